#!/usr/bin/env bash
# cmake --install of this build into a temporary prefix, then from there: examples/ builds against the
# installed package (find_package(mrvs)) and runs; the installed mrvs_run runs a scenario of
# share/mrvs/config and finds its plot scripts in share/mrvs/plot (not in the source tree).
#   usage: install_test.sh BUILD_DIR SOURCE_DIR   (inside a private network namespace: tests/e2e/netns.sh)
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "install_test: FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" || { tail -5 "$tmp/install.log"; fail "cmake --install"; }
for f in bin/mrvs_run bin/mrvs_sweep bin/mrvs_compare lib/cmake/mrvs/mrvsConfig.cmake include/mrvs/control/design.h \
         include/mrvs/summary/run_summary.h include/mrvs/lcmt_mrvs_feature.hpp share/mrvs/plot/report.py share/mrvs/plot/run_folder.json \
         share/mrvs/config/default.yaml libexec/mrvs/mrvs_prefault.so; do
  [ -e "$tmp/prefix/$f" ] || fail "not installed: $f"
done

# The example, built against the installed package only.
cmake -S "$src/examples" -B "$tmp/example" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  > "$tmp/configure.log" 2>&1 || { tail -20 "$tmp/configure.log"; fail "configuring examples/ against the package"; }
cmake --build "$tmp/example" > "$tmp/build.log" 2>&1 || { tail -20 "$tmp/build.log"; fail "building examples/"; }
out=$("$tmp/example/feedback_repetitive")
echo "$out"
/usr/bin/python3 - "$out" <<'PY' || fail "the example's figures"
import re, sys
rows = {m.group(1): (float(m.group(2)), float(m.group(3))) for m in
        re.finditer(r"^(\S+): steady-state RMS error (\S+), max at the frame instants (\S+)$", sys.argv[1], re.M)}
mr, sr = rows["multirate_feedback_repetitive"], rows["single_rate"]
# Both reject the target exactly at the frame instants once the transient (poles at -20 rad/s: e^(-20 * 9)
# ~ 1e-78) has gone: what is left is round-off, far below 1e-9 m of a 1 m target.
assert mr[1] < 1e-9 and sr[1] < 1e-9, rows
# Between the frames only the multirate controller rejects it (the paper's Fig. 9b: about 25 dB at N = 4).
assert mr[0] < sr[0] / 10, rows
print(f"multirate / single rate steady RMS: {mr[0] / sr[0]:.3g}")
PY

# The installed app: a scenario of share/mrvs/config, its plots and page from share/mrvs/plot.
run="$tmp/run"
"$tmp/prefix/bin/mrvs_run" --config "$tmp/prefix/share/mrvs/config/default.yaml" --out "$run" \
  --set duration_sec=1.0 > "$tmp/run.log" 2>&1 || { tail -5 "$tmp/run.log"; fail "the installed mrvs_run"; }
for f in errors.svg errors_steady.svg report.html summary.json scenario.yaml; do
  [ -s "$run/$f" ] || fail "the installed mrvs_run wrote no $f"
done
# Without the installed page script it says where it looked: the prefix, not the source tree.
rm "$tmp/prefix/share/mrvs/plot/report.py"
"$tmp/prefix/bin/mrvs_run" --config "$tmp/prefix/share/mrvs/config/default.yaml" --out "$run" \
  --set duration_sec=1.0 --set output.plots=false > "$tmp/run2.log" 2>&1 || true
grep -q "report: plot script not found: $tmp/prefix/share/mrvs/plot/report.py" "$tmp/run2.log" ||
  { cat "$tmp/run2.log"; fail "the installed app does not look for its scripts in share/mrvs/plot"; }
echo "install_test: ok"
