#!/usr/bin/env bash
# The operator tools against a running two-drone swarm on loopback DDS
# (docs/operating.md): $1 = status | ctl | watch | launch_inproc, $2 = vendor.
#   status         every member listed with its role, host, pid and version; a
#                  silent (SIGSTOPped) agent shown as gone, not hidden
#   ctl            checkpoint (file appears), eval (a row in eval.csv), pause
#                  (ticks stop, nobody gone), resume (ticks go on), stop (every
#                  process exits 0, final checkpoint)
#   watch          the picture's cell states equal the in-process replica of the
#                  same episode (`uavloc render --cells` at the same step)
#   launch_inproc  deploy/launch runs an INPROC config on Fast DDS
source "$(dirname "$0")/common.sh"
mode="${1:?usage: operating.sh status|ctl|watch|launch_inproc VENDOR}" vendor="${2:-fastdds}"
two=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2)
tool=("${two[@]}" --vendor "$vendor")
run="$tmp/run"

# status_json [MS]: one StatusReport (listening 3 s) into $tmp/status.json.
status_json() { "$bin" status "${tool[@]}" --json --listen-ms "${1:-3000}" > "$tmp/status.json"; }
# member ROLE ID FIELD: a field of one member of $tmp/status.json.
member() {
  python3 -c 'import json,sys
r = json.load(open(sys.argv[1]))
m = [m for m in r["members"] if m["role"] == sys.argv[2] and m["id"] == int(sys.argv[3])]
print(m[0][sys.argv[4]] if m else "")' "$tmp/status.json" "$1" "$2" "$3"
}
# A long training run in the background; waits until all four are running.
start_run() {
  "$launch" --uavloc "$bin" "${two[@]}" --set learner.total_env_steps=100000000 \
    --vendor "$vendor" --run-dir "$run" --grace 10 > "$tmp/launch.out" 2>&1 &
  launch_pid=$!
  for _ in $(seq 60); do
    status_json 2000
    [ "$(member world 0 state)" = running ] && [ "$(member agent 0 state)" = running ] &&
      [ "$(member agent 1 state)" = running ] && [ "$(member trainer 0 state)" = running ] && return 0
    sleep 0.5
  done
  tail -n 30 "$tmp/launch.out"; fail "the run did not start"
}
# world_ticks: world 0's progress, asking again when a status missed it (a
# fresh participant's discovery can take longer than one listen under load).
world_ticks() {
  local t
  for _ in 1 2 3 4; do status_json; t="$(member world 0 progress)"; [ -n "$t" ] && { echo "$t"; return; }; done
}
# nobody_gone: trainer 0 and agents 0, 1 listed and alive. A fresh listener
# that missed 1.5 s of one member's best-effort heartbeats (a starved receive
# thread on a loaded 2-core CI machine) asks again: a member that really went
# silent stays gone in every listen.
nobody_gone() {
  for _ in 1 2 3; do
    status_json
    [ "$(member trainer 0 gone)" = False ] && [ "$(member agent 0 gone)" = False ] &&
      [ "$(member agent 1 gone)" = False ] && return 0
    echo "a listen saw someone gone or missing: $(cat "$tmp/status.json")"
  done
  return 1
}
stop_run() { [ -n "${launch_pid:-}" ] && kill "$launch_pid" 2>/dev/null && wait "$launch_pid" 2>/dev/null; launch_pid=""; }
# A failing check must not leave a run behind on the shared domain.
trap 'stop_run; [ -n "${watch_pid:-}" ] && kill "$watch_pid" 2>/dev/null' EXIT
ctl() { "$bin" ctl "${tool[@]}" "$@" > "$tmp/ctl.out" 2>&1 || { cat "$tmp/ctl.out"; stop_run; fail "uavloc ctl $*"; }; cat "$tmp/ctl.out"; }

case "$mode" in
status)
  start_run
  # THEN every member is listed with its role, this host, a live pid and a version
  for m in "trainer 0" "world 0" "agent 0" "agent 1"; do
    pid="$(member $m pid)"
    [ "$(member $m host)" = "$(hostname)" ] || fail "$m: host '$(member $m host)'"
    grep -q uavloc "/proc/$pid/cmdline" 2>/dev/null || fail "$m: pid $pid is no uavloc process"
    [ "$(member $m gone)" = False ] || fail "$m listed as gone"
  done
  [ "$(member world 0 world_id)" = 0 ] && [ "$(member agent 1 drone_id)" = 1 ] || fail "ids"
  [ "$(member trainer 0 policy_version)" -ge 0 ] || fail "trainer version"
  for a in 0 1; do [ "$(member agent $a policy_version)" -ge 0 ] || fail "agent $a runs no weights"; done
  [ "$(member world 0 policy_version)" = -1 ] || fail "the world runs no weights"
  "$bin" status "${tool[@]}" > "$tmp/table.out" || fail "status table"
  cat "$tmp/table.out"
  expect_in "$tmp/table.out" "^agent +0\.1 " "agent 0.1 in the table"
  expect_in "$tmp/table.out" "^4 members \(0 gone\)" "the summary line"
  # WHEN agent 0.1 freezes (SIGSTOP: silent, yet no exit that would make the
  # launcher stop the others) under a `status --watch` that has it listed running
  victim="$(member agent 1 pid)"
  "$bin" status "${tool[@]}" --watch > "$tmp/status_watch.out" 2>&1 &
  status_pid=$!
  for _ in $(seq 1 300); do grep -Eq "^agent +0\.1 .* running " "$tmp/status_watch.out" && break; sleep 0.1; done
  expect_in "$tmp/status_watch.out" "^agent +0\.1 .* running " "status --watch lists agent 0.1 running"
  seen=$(wc -c < "$tmp/status_watch.out")
  kill -STOP "$victim"
  # THEN a later frame shows it gone, not hidden, and agent 0.0 still running
  after() { tail -c +$((seen + 1)) "$tmp/status_watch.out"; }
  for _ in $(seq 1 100); do after | grep -Eq "^agent +0\.1 .* gone " && break; sleep 0.1; done
  kill -INT "$status_pid"; wait "$status_pid" || fail "status --watch ended with an error"
  kill -9 "$victim"
  after | grep -Eq "^agent +0\.1 .* gone " || { after | tail -n 8; fail "silent agent 0.1 not shown as gone"; }
  after | grep -Eq "^agent +0\.0 .* running " || fail "agent 0.0 not shown running"
  stop_run
  ;;
ctl)
  start_run
  # checkpoint: the file appears (the tiny config never checkpoints on its own)
  [ ! -e "$run/checkpoint.pb" ] || fail "a checkpoint before the command"
  ctl checkpoint
  [ -s "$run/checkpoint.pb" ] || fail "no checkpoint.pb after ctl checkpoint"
  # eval: one more row in eval.csv
  rows() { [ -s "$1" ] && echo $(( $(wc -l < "$1") - 1 )) || echo 0; }  # eval.csv may be empty, headerless
  before="$(rows "$run/eval.csv")"
  ctl eval --suite test
  [ "$(rows "$run/eval.csv")" -eq $((before + 1)) ] || fail "ctl eval added no row to eval.csv"
  # pause: ticks stop, heartbeats go on, nobody is declared gone
  ctl pause
  t1="$(world_ticks)"
  sleep 3
  t2="$(world_ticks)"
  echo "paused: world ticks $t1 -> $t2"
  [ -n "$t1" ] && [ "$t1" = "$t2" ] || fail "ticks advanced while paused ($t1 -> $t2)"
  [ "$(member world 0 state)" = paused ] || fail "world state $(member world 0 state)"
  nobody_gone || fail "gone while paused: $(cat "$tmp/status.json")"
  # resume: ticks go on
  ctl resume
  sleep 2
  t3="$(world_ticks)"
  echo "resumed: world ticks $t2 -> $t3"
  [ "$t3" -gt "$t2" ] || fail "ticks did not resume ($t2 -> $t3)"
  # stop: a clean end, every process exits 0, final checkpoint and policy
  rm -f "$run/checkpoint.pb"
  ctl stop
  wait "$launch_pid"; rc=$?
  tail -n 12 "$tmp/launch.out"
  [ "$rc" -eq 0 ] || fail "deploy/launch exited $rc after ctl stop"
  for p in trainer world0 agent0.0 agent0.1; do expect_in "$tmp/launch.out" "\[launch\] $p finished" "$p exited 0"; done
  ! grep -q "exited with status" "$tmp/launch.out" || fail "a process exited non-zero"
  [ -s "$run/checkpoint.pb" ] && [ -s "$run/policy.pb" ] || fail "no final checkpoint / policy"
  for p in world0 agent0.0 agent0.1; do
    ! grep -q "silent for\|declared gone\|crashes" "$run/$p.log" || fail "$p: someone was declared gone"
  done
  ;;
watch)
  policy="$src/deploy/models/two_drones.pb"
  # GIVEN a world evaluating the first test scenario, paused by the operator
  # while it waits for its agents, and a watcher of its env 0 (a fresh
  # participant's discovery can take seconds under load: the pause holds the
  # episode until the watcher has heard everyone)
  ev=(--checkpoint "$policy" --vendor "$vendor" --set topology.member_timeout_ms=6000)
  "$bin" world "${two[@]}" "${ev[@]}" --world-id 0 --eval-suite test --limit 1 \
    --eval-out "$tmp/eval.json" > "$tmp/world.out" 2>&1 &
  world_pid=$!
  trap 'kill $world_pid ${agent_pids:-} ${watch_pid:-} 2>/dev/null' EXIT
  ctl pause --timeout-s 60
  expect_in "$tmp/world.out" "operator: paused before tick 0" "the world holds before its first readings"
  "$bin" watch "${tool[@]}" --world-id 0 --env 0 --out "$tmp/live.png" --every-ms 200 \
    --cells "$tmp/wire_cells.txt" > "$tmp/watch.out" 2> "$tmp/watch.err" &
  watch_pid=$!
  agent_pids=""
  for d in 0 1; do
    "$bin" agent "${two[@]}" "${ev[@]}" --world-id 0 --drone $d > "$tmp/agent$d.out" 2>&1 &
    agent_pids+=" $!"
  done
  for _ in $(seq 1 300); do grep -q "world 0 heard" "$tmp/watch.err" && break; sleep 0.1; done
  expect_in "$tmp/watch.err" "world 0 heard" "the watcher hears the world"
  for _ in $(seq 1 300); do grep -q "all 2 agents ready" "$tmp/world.out" && break; sleep 0.1; done
  sleep 3  # the watcher's discovery of the agents' MapDelta writers (no signal for it)
  # WHEN the operator resumes the world
  ctl resume --timeout-s 60
  for p in $world_pid $agent_pids; do wait "$p" || { tail -n 20 "$tmp"/*.out; fail "a process of the evaluation failed"; }; done
  wait "$watch_pid" || { cat "$tmp/watch.out" "$tmp/watch.err"; fail "uavloc watch"; }
  cat "$tmp/watch.out"
  [ "$(head -c 4 "$tmp/live.png" | tail -c 3)" = PNG ] || fail "live.png is no PNG"
  # THEN its cells equal the in-process replica of the same episode at the same step
  step="$(head -n1 "$tmp/wire_cells.txt" | awk '{print $4}')"
  "$bin" render "${two[@]}" --maps test --scenario 0 --policy "$policy" --drones 2 \
    --out "$tmp/inproc.png" --cells "$tmp/inproc_cells.txt" --cells-step "$step" > /dev/null ||
    fail "uavloc render"
  echo "wire: $(head -n1 "$tmp/wire_cells.txt"); visited cells $(tail -n +2 "$tmp/wire_cells.txt" | tr -cd 234 | wc -c)"
  [ "$step" -gt 0 ] || fail "the watcher saw no step"
  cmp -s <(tail -n +2 "$tmp/wire_cells.txt") <(tail -n +2 "$tmp/inproc_cells.txt") ||
    { diff <(tail -n +2 "$tmp/wire_cells.txt") <(tail -n +2 "$tmp/inproc_cells.txt") | head; fail "cell states differ"; }
  ;;
launch_inproc)
  # GIVEN a shipped config whose topology.vendor is INPROC WHEN launched without --vendor
  "$launch" --uavloc "$bin" --config "$src/deploy/configs/two_drones.textproto" "${TINY[@]}" \
    --set learner.total_env_steps=64 --run-dir "$run" > "$tmp/launch.out" 2>&1
  rc=$?
  tail -n 8 "$tmp/launch.out"
  # THEN it runs on Fast DDS and trains
  [ "$rc" -eq 0 ] || fail "deploy/launch exited $rc"
  expect_in "$tmp/launch.out" "INPROC.*fastdds" "the launcher says which vendor"
  expect_in "$run/world0.log" "on fastdds" "the world on Fast DDS"
  ;;
*) fail "unknown mode $mode" ;;
esac
echo "PASS: $mode $vendor"
