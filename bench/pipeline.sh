#!/usr/bin/env bash
# Pipeline benchmark: runs the default scenario end to end (both videos) RUNS times with mrvs_run, and
# each stage of a frame alone (mrvs_bench_stages), in one session, inside a private network namespace.
# Reports the real-time factor and the ratio of the pipeline's wall time per frame to the sum of the
# stages measured alone (medians over the runs); then the whole command as a user waits for it (plots,
# the linear counterpart and report.html included), RUNS times: its wall time, real-time factor, the
# ratio whole command / loop, and the CPU seconds and peak memory of each process (summary.json
# "resources", from wait4 and getrusage). The loop is set against its critical path: the sum over the
# frames of what each frame waits for (render + extract + round trip + control + arm, timing.csv). Then
# the renderer against OSMesa's floor at both image sizes (bench/render/render_floor.cc).
#   usage: bench/pipeline.sh [CONFIG] [RUNS=3]   (after scripts/test.sh or a release build; without CONFIG:
#          config/default.yaml (640 x 480) and config/paper_fig9_feedback.yaml (960 x 720), one after the other)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${2:-3}
bin=${MRVS_BIN:-build/release/bin}
if [ -z "${1:-}" ]; then
  "$0" config/default.yaml "$runs"
  "$0" config/paper_fig9_feedback.yaml "$runs"
  echo "renderer against OSMesa's floor (per frame, medians; render_over_* are the ratios):"
  "$bin/../bench/render_floor" 300
  exit 0
fi
config=$1
[ -x "$bin/mrvs_bench_stages" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 2; }
out=$(mktemp -d)
tests/e2e/netns.sh bash -c '
  set -euo pipefail
  bin=$1; config=$2; runs=$3; out=$4
  for i in $(seq 1 "$runs"); do
    "$bin/mrvs_run" --config "$config" --out "$out/run$i" --set output.plots=false >/dev/null
  done
  "$bin/mrvs_bench_stages" --config "$config" > "$out/stages.json"
  for i in $(seq 1 "$runs"); do
    "$bin/mrvs_run" --config "$config" --out "$out/whole$i" >/dev/null
  done
' netns "$bin" "$config" "$runs" "$out"
/usr/bin/python3 - "$out" "$runs" <<'PY'
import csv, json, statistics, sys
out, runs = sys.argv[1], int(sys.argv[2])
s = [json.load(open(f"{out}/run{i}/summary.json")) for i in range(1, runs + 1)]
stages = json.load(open(f"{out}/stages.json"))
frame = statistics.median(x["frame_wall_us"] for x in s)
rtf = statistics.median(x["realtime_factor"] for x in s)
print(f"pipeline ({runs} runs of {s[0]['scenario']}, {s[0]['frames_total']} frames, both videos):")
print(f"  real-time factor (median): {rtf:.2f}x   (simulated {s[0]['simulated_sec']:.1f} s)")
print(f"  wall time per frame (median of runs): {frame:.0f} us")
print("  stages alone (median per frame, us):")
for k in ("render_us", "extract_us", "encode_us", "control_us", "arm_us", "roundtrip_us", "log_us", "world_video_us"):
    print(f"    {k[:-3]:12s} {stages[k]:9.1f}")
print(f"    {'sum':12s} {stages['sum_us']:9.1f}")
print(f"  pipeline / sum of stages alone: {frame / stages['sum_us']:.3f}")
def critical_sec(run):  # what the frames waited for, summed over the run
    rows = list(csv.DictReader(open(f"{out}/{run}/timing.csv")))
    return 1e-6 * sum(sum(float(r[k]) for k in ("render_us", "extract_us", "roundtrip_us", "control_us", "arm_us"))
                      for r in rows)
crit = statistics.median(critical_sec(f"run{i}") for i in range(1, runs + 1))
loop = statistics.median(x["wall_sec"] for x in s)
print(f"  loop {loop:.2f} s, critical path {crit:.2f} s (render + extract + round trip + control + arm):"
      f" loop / critical path {statistics.median(x['wall_sec'] / critical_sec(f'run{i + 1}') for i, x in enumerate(s)):.2f}")
w = [json.load(open(f"{out}/whole{i}/summary.json")) for i in range(1, runs + 1)]
med = lambda f: statistics.median(f(x) for x in w)
whole = med(lambda x: x["command_wall_sec"])
print(f"whole command ({runs} runs, both videos, plots, linear counterpart, report.html), medians:")
print(f"  {whole:.2f} s for {w[0]['simulated_sec']:.1f} s simulated: {w[0]['simulated_sec'] / whole:.2f}x real time;"
      f" whole command / loop {med(lambda x: x['command_wall_sec'] / x['wall_sec']):.2f}")
if all("command_phases" in x for x in w):  # builds before it had no such account
    print(f"  before the loop {med(lambda x: x['command_phases']['before_loop_sec']):.3f} s (the processes' start, "
          f"the renderer's set-up), after it {med(lambda x: x['command_phases']['after_loop_sec']):.3f} s (their end, "
          "the summary, the figures, the page)")
print(f"  CPU seconds, all processes: {med(lambda x: x['resources']['total_cpu_sec']):.2f}")
# "report": the page's Python process ("plots" in builds before the plots were drawn in mrvs_run).
for p in ("camera", "controller", "report", "plots", "launcher"):
    if not all(p in x["resources"] for x in w):
        continue
    print(f"    {p:10s} {med(lambda x: x['resources'][p]['cpu_sec']):6.2f} CPU s, peak "
          f"{med(lambda x: x['resources'][p]['peak_rss_mb']):6.1f} MB")
PY
rm -rf "$out"
