#!/usr/bin/env bash
# A throw-away one-node Slurm cluster (slurmctld + slurmd + munged) for tests, living entirely in a
# state folder: keys, sockets, configuration, spool, state, PID files and logs all go under DIR, and
# nothing is installed or started as a system service.
#
#   tests/slurm/cluster.sh start [--allow-host-network] DIR
#       Creates DIR, writes DIR/slurm.conf and a munge key, starts munged, slurmctld and slurmd, waits
#       until the node `localhost` (partition `debug`, the default) is idle, and prints exactly one line
#       on stdout:  export SLURM_CONF=DIR/slurm.conf
#       so that a caller may  eval "$(tests/slurm/cluster.sh start "$dir")"  and then use sbatch,
#       squeue, sinfo and scancel. Diagnostics go to stderr; on failure it prints the tail of the logs
#       and exits 1.
#   tests/slurm/cluster.sh stop DIR
#       Cancels what is left in the queue, then stops slurmd, slurmctld and munged by their PID files
#       (SIGTERM, bounded wait, then SIGKILL) and kills what is left of this cluster's jobs
#       (slurmstepd and the job processes). Stopping a stopped (or never started) cluster is fine,
#       from any network namespace. DIR itself (logs included) is left for the caller to remove.
#
# Needs root (jobs run as the submitting user, root). `start` must run inside a private network
# namespace that the caller made, e.g.
#   scripts/netns.sh bash -c 'eval "$(tests/slurm/cluster.sh start /tmp/c)"; sbatch ...; ...'
# or `unshare -n`: it refuses when it sees a network interface other than lo, unless
# --allow-host-network is given (then the daemons listen on the machine's real network).
# Do not use `ip netns exec`: it remounts /sys. Jobs run in the daemons' namespace (so they see its
# loopback, e.g. for LCM multicast) and in the caller's file system and working folder, with the
# submitter's environment (sbatch's default --export=ALL).
#
# Environment (optional): SLURM_TEST_CTLD_PORT / SLURM_TEST_SLURMD_PORT (default 16817 / 16818),
# SLURM_TEST_START_TIMEOUT (seconds to wait for the node to be idle, default 30).
#
# Quirks handled here:
# - munged runs as user munge: DIR (and its parents) must be searchable by munge, so DIR gets mode
#   0755; DIR/munge is owned by munge, mode 0755 (munged insists that everybody may search the
#   folder of its socket), and the key is munge-owned, mode 0400. munged also refuses a log, PID or
#   key file below a folder that is group/world-writable without the sticky bit (/tmp itself is
#   fine, being sticky; /tmp/x with mode 0777 is not): then we retry with --force, which turns
#   those refusals into warnings, and say so on stderr.
# - Names: the node is called `localhost` (slurmd -N localhost, so the machine's hostname does not
#   matter) and resolves through /etc/hosts to 127.0.0.1. In a fresh namespace that is not enough:
#   Slurm resolves with getaddrinfo(AI_ADDRCONFIG), and glibc then returns no IPv4 address at all
#   while 127.0.0.1 is the only IPv4 address configured ("Unable to resolve localhost", slurmd
#   "Unable to bind listen port"). So `start` brings lo up and adds 127.0.0.2/8 to it, only inside
#   a private namespace; the namespace keeps that address after stop.
# - cgroups: proctrack/linuxproc and task/none, so no cgroup plugin is loaded and no cgroup.conf is
#   needed (nothing under /sys/fs/cgroup is touched).
# - The daemons daemonise themselves with stdin/stdout/stderr on /dev/null or their logs, so
#   $(cluster.sh start DIR) returns as soon as the node is idle.
set -euo pipefail

prog=tests/slurm/cluster.sh
usage() {
  echo "usage: $prog start [--allow-host-network] DIR | $prog stop DIR" >&2
  exit 2
}
die() {
  echo "cluster.sh: error: $*" >&2
  exit 1
}

ctld_port=${SLURM_TEST_CTLD_PORT:-16817}
slurmd_port=${SLURM_TEST_SLURMD_PORT:-16818}
start_timeout=${SLURM_TEST_START_TIMEOUT:-30}

# alive PID NAME: true when process PID runs and is not a zombie, and (with NAME) its comm is NAME.
alive() {
  local pid=$1 name=${2:-} stat comm
  [[ $pid =~ ^[0-9]+$ ]] || return 1
  { read -r stat <"/proc/$pid/stat"; } 2>/dev/null || return 1
  # Field 3, after the parenthesised comm (which may hold blanks).
  stat=${stat##*) }
  [ "${stat%% *}" != Z ] || return 1
  if [ -n "$name" ]; then
    { read -r comm <"/proc/$pid/comm"; } 2>/dev/null || return 1
    [ "$comm" = "$name" ] || return 1
  fi
  return 0
}

# pid_of PIDFILE NAME: the PID in PIDFILE if that process is alive and is NAME, else nothing.
pid_of() {
  local pid
  [ -r "$1" ] || return 0
  pid=$(tr -dc 0-9 <"$1" 2>/dev/null || true)
  if [ -n "$pid" ] && alive "$pid" "$2"; then
    echo "$pid"
  fi
}

# terminate PID NAME: SIGTERM, wait up to 10 s, then SIGKILL and wait up to 5 s more.
terminate() {
  local pid=$1 name=$2 i
  alive "$pid" "$name" || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do
    alive "$pid" "$name" || return 0
    sleep 0.1
  done
  echo "cluster.sh: $name ($pid) ignored SIGTERM; sending SIGKILL" >&2
  kill -KILL "$pid" 2>/dev/null || true
  for ((i = 0; i < 50; i++)); do
    alive "$pid" "$name" || return 0
    sleep 0.1
  done
  echo "cluster.sh: warning: $name ($pid) still alive" >&2
}

show_logs() {
  local f
  for f in "$dir/munge/munged.log" "$dir/log/slurmctld.log" "$dir/log/slurmd.log"; do
    if [ -s "$f" ]; then
      echo "---- tail of $f" >&2
      tail -n 15 "$f" >&2
    fi
  done
}

fail_start() {
  echo "cluster.sh: error: $*" >&2
  show_logs
  stop_cluster
  exit 1
}

# Processes of this cluster that outlive slurmd (when the jobs could not be cancelled): slurmstepd,
# which carries slurmd's environment, so our SLURM_CONF; the job processes below it; and job
# processes that left that tree, which carry SLURM_CONF and SLURM_JOB_ID in their environment
# (the caller's shell has SLURM_CONF too, but no SLURM_JOB_ID of this cluster).
leftovers() {
  local pid steps=
  for pid in $(pgrep -x slurmstepd || true); do
    if tr '\0' '\n' 2>/dev/null <"/proc/$pid/environ" | grep -qxF "SLURM_CONF=$conf"; then
      steps="$steps $pid"
    fi
  done
  {
    if [ -n "$steps" ]; then
      ps -e -o pid=,ppid= | awk -v roots="$steps" '
        { parent[$1] = $2 }
        END {
          n = split(roots, r, " ")
          for (i = 1; i <= n; i++) keep[r[i]] = 1
          for (p in parent) {
            for (q = p; q in parent && q + 0 > 1; q = parent[q]) if (q in keep) { print p; break }
          }
        }'
    fi
    grep -lszxF "SLURM_CONF=$conf" /proc/[0-9]*/environ | xargs -r grep -lsz '^SLURM_JOB_ID=' |
      sed -n 's|^/proc/\([0-9]*\)/environ$|\1|p' | grep -vx "$$" || true
  } | sort -un
}

stop_cluster() {
  local ctld slurmd munged pid pids netns i
  ctld=$(pid_of "$dir/run/slurmctld.pid" slurmctld)
  slurmd=$(pid_of "$dir/run/slurmd.pid" slurmd)
  munged=$(pid_of "$dir/munge/munged.pid" munged)
  if [ -n "$ctld" ] && [ -n "$munged" ] && [ -r "$conf" ]; then
    # Cancel the jobs, so that their steps end cleanly while slurmd still runs. The controller
    # listens in its own namespace, which need not be ours: enter it.
    netns=(nsenter "--net=/proc/$ctld/ns/net" --)
    if "${netns[@]}" env SLURM_CONF="$conf" timeout 10 squeue -h -o %A 2>/dev/null | grep -q .; then
      "${netns[@]}" env SLURM_CONF="$conf" timeout 10 scancel --user=root >/dev/null 2>&1 || true
      for ((i = 0; i < 50; i++)); do
        "${netns[@]}" env SLURM_CONF="$conf" timeout 10 squeue -h -o %A -t PD,R,CG,S 2>/dev/null \
          | grep -q . || break
        sleep 0.2
      done
    fi
  fi
  [ -z "$slurmd" ] || terminate "$slurmd" slurmd
  pids=$(leftovers)
  if [ -n "$pids" ]; then
    echo "cluster.sh: killing leftover job processes:" "${pids//$'\n'/ }" >&2
    # slurmstepd ignores SIGTERM; the jobs get no grace here (scancel above is the clean way).
    # shellcheck disable=SC2086 # a list of PIDs
    kill -KILL $pids 2>/dev/null || true
    for pid in $pids; do
      for ((i = 0; i < 50; i++)); do
        alive "$pid" || break
        sleep 0.1
      done
    done
  fi
  [ -z "$ctld" ] || terminate "$ctld" slurmctld
  [ -z "$munged" ] || terminate "$munged" munged
  rm -f "$dir/run/slurmctld.pid" "$dir/run/slurmd.pid" "$dir/munge/munged.pid"
}

# Refuses unless this is a private network namespace with nothing but lo (and the fallback tunnel
# devices that the kernel puts into every new namespace when their modules are loaded).
check_netns() {
  local names name bad=
  names=$(ip -o link show | awk -F': ' '{ sub(/@.*/, "", $2); print $2 }') ||
    die "cannot list network interfaces (ip -o link)"
  for name in $names; do
    case $name in
      lo | tunl0 | sit0 | ip6tnl0 | ip6gre0 | gre0 | gretap0 | erspan0 | ip_vti0 | ip6_vti0) ;;
      *) bad="$bad $name" ;;
    esac
  done
  if [ -n "$bad" ]; then
    die "refusing to start on a network with interfaces other than lo (${bad# }); run it in a private namespace (scripts/netns.sh or unshare -n) or pass --allow-host-network"
  fi
}

start_cluster() {
  local state i hw cpus force=
  [ "$(id -u)" -eq 0 ] || die "start needs root"
  # Root of a user namespace (scripts/netns.sh run by a non-root user) cannot become user munge.
  if [ -r /proc/self/uid_map ] && [ "$(awk 'NR == 1 { print $1, $2 }' /proc/self/uid_map)" != "0 0" ]; then
    die "start needs real root, not root of a user namespace"
  fi
  for cmd in munged slurmctld slurmd sinfo squeue scancel ip nsenter runuser pgrep; do
    command -v "$cmd" >/dev/null 2>&1 || [ -x "/usr/sbin/$cmd" ] || die "missing command $cmd"
  done
  export PATH="$PATH:/usr/sbin:/sbin"
  id munge >/dev/null 2>&1 || die "no user munge (install the munge package)"

  if [ "$allow_host" -eq 0 ]; then
    check_netns
    if ! ip -o link show lo | grep -q '[<,]UP[,>]'; then
      ip link set lo up
    fi
    # glibc's getaddrinfo(AI_ADDRCONFIG), which Slurm uses, returns no IPv4 address at all while
    # 127.0.0.1 is the only one configured (it does not count): then neither `localhost` nor the
    # wildcard listen address resolves. A second loopback address makes IPv4 count as configured.
    if ! ip -o -4 addr show | awk '{ print $4 }' | grep -qv '^127\.0\.0\.1/'; then
      ip addr add 127.0.0.2/8 dev lo
    fi
  fi

  if [ -n "$(pid_of "$dir/run/slurmctld.pid" slurmctld)$(pid_of "$dir/run/slurmd.pid" slurmd)$(pid_of "$dir/munge/munged.pid" munged)" ]; then
    die "a cluster already runs in $dir (stop it first)"
  fi
  if command -v ss >/dev/null 2>&1; then
    local port
    for port in "$ctld_port" "$slurmd_port"; do
      if ss -Hltn "sport = :$port" 2>/dev/null | grep -q .; then
        die "port $port is in use here (another cluster in this namespace?); set SLURM_TEST_CTLD_PORT / SLURM_TEST_SLURMD_PORT"
      fi
    done
  fi
  chmod 0755 "$dir"
  runuser -u munge -- test -x "$dir" ||
    die "user munge cannot reach $dir: give its parent folders o+x, or use another folder"
  mkdir -p "$dir/munge" "$dir/log" "$dir/run" "$dir/state" "$dir/spool"

  # munge: its own key, socket, PID, log and seed files.
  local m=$dir/munge
  chown munge:munge "$m"
  chmod 0755 "$m"
  rm -f "$m/munge.socket" "$m/munge.socket.lock" "$m/munged.pid"
  if [ ! -s "$m/munge.key" ]; then
    if ! mungekey --create --keyfile="$m/munge.key" >/dev/null 2>&1; then
      dd if=/dev/urandom of="$m/munge.key" bs=1024 count=1 status=none
    fi
  fi
  chown munge:munge "$m/munge.key"
  chmod 0400 "$m/munge.key"
  local munged_args=(--socket="$m/munge.socket" --pid-file="$m/munged.pid"
    --log-file="$m/munged.log" --seed-file="$m/munged.seed" --key-file="$m/munge.key")
  if ! runuser -u munge -- munged "${munged_args[@]}" </dev/null >>"$dir/log/munged.err" 2>&1; then
    # Most likely a parent of DIR is group/world-writable without the sticky bit (see the header).
    if grep -q insecure "$dir/log/munged.err"; then
      echo "cluster.sh: munged refuses the permissions of a parent of $dir; retrying with --force" >&2
      force=--force
      runuser -u munge -- munged $force "${munged_args[@]}" </dev/null >>"$dir/log/munged.err" 2>&1 ||
        { cat "$dir/log/munged.err" >&2; fail_start "munged did not start"; }
    else
      cat "$dir/log/munged.err" >&2
      fail_start "munged did not start"
    fi
  fi
  for ((i = 0; i < 50; i++)); do
    [ -S "$m/munge.socket" ] && [ -n "$(pid_of "$m/munged.pid" munged)" ] && break
    sleep 0.1
  done
  [ -S "$m/munge.socket" ] || fail_start "munged made no socket"

  # The node's hardware as slurmd sees it (so that it is not drained for a mismatch), else nproc.
  hw=$(slurmd -C 2>/dev/null | sed -n 's/^NodeName=[^ ]* //p' | head -n 1)
  if [ -z "$hw" ]; then
    cpus=$(nproc)
    hw="CPUs=$cpus"
  fi

  cat >"$conf" <<EOF
# Written by $prog start; a one-node test cluster whose files all live in $dir.
ClusterName=mrvstest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$m/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmdParameters=config_overrides
ReturnToService=2
InactiveLimit=0
KillWait=5
MinJobAge=30
SlurmctldTimeout=30
SlurmdTimeout=60
NodeName=localhost $hw State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  : >"$dir/plugstack.conf"
  export SLURM_CONF=$conf

  # Both daemonise themselves and write their PID files.
  slurmctld -f "$conf" </dev/null >>"$dir/log/slurmctld.err" 2>&1 ||
    { cat "$dir/log/slurmctld.err" >&2; fail_start "slurmctld did not start"; }
  slurmd -f "$conf" -N localhost </dev/null >>"$dir/log/slurmd.err" 2>&1 ||
    { cat "$dir/log/slurmd.err" >&2; fail_start "slurmd did not start"; }

  local t0=$SECONDS deadline=$((SECONDS + start_timeout))
  state=
  while ((SECONDS < deadline)); do
    state=$(timeout 10 sinfo -h -n localhost -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    # Give up early when a daemon has died (they write their PID files right after forking).
    if ((SECONDS >= t0 + 3)); then
      [ -n "$(pid_of "$dir/run/slurmctld.pid" slurmctld)" ] || fail_start "slurmctld died"
      [ -n "$(pid_of "$dir/run/slurmd.pid" slurmd)" ] || fail_start "slurmd died"
    fi
    sleep 0.2
  done
  [ "$state" = idle ] || fail_start "node not idle after ${start_timeout}s (sinfo says '${state:-nothing}')"
  echo "export SLURM_CONF=$conf"
}

[ $# -ge 1 ] || usage
action=$1
shift
allow_host=0
dir=
for arg in "$@"; do
  case $arg in
    --allow-host-network) allow_host=1 ;;
    -*) usage ;;
    *)
      [ -z "$dir" ] || usage
      dir=$arg
      ;;
  esac
done
[ -n "$dir" ] || usage
case $dir in
  *[[:space:]]* | *'#'* | *'='*) die "DIR may not hold blanks, '#' or '=' (slurm.conf cannot quote them): $dir" ;;
esac

case $action in
  start)
    mkdir -p "$dir"
    dir=$(cd "$dir" && pwd -P)
    conf=$dir/slurm.conf
    start_cluster
    ;;
  stop)
    [ "$(id -u)" -eq 0 ] || die "stop needs root"
    if [ ! -d "$dir" ]; then
      exit 0
    fi
    dir=$(cd "$dir" && pwd -P)
    conf=$dir/slurm.conf
    stop_cluster
    ;;
  *) usage ;;
esac
