#!/usr/bin/env bash
# Installs every Debian package uavloc needs (only what is missing; apt-get
# update at most once) and builds into build/. Idempotent.
# The build is portable and as fast as a -march=native one: the NN kernels
# are built for x86-64, x86-64-v3 (AVX2 + FMA) and x86-64-v4 (AVX-512) and
# the loader picks the best this CPU has (cmake/nn_kernels.cmake; `uavloc
# --version` names it);
#   UAVLOC_NATIVE=1 deploy/setup.sh   tunes everything for this CPU instead
# (binaries that may not run elsewhere; option UAVLOC_NATIVE, default OFF).
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libprotobuf-dev protobuf-compiler
  libgtest-dev libgmock-dev libbenchmark-dev libpng-dev libcli11-dev
  libfastrtps-dev fastddsgen fastdds-tools
  cyclonedds-dev cyclonedds-tools
  iproute2 nftables  # multi-host tests: network namespaces, datagram loss (tests/integration/netns.sh)
  openssl libssl-dev tcpdump  # DDS Security: make_pki.sh, the bus's file checks, the capture test
  python3-minimal  # test helpers only (the capture checker, JSON checks); nothing in the product
  libcpp-httplib-dev  # uavloc serve's HTTP server (tools/web_server.cc)
  chromium chromium-driver python3-selenium  # the browser test of uavloc serve's page (tests/integration/serve.sh)
  dpkg-dev lintian debootstrap  # the Debian package and its install test (deploy/package.sh, tests/install/)
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

native=OFF; [ "${UAVLOC_NATIVE:-0}" = "1" ] && native=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DUAVLOC_NATIVE=$native > build.log 2>&1 || { cat build.log; exit 1; }
# Two cores: -j2 keeps the machine usable; the DDS-generated sources are the slow part.
if ! cmake --build build -j"${UAVLOC_JOBS:-2}" >> build.log 2>&1; then
  grep -E -B2 -A8 "error|Error" build.log | head -80
  echo "setup: build failed (full log: build.log)"; exit 1
fi
echo "setup: built build/uavloc"
