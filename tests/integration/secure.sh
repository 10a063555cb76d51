#!/usr/bin/env bash
# DDS Security by attack (docs/security.md). $1 is the case, $2 the vendor:
#   train    a secure 2-drone training run (deploy/launch --secure) completes;
#   outsider a participant without credentials (uavloc_secure_probe) forges
#            STOP, weights, actions and deltas during a secure 1-drone run, and
#            a credential-less `uavloc agent` for the same world and drone is
#            started by hand: neither matches any endpoint of the run, and the
#            weights equal the undisturbed in-process run's bit for bit. The
#            same probe against an insecure run shows the forgeries do bite;
#   rogue    a process with a valid identity but an agent's permissions
#            (agent0.1, not in the run) cannot create writers of weights or
#            control (refused by access control) and the run is unchanged.
source "$(dirname "$0")/common.sh"
probe="${UAVLOC_SECURE_PROBE:?}"
case="${1:-}" vendor="${2:-}"
case "$vendor" in fastdds | cyclonedds) ;; *) fail "usage: secure.sh train|outsider|rogue fastdds|cyclonedds" ;; esac
pki="$tmp/pki"
"$src/deploy/security/make_pki.sh" "$pki" --uavloc "$bin" --config "$config" \
  --set topology.drones_per_world=2 > "$tmp/make_pki.out" 2>&1 || { cat "$tmp/make_pki.out"; fail "make_pki.sh"; }

# run_secure NAME [launch args...]: a secure run of the tiny config into $tmp/NAME.
run_secure() {
  local name="$1"; shift
  "$launch" --uavloc "$bin" --config "$config" "${TINY[@]}" --vendor "$vendor" --secure "$pki" \
    --run-dir "$tmp/$name" --grace 10 "$@" > "$tmp/$name.out" 2>&1
}
# probe_summary FILE: the probe's last line, and it must be there.
probe_summary() { expect_in "$1" "^probe: matched" "probe summary"; grep "^probe: matched" "$1"; }

case "$case" in
train)
  updates=4
  # GIVEN a PKI for 1 world x 2 drones WHEN the launcher runs them secure
  run_secure run --set topology.drones_per_world=2 --set learner.total_env_steps=$((updates * 64))
  rc=$?
  tail -n 15 "$tmp/run.out"
  # THEN it trains to the budget with both agents in every round, all secure
  [ "$rc" -eq 0 ] || fail "deploy/launch --secure exited $rc"
  [ "$(csv_rows "$tmp/run/metrics.csv")" -eq "$updates" ] || fail "expected $updates metrics rows"
  [ "$(csv_last "$tmp/run/metrics.csv" runtime/agents_per_round)" = 2 ] || fail "both agents in every round"
  for p in world0 agent0.0 agent0.1 trainer; do
    expect_in "$tmp/run/$p.log" "DDS Security on: identity $p" "$p is a secure participant"
  done
  ;;
outsider | rogue)
  updates=100  # ~4 s of training: the attackers are running all along
  one=(--set topology.drones_per_world=1 --set learner.total_env_steps=$((updates * 64)))
  "$bin" train --config "$config" "${TINY[@]}" "${one[@]}" --set logging.run_name=inproc \
    > "$tmp/inproc.out" 2>&1 || { cat "$tmp/inproc.out"; fail "uavloc train"; }
  params="$("$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/runs/inproc/policy.pb" |
    sed -n 's/^identical (\([0-9]*\) parameters.*/\1/p')"
  [ -n "$params" ] || fail "cannot count the policy's parameters"
  if [ "$case" = outsider ]; then
    attack=(--vendor "$vendor" --domain "$domain" --seconds 40 --params "$params")
  else
    attack=(--vendor "$vendor" --domain "$domain" --seconds 40 --params "$params"
            --pki "$pki" --identity agent0.1 --publish weights,control --subscribe weights,obs)
  fi
  # GIVEN the attacker (and, for the outsider, a credential-less agent 0.0) on the run's domain
  "$probe" "${attack[@]}" > "$tmp/probe.out" 2>&1 &
  probe_pid=$!
  intruder_pid=""
  if [ "$case" = outsider ]; then
    "$bin" agent --config "$config" "${TINY[@]}" "${one[@]}" --vendor "$vendor" --world-id 0 \
      --drone 0 > "$tmp/intruder.log" 2>&1 &
    intruder_pid=$!
  fi
  trap 'kill -TERM $probe_pid $intruder_pid 2>/dev/null' EXIT
  sleep 2
  # WHEN the secure run trains next to them
  run_secure run "${one[@]}"
  rc=$?
  kill -INT $probe_pid 2>/dev/null; kill -TERM $intruder_pid 2>/dev/null
  wait $probe_pid $intruder_pid 2>/dev/null
  tail -n 8 "$tmp/run.out"
  [ "$rc" -eq 0 ] || fail "deploy/launch --secure exited $rc"
  cat "$tmp/probe.out"
  # THEN the attacker matched nothing (outsider) or was refused its writers (rogue) ...
  if [ "$case" = outsider ]; then
    probe_summary "$tmp/probe.out" | grep -q "matched 0 endpoints, received 0 samples" ||
      fail "the outsider matched or received something"
    expect_in "$tmp/intruder.log" "waiting for" "the intruding agent waits"
    ! grep -q "stopped after" "$tmp/intruder.log" || fail "the intruding agent ran ticks"
  else
    probe_summary "$tmp/probe.out" |
      grep -q "refused 2 endpoints: writer uavloc/trainer/weights, writer uavloc/control" ||
      fail "agent0.1's permissions did not refuse weights and control writers"
  fi
  # ... and the run is the undisturbed one
  [ "$(csv_rows "$tmp/run/metrics.csv")" -eq "$updates" ] || fail "expected $updates metrics rows"
  "$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/run/policy.pb" | tee "$tmp/diff.out"
  grep -q "^identical" "$tmp/diff.out" || fail "weights differ from the undisturbed run"
  if [ "$case" = outsider ]; then
    # CONTROL: the same forgeries against an insecure run are heard and change it.
    "$probe" "${attack[@]}" --seconds 30 > "$tmp/probe_insecure.out" 2>&1 &
    probe_pid=$!
    sleep 1
    timeout 25 "$launch" --uavloc "$bin" --config "$config" "${TINY[@]}" "${one[@]}" \
      --vendor "$vendor" --run-dir "$tmp/insecure" --grace 5 > "$tmp/insecure.out" 2>&1
    irc=$?
    kill -INT $probe_pid 2>/dev/null; wait $probe_pid 2>/dev/null
    probe_summary "$tmp/probe_insecure.out"
    effect="launch exited $irc"
    if [ "$irc" -eq 0 ]; then
      "$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/insecure/policy.pb" > "$tmp/idiff.out" 2>&1 &&
        fail "control: the insecure run was not disturbed (the attack proves nothing)"
      effect="weights differ: $(head -n 1 "$tmp/idiff.out")"
    fi
    probe_summary "$tmp/probe_insecure.out" | grep -q "matched 0 endpoints" &&
      fail "control: the probe matched nothing on an insecure run"
    echo "control: without security the same probe matched the run and disturbed it ($effect)"
  fi
  ;;
*) fail "usage: secure.sh train|outsider|rogue fastdds|cyclonedds" ;;
esac
echo "PASS: secure $case $vendor"
