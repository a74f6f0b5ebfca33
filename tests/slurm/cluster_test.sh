#!/usr/bin/env bash
# Checks tests/slurm/cluster.sh end to end: starts a one-node Slurm cluster in a fresh temporary
# folder, runs a 6-task job array throttled to 2 at a time (each task writes its array index,
# hostname, working folder, user and an environment variable of ours to a file), checks those
# files and the throttle, checks `sbatch --wait` exit codes and that sbatch to an unknown partition
# fails, stops the cluster and checks that its daemons are gone. The cluster is always stopped and
# the folder removed, whatever happens.
#
#   scripts/netns.sh bash tests/slurm/cluster_test.sh
#   bash tests/slurm/cluster_test.sh      (re-executes itself under scripts/netns.sh)
#
# Needs root. Prints how long start and stop took, then `cluster_test: ok` (exit 0), or a one-line
# reason `cluster_test: FAIL: ...` (exit 1; the cluster's log tails go to stderr).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)
root=$(cd "$here/../.." && pwd -P)
cluster=$here/cluster.sh

fail() {
  echo "cluster_test: FAIL: $*"
  exit 1
}

[ "$(id -u)" -eq 0 ] || fail "needs root"

# Only lo (and the kernel's fallback tunnel devices) means a private network namespace.
private_netns() {
  ! ip -o link show | awk -F': ' '{ sub(/@.*/, "", $2); print $2 }' |
    grep -qvxE 'lo|tunl0|sit0|ip6tnl0|ip6gre0|gre0|gretap0|erspan0|ip_vti0|ip6_vti0'
}
if ! private_netns; then
  [ -z "${CLUSTER_TEST_REEXEC:-}" ] || fail "not in a private network namespace"
  CLUSTER_TEST_REEXEC=1 exec "$root/scripts/netns.sh" bash "$here/cluster_test.sh" "$@"
fi

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }

dir=$(mktemp -d /tmp/slurm-cluster-test.XXXXXX)
cleanup() {
  "$cluster" stop "$dir/cluster" >/dev/null 2>&1 || true
  rm -rf "$dir"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP
chmod 0755 "$dir" # mktemp makes it 0700, but munged (user munge) must reach the cluster folder
mkdir -p "$dir/work" "$dir/out"

dump_logs() {
  local f
  for f in "$dir"/cluster/log/slurmctld.log "$dir"/cluster/log/slurmd.log "$dir"/out/*.log; do
    [ -s "$f" ] || continue
    echo "---- tail of $f" >&2
    tail -n 20 "$f" >&2
  done
}

t0=$(now)
env_line=$("$cluster" start "$dir/cluster") || fail "cluster.sh start failed"
t1=$(now)
[ "$env_line" = "export SLURM_CONF=$dir/cluster/slurm.conf" ] ||
  fail "cluster.sh start printed '$env_line', not one export line"
eval "$env_line"
start_s=$(elapsed "$t0" "$t1")

# The tasks run in the submit folder with our environment (sbatch's default --export=ALL).
export CLUSTER_TEST_TOKEN=token$$
cat >"$dir/work/task.sh" <<EOF
#!/bin/bash
#SBATCH --job-name=cluster_test
#SBATCH --output=$dir/out/%a.log
#SBATCH --error=$dir/out/%a.log
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -eu
start=\$(date +%s.%N)
sleep 1
printf '%s %s %s %s %s %s %s\n' "\$SLURM_ARRAY_TASK_ID" "\$(hostname)" "\$(pwd -P)" "\$(id -u)" \\
  "\$CLUSTER_TEST_TOKEN" "\$start" "\$(date +%s.%N)" >"$dir/out/task_\$SLURM_ARRAY_TASK_ID.tmp"
mv "$dir/out/task_\$SLURM_ARRAY_TASK_ID.tmp" "$dir/out/task_\$SLURM_ARRAY_TASK_ID"
EOF

cd "$dir/work"
t2=$(now)
jobid=$(sbatch --parsable --array=0-5%2 task.sh) || fail "sbatch of the job array failed"
jobid=${jobid%%;*}
[[ $jobid =~ ^[0-9]+$ ]] || fail "sbatch --parsable printed '$jobid'"

# Wait (at most 120 s) until no task of the job is pending or running. squeue lists only active
# jobs by default; finished ones (CD, F, CA, ...) are ignored should they show up.
deadline=$((SECONDS + 120))
while :; do
  states=$(squeue -h -j "$jobid" -o %t 2>/dev/null) || {
    ((SECONDS < deadline)) || fail "squeue keeps failing"
    sleep 1
    continue
  }
  active=$(grep -cvxE 'CD|F|CA|TO|NF|OOM|BF|DL|PR' <<<"$states" || true)
  [ -n "$states" ] || active=0
  ((active > 0)) || break
  if ((SECONDS >= deadline)); then
    dump_logs
    fail "job $jobid still queued after 120 s: $(tr '\n' ' ' <<<"$states")"
  fi
  sleep 0.5
done
t3=$(now)
array_s=$(elapsed "$t2" "$t3")

host=$(hostname)
for i in 0 1 2 3 4 5; do
  f=$dir/out/task_$i
  [ -s "$f" ] || { dump_logs; fail "task $i wrote no $f"; }
  read -r id h wd uid token start end <"$f"
  [ "$id" = "$i" ] || fail "task $i wrote the id '$id'"
  [ "$h" = "$host" ] || fail "task $i ran on host '$h', not '$host'"
  [ "$wd" = "$dir/work" ] || fail "task $i ran in '$wd', not in the submit folder"
  [ "$uid" = 0 ] || fail "task $i ran as uid $uid, not root"
  [ "$token" = "$CLUSTER_TEST_TOKEN" ] || fail "task $i did not get our environment"
  echo "$start +1" >>"$dir/events"
  echo "$end -1" >>"$dir/events"
done
# The %2 throttle: never more than 2 tasks at once.
most=$(sort -n "$dir/events" | awk '{ n += $2; if (n > m) m = n } END { print m }')
((most <= 2)) || fail "$most tasks ran at once despite %2"

# sbatch --wait returns 0 when every task succeeded and non-zero when one failed.
rc=0
timeout 120 sbatch --wait --quiet --array=0-1 --output=/dev/null --wrap true || rc=$?
[ "$rc" -eq 0 ] || fail "sbatch --wait of a succeeding array returned $rc"
rc=0
# shellcheck disable=SC2016 # expanded by the task
timeout 120 sbatch --wait --quiet --array=0-1 --output=/dev/null \
  --wrap '[ "$SLURM_ARRAY_TASK_ID" = 0 ] || exit 3' || rc=$?
if [ "$rc" -eq 0 ] || [ "$rc" -eq 124 ]; then
  fail "sbatch --wait of an array with a failing task returned $rc"
fi

# A bad partition is refused at submission.
if sbatch --quiet --partition=no_such_partition --wrap true >/dev/null 2>&1; then
  fail "sbatch to an unknown partition succeeded"
fi

pids=$(cat "$dir"/cluster/run/*.pid "$dir"/cluster/munge/munged.pid 2>/dev/null | tr -dc '0-9\n')
cd /
t4=$(now)
"$cluster" stop "$dir/cluster" || fail "cluster.sh stop failed"
t5=$(now)
stop_s=$(elapsed "$t4" "$t5")
for pid in $pids; do
  if [ -e "/proc/$pid/stat" ] && ! grep -q ') Z ' "/proc/$pid/stat" 2>/dev/null; then
    fail "process $pid ($(cat "/proc/$pid/comm" 2>/dev/null)) survived cluster.sh stop"
  fi
done
"$cluster" stop "$dir/cluster" || fail "a second cluster.sh stop failed"

echo "cluster_test: start ${start_s} s, 6-task array ${array_s} s, stop ${stop_s} s"
echo "cluster_test: ok"
