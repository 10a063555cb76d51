#!/usr/bin/env bash
# Expert iteration with two drones through the DDS runtime (issue 27): a
# floor plan the world sends (env.floor_plan), the rollout searcher as the
# imitation teacher inside each agent process (multiagent rollout, each drone
# from its own replica), the PPO loss kept. deploy/launch trains it on Fast
# DDS and on Cyclone DDS; the two runs must end with bit-identical weights
# (two agents' gradients are averaged by the trainer, so a DDS run is not the
# in-process one, but it is the same on either vendor: docs/runtime.md).
source "$(dirname "$0")/common.sh"
updates=3
# A generous member timeout (as eval.sh): an agent waits that long for a
# peer's MapDelta before it proceeds without it. With TINY's 1.5 s, under
# load, an agent twice went on at tick 0 without its peer's first delta, so
# the replicas and the weights of the two vendors' runs differed (the cause
# of the late delta is not pinned down).
c=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2
   --set topology.member_timeout_ms=6000
   --set env.coverage_inputs=true --set env.belief_inputs=true --set env.share_readings=true
   --set env.mask_drone_cells=true --set env.floor_plan=true
   --set learner.imitation_coef=1 --set learner.imitation_env_steps=$((2 * updates * 64))
   --set learner.imitation_teacher=rollout
   --set env.rollout.unknown_wall_rate=0 --set env.rollout.sweep_horizon=40
   --set env.rollout.min_gain=0 --set learner.total_env_steps=$((updates * 64)))
for vendor in fastdds cyclonedds; do
  # WHEN the launcher runs world, two agents and the trainer on $vendor
  "$launch" --uavloc "$bin" "${c[@]}" --vendor "$vendor" --run-dir "$tmp/$vendor" --grace 10 \
    > "$tmp/$vendor.out" 2>&1 || { tail -n 30 "$tmp/$vendor.out"; fail "deploy/launch on $vendor"; }
  # THEN it trains to the budget with both agents in every round
  m="$tmp/$vendor/metrics.csv"
  [ "$(csv_last "$m" env_steps)" = $((updates * 64)) ] || fail "$vendor: env_steps"
  [ "$(csv_last "$m" runtime/agents_per_round)" = 2 ] || fail "$vendor: both agents in every round"
  grep -h "proceeding without" "$tmp/$vendor"/agent*.log | sed "s/^/$vendor: /"
done
# AND the trainer's metrics carry the agents' teacher agreement, in [0, 1], the
# same on both vendors
agreement="$(csv_col "$tmp/fastdds/metrics.csv" charts/teacher_agreement)"
[ "$(echo "$agreement" | awk '$1 >= 0 && $1 <= 1' | wc -l)" = $updates ] ||
  fail "teacher agreement per update, in [0, 1], expected $updates rows: '$agreement'"
[ "$agreement" = "$(csv_col "$tmp/cyclonedds/metrics.csv" charts/teacher_agreement)" ] ||
  fail "the two vendors' teacher agreement differs"
echo "teacher agreement per update: $(echo $agreement)"
# AND both vendors end with the same weights
"$UAVLOC_POLICY_DIFF" "$tmp/fastdds/policy.pb" "$tmp/cyclonedds/policy.pb" | tee "$tmp/diff.out"
grep -q "^identical" "$tmp/diff.out" || fail "the two vendors' weights differ"
echo "PASS: two-drone distillation with a floor plan, bit-identical on both vendors"
