#!/usr/bin/env bash
# DDS Security by attack (docs/security.md). $1 is the case, $2 the vendor:
#   train    a secure 2-drone training run (deploy/launch --secure) completes;
#   operate  uavloc status and ctl with the PKI's monitor / ctl identities list
#            and stop a secure run; a status without credentials hears nobody
#   outsider a participant without credentials (uavloc_secure_probe) forges
#            STOP, weights, actions and deltas during a secure 1-drone run: it
#            matches no endpoint of the run, and the weights equal the
#            undisturbed in-process run's bit for bit. Then a credential-less
#            `uavloc agent` for the same world and drone, started by hand next
#            to a second secure run, never gets a tick, and the weights are
#            again the undisturbed ones. (Two runs: the two outsiders would match
#            each other.) The probe against an insecure run shows the forgeries bite;
#   rejoin   (Fast DDS) a secure agent still unmatched (here: no world, no
#            trainer) 20 s after start starts over with a new participant (AgentNode::HandshakeLost),
#            and trains once they come;
#   rogue    a process with a valid identity but an agent's permissions
#            (agent0.1, not in the run) cannot create writers of weights or
#            control (refused by access control) and the run is unchanged;
#   revoke   make_pki.sh --revoke agent0.1: the other identities are unchanged
#            (no re-keying); agent0.1's old files (a stolen drone's copy, without
#            the new list) match nothing next to a secure run, whose weights are
#            the undisturbed ones; a process with the revoked certificate and the
#            swarm's list stops at start naming it;
#   impersonate  per-drone permissions (docs/security.md): three processes
#            holding agent0.1's identity write drone 0's Action, MapDelta and
#            Gradient during a 1-drone run (drone 0) — in drone 0's partition
#            w0.d0 (refused by access control: no writer, no match), in their
#            own w0.d1 (matched, every sample dropped by the receivers: its key
#            is not its partition's) and in the pattern "*" (refused, or
#            matched and dropped the same way). The run's weights equal the
#            undisturbed run's bit for bit.
source "$(dirname "$0")/common.sh"
probe="${UAVLOC_SECURE_PROBE:?}"
case="${1:-}" vendor="${2:-}"
case "$vendor" in fastdds | cyclonedds) ;; *) fail "usage: secure.sh train|operate|outsider|rogue|rejoin fastdds|cyclonedds" ;; esac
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
revoke)
  updates=100
  one=(--set topology.drones_per_world=1 --set learner.total_env_steps=$((updates * 64)))
  "$bin" train --config "$config" "${TINY[@]}" "${one[@]}" --set logging.run_name=inproc \
    > "$tmp/inproc.out" 2>&1 || { cat "$tmp/inproc.out"; fail "uavloc train"; }
  # GIVEN a drone's files stolen before it was revoked
  mkdir -p "$tmp/stolen" && cp -r "$pki/"*.pem "$pki/"governance.* "$pki/agent0.1" "$tmp/stolen/"
  cp -r "$pki" "$tmp/before"
  # (CONTROL: before the revocation they match a secure run's endpoints)
  "$probe" --vendor "$vendor" --domain "$domain" --seconds 20 --pki "$tmp/stolen" --identity agent0.1 \
    --publish member --subscribe weights,obs --until-matched 1 > "$tmp/control.out" 2>&1 &
  spid=$!
  run_secure control "${one[@]}" --set learner.total_env_steps=640
  wait $spid
  probe_summary "$tmp/control.out" | grep -Eq "matched [1-9]" || fail "control: the stolen identity matched nothing before its revocation"
  echo "control: before the revocation, $(probe_summary "$tmp/control.out")"
  # WHEN the operator revokes it
  "$src/deploy/security/make_pki.sh" "$pki" --revoke agent0.1 | tee "$tmp/revoke.out" ||
    fail "make_pki.sh --revoke"
  # THEN nobody else was re-keyed
  for n in trainer world0 agent0.0 monitor ctl; do
    cmp -s "$pki/$n/identity.pem" "$tmp/before/$n/identity.pem" || fail "$n was re-keyed"
  done
  # (identity_ca.pem now ends with the list, for Fast DDS; the CA certificate is the same)
  [ "$(openssl x509 -in "$pki/identity_ca.pem")" = "$(openssl x509 -in "$tmp/before/identity_ca.pem")" ] ||
    fail "the identity CA changed"
  [ ! -e "$pki/agent0.1" ] || fail "agent0.1's files are still in the PKI"
  # AND the stolen identity, next to a secure run, is refused at authentication
  "$probe" --vendor "$vendor" --domain "$domain" --seconds 40 --pki "$tmp/stolen" --identity agent0.1 \
    --publish action,map_delta,gradient --subscribe weights,obs --partition w0.d1 > "$tmp/stolen.out" 2>&1 &
  spid=$!
  trap 'kill -TERM $spid 2>/dev/null' EXIT
  sleep 2
  run_secure run "${one[@]}"; rc=$?
  kill -TERM $spid 2>/dev/null; wait $spid 2>/dev/null
  cat "$tmp/stolen.out" | grep "^probe"
  [ "$rc" -eq 0 ] || { tail "$tmp/run.out"; fail "the secure run failed"; }
  probe_summary "$tmp/stolen.out" | grep -q "matched 0 endpoints, received 0 samples" ||
    fail "the revoked identity matched or received something"
  "$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/run/policy.pb" | tee "$tmp/run.diff"
  grep -q "^identical" "$tmp/run.diff" || fail "weights differ from the undisturbed run"
  # AND a process holding the revoked certificate with the swarm's list stops at start, naming it
  cp -r "$tmp/stolen/agent0.1" "$pki/agent0.1"
  "$bin" agent --config "$config" "${TINY[@]}" --set topology.drones_per_world=2 --set topology.vendor="$vendor" \
    --set security.enabled=true --set "security.dir=$pki" --drone 1 > "$tmp/revoked_agent.out" 2>&1 &&
    fail "the revoked agent started"
  rm -rf "$pki/agent0.1"
  expect_in "$tmp/revoked_agent.out" "error: security: $pki/agent0.1/identity.pem: revoked by $pki/identity_crl.pem" \
    "the revoked agent names its certificate"
  cat "$tmp/revoked_agent.out"
  ;;
rejoin)
  sec=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=1 --set topology.vendor="$vendor" --set security.enabled=true
       --set "security.dir=$pki" --set learner.total_env_steps=128 --set logging.run_name=rejoin)
  # GIVEN a secure agent started alone: no world, no trainer to hear
  "$bin" agent "${sec[@]}" --drone 0 > "$tmp/agent.log" 2>&1 &
  apid=$!
  trap 'kill -KILL $apid ${wpid:-} ${tpid:-} 2>/dev/null' EXIT
  # WHEN 20 s pass THEN it starts over with a new participant, saying why
  for _ in $(seq 1 300); do grep -q "starting over with a new participant" "$tmp/agent.log" && break; sleep 0.1; done
  expect_in "$tmp/agent.log" "not matched with its world, peers and trainer within 20 s.*starting over with a new participant" \
    "the lone agent starts over"
  # AND once the world and the trainer come, the run trains to its budget
  "$bin" world "${sec[@]}" --world-id 0 > "$tmp/world.log" 2>&1 & wpid=$!
  "$bin" trainer "${sec[@]}" > "$tmp/trainer.log" 2>&1 & tpid=$!
  for p in $tpid $wpid $apid; do
    for _ in $(seq 1 600); do kill -0 $p 2>/dev/null || break; sleep 0.1; done
    kill -0 $p 2>/dev/null && { tail -n 5 "$tmp"/*.log; fail "a process still runs 60 s after the world and trainer started"; }
    wait $p || { tail -n 5 "$tmp"/*.log; fail "a process exited non-zero"; }
  done
  expect_in "$tmp/trainer.log" "trained 128 env steps" "training finished"
  ;;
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
operate)
  # GIVEN a long secure 2-drone training run
  # (a run an earlier, interrupted test left on this domain would be listed too)
  pkill -KILL -f -- "uavloc [a-z]+ --config .*topology.domain_id=$domain( |$)" 2>/dev/null && sleep 1
  run_secure run --set topology.drones_per_world=2 --set learner.total_env_steps=100000000 &
  launch_pid=$!  # the subshell running run_secure; deploy/launch is its child
  trap 'pkill -TERM -P $launch_pid; kill $launch_pid; wait' EXIT
  sec=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2 --set topology.vendor="$vendor"
       --set security.enabled=true --set "security.dir=$pki")
  for _ in $(seq 1 600); do [ "$(csv_rows "$tmp/run/metrics.csv")" -ge 1 ] && break; sleep 0.1; done
  [ "$(csv_rows "$tmp/run/metrics.csv")" -ge 1 ] || { tail -n 20 "$tmp/run.out"; fail "the secure run did not start training"; }
  # WHEN the operator asks who is there with the monitor identity
  # (asked up to three times: a fresh listener on a loaded machine can miss a
  # member timeout's worth of one member's best-effort heartbeats and list it
  # gone; a member that really went silent stays gone in every listen)
  for _ in 1 2 3; do
    "$bin" status "${sec[@]}" > "$tmp/status.out" 2>&1 || { cat "$tmp/status.out"; fail "secure uavloc status"; }
    cat "$tmp/status.out"
    grep -Eq "^4 members \(0 gone\)" "$tmp/status.out" && break
  done
  # THEN all four are listed, and the tool was a secure participant itself
  expect_in "$tmp/status.out" "DDS Security on: identity monitor" "status loads the monitor identity"
  expect_in "$tmp/status.out" "^4 members \(0 gone\)" "every member listed"
  # (each with its certificate's expiry: make_pki.sh's default --days 365)
  [ "$(grep -Ec "(trainer|world|agent) .* $(date -u -d '+365 days' +%Y-%m-%d) \(365 d\)$" "$tmp/status.out")" -eq 4 ] ||
    fail "uavloc status does not show each member's certificate expiry"
  # AND a tool without credentials hears nobody (exit 3: nobody heard)
  "$bin" status --config "$config" "${TINY[@]}" --vendor "$vendor" --listen-ms 3000 > "$tmp/plain.out" 2>&1
  [ $? -eq 3 ] || { cat "$tmp/plain.out"; fail "an insecure status heard the secure run"; }
  # WHEN the operator stops the run with the ctl identity THEN everyone exits 0
  "$bin" ctl "${sec[@]}" stop > "$tmp/ctl.out" 2>&1 || { cat "$tmp/ctl.out"; fail "secure uavloc ctl stop"; }
  cat "$tmp/ctl.out"
  expect_in "$tmp/ctl.out" "DDS Security on: identity ctl" "ctl loads the ctl identity"
  wait "$launch_pid" || fail "the secure run did not end cleanly after ctl stop"
  trap - EXIT
  ;;
outsider | rogue | impersonate)
  updates=100  # ~4 s of training: the attackers are running all along
  # impersonate: ~8 s, for a probe whose handshake with the trainer was lost
  # starts over after 4 s (--rejoin-unmatched; a CI run had its Gradient
  # writer in w0.d1 never matched within 100 updates)
  [ "$case" = impersonate ] && updates=200
  one=(--set topology.drones_per_world=1 --set learner.total_env_steps=$((updates * 64)))
  # The agent takes the trainer's step itself (topology.solo_local_step): the
  # comparison with the in-process run checks that step too, impostors or not.
  "$bin" train --config "$config" "${TINY[@]}" "${one[@]}" --set logging.run_name=inproc \
    > "$tmp/inproc.out" 2>&1 || { cat "$tmp/inproc.out"; fail "uavloc train"; }
  params="$("$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/runs/inproc/policy.pb" |
    sed -n 's/^identical (\([0-9]*\) parameters.*/\1/p')"
  [ -n "$params" ] || fail "cannot count the policy's parameters"
  if [ "$case" = outsider ]; then
    attack=(--vendor "$vendor" --domain "$domain" --seconds 40 --params "$params")
  elif [ "$case" = impersonate ]; then
    attack=(--vendor "$vendor" --domain "$domain" --seconds 40 --params "$params"
            --pki "$pki" --identity agent0.1 --publish action,map_delta,gradient --subscribe weights,obs
            --period-ms 100 --rejoin-unmatched 4)
  else
    attack=(--vendor "$vendor" --domain "$domain" --seconds 40 --params "$params"
            --pki "$pki" --identity agent0.1 --publish weights,control --subscribe weights,obs)
  fi
  # attacked NAME CMD...: a secure 1-drone run into $tmp/NAME while CMD runs beside it
  # (output in $tmp/NAME.attacker); the run must complete with the undisturbed weights.
  attacked() {
    local name="$1" rc; shift
    "$@" > "$tmp/$name.attacker" 2>&1 &
    apid=$!
    trap 'kill -TERM $apid 2>/dev/null' EXIT
    sleep 2
    run_secure "$name" "${one[@]}"
    rc=$?
    kill -TERM $apid 2>/dev/null; wait $apid 2>/dev/null
    tail -n 4 "$tmp/$name.out"
    [ "$rc" -eq 0 ] || fail "$name: deploy/launch --secure exited $rc"
    [ "$(csv_rows "$tmp/$name/metrics.csv")" -eq "$updates" ] || fail "$name: expected $updates metrics rows"
    "$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/$name/policy.pb" | tee "$tmp/$name.diff"
    grep -q "^identical" "$tmp/$name.diff" || fail "$name: weights differ from the undisturbed run"
  }
  if [ "$case" = impersonate ]; then
    # GIVEN agent0.1's identity writing drone 0's samples in three partitions at once
    impostors() {
      local part pids=()
      for part in w0.d0 w0.d1 '*'; do
        "$probe" "${attack[@]}" --partition "$part" > "$tmp/impostor.${part/\*/any}" 2>&1 &
        pids+=($!)
      done
      trap 'kill -TERM "${pids[@]}" 2>/dev/null; wait "${pids[@]}"' TERM  # summaries first
      wait "${pids[@]}"
    }
    # WHEN the secure 1-drone run trains next to them (THEN its weights are the undisturbed ones)
    attacked run impostors
    for part in w0.d0 w0.d1 any; do echo "impostor in partition $part:"; cat "$tmp/impostor.$part"; done
    # THEN in w0.d0 its own access control refuses all three writers: nothing matches
    # (its readers of obs and weights, which its role may read, match as usual)
    probe_summary "$tmp/impostor.w0.d0" | grep -q "refused 3 endpoints: writer uavloc/agent/action, writer uavloc/agent/map_delta, writer uavloc/agent/gradient" ||
      fail "agent0.1 could create writers in drone 0's partition w0.d0"
    ! grep -q "^probe: uavloc/agent/" "$tmp/impostor.w0.d0" || fail "a writer in w0.d0 matched"
    # AND in w0.d1 (its own) they match, and the receivers drop every sample keyed drone 0
    probe_summary "$tmp/impostor.w0.d1" | grep -q "refused 0 endpoints" || fail "agent0.1 refused in its own partition"
    expect_in "$tmp/run/world0.log" "dropped an invalid Action .*key world 0 drone 0 from a writer in partition 'w0.d1'" \
      "the world drops drone 0's actions from partition w0.d1"
    expect_in "$tmp/run/trainer.log" "dropped an invalid Gradient .*key world 0 drone 0 from a writer in partition 'w0.d1'" \
      "the trainer drops drone 0's gradients from partition w0.d1"
    expect_in "$tmp/run/agent0.0.log" "dropped an invalid MapDelta .*key world 0 drone 0 from a writer in partition" \
      "the agent drops drone 0's map deltas from another partition"
    grep -h "dropped an invalid" "$tmp/run/"*.log
  else
  # GIVEN the attacker on the run's domain WHEN the secure run trains next to it
  attacked run "$probe" "${attack[@]}"
  cat "$tmp/run.attacker"
  # THEN it matched nothing (outsider) or was refused its writers (rogue), and the
  # run is the undisturbed one (checked by attacked)
  if [ "$case" = outsider ]; then
    probe_summary "$tmp/run.attacker" | grep -q "matched 0 endpoints, received 0 samples" ||
      fail "the outsider matched or received something"
    # GIVEN a credential-less agent for world 0 drone 0 WHEN a secure run trains
    attacked intruded "$bin" agent --config "$config" "${TINY[@]}" "${one[@]}" --vendor "$vendor" \
      --world-id 0 --drone 0
    # THEN it never got past waiting (no tick), and the run is undisturbed
    expect_in "$tmp/intruded.attacker" "waiting for" "the intruding agent waits"
    ! grep -q "stopped after" "$tmp/intruded.attacker" || fail "the intruding agent ran ticks"
    echo "intruder: $(grep -c "waiting for" "$tmp/intruded.attacker") 'waiting' lines, no tick"
  else
    probe_summary "$tmp/run.attacker" |
      grep -q "refused 2 endpoints: writer uavloc/trainer/weights, writer uavloc/control" ||
      fail "agent0.1's permissions did not refuse weights and control writers"
  fi
  fi
  if [ "$case" = outsider ]; then
    # CONTROL: the same forgeries against an insecure run are heard and change it.
    "$probe" "${attack[@]}" --seconds 30 > "$tmp/probe_insecure.out" 2>&1 &
    probe_pid=$!
    sleep 1
    timeout 25 "$launch" --uavloc "$bin" --config "$config" "${TINY[@]}" "${one[@]}" \
      --vendor "$vendor" --run-dir "$tmp/insecure" --grace 5 > "$tmp/insecure.out" 2>&1
    irc=$?
    kill -TERM $probe_pid 2>/dev/null; wait $probe_pid 2>/dev/null
    probe_summary "$tmp/probe_insecure.out"
    rows="$(csv_rows "$tmp/insecure/metrics.csv")"; [ "$rows" -ge 0 ] || rows=0
    effect="launch exited $irc after $rows of $updates updates"
    if [ "$irc" -eq 0 ] && [ "$rows" -eq "$updates" ]; then
      "$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/insecure/policy.pb" > "$tmp/idiff.out" 2>&1 &&
        fail "control: the insecure run was not disturbed (the attack proves nothing)"
      effect="weights differ: $(head -n 1 "$tmp/idiff.out")"
    fi
    ! grep -q "STOP\|stop" "$tmp/insecure/trainer.log" || effect="$effect; trainer: $(grep -i -m1 stop "$tmp/insecure/trainer.log")"
    probe_summary "$tmp/probe_insecure.out" | grep -q "matched 0 endpoints" &&
      fail "control: the probe matched nothing on an insecure run"
    echo "control: without security the same probe matched the run and disturbed it ($effect)"
  fi
  ;;
*) fail "usage: secure.sh train|operate|outsider|rogue|impersonate|rejoin fastdds|cyclonedds" ;;
esac
echo "PASS: secure $case $vendor"
