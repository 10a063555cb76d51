#!/usr/bin/env bash
# The solo agent's local step (topology.solo_local_step) when the trainer's
# step differs from it: a trainer started with another learning rate than the
# agent (a user's slip, or another build). With one round per update every
# local step is an update's last, so the next rollout runs on it; the trainer's
# weights then belie it at the next update's first round. The agent must say
# so, drop that rollout (no gradient of weights the trainer does not hold may
# leave), follow the trainer's weights from then on, and the run must finish.
#   solo_mismatch.sh fastdds|cyclonedds
source "$(dirname "$0")/common.sh"
vendor="${1:-fastdds}"
steps=640  # 10 updates of T x B = 64 env steps
c=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=1 --set learner.minibatches=1
   --set learner.total_env_steps=$steps --vendor "$vendor")
declare -A pid
cleanup() { for p in "${pid[@]}"; do kill -KILL "$p" 2>/dev/null; done; }
trap cleanup EXIT
# GIVEN a trainer whose Adam step differs from the agent's (learning rate)
"$bin" trainer "${c[@]}" --set logging.run_name=mismatch --set learner.learning_rate=0.001 \
  > "$tmp/trainer.log" 2>&1 & pid[trainer]=$!
"$bin" world "${c[@]}" > "$tmp/world.log" 2>&1 & pid[world]=$!
"$bin" agent "${c[@]}" --drone 0 > "$tmp/agent.log" 2>&1 & pid[agent]=$!
# WHEN the run goes its course
for n in trainer world agent; do
  for _ in $(seq 600); do kill -0 "${pid[$n]}" 2>/dev/null || break; sleep 0.1; done
  kill -0 "${pid[$n]}" 2>/dev/null && { tail -n 20 "$tmp"/*.log; fail "$n still running after 60 s"; }
  wait "${pid[$n]}"; rc=$?
  [ "$rc" -eq 0 ] || { tail -n 30 "$tmp/$n.log"; fail "$n exited $rc"; }
done
# THEN the agent noticed, dropped the rollout of its own step and followed the trainer
expect_in "$tmp/agent.log" "differ from our step" "the agent compared the trainer's weights with its step"
expect_in "$tmp/agent.log" "rollout ran on our step, not on the trainer's weights: dropping the rollout of version 1" \
  "the agent dropped the rollout that ran on its own step"
expect_in "$tmp/trainer.log" "trained [0-9]+ env steps" "training finished"
[ "$(csv_last "$tmp/runs/mismatch/metrics.csv" env_steps)" -ge "$steps" ] ||
  fail "training stopped short of $steps env steps"
grep -h "stopped after" "$tmp/agent.log"
echo "PASS: a solo local step the trainer's weights belie is dropped with its rollout ($vendor)"
