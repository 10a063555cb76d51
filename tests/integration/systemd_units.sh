#!/usr/bin/env bash
# The systemd units of deploy/systemd/: (1) their ExecStart wrapper
# uavloc-node builds the right uavloc command lines from uavloc.env and the
# instance name (with a stub binary that prints its arguments); (2)
# `systemd-analyze verify` accepts every unit, with the wrapper's installed
# path replaced by the one in the source tree (verify checks that it exists)
# and any warning counting as a failure. Without systemd-analyze: exit 77
# (ctest: skipped).
source "$(dirname "$0")/common.sh"
units="$src/deploy/systemd"
node="$units/uavloc-node"

# (1) GIVEN uavloc.env's settings and a stub uavloc
stub="$tmp/uavloc"
printf '#!/bin/sh\necho "$*"\n' > "$stub" && chmod +x "$stub"
mkdir -p "$tmp/run"
envs=(UAVLOC_BIN="$stub" UAVLOC_CONFIG=/etc/uavloc/config.textproto UAVLOC_VENDOR=fastdds
      UAVLOC_RUN_DIR="$tmp/run" UAVLOC_ARGS="--set topology.domain_id=42")
# expect_cmd WANT ARGS...: uavloc-node ARGS must exec uavloc with WANT.
expect_cmd() {
  local want="$1" got; shift
  got="$(env -i PATH="$PATH" "${envs[@]}" sh "$node" "$@" 2>&1)" || fail "uavloc-node $* failed: $got"
  [ "$got" = "$want" ] || fail "uavloc-node $*: got '$got', want '$want'"
}
c="--config /etc/uavloc/config.textproto --vendor fastdds"
expect_cmd "agent $c --world-id 0 --drone 1 --set topology.domain_id=42" agent 0.1
expect_cmd "agent $c --world-id 12 --drone 3 --set topology.domain_id=42" agent 12.3
expect_cmd "world $c --world-id 2 --set topology.domain_id=42" world 2
expect_cmd "trainer $c --set logging.run_dir=$tmp --set logging.run_name=run --set topology.domain_id=42" trainer
touch "$tmp/run/checkpoint.pb"  # after a crash: resume
expect_cmd "trainer $c --resume $tmp/run --set topology.domain_id=42" trainer
envs+=(UAVLOC_CHECKPOINT=/etc/uavloc/policy.pb UAVLOC_VENDOR=)
expect_cmd "agent --config /etc/uavloc/config.textproto --world-id 0 --drone 0 --checkpoint /etc/uavloc/policy.pb --set topology.domain_id=42" agent 0.0
for bad in "agent 1" "agent 0.x" "agent .1" "world a" "nonsense"; do
  # shellcheck disable=SC2086
  if env -i PATH="$PATH" "${envs[@]}" sh "$node" $bad > /dev/null 2>&1; then fail "uavloc-node $bad should fail"; fi
done
echo "uavloc-node: command lines as expected"

# (2) WHEN systemd-analyze verifies every unit
if ! command -v systemd-analyze > /dev/null; then
  echo "SKIP: systemd-analyze is not installed (Debian package systemd), units not verified"
  exit 77
fi
mkdir -p "$tmp/units"
for u in "$units"/*.service; do
  sed "s#/usr/local/lib/uavloc/uavloc-node#$node#" "$u" > "$tmp/units/$(basename "$u")"
done
n=0
for u in "$tmp"/units/*.service; do
  b="$(basename "$u")"
  case "$b" in  # a template needs an instance
    uavloc-agent@.service) b="uavloc-agent@0.1.service" ;;
    *@.service) b="${b%@.service}@0.service" ;;
  esac
  out="$(systemd-analyze verify "$tmp/units/$b" 2>&1)"; rc=$?
  # THEN it passes without a single warning
  { [ "$rc" -eq 0 ] && [ -z "$out" ]; } || fail "systemd-analyze verify $b (exit $rc): $out"
  n=$((n + 1))
done
[ "$n" -eq 3 ] || fail "expected 3 units in $units, verified $n"
echo "PASS: systemd-analyze verify: $n units"
