#!/usr/bin/env bash
# Installs every Debian 12 package that the build, the tests, the demo and the plots need.
# Idempotent: when everything is present it only checks (about a second) and changes nothing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libvisp-dev libopencv-dev libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libfmt-dev zlib1g-dev
  libosmesa6-dev libgl-dev libx264-dev
  liblcm-dev liblcm-bin liblcm-java default-jdk-headless
  default-jre libjchart2d-java xvfb xdotool imagemagick
  libgtest-dev libgmock-dev libbenchmark-dev
  ffmpeg python3
  iproute2 util-linux
  clang-14 libclang-rt-14-dev libomp-14-dev clang-format-14
  slurm-wlm munge
  chromium python3-websocket python3-yaml
  debootstrap
)
# libomp-14-dev: ViSP's CMake package adds -fopenmp to every target that uses it (it was built with
# OpenMP), and with it Eigen includes <omp.h>; clang 14 (the fuzz preset) finds that header only in this
# package. The fuzz targets keep the flags of the release and asan builds, so they fuzz the same code.
# debootstrap: scripts/fresh-root.sh (CI's check of the README's commands on a fresh Debian 12 root).

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
  else
    echo "setup: error: not root and no sudo; cannot install: ${missing[*]}" >&2
    exit 1
  fi
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
if ! $SUDO apt-get update -qq; then
  echo "setup: error: apt-get update failed; cannot install: ${missing[*]}" >&2
  exit 1
fi
if ! $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/mrvs-setup-apt.log 2>&1; then
  tail -n 20 /tmp/mrvs-setup-apt.log >&2
  echo "setup: error: apt-get install failed for: ${missing[*]} (log: /tmp/mrvs-setup-apt.log)" >&2
  exit 1
fi
echo "setup: done"
