#!/usr/bin/env bash
# Installs CFORB's Debian packages. Idempotent: installs only what is missing, so a second run does nothing.
set -euo pipefail

PACKAGES=(
  cmake ninja-build g++ clang libclang-rt-14-dev pkg-config
  libopencv-dev libceres-dev libeigen3-dev libgoogle-glog-dev libgflags-dev
  libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox libyaml-cpp-dev
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  slurm-wlm munge parallel   # the cluster test (tests/cluster): a local Slurm cluster and GNU parallel
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
