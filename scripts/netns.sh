#!/usr/bin/env bash
# A private network namespace whose loopback carries LCM's UDP multicast, so that runs never send
# multicast on the machine's real interfaces.
#   scripts/netns.sh COMMAND [ARGS...]             run COMMAND in a new private namespace
#   scripts/netns.sh --join PID COMMAND [ARGS...]  run COMMAND in the namespace of process PID (e.g. a
#                                                  running mrvs_run, to watch it with lcm-spy or lcm-logger)
# As root it needs nothing else; otherwise a user namespace maps the caller to root inside it (needs
# unprivileged user namespaces, the Debian default).
set -euo pipefail
usage() { echo "usage: scripts/netns.sh [--join PID] COMMAND [ARGS...]" >&2; exit 2; }
[ $# -ge 1 ] || usage
if [ "$1" = "--join" ]; then
  [ $# -ge 3 ] || usage
  pid=$2
  shift 2
  if [ ! -e "/proc/$pid/ns/net" ]; then
    echo "netns.sh: error: no process $pid" >&2
    exit 1
  fi
  if [ "$(id -u)" -eq 0 ]; then
    exec nsenter --net="/proc/$pid/ns/net" -- "$@"
  fi
  # The namespace was made inside a user namespace of ours: enter both.
  exec nsenter --target "$pid" --user --net --preserve-credentials -- "$@"
fi
setup='ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$@"'
if [ "$(id -u)" -eq 0 ]; then
  exec unshare --net -- bash -c "$setup" netns "$@"
fi
exec unshare --user --map-root-user --net -- bash -c "$setup" netns "$@"
