#!/usr/bin/env bash
# Installs what cross-building and testing uavloc for arm64 needs on an amd64
# Debian 12 host (deploy/package.sh --arch arm64, tests/arm64/run_arm64.sh):
# the cross toolchain, the :arm64 multi-arch libraries uavloc links (the same
# list as deploy/setup.sh's, arm64 side) and qemu-user to run arm64 binaries.
# Idempotent: adds the arm64 architecture once, installs only what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
PACKAGES=(
  crossbuild-essential-arm64 qemu-user
  libfastrtps-dev:arm64 libfastcdr-dev:arm64 cyclonedds-dev:arm64
  libprotobuf-dev:arm64 libpng-dev:arm64 libcpp-httplib-dev:arm64 libssl-dev:arm64
  libgtest-dev:arm64 libgmock-dev:arm64 libbenchmark-dev:arm64
)
updated=0
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  echo "setup_arm64: dpkg --add-architecture arm64"
  $SUDO dpkg --add-architecture arm64
  $SUDO apt-get update -qq; updated=1
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup_arm64: installing ${missing[*]}"
  [ $updated = 1 ] || $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "setup_arm64: ready (deploy/package.sh --arch arm64)"
