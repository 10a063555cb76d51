#!/usr/bin/env bash
# kill -9 of one agent process must neither hang nor crash the others: the
# trainer proceeds without its gradients, the world crashes its drone, the
# peer stops waiting for its MapDeltas, and training completes.
source "$(dirname "$0")/common.sh"
updates=25
c=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2 --vendor fastdds
   --set learner.total_env_steps=$((updates * 64)))
pids=()
cleanup() { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; }
trap cleanup EXIT
"$bin" trainer "${c[@]}" --set logging.run_name=crash > "$tmp/trainer.log" 2>&1 & trainer=$!
"$bin" world "${c[@]}" > "$tmp/world.log" 2>&1 & world=$!
"$bin" agent "${c[@]}" --drone 0 > "$tmp/agent0.log" 2>&1 & a0=$!
"$bin" agent "${c[@]}" --drone 1 > "$tmp/agent1.log" 2>&1 & a1=$!
pids=("$trainer" "$world" "$a0" "$a1")
metrics="$tmp/runs/crash/metrics.csv"
# GIVEN a run that has finished two updates
for _ in $(seq 200); do [ "$(csv_rows "$metrics")" -ge 2 ] && break; sleep 0.1; done
[ "$(csv_rows "$metrics")" -ge 2 ] || { tail "$tmp"/*.log; fail "no two updates within 20 s"; }
# WHEN agent 1 is killed without a chance to say goodbye
kill -KILL "$a1"
# THEN the others finish the training and exit cleanly
for p in "$trainer" "$world" "$a0"; do
  for _ in $(seq 250); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$p" 2>/dev/null && { tail "$tmp"/*.log; fail "process $p still running 25 s after the kill"; }
done
wait "$trainer"; rt=$?
wait "$world"; rw=$?
wait "$a0"; ra=$?
tail -n 6 "$tmp/trainer.log" "$tmp/world.log" "$tmp/agent0.log"
[ "$rt" -eq 0 ] && [ "$rw" -eq 0 ] && [ "$ra" -eq 0 ] || fail "exit codes trainer $rt world $rw agent0 $ra"
[ "$(csv_rows "$metrics")" -eq "$updates" ] || fail "expected $updates updates"
[ "$(csv_last "$metrics" runtime/agents_per_round)" = 1 ] || fail "rounds go on with one agent"
expect_in "$tmp/world.log" "drone 1: agent 1 silent .* the drone crashes" "world declares drone 1 gone"
expect_in "$tmp/trainer.log" "trained $((updates * 64)) env steps" "trainer completes"
echo "PASS: the runtime survived kill -9 of an agent"
