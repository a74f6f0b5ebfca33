#!/usr/bin/env bash
# Builds the fuzz preset (clang 14: libFuzzer, AddressSanitizer, UndefinedBehaviorSanitizer) and runs
# every target of tests/fuzz on its corpus.
#   scripts/fuzz.sh [SECONDS]   each target for SECONDS (default 60), new inputs kept in build/fuzz/corpus/
#   scripts/fuzz.sh --runs N    each target for N inputs with a fixed seed (what scripts/test.sh does)
# A crash leaves its input in build/fuzz/crashes/<target>/ and ends the script with exit 1; once fixed,
# the input goes into tests/fuzz/regressions/<target>/, where ctest replays it (fuzz.<target>.replay).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=(-max_total_time=60)
case "${1:-}" in
  --runs) [ -n "${2:-}" ] || { echo "usage: scripts/fuzz.sh [SECONDS | --runs N]" >&2; exit 2; }; mode=(-runs="$2" -seed=1) ;;
  "") ;;
  *[!0-9]*) echo "usage: scripts/fuzz.sh [SECONDS | --runs N]" >&2; exit 2 ;;
  *) mode=(-max_total_time="$1") ;;
esac
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1"
export LSAN_OPTIONS="suppressions=$PWD/cmake/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
failed=0
for target in loader set_override messages datagram; do
  bin=build/fuzz/fuzz/${target}_fuzz
  work=build/fuzz/corpus/$target
  crashes=build/fuzz/crashes/$target
  mkdir -p "$work" "$crashes"
  seeds=(tests/fuzz/corpus/$target tests/fuzz/regressions/$target)
  [ "$target" = loader ] && seeds+=(config)
  # rss_limit: unbounded memory is a finding too; -timeout: so is a hang.
  if "$bin" "${mode[@]}" -rss_limit_mb=1024 -timeout=10 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$crashes/" "$work" "${seeds[@]}" >"build/fuzz/$target.log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "build/fuzz/$target.log" | grep -o '[0-9]*$' || echo "?")
    secs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "build/fuzz/$target.log" | grep -o 'in [0-9]*' | grep -o '[0-9]*' || echo "?")
    echo "fuzz $target: ${runs} inputs in ${secs} s, no crash"
  else
    echo "fuzz $target: FAILED (build/fuzz/$target.log; inputs in $crashes/)"
    tail -n 30 "build/fuzz/$target.log"
    failed=1
  fi
done
exit $failed
