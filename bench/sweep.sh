#!/usr/bin/env bash
# Sweep benchmark: the same 8-point sweep (config/default.yaml, 2 s each, a 2 x 2 grid x 2 seeds) run
# serially (--jobs 1) and two at a time (--jobs 2), RUNS times each, interleaved, in one session inside a
# private network namespace. Reports the median wall time of the points (the pool, from sweep.json
# "last_run") and of the whole command, with their ratios, and the overhead per
# point: a point's wall time (mrvs_sweep run-point, point.json) minus the loop of its run (summary.json
# wall_sec), i.e. process starts, LCM set-up and teardown, the linear counterpart and the summary; and the
# bound that a point's own use of the cores puts on the ratio. Each sweep runs twice: with the pool's camera
# workers (one camera process per slot, the default) and with --camera-per-point (a camera process per
# point, as a Slurm task or a single mrvs_run has).
#   usage: bench/sweep.sh [RUNS=3]   (after scripts/test.sh or a release build; MRVS_SWEEP_BENCH_SEC sets
#          the points' duration, 2.0 s by default; the shipped noise and delay sweeps use 4 s)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
bin=${MRVS_BIN:-build/release/bin}
[ -x "$bin/mrvs_sweep" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 2; }
out=$(mktemp -d)
cat > "$out/sweep.yaml" <<YAML
base: $PWD/config/default.yaml
set:
  duration_sec: ${MRVS_SWEEP_BENCH_SEC:-2.0}
grid:
  camera.noise_stddev: [0, 2]
  controller.type: [multirate_feedforward_repetitive, single_rate]
repeats:
  seeds: [1, 2]
YAML
tests/e2e/netns.sh bash -c '
  set -euo pipefail
  bin=$1; runs=$2; out=$3
  for i in $(seq 1 "$runs"); do
    for mode in warm cold; do
      for jobs in 1 2; do
        extra=""
        [ "$mode" = cold ] && extra=--camera-per-point
        t0=$(date +%s.%N)
        "$bin/mrvs_sweep" run "$out/sweep.yaml" --out "$out/${mode}_j${jobs}_$i" --jobs "$jobs" $extra >/dev/null
        t1=$(date +%s.%N)
        echo "$mode $jobs $i $t0 $t1" >> "$out/times"
      done
    done
  done
' netns "$bin" "$runs" "$out"
/usr/bin/python3 - "$out" <<'PY'
import glob, json, os, statistics, sys
out = sys.argv[1]
# The files' names, from the table of the run and sweep folders (summary/run_folder.h, sweep_folder.h).
table = json.load(open("scripts/plot/run_folder.json"))
RUN = {e["key"]: e["name"] for e in table["run"]}
SWEEP = {e["key"]: e["name"] for e in table["sweep"]["folder"]}
POINT = {e["key"]: e["name"] for e in table["sweep"]["point"]}
med = statistics.median
wall = {}
for line in open(os.path.join(out, "times")):
    mode, jobs, i, t0, t1 = line.split()
    wall.setdefault((mode, int(jobs)), []).append(float(t1) - float(t0))
print(f"sweep of 8 points ({os.environ.get('MRVS_SWEEP_BENCH_SEC', '2.0')} s each), {len(wall[('warm', 1)])} runs "
      "of each, interleaved, medians:")
pool = {}
for mode, title in (("warm", "a camera worker per slot (the default)"), ("cold", "a camera per point (--camera-per-point)")):
    for d in glob.glob(os.path.join(out, f"{mode}_j*_*")):
        j = json.load(open(os.path.join(d, SWEEP["plan"])))
        pool.setdefault((mode, j["last_run"]["jobs"]), []).append(j["last_run"]["pool_wall_sec"])
    overhead, point_wall, loop, cores_used, cpu = [], [], [], [], []
    for d in glob.glob(os.path.join(out, f"{mode}_j1_*", SWEEP["points"], "*")):
        p = json.load(open(os.path.join(d, POINT["status"])))
        s = json.load(open(os.path.join(d, RUN["summary"])))
        point_wall.append(p["wall_sec"])
        loop.append(s["wall_sec"])
        overhead.append(p["wall_sec"] - s["wall_sec"])
        cpu.append(s["resources"]["total_cpu_sec"])
        cores_used.append(s["resources"]["total_cpu_sec"] / s["command_wall_sec"])
    p1, p2 = med(pool[(mode, 1)]), med(pool[(mode, 2)])
    s1, s2 = med(wall[(mode, 1)]), med(wall[(mode, 2)])
    print(f"{title}:")
    print(f"  the points (the pool):  --jobs 1: {p1:.2f} s   --jobs 2: {p2:.2f} s   ratio {p2 / p1:.2f}")
    print(f"  whole command (plan, pool, collect with its plots and page):  --jobs 1: {s1:.2f} s   --jobs 2: {s2:.2f} s"
          f"   ratio {s2 / s1:.2f}")
    print(f"  per point (serial runs): {med(point_wall):.3f} s, of which the run's loop {med(loop):.3f} s; overhead "
          f"{med(overhead):.3f} s; {med(cpu):.3f} CPU s over its processes")
    # A point alone already keeps more than one core busy (the camera renders on llvmpipe's threads while the
    # controller and the linear counterpart run beside it): with C CPU seconds in W seconds of wall time, two
    # points at a time on two cores take at least C / (2 W) of the serial time.
    u = med(cores_used)
    print(f"  a point alone keeps {u:.2f} cores busy (CPU seconds of all its processes / its wall time): two at a "
          f"time can take no less than {u / 2:.2f} of the serial time")
print(f"two at a time with camera workers against one at a time with a camera per point (each point as a "
      f"single mrvs_run runs it): the pool {med(pool[('warm', 2)]) / med(pool[('cold', 1)]):.2f} of the time")
for jobs in (1, 2):
    print(f"camera workers against a camera per point, --jobs {jobs}: the pool "
          f"{med(pool[('cold', jobs)]) / med(pool[('warm', jobs)]):.2f}x faster, the whole command "
          f"{med(wall[('cold', jobs)]) / med(wall[('warm', jobs)]):.2f}x")
PY
rm -rf "$out"
