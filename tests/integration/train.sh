#!/usr/bin/env bash
# 1 world + 2 agents + trainer, a few updates over loopback DDS, launched by
# deploy/launch. $1: fastdds | cyclonedds | mixed (world on Cyclone DDS,
# agents and trainer on Fast DDS: the two vendors interoperate on the wire).
source "$(dirname "$0")/common.sh"
case "${1:-}" in
  fastdds | cyclonedds) vendors=(--vendor "$1") ;;
  mixed) vendors=(--vendor fastdds --world-vendor cyclonedds) ;;
  *) fail "usage: train.sh fastdds|cyclonedds|mixed" ;;
esac
updates=4
run="$tmp/run"
# GIVEN the tiny config WHEN the launcher runs the whole runtime
"$launch" --uavloc "$bin" --config "$config" "${TINY[@]}" --set topology.drones_per_world=2 \
  --set learner.total_env_steps=$((updates * 64)) "${vendors[@]}" --run-dir "$run" --grace 10 \
  > "$tmp/launch.out" 2>&1
rc=$?
tail -n 25 "$tmp/launch.out"
# THEN it trains to the budget, every process stops cleanly and reports
[ "$rc" -eq 0 ] || fail "deploy/launch exited $rc"
[ -s "$run/policy.pb" ] || fail "no policy.pb in $run"
[ "$(csv_rows "$run/metrics.csv")" -eq "$updates" ] || fail "expected $updates metrics rows"
[ "$(csv_last "$run/metrics.csv" env_steps)" = $((updates * 64)) ] || fail "env_steps"
[ "$(csv_last "$run/metrics.csv" runtime/agents_per_round)" = 2 ] || fail "both agents in every round"
for p in world0 agent0.0 agent0.1 trainer; do
  expect_in "$run/$p.log" "peak RSS \(VmHWM\) [0-9]+ kB" "$p reports its peak RSS"
  expect_in "$tmp/launch.out" "^\[$p\] " "$p output is prefixed with its name"
done
expect_in "$run/world0.log" "stopped after [0-9]+ ticks" "world summary"
expect_in "$run/trainer.log" "rounds $((2 * updates)), stale gradients dropped 0" "trainer rounds"
if [ "$1" = mixed ]; then
  expect_in "$run/world0.log" "on cyclonedds" "world on Cyclone DDS"
  expect_in "$run/agent0.0.log" "on fastdds" "agent on Fast DDS"
fi
echo "PASS: $1"
