#!/usr/bin/env bash
# deploy/launch --restart on-failure (docs/supervision.md), 1 world x 2 drones
# on Fast DDS, tiny budget. $1:
#   agent     kill -9 of agent0.1 mid-run: restarted, rejoins, training ends with 0
#   trainer   kill -9 of the trainer after a checkpoint: restarted with --resume,
#             training ends with 0 (needs the runtime to bring the agents to the
#             resumed trainer's version)
#   give-up   agent0.1 fails at every start: after --max-restarts 2 the launcher
#             stops everything and exits 1 saying why
source "$(dirname "$0")/common.sh"
case "${1:-}" in agent | trainer | give-up) ;; *) fail "usage: supervise.sh agent|trainer|give-up" ;; esac
updates=100  # ~10 s of training on 2 cores: the restart (1 s back-off) lands mid-run
run="$tmp/run" out="$tmp/launch.out"
launcher=""
cleanup() { [ -n "$launcher" ] && kill -TERM "$launcher" 2>/dev/null; wait 2>/dev/null; }
trap cleanup EXIT

launch_bg() {  # launch_bg ARGS...: the supervised launcher in the background
  "$launch" --uavloc "$bin" --config "$config" "${TINY[@]}" --set topology.drones_per_world=2 \
    --set learner.total_env_steps=$((updates * 64)) --vendor fastdds --run-dir "$run" --grace 10 \
    --restart on-failure --restart-delay 1 "$@" > "$out" 2>&1 &
  launcher=$!
}
# finish SECONDS: waits for the launcher; sets rc (or fails after SECONDS).
finish() {
  local i
  for ((i = 0; i < $1 * 10; i++)); do kill -0 "$launcher" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$launcher" 2>/dev/null; then
    tail -n 30 "$out" >&2
    echo "--- known runtime symptoms in the logs:" >&2
    grep -H -E "Interprocess|resumed from|left; stopping|vanished|stale gradients dropped [1-9]" "$run"/*.log | cut -c1-200 >&2
    fail "${2:-the launcher} still running after $1 s"
  fi
  wait "$launcher"; rc=$?; launcher=""
  tail -n 12 "$out"
}
# pid_of ROLE-PATTERN: the uavloc pid of this test's process (domain-unique).
pid_of() { pgrep -f -- "uavloc[^ ]* $1 --config .*topology.domain_id=$domain .*${2:-}" | head -n 1; }
wait_rows() {  # wait_rows N [FILE]: until the run has N metrics rows (20 s at most)
  local i
  for ((i = 0; i < 200; i++)); do
    [ "$(csv_rows "$run/metrics.csv")" -ge "$1" ] && { [ -z "${2:-}" ] || [ -f "$2" ]; } && return 0
    sleep 0.1
  done
  tail -n 30 "$out" >&2; fail "no $1 metrics rows within 20 s"
}
# kill_and_expect NAME PID: kill -9, then the launcher must log the restart
# and start NAME again as another pid (within 10 s); sets new_pid.
kill_and_expect() {
  local i
  kill -KILL "$2" || fail "cannot kill $1 (pid $2)"
  for ((i = 0; i < 100; i++)); do grep -q "^\[launch\] $1 restarted" "$out" && break; sleep 0.1; done
  expect_in "$out" "^\[launch\] $1 exited with status 137; restart 1 of 5 in 1 s$" "restart of $1 logged"
  expect_in "$out" "^\[launch\] $1 restarted \(pid [0-9]+\)$" "$1 restarted"
  new_pid="$(sed -n "s/^\[launch\] $1 restarted (pid \([0-9]*\))$/\1/p" "$out" | tail -n 1)"
  [ "$new_pid" != "$2" ] || fail "$1 restarted with the killed pid $2"
}

case "$1" in
  agent)
    # GIVEN a supervised run past its first updates
    launch_bg; wait_rows 2
    pid="$(pid_of agent "--drone 1")"; [ -n "$pid" ] || fail "no agent0.1 process"
    # WHEN agent0.1 is killed with kill -9
    kill_and_expect agent0.1 "$pid"
    finish 60
    # THEN it was started again, rejoined the rounds, and training finished
    [ "$rc" -eq 0 ] || fail "deploy/launch exited $rc"
    [ "$(grep -c "training: agent 1 = world 0 drone 1" "$run/agent0.1.log")" -eq 2 ] ||
      fail "agent0.1.log should show two starts"
    # (the world logs "its agent is back" only if it had declared the drone gone)
    expect_in "$run/agent0.1.log" "stopped after [1-9][0-9]* ticks" "the restarted agent acts"
    [ "$(csv_last "$run/metrics.csv" runtime/agents_per_round)" = 2 ] || fail "both agents in the last rounds"
    [ "$(csv_last "$run/metrics.csv" env_steps)" = $((updates * 64)) ] || fail "env_steps"
    expect_in "$out" "^\[launch\] done" "clean end"
    ;;
  trainer)
    # GIVEN a supervised run that has written a checkpoint
    launch_bg --set logging.checkpoint_every_env_steps=128
    wait_rows 3 "$run/checkpoint.pb"
    pid="$(pid_of trainer)"; [ -n "$pid" ] || fail "no trainer process"
    # WHEN the trainer is killed with kill -9
    kill_and_expect trainer "$pid"
    # THEN it is started again with --resume of the same run dir ...
    expect_in "$out" "^\[launch\] trainer: .* trainer --config .* --resume $run( |$)" "trainer restarted with --resume"
    # ... and (runtime side) the agents follow it: training finishes
    finish 60 "training after the trainer's restart (runtime: agents must follow a resumed trainer)"
    [ "$rc" -eq 0 ] || fail "deploy/launch exited $rc"
    [ "$(csv_last "$run/metrics.csv" env_steps)" = $((updates * 64)) ] || fail "env_steps"
    [ -s "$run/policy.pb" ] || fail "no policy.pb"
    [ "$(grep -Ec "^\+[0-9.]+s training " "$run/trainer.log")" -eq 2 ] || fail "trainer.log should show two starts"
    ;;
  give-up)
    # GIVEN a uavloc whose agent for drone 1 fails at every start
    wrapper="$tmp/uavloc-failing-agent"
    cat > "$wrapper" <<EOF
#!/usr/bin/env bash
case " \$* " in *" agent "*" --drone 1 "*) echo "drone 1 refuses to start" >&2; exit 3 ;; esac
exec "$bin" "\$@"
EOF
    chmod +x "$wrapper"
    # WHEN the launcher supervises it with --max-restarts 2
    SECONDS=0
    launch_bg --uavloc "$wrapper" --max-restarts 2 --restart-delay 0.5
    finish 30
    # THEN two restarts (0.5 s, 1 s), then it gives up, stops all and exits 1
    [ "$rc" -eq 1 ] || fail "deploy/launch exited $rc, expected 1"
    expect_in "$out" "^\[launch\] agent0.1 exited with status 3; restart 1 of 2 in 0.5 s$" "first restart"
    expect_in "$out" "^\[launch\] agent0.1 exited with status 3; restart 2 of 2 in 1 s$" "second restart, doubled"
    expect_in "$out" "^\[launch\] agent0.1 exited with status 3; giving up: agent0.1 failed again after 2 restarts within 60 s" "gives up"
    expect_in "$out" "^\[launch\] failed: agent0.1 failed again after 2 restarts" "says why at the end"
    [ "$(grep -c "drone 1 refuses to start" "$run/agent0.1.log")" -eq 3 ] || fail "agent0.1 should start 3 times"
    for p in trainer world0 agent0.0; do expect_in "$out" "^\[launch\] $p (finished|exited)" "$p stopped"; done
    ! pgrep -f -- "topology.domain_id=$domain " > /dev/null || fail "processes left behind"
    [ "$SECONDS" -lt 25 ] || fail "giving up took $SECONDS s"
    ;;
esac
echo "PASS: supervise $1"
