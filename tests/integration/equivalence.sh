#!/usr/bin/env bash
# One drone, one seed, K updates: the DDS runtime (world, agent and trainer
# processes) must end with exactly the weights of the in-process trainer.
# With the coverage and belief inputs on, as in the shipped configs (the agent
# computes them from its readings and replica; the in-process collector from
# the same code).
source "$(dirname "$0")/common.sh"
updates=3
common=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=1
        --set env.coverage_inputs=true --set env.belief_inputs=true --set learner.total_env_steps=$((updates * 64)))
# GIVEN the in-process run
"$bin" train "${common[@]}" --set logging.run_name=inproc > "$tmp/inproc.out" 2>&1 ||
  { cat "$tmp/inproc.out"; fail "uavloc train"; }
# WHEN the same config runs through the DDS runtime
"$launch" --uavloc "$bin" "${common[@]}" --vendor "${1:-fastdds}" --run-dir "$tmp/dds" \
  > "$tmp/launch.out" 2>&1 || { tail -n 30 "$tmp/launch.out"; fail "deploy/launch"; }
# THEN the weights are bit-identical
"$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/dds/policy.pb" | tee "$tmp/diff.out"
grep -q "^identical" "$tmp/diff.out" || fail "DDS weights differ from the in-process ones"
echo "PASS: bit-identical after $updates updates"
