#!/usr/bin/env bash
# Semantically wrong messages (unknown drone, future tick, wrong sizes, stray
# members; some also invalid on the wire) injected by another participant
# during a 1-drone run: every process drops, counts and logs them, and the
# weights still equal the in-process trainer's bit for bit. (The injector uses
# the runtime's vendor: cross-vendor discovery can take longer than the run.)
source "$(dirname "$0")/common.sh"
updates=150  # long enough (~5 s) for the injector to be matched and heard under ctest -j2,
            # also with the native build (30 updates took under a second and were flaky)
common=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=1
        --set learner.total_env_steps=$((updates * 64)))
"$bin" train "${common[@]}" --set logging.run_name=inproc > "$tmp/inproc.out" 2>&1 ||
  { cat "$tmp/inproc.out"; fail "uavloc train"; }
# GIVEN an injector publishing garbage on the domain
"$UAVLOC_INJECT" --vendor fastdds --domain "$domain" --envs 4 > "$tmp/inject.log" 2>&1 &
injector=$!
trap 'kill -TERM $injector 2>/dev/null' EXIT
sleep 1
# WHEN the runtime trains next to it
"$launch" --uavloc "$bin" "${common[@]}" --vendor fastdds --run-dir "$tmp/dds" \
  > "$tmp/launch.out" 2>&1
rc=$?
kill -TERM $injector 2>/dev/null
tail -n 20 "$tmp/launch.out"
[ "$rc" -eq 0 ] || fail "deploy/launch exited $rc"
# THEN everything was dropped and logged once per kind ...
expect_in "$tmp/dds/world0.log" "unknown drone 7" "world: action of an unknown drone"
expect_in "$tmp/dds/world0.log" "for tick [0-9]+ \(now" "world: action for a future tick"
expect_in "$tmp/dds/world0.log" "action with 7 entries" "world: action of the wrong size"
expect_in "$tmp/dds/agent0.0.log" "dropped an observation of" "agent: forged observation"
expect_in "$tmp/dds/agent0.0.log" "dropped PolicyWeights with 10 parameters" "agent: wrong weights"
expect_in "$tmp/dds/agent0.0.log" "MapDelta of unknown drone 9" "agent: delta of an unknown drone"
expect_in "$tmp/dds/trainer.log" "dropped a gradient of agent 5000 with 10 values" "trainer: wrong size"
expect_in "$tmp/launch.out" "dropped an invalid Gradient" "bus: NaN gradient"
# ... and training was not disturbed
"$UAVLOC_POLICY_DIFF" "$tmp/runs/inproc/policy.pb" "$tmp/dds/policy.pb" | tee "$tmp/diff.out"
grep -q "^identical" "$tmp/diff.out" || fail "weights differ from the in-process run"
echo "PASS: hostile messages dropped, training unchanged"
