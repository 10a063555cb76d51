#!/usr/bin/env bash
# Builds the Debian package of uavloc (cmake/package.cmake, docs/companion-computer.md):
#   deploy/package.sh                 build-deb-amd64/uavloc_<version>_amd64.deb
#   deploy/package.sh --arch arm64    build-deb-arm64/uavloc_<version>_arm64.deb, cross-built
#                                     (deploy/setup_arm64.sh installs the toolchain and the
#                                     :arm64 libraries first)
#   deploy/package.sh --no-lintian    skip the lintian check
#   UAVLOC_BUILD_DIR=D deploy/package.sh   build in D instead (e.g. an existing portable tree)
# Always portable: -march=native is refused here (a package runs on other CPUs);
# on x86-64 the NN kernels come in three levels (cmake/nn_kernels.cmake).
# Then runs lintian on the package and fails on any error it reports.
# Prints the path of the .deb on its last line.
set -euo pipefail
cd "$(dirname "$0")/.."
arch="$(dpkg --print-architecture)" lint=1
die() { echo "package: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --arch) [ $# -ge 2 ] || die "--arch needs a value (amd64 or arm64)"; arch="$2"; shift 2 ;;
    --no-lintian) lint=0; shift ;;
    -h | --help) sed -n '2,12p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (expected --arch amd64|arm64, --no-lintian)" ;;
  esac
done
host="$(dpkg --print-architecture)"
case "$arch" in
  "$host") cross=() ;;
  arm64)
    [ "$host" = amd64 ] || die "cross-building arm64 is set up for an amd64 host only (this is $host)"
    command -v aarch64-linux-gnu-g++ >/dev/null ||
      die "no aarch64-linux-gnu-g++: run deploy/setup_arm64.sh first"
    # The multi-arch private library folder, as on amd64 (GNUInstallDirs picks
    # plain lib/ when cross-compiling).
    cross=(-DCMAKE_TOOLCHAIN_FILE="$PWD/deploy/arm64-toolchain.cmake" -DCMAKE_INSTALL_LIBDIR=lib/aarch64-linux-gnu)
    # dpkg-shlibdeps (run by cpack) must read arm64 binaries and the :arm64 shlibs files.
    export DEB_HOST_ARCH=arm64 ;;
  *) die "--arch '$arch': expected $host or arm64" ;;
esac

need=(dpkg-dev file)
[ $lint = 1 ] && need+=(lintian)
missing=()
for p in "${need[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "package: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# UAVLOC_BUILD_DIR: reuse a build tree (configured again here with the package settings).
out="${UAVLOC_BUILD_DIR:-build-deb-$arch}"
log="$PWD/$out.log"
echo "package: configuring $out (log: $log)"
# CMAKE_SKIP_INSTALL_ALL_DEPENDENCY: cpack installs what is built below, not every
# test and benchmark target.
cmake -S . -B "$out" "${cross[@]}" -DCMAKE_BUILD_TYPE=Release -DUAVLOC_NATIVE=OFF \
  -DCMAKE_INSTALL_PREFIX=/usr -DCMAKE_SKIP_INSTALL_ALL_DEPENDENCY=ON -DCPACK_DEBIAN_PACKAGE_ARCHITECTURE="$arch" \
  > "$log" 2>&1 || { tail -30 "$log"; die "configure failed (log: $log)"; }
echo "package: building uavloc"
if ! cmake --build "$out" -j"${UAVLOC_JOBS:-2}" --target uavloc >> "$log" 2>&1; then
  grep -E -B2 -A8 "error|Error" "$log" | head -60; die "build failed (log: $log)"
fi
rm -f "$out"/uavloc_*.deb
(cd "$out" && cpack -G DEB >> "$log" 2>&1) || { tail -30 "$log"; die "cpack failed (log: $log)"; }
deb="$(ls "$out"/uavloc_*_"$arch".deb)"
echo "package: $(dpkg-deb -f "$deb" Package Version Architecture Depends | tr '\n' ' ')"
if [ $lint = 1 ]; then
  # Errors fail; warnings and notes are printed for the reader.
  lintian --fail-on error --tag-display-limit 0 "$deb" || die "lintian reports errors on $deb"
  echo "package: lintian: no errors"
fi
echo "$deb"
