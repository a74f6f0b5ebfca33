# Benchmarks (Google Benchmark); not part of ctest's pass/fail.
