#!/usr/bin/env bash
# The paper's Fig. 9 through the pipeline: runs its three scenarios (config/paper_fig9_feedforward.yaml,
# paper_fig9_feedback.yaml, paper_fig9_single_rate.yaml) with mrvs_run into OUT/feedforward, OUT/feedback and
# OUT/single_rate, then compares them with mrvs_compare:
#   OUT/fig9a: the multirate feedforward repetitive controller with the feedback one (Fig. 9a)
#   OUT/fig9b: the multirate (feedback) controller with the single-rate one (Fig. 9b)
# and prints where the pages are.
#   usage: scripts/fig9.sh [OUT] [extra mrvs_run flags, e.g. --set duration_sec=4]   (default OUT: out/fig9)
# The binaries come from $MRVS_BIN (default build/release/bin: build them first, e.g. with scripts/demo.sh or
# cmake --preset release && cmake --build --preset release).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=$root/out/fig9
if [ $# -ge 1 ] && [ "${1#-}" = "$1" ]; then  # an OUT (not a flag of mrvs_run)
  out=$1
  shift
fi
bin=${MRVS_BIN:-$root/build/release/bin}
case $bin in /*) ;; *) bin=$PWD/$bin ;; esac
for b in mrvs_run mrvs_compare; do
  if [ ! -x "$bin/$b" ]; then
    echo "fig9.sh: error: no $bin/$b (build first, or set MRVS_BIN to the folder of the mrvs binaries)" >&2
    exit 2
  fi
done
mkdir -p "$out"
out=$(cd "$out" && pwd)

# LCM's UDP multicast would leave through this machine's network interface: unless it already stays on the
# loopback (as inside scripts/netns.sh), each run gets a private network namespace (as scripts/demo.sh does).
run=("$bin/mrvs_run")
if ! ip route get 239.255.76.67 2>/dev/null | grep -q " dev lo "; then
  run=("$root/scripts/netns.sh" "$bin/mrvs_run")
fi

for name in feedforward feedback single_rate; do
  echo "fig9.sh: running paper_fig9_$name into $out/$name"
  "${run[@]}" --config "$root/config/paper_fig9_$name.yaml" --out "$out/$name" "$@"
done

echo "fig9.sh: Fig. 9a, feedforward with feedback"
"$bin/mrvs_compare" "$out/feedforward" "$out/feedback" --labels feedforward,feedback --out "$out/fig9a"
echo "fig9.sh: Fig. 9b, multirate with single rate"
"$bin/mrvs_compare" "$out/feedback" "$out/single_rate" --labels multirate,single_rate --out "$out/fig9b"

echo
echo "fig9.sh: pages:"
printf '  %-38s %s\n' "Fig. 9a (feedforward with feedback):" "$out/fig9a/compare.html"
printf '  %-38s %s\n' "Fig. 9b (multirate with single rate):" "$out/fig9b/compare.html"
for name in feedforward feedback single_rate; do
  printf '  %-38s %s\n' "run $name:" "$out/$name/report.html"
done
