#!/usr/bin/env bash
# Runs a command inside a private network namespace whose loopback carries LCM's UDP multicast, so that
# multi-process tests never send multicast on the machine's real interfaces.
#   usage: netns.sh COMMAND [ARGS...]
set -euo pipefail
if [ "$(id -u)" -eq 0 ]; then
  exec unshare --net -- bash -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$@"' netns "$@"
else
  # Unprivileged: a user namespace maps us to root inside it (needs kernel.unprivileged_userns_clone).
  exec unshare --user --map-root-user --net -- bash -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$@"' netns "$@"
fi
