#!/usr/bin/env bash
# Installs every build and test dependency of lpcal from Debian's packages (Debian 12).
# Safe to run again: apt-get skips what is already there. Needs root (or sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git clang-format
  libceres-dev libeigen3-dev libgoogle-glog-dev libgflags-dev
  nlohmann-json3-dev libsimdjson-dev googletest libgtest-dev libgmock-dev libbenchmark-dev libpng-dev
  clang libclang-rt-14-dev chromium
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
