#!/usr/bin/env bash
# Set-up, configure, build (release preset, warnings as errors) and run every test.
# Usage: scripts/test.sh [extra ctest arguments, e.g. -L unit or -R Loader]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build/release --output-on-failure -j "$jobs" "$@"
