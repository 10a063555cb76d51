#!/usr/bin/env bash
# Secure runs use one vendor (docs/security.md, pairing table): Fast DDS 2.9 and
# Cyclone DDS 0.10 fail their secure handshake whenever Fast DDS initiates,
# which is decided by the two certificates, so a mixed secure swarm would hang
# on some pairs. Both ways of asking for one fail at start, loudly, in seconds:
# deploy/launch --secure with per-role vendors that differ, and a process whose
# --vendor disagrees with the secure config's topology.vendor.
source "$(dirname "$0")/common.sh"
pki="$tmp/pki"
"$src/deploy/security/make_pki.sh" "$pki" --worlds 1 --drones 2 > /dev/null || fail "make_pki.sh"

# GIVEN a secure launch with the world on Cyclone DDS and the rest on Fast DDS
start=$SECONDS
timeout 20 "$launch" --uavloc "$bin" --config "$config" "${TINY[@]}" --secure "$pki" \
  --vendor fastdds --world-vendor cyclonedds --run-dir "$tmp/mixed" > "$tmp/mixed.out" 2>&1
rc=$?
cat "$tmp/mixed.out"
# THEN it is refused at once, saying why
[ "$rc" -eq 2 ] || fail "mixed secure launch exited $rc, want 2 (refused)"
[ $((SECONDS - start)) -le 5 ] || fail "the refusal took $((SECONDS - start)) s"
expect_in "$tmp/mixed.out" "vendors differ .*cyclonedds fastdds fastdds.*fail when Fast DDS initiates" \
  "the launcher names the vendors and the reason"
[ ! -e "$tmp/mixed/trainer.log" ] || fail "a process was started"

# GIVEN one process started by hand on the other vendor of a secure Fast DDS config
timeout 20 "$bin" agent --config "$config" "${TINY[@]}" --set security.enabled=true \
  --set security.dir="$pki" --world-id 0 --drone 0 --vendor cyclonedds > "$tmp/agent.out" 2>&1
rc=$?
cat "$tmp/agent.out"
[ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] || fail "the cross-vendor secure agent did not fail at start ($rc)"
expect_in "$tmp/agent.out" "error: --vendor cyclonedds disagrees with topology.vendor FASTDDS" \
  "the agent names the disagreement"

# AND a one-vendor secure launch passes the check (--vendor becomes topology.vendor)
timeout 60 "$launch" --uavloc "$bin" --config "$config" "${TINY[@]}" --secure "$pki" \
  --vendor cyclonedds --world-vendor cyclonedds --set learner.total_env_steps=64 \
  --set topology.drones_per_world=2 --run-dir "$tmp/one" --grace 5 > "$tmp/one.out" 2>&1 ||
  { tail -n 20 "$tmp/one.out"; fail "one-vendor secure launch"; }
expect_in "$tmp/one/world0.log" "DDS Security on: identity world0, cyclonedds" "world secure on Cyclone"
echo "PASS: mixed-vendor secure runs are refused at start"
