#!/usr/bin/env bash
# Installs the Debian 12 packages changemon needs. Idempotent and silent when all are present.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config git
  liboctomap-dev liblcm-dev liblcm-bin libglib2.0-dev libeigen3-dev libopencv-dev
  libspdlog-dev libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev libnanoflann-dev
  libsystemd-dev systemd iproute2 util-linux clang clang-format libclang-rt-14-dev
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup: installing ${missing[*]}" >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
