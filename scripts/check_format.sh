#!/usr/bin/env bash
# Layout check: every C++ file of the project as clang-format 14 lays it out (.clang-format). Prints the
# files that differ and how to fix them, and exits 1; or "format: ok".
#   usage: scripts/check_format.sh [--fix]
set -euo pipefail
cd "$(dirname "$0")/.."
fmt=clang-format-14
command -v "$fmt" >/dev/null || { echo "format: $fmt not found (Debian package clang-format-14; scripts/setup.sh)"; exit 1; }
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cc' '*.h')
else
  mapfile -t files < <(find src apps tests bench examples -name '*.cc' -o -name '*.h' | sort)
fi
if [ "${1:-}" = "--fix" ]; then
  "$fmt" -i --style=file "${files[@]}"
  echo "format: ${#files[@]} files laid out"
  exit 0
fi
# One clang-format for all files; each file it would change is named in its "file:line:col: error:" lines.
if report=$("$fmt" --style=file --dry-run --Werror "${files[@]}" 2>&1); then
  echo "format: ok (${#files[@]} files)"
  exit 0
fi
mapfile -t bad < <(printf '%s\n' "$report" | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: .*/\1/p' | sort -u)
[ ${#bad[@]} -gt 0 ] || bad=("(clang-format failed: $(printf '%s' "$report" | head -1))")
if [ ${#bad[@]} -gt 0 ]; then
  printf 'format: not as clang-format lays it out: %s\n' "${bad[@]}"
  echo "format: ${#bad[@]} files; fix them with scripts/check_format.sh --fix"
  exit 1
fi
echo "format: ok (${#files[@]} files)"
