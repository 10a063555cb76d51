#!/usr/bin/env bash
# Chaos (DESIGN §7, crash-recovery): two worlds x two drones + trainer on
# loopback under `deploy/launch --restart on-failure`, and a kill -9 of a
# random process every ~10 s — the first three, 4-6 s apart, are a world, the
# trainer and an agent, so each role dies at least once. Training must reach its budget, the
# final policy must load, and it must evaluate within noise of an undisturbed
# run of the same budget (the in-process trainer, same config and seed: the
# same algorithm without faults). Both figures are printed.
#   chaos.sh [VENDOR]   (default fastdds)
source "$(dirname "$0")/common.sh"
# Processes an earlier run on this domain left behind (a run killed by ctest's
# timeout never reaches its cleanup) would talk to this one: stop them first.
pkill -KILL -f -- "uavloc [a-z]+ --config .*topology.domain_id=$domain( |$)" 2>/dev/null && sleep 1
vendor="${1:-fastdds}"
steps=60000
scenarios=50
run="$tmp/chaos" out="$tmp/launch.out"
# A small but real learning budget: B = 8, T = 32 per world (512 env steps
# per update with two worlds), a checkpoint every update so a killed trainer
# loses at most the update in progress.
cfg=(--config "$config" --set topology.worlds=2 --set topology.drones_per_world=2
     --set topology.envs_per_world=8 --set learner.rollout_steps=32 --set learner.seq_len=16
     --set learner.epochs=2 --set learner.minibatches=2 --set learner.total_env_steps=$steps
     --set eval.every_env_steps=0 --set logging.checkpoint_every_env_steps=512
     --set topology.domain_id="$domain" --set topology.heartbeat_ms=200
     --set topology.member_timeout_ms=1500 --set topology.round_timeout_ms=5000 --set seed=3)
launcher=""
cleanup() { [ -n "$launcher" ] && kill -TERM "$launcher" 2>/dev/null; wait 2>/dev/null; }
trap cleanup EXIT

# GIVEN the supervised runtime training
"$launch" --uavloc "$bin" "${cfg[@]}" --vendor "$vendor" --run-dir "$run" --grace 10 \
  --restart on-failure --restart-delay 1 --max-restarts 6 --restart-window 120 > "$out" 2>&1 &
launcher=$!
t0=$(date +%s)
# WHEN a random process is killed every ~10 s (RANDOM seeded: the same victims each run)
RANDOM=7
order=(world trainer agent)
kills=0
while kill -0 "$launcher" 2>/dev/null; do
  # The first three kills (one per role) come every 4-6 s, so a fast run on a
  # quiet machine (~30 s) still loses each role; then every 8-12 s.
  if [ "$kills" -lt 3 ]; then sleep $((4 + RANDOM % 3)); else sleep $((8 + RANDOM % 5)); fi
  kill -0 "$launcher" 2>/dev/null || break
  role="${order[$kills]:-}"
  [ -n "$role" ] || role="${order[$((RANDOM % 3))]}"
  mapfile -t pids < <(pgrep -f -- "uavloc $role --config .*topology.domain_id=$domain( |$)")
  [ "${#pids[@]}" -gt 0 ] || continue  # between a death and its restart
  victim="${pids[$((RANDOM % ${#pids[@]}))]}"
  echo "chaos: +$(($(date +%s) - t0)) s kill -9 $role (pid $victim) at $(csv_last "$run/metrics.csv" env_steps) env steps"
  kill -KILL "$victim" 2>/dev/null && kills=$((kills + 1))
  # A bound, not a speed target: on one 2-core machine 176-256 s away from
  # the suite's heavy tests, 337-425 s inside the suite (another trained the
  # budget in ~30 s).
  [ $(($(date +%s) - t0)) -lt 540 ] || { tail -n 40 "$out"; fail "still training after 540 s"; }
done
wait "$launcher"; rc=$?; launcher=""
elapsed=$(($(date +%s) - t0))
grep -E "^\[launch\]" "$out" | tail -n 12
echo "recoveries logged: $(grep -h "recovered:" "$run"/*.log | wc -l); slowest:"
grep -ho "recovered: .*" "$run"/*.log | sort -t' ' -k4 -n | tail -n 3
# THEN training reached its budget with every role killed at least once
[ "$rc" -eq 0 ] || { tail -n 40 "$out"; fail "deploy/launch exited $rc"; }
[ "$kills" -ge 3 ] || fail "only $kills kills before the run ended (need one per role)"
for r in world trainer agent; do
  grep -Eq "^\[launch\] $r[0-9.]* exited with status 137" "$out" || fail "no $r was killed and restarted"
done
[ "$(csv_last "$run/metrics.csv" env_steps)" -ge "$steps" ] || fail "budget not reached"
[ -s "$run/policy.pb" ] || fail "no final policy"
"$bin" eval --policy "$run/checkpoint.pb" --maps test --drones 2 --limit 1 > /dev/null 2>&1 ||
  fail "the final checkpoint does not load"
echo "chaos: $kills kills, $elapsed s, $(csv_last "$run/metrics.csv" env_steps) env steps"
# ... and the policy is as good as an undisturbed run's, within noise
"$bin" train "${cfg[@]}" --set logging.run_dir="$tmp" --set logging.run_name=calm > "$tmp/calm.out" 2>&1 ||
  { tail "$tmp/calm.out"; fail "in-process run"; }
"$bin" eval --policy "$run/policy.pb" "$tmp/calm/policy.pb" --maps test --drones 2 \
  --limit "$scenarios" --json > "$tmp/eval.json" 2> "$tmp/eval.err" || { cat "$tmp/eval.err"; fail "eval"; }
"$bin" eval --policy "$run/policy.pb" "$tmp/calm/policy.pb" --maps test --drones 2 --limit "$scenarios"
# One JSON object per policy: success counts and Wilson intervals.
first() { grep -o "\"$1\":[0-9.e-]*" <<< "$2" | head -n 1 | cut -d: -f2; }  # top level, not per_layout
lo=() hi=()
while read -r line; do lo+=("$(first wilson_low "$line")") hi+=("$(first wilson_high "$line")"); done < "$tmp/eval.json"
[ "${#lo[@]}" -ge 2 ] || { cat "$tmp/eval.json"; fail "eval --json gave no two reports"; }
awk -v l1="${lo[0]}" -v h1="${hi[0]}" -v l2="${lo[1]}" -v h2="${hi[1]}" \
  'BEGIN { exit !(l1 <= h2 && l2 <= h1) }' ||
  fail "chaos policy [${lo[0]}, ${hi[0]}] and undisturbed [${lo[1]}, ${hi[1]}]: no overlap"
echo "PASS: chaos run (success 95 % interval [${lo[0]}, ${hi[0]}]) within noise of the undisturbed run ([${lo[1]}, ${hi[1]}])"
