#!/usr/bin/env bash
# Restart any role (DESIGN §7, crash-recovery): trainer, world and two agents
# started by hand, as a user would; after two updates one process of role $1
# is killed with kill -9 and started again 3 s later with the same command line
# (the trainer with --resume of its run dir). The run must go on: training
# reaches its budget, every process exits 0, and the restarted process or its
# peers print how long the recovery took.
#   restart.sh world|trainer|agent fastdds|cyclonedds
# With UAVLOC_RESTART_CONFIG=F (bench/bench_faults.sh --config F) it runs F as
# shipped instead of the tiny test budget — the issue's "as a new user would"
# — for UAVLOC_RESTART_STEPS env steps, killing the process after
# UAVLOC_RESTART_KILL_AFTER seconds (default 20). With a third argument 1 the
# run has one drone (world and trainer only): the solo agent then takes its
# own optimiser steps (topology.solo_local_step) across the restart.
#   restart.sh world|trainer fastdds|cyclonedds 1
source "$(dirname "$0")/common.sh"
# Processes an earlier run on this domain left behind (a run killed by ctest's
# timeout never reaches its cleanup) would talk to this one: stop them first.
pkill -KILL -f -- "uavloc [a-z]+ --config .*topology.domain_id=$domain( |$)" 2>/dev/null && sleep 1
role="${1:?role}" vendor="${2:?vendor}" drones="${3:-2}"
[ "$drones" = 1 ] && [ "$role" = agent ] && fail "an agent restart needs two drones (one goes on alone)"
run="$tmp/runs/restart"
if [ -n "${UAVLOC_RESTART_CONFIG:-}" ]; then
  steps="${UAVLOC_RESTART_STEPS:-300000}"
  c=(--config "$UAVLOC_RESTART_CONFIG" --vendor "$vendor" --set topology.domain_id="$domain"
     --set logging.run_dir="$tmp/runs" --set learner.total_env_steps="$steps"
     --set eval.every_env_steps=0)
  rollout=$(( $("$bin" config "${c[@]}" --get learner.rollout_steps) *
              $("$bin" config "${c[@]}" --get topology.envs_per_world) ))
  c+=(--set logging.checkpoint_every_env_steps="$rollout")
  kill_after="${UAVLOC_RESTART_KILL_AFTER:-20}"
else
  rollout=64 steps=6400 kill_after=""  # T x B of the tiny budget; 100 updates
  # The two agents' run goes on with one: it must last long enough for the
  # restarted agent to rejoin on a loaded machine (CI measured > 3 s there).
  [ "$role" = agent ] && steps=19200
  c=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=$drones --vendor "$vendor"
     --set learner.total_env_steps=$steps --set logging.checkpoint_every_env_steps=$rollout)
fi
updates=$((steps / rollout))
declare -A pid
cleanup() { for p in "${pid[@]}"; do kill -KILL "$p" 2>/dev/null; done; }
trap cleanup EXIT
start() {  # start NAME ARGS...: one uavloc process, its log appended to NAME.log
  local n="$1"; shift
  "$bin" "$@" >> "$tmp/$n.log" 2>&1 &
  pid[$n]=$!
}
start_role() {
  case "$1" in
    trainer) start trainer trainer "${c[@]}" --set logging.run_name=restart ${2:-} ;;
    world) start world world "${c[@]}" ;;
    agent0) start agent0 agent "${c[@]}" --drone 0 ;;
    agent1) start agent1 agent "${c[@]}" --drone 1 ;;
  esac
}
agents=(agent0); [ "$drones" = 2 ] && agents+=(agent1)
for r in trainer world "${agents[@]}"; do start_role "$r"; done
metrics="$run/metrics.csv"
# GIVEN a run that has finished two updates (or run for kill_after seconds)
for _ in $(seq 300); do [ "$(csv_rows "$metrics")" -ge 2 ] && break; sleep 0.1; done
[ "$(csv_rows "$metrics")" -ge 2 ] || { tail "$tmp"/*.log; fail "no two updates within 30 s"; }
[ -n "$kill_after" ] && sleep "$kill_after"
# WHEN one process dies without a word and comes back 3 s later
victim="$role"; [ "$role" = agent ] && victim=agent1
kill -KILL "${pid[$victim]}"
wait "${pid[$victim]}" 2>/dev/null
killed_at=$(csv_last "$metrics" env_steps)
echo "killed $victim at $killed_at env steps"
sleep 3
[ "$victim" = trainer ] && [ -s "$run/checkpoint.pb" ] || [ "$victim" != trainer ] ||
  fail "the trainer wrote no checkpoint before it was killed"
start_role "$victim" "--resume $run"
# THEN training reaches its budget and everyone exits cleanly (the tiny
# budget's two-agent run on Cyclone DDS took 57 s alone on a 2-core machine,
# 73-76 s beside another test: up to 180 s)
for n in trainer world "${agents[@]}"; do
  for _ in $(seq $((kill_after ? 6000 : 1800))); do kill -0 "${pid[$n]}" 2>/dev/null || break; sleep 0.1; done
  kill -0 "${pid[$n]}" 2>/dev/null && { tail -n 30 "$tmp"/*.log; fail "$n still running long after the restart"; }
  wait "${pid[$n]}"; rc=$?
  [ "$rc" -eq 0 ] || { tail -n 30 "$tmp/$n.log"; fail "$n exited $rc"; }
done
tail -n 4 "$tmp"/*.log
expect_in "$tmp/trainer.log" "trained [0-9]+ env steps" "training finished"
[ "$(csv_last "$metrics" env_steps)" -ge "$steps" ] || fail "training stopped short of $steps env steps"
case "$victim" in
  world)
    expect_in "$tmp/agent0.log" "world 0 restarted" "agent 0 follows the new world"
    [ "$drones" = 1 ] || expect_in "$tmp/agent1.log" "world 0 restarted" "agent 1 follows the new world"
    expect_in "$tmp/world.log" "recovered: first tick answered" "the world reports its recovery" ;;
  trainer)
    expect_in "$tmp/trainer.log" "resumed from .*checkpoint.pb at version" "the trainer resumed"
    expect_in "$tmp/trainer.log" "recovered: first round closed" "the trainer reports its recovery"
    expect_in "$tmp/agent0.log" "trainer restarted" "agent 0 follows the resumed trainer" ;;
  agent1)
    expect_in "$tmp/agent1.log" "recovered: first action" "the agent reports its recovery" ;;
esac
# One summary line (bench/bench_faults.sh tabulates it): the restarted side's
# recovery time, and what the fault cost in env steps of training.
recovery_ms=$(grep -ho "recovered: first [a-z ]* [0-9]* ms" "$tmp"/*.log | grep -o "[0-9]* ms" | sort -n | tail -n 1)
case "$victim" in
  trainer)
    resumed=$(grep -o "resumed from .* at version [0-9]*, [0-9]* env steps" "$tmp/trainer.log" | grep -o "[0-9]* env steps" | grep -o "[0-9]*")
    lost="$((killed_at - resumed)) env steps trained since the last checkpoint"
    [ $((killed_at - resumed)) -le "$rollout" ] ||
      fail "the resumed trainer lost $((killed_at - resumed)) env steps (checkpoints every $rollout)" ;;
  world)
    dropped=$(grep -ho "rollouts dropped [0-9]*" "$tmp"/agent*.log | awk '{ n += $3 } END { print n + 0 }')
    lost="$dropped rollouts in progress dropped (T x B = $rollout env steps each)"
    [ "$dropped" -le 2 ] || fail "a world restart dropped $dropped rollouts (at most one per agent)" ;;
  agent1)
    alone=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "runtime/agents_per_round") k = i; next }
                     $k < 2 { n++ } END { print n + 0 }' "$metrics")
    lost="$alone of $updates updates without agent 1's gradients" ;;
esac
[ "$drones" = 1 ] && expect_in "$tmp/agent0.log" "solo local steps [1-9]" "the solo agent took local steps"
echo "fault: role=$role vendor=$vendor drones=$drones recovery=${recovery_ms:-?} lost=$lost"
echo "PASS: the run survived kill -9 and a restart of the $role ($vendor, $drones drones)"
