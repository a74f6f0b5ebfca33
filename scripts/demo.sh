#!/usr/bin/env bash
# The main job: set-up, configure, build (release preset), then run the default scenario end to end and
# say where its video, logs and plots are.
#   usage: scripts/demo.sh [config/<scenario>.yaml] [extra mrvs_run flags]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
config=${1:-config/default.yaml}
shift || true
if ip route get 239.255.76.67 2>/dev/null | grep -q " dev lo "; then
  exec build/release/bin/mrvs_run --config "$config" "$@"
fi
# LCM's UDP multicast would leave through this machine's network interface: keep it on a private
# loopback instead, inside a network namespace of our own (nothing leaves this machine).
exec scripts/netns.sh build/release/bin/mrvs_run --config "$config" "$@"
