#!/usr/bin/env bash
# mrvs_analyze benchmark: the whole command of each subcommand (start to exit, wall and CPU seconds of the
# process and its threads, from wait4) on config/default.yaml, without figures (--set output.plots=false)
# and with them, RUNS times each, interleaved; medians.
#   usage: bench/analyze.sh [RUNS=5]   (after scripts/test.sh or a release build)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
bin=${MRVS_BIN:-build/release/bin}
[ -x "$bin/mrvs_analyze" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
/usr/bin/python3 - "$bin/mrvs_analyze" "$runs" "$out" <<'PY'
import os, statistics, subprocess, sys, time
exe, runs, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
subcommands = ["design", "error-ratio", "frequency-response", "simulate", "arm-response"]
times = {}
for i in range(runs):
    for sub in subcommands:
        for plots in ("false", "true"):
            cmd = [exe, sub, "--config", "config/default.yaml", "--out", os.path.join(out, f"{sub}_{plots}_{i}"),
                   "--set", f"output.plots={plots}"]
            t0 = time.monotonic()
            p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            _, status, ru = os.wait4(p.pid, 0)
            wall = time.monotonic() - t0
            err = p.stderr.read().decode()
            p.stderr.close()
            if os.waitstatus_to_exitcode(status) != 0:
                sys.exit(f"{' '.join(cmd)} failed: {err.strip()}")
            times.setdefault((sub, plots), []).append((wall, ru.ru_utime + ru.ru_stime))
med = statistics.median
print(f"mrvs_analyze on config/default.yaml, whole command, {runs} runs each, interleaved, medians:")
print(f"{'subcommand':<20} {'no figure wall':>15} {'CPU':>8} {'with figure wall':>17} {'CPU':>8}")
for sub in subcommands:
    cells = []
    for plots in ("false", "true"):
        w = med(t[0] for t in times[(sub, plots)])
        c = med(t[1] for t in times[(sub, plots)])
        cells.append((w, c))
    print(f"{sub:<20} {cells[0][0] * 1e3:>12.1f} ms {cells[0][1] * 1e3:>5.0f} ms "
          f"{cells[1][0] * 1e3:>14.1f} ms {cells[1][1] * 1e3:>5.0f} ms")
PY
