#!/usr/bin/env bash
# Decentralized evaluation: a world and two agents run a checkpoint over DDS,
# no trainer; the report must equal `uavloc eval` on the same scenarios.
source "$(dirname "$0")/common.sh"
two=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2)
# GIVEN a checkpoint (one in-process update)
"$bin" train "${two[@]}" --set learner.total_env_steps=64 --set logging.run_name=ckpt \
  > "$tmp/train.out" 2>&1 || { cat "$tmp/train.out"; fail "uavloc train"; }
policy="$tmp/runs/ckpt/policy.pb"
# WHEN the launcher evaluates it on the first 8 test scenarios without a trainer
"$launch" --uavloc "$bin" "${two[@]}" --vendor "${1:-cyclonedds}" --checkpoint "$policy" \
  --eval-suite test --limit 8 --run-dir "$tmp/eval" > "$tmp/launch.out" 2>&1
rc=$?
tail -n 30 "$tmp/launch.out"
[ "$rc" -eq 0 ] || fail "deploy/launch exited $rc"
[ ! -e "$tmp/eval/trainer.log" ] || fail "a trainer was started"
expect_in "$tmp/launch.out" "success %" "the world prints the eval table"
# THEN its JSON equals the in-process evaluation's
"$bin" eval "${two[@]}" --policy "$policy" --maps test --limit 8 --json > "$tmp/inproc.json" ||
  fail "uavloc eval"
echo "dds:     $(cut -c1-160 "$tmp/eval/eval.json")"
echo "inproc:  $(cut -c1-160 "$tmp/inproc.json")"
cmp -s "$tmp/eval/eval.json" "$tmp/inproc.json" || fail "DDS evaluation differs from uavloc eval"
echo "PASS: decentralized evaluation equals uavloc eval"
