#!/usr/bin/env bash
# The tests' private network namespace: scripts/netns.sh (LCM's multicast on its loopback only).
exec "$(dirname "$0")/../../scripts/netns.sh" "$@"
