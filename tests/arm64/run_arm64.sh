#!/usr/bin/env bash
# arm64 under qemu-user (issue 29; docs/companion-computer.md, "arm64"): the
# cross-built tree of `deploy/package.sh --arch arm64` (build-deb-arm64/),
#  1. the unit tests (uavloc_tests, every TEST a ctest; ctest runs each through
#     qemu-aarch64, the toolchain's CMAKE_CROSSCOMPILING_EMULATOR);
#  2. the in-process evaluation of two_drones.pb under qemu against x86-64's JSON;
#  3. a decentralized evaluation over loopback DDS: world + 2 agents, one
#     vendor, two_drones.pb on the first K test scenarios, every process the
#     arm64 binary under qemu-aarch64 — and its JSON compared byte for byte
#     with the x86-64 build's in-process `uavloc eval` of the same scenarios.
#   tests/arm64/run_arm64.sh [--x86 BUILD] [--vendor V] [--limit K] [--skip-unit] [-R REGEX]
# --x86 BUILD: the amd64 build to compare with (default build-portable).
# Prints each phase's time. Needs deploy/setup_arm64.sh (qemu-user, libraries).
set -euo pipefail
cd "$(dirname "$0")/../.."
arm=build-deb-arm64 x86=build-portable vendor=fastdds limit=10 unit=1 regex=""
die() { echo "run_arm64: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --x86) x86="${2:?}"; shift 2 ;;
    --vendor) vendor="${2:?}"; shift 2 ;;
    --limit) limit="${2:?}"; shift 2 ;;
    --skip-unit) unit=0; shift ;;
    -R) regex="${2:?}"; shift 2 ;;
    *) die "unknown argument '$1' (expected --x86 BUILD, --vendor V, --limit K, --skip-unit, -R REGEX)" ;;
  esac
done
case "$vendor" in fastdds | cyclonedds) ;; *) die "--vendor '$vendor': expected fastdds or cyclonedds" ;; esac
case "$limit" in '' | *[!0-9]*) die "--limit '$limit' is not a number" ;; esac
command -v qemu-aarch64 >/dev/null || die "no qemu-aarch64: run deploy/setup_arm64.sh"
[ -x "$arm/uavloc" ] || die "no $arm/uavloc: run deploy/package.sh --arch arm64 first"
file "$arm/uavloc" | grep -q "ARM aarch64" || die "$arm/uavloc is not an arm64 binary"
[ -x "$x86/uavloc" ] || die "no $x86/uavloc to compare with (--x86 BUILD)"
t0=$SECONDS
phase() { echo "run_arm64: [$((SECONDS - t0)) s] $*"; }
fail() { echo "run_arm64: FAIL: $*" >&2; exit 1; }
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
# deploy/launch runs `$uavloc ARGS`: a wrapper puts qemu in front. qemu-user
# answers /proc/self/exe with the guest binary, so the data lookups find this
# checkout from $arm/uavloc as on amd64.
cat > "$tmp/uavloc" <<WRAP
#!/bin/sh
exec qemu-aarch64 "$PWD/$arm/uavloc" "\$@"
WRAP
chmod 755 "$tmp/uavloc"
"$tmp/uavloc" --version || fail "uavloc --version under qemu"

if [ $unit = 1 ]; then
  phase "building uavloc_tests for arm64"
  nice -n 10 cmake --build "$arm" -j"${UAVLOC_JOBS:-2}" --target uavloc_tests > "$tmp/build.log" 2>&1 ||
    { grep -E -A8 "error" "$tmp/build.log" | head -40; fail "building uavloc_tests"; }
  phase "unit tests under qemu-aarch64 (ctest -E integration ${regex:+-R $regex})"
  (cd "$arm" && nice -n 10 ctest -E '^integration\.' ${regex:+-R "$regex"} -j2 --timeout 600 \
     --output-on-failure > "$tmp/ctest.log" 2>&1) || { grep -E "Failed|\*\*\*" "$tmp/ctest.log" | head -40; tail -5 "$tmp/ctest.log"; fail "unit tests"; }
  grep -E "tests passed|Total Test time" "$tmp/ctest.log"
fi

dds=(--config deploy/configs/two_drones.textproto --set topology.domain_id=220
     --set topology.member_timeout_ms=20000 --set topology.round_timeout_ms=60000)
policy=deploy/models/two_drones.pb
"$x86/uavloc" eval "${dds[@]}" --force-config --policy "$policy" --maps test --limit "$limit" --json \
  > "$tmp/x86.json" 2> /dev/null || fail "x86-64 uavloc eval"
# The maths without DDS first: the same evaluation in one arm64 process.
phase "in-process evaluation under qemu: two_drones.pb, 2 drones, $limit test scenarios"
"$tmp/uavloc" eval "${dds[@]}" --force-config --policy "$policy" --maps test --limit "$limit" --json \
  > "$tmp/arm_inproc.json" 2> /dev/null || fail "arm64 uavloc eval"
cmp -s "$tmp/arm_inproc.json" "$tmp/x86.json" || fail "the arm64 in-process evaluation differs from x86-64's"
phase "the arm64 in-process evaluation JSON equals x86-64's byte for byte"

# Known to fail under Debian 12's qemu-user 7.2 (docs/companion-computer.md,
# "arm64"): Fast DDS participants never discover each other (qemu refuses
# IP_MULTICAST_IF, errno 92), Cyclone DDS's dds_create_domain fails. Bounded by
# ARM64_DDS_TIMEOUT seconds (default 180) so the script ends saying so.
phase "decentralized evaluation under qemu: world + 2 agents over $vendor, $limit test scenarios"
timeout "${ARM64_DDS_TIMEOUT:-180}" deploy/launch --uavloc "$tmp/uavloc" "${dds[@]}" --vendor "$vendor" --checkpoint "$policy" \
  --eval-suite test --limit "$limit" --run-dir "$tmp/eval" > "$tmp/launch.out" 2>&1 ||
  { tail -6 "$tmp/launch.out"; fail "deploy/launch under qemu (exit or timeout)"; }
tail -4 "$tmp/launch.out"
echo "arm64 dds: $(cut -c1-150 "$tmp/eval/eval.json")"
echo "x86-64:    $(cut -c1-150 "$tmp/x86.json")"
if cmp -s "$tmp/eval/eval.json" "$tmp/x86.json"; then
  phase "PASS: the arm64 evaluation JSON equals x86-64's byte for byte"
else
  python3 - "$tmp/eval/eval.json" "$tmp/x86.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for k in sorted(set(a) | set(b)):
    if a.get(k) != b.get(k):
        print(f"  differs: {k}: arm64 {str(a.get(k))[:100]}  x86-64 {str(b.get(k))[:100]}")
PY
  fail "the arm64 evaluation differs from x86-64's (above)"
fi
