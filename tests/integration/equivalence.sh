#!/usr/bin/env bash
# One drone, one seed, K updates: the DDS runtime (world, agent and trainer
# processes) must end with exactly the weights of the in-process trainer —
# with the solo agent's local step (topology.solo_local_step, the default for
# one agent) and without it (every round waits for the trainer's weights).
# With the coverage and belief inputs on, as in the shipped configs (the agent
# computes them from its readings and replica; the in-process collector from
# the same code), a decaying learning rate and the imitation term decaying over
# the run, so the agent must take the env steps its weights carry and the local
# step must count them as the trainer does.
#   equivalence.sh VENDOR [distill]   (distill: expert iteration with a floor
#   plan, issue 27 — env.floor_plan, whose walls the world sends, and the
#   rollout searcher as the imitation teacher, run inside the agent process)
source "$(dirname "$0")/common.sh"
vendor="${1:-fastdds}"
updates=3
common=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=1
        --set env.coverage_inputs=true --set env.belief_inputs=true
        --set learner.lr_linear_decay=true --set learner.total_env_steps=$((updates * 64))
        --set learner.imitation_coef=1 --set learner.imitation_env_steps=$((updates * 64)))
[ "${2:-}" = distill ] && common+=(--set env.floor_plan=true --set learner.imitation_teacher=rollout
  --set env.rollout.unknown_wall_rate=0 --set env.rollout.sweep_horizon=40 --set env.rollout.min_gain=0)
# GIVEN the in-process run
"$bin" train "${common[@]}" --set logging.run_name=inproc > "$tmp/inproc.out" 2>&1 ||
  { cat "$tmp/inproc.out"; fail "uavloc train"; }
for local_step in true false; do
  # WHEN the same config runs through the DDS runtime
  run="$tmp/dds_$local_step"
  "$launch" --uavloc "$bin" "${common[@]}" --set topology.solo_local_step=$local_step \
    --vendor "$vendor" --run-dir "$run" > "$tmp/launch.out" 2>&1 ||
    { tail -n 30 "$tmp/launch.out"; fail "deploy/launch (solo_local_step $local_step)"; }
  # THEN the weights are bit-identical
  "$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$run/policy.pb" | tee "$tmp/diff.out"
  grep -q "^identical" "$tmp/diff.out" ||
    fail "DDS weights (solo_local_step $local_step) differ from the in-process ones"
  # AND the agent took its steps locally only when asked to, every one confirmed
  steps="$(grep -o 'solo local steps [0-9]*' "$run/agent0.0.log" | awk '{ print $4 }')"
  if [ "$local_step" = true ]; then
    # (2 rounds per update; the agent may begin a next update before the stop)
    [ "${steps:-0}" -ge $((updates * 2)) ] || fail "expected >= $((updates * 2)) solo local steps, got '${steps:-none}'"
    ! grep -q "differ from our step" "$run/agent0.0.log" || fail "a local step differed from the trainer's"
  else
    [ -z "$steps" ] || fail "solo_local_step false, yet $steps local steps"
  fi
  # AND the trainer's metrics show the agents' imitation terms and whole loss,
  # as in-process (through the wire's floats: to 1e-5)
  for col in charts/teacher_agreement losses/imitation_loss charts/imitation_coef losses/loss; do
    paste -d' ' <(csv_col "$tmp/runs/inproc/metrics.csv" "$col") <(csv_col "$run/metrics.csv" "$col") \
      > "$tmp/col.txt"
    awk -v rows="$updates" 'NF != 2 { bad = 1 }
      NF == 2 { d = $1 - $2; a = $1; if (d < 0) d = -d; if (a < 0) a = -a; if (d > 1e-5 * (1 + a)) bad = 1; n++ }
      END { exit (bad || n != rows) }' "$tmp/col.txt" ||
      { cat "$tmp/col.txt"; fail "DDS metrics.csv's $col differs from in-process (in-process | DDS above)"; }
  done
  [ -s "$run/teacher_agreement.svg" ] || fail "no teacher_agreement.svg in the DDS run directory"
  echo "solo_local_step $local_step: bit-identical, local steps ${steps:-0}, teacher agreement $(csv_last "$run/metrics.csv" charts/teacher_agreement)"
done
if [ "${2:-}" = distill ]; then  # the rollout's labels took effect: other weights without them
  "$bin" train "${common[@]}" --set learner.imitation_teacher= --set logging.run_name=columns \
    > "$tmp/columns.out" 2>&1 || { cat "$tmp/columns.out"; fail "uavloc train, belief's labels"; }
  ! "$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/runs/columns/policy.pb" | grep -q "^identical" ||
    fail "the rollout teacher changed nothing"
fi
echo "PASS: bit-identical after $updates updates, with and without the solo local step ($vendor${2:+, $2})"
