#!/usr/bin/env bash
# Set-up, configure, build (release preset, warnings as errors) and run every test: ctest (unit, app,
# e2e, and each fuzz target replaying its corpus and past crashes), then each fuzz target under libFuzzer
# for a fixed number of inputs (scripts/fuzz.sh --runs). With --asan (what CI runs) ctest runs again on the
# asan preset (AddressSanitizer + UndefinedBehaviorSanitizer, -O1 with line tables), all but the tests
# whose subject is not the project's C++ (the layout and layering checks, the installed package, the lcm-spy
# GUI, the browser's view of report.html, the Slurm daemons): their C++ paths run under the sanitizers in
# the other tests.
# Usage: scripts/test.sh [--asan] [extra ctest arguments, e.g. -L unit or -R Loader; then no fuzzing]
set -euo pipefail
cd "$(dirname "$0")/.."
asan=0
if [ "${1:-}" = "--asan" ]; then
  asan=1
  shift
fi
bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release
ctest --test-dir build/release --output-on-failure -j "$jobs" "$@"
if [ $# -eq 0 ]; then
  bash scripts/fuzz.sh --runs 3000
fi
if [ "$asan" -eq 1 ]; then
  cmake --preset asan >/dev/null
  cmake --build --preset asan
  if [ $# -eq 0 ]; then
    ctest --preset asan -j "$jobs" -E '^(style\.|package\.|e2e\.(lcm_spy|report|sweep_slurm)$)'
  else
    ctest --preset asan -j "$jobs" "$@"
  fi
fi
