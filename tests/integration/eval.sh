#!/usr/bin/env bash
# Decentralized evaluation: a world and two agents run a checkpoint over DDS,
# no trainer; the report must equal `uavloc eval` on the same scenarios.
#   eval.sh VENDOR [shared|joint|both|targets|links]   (shared: env.share_readings and
#   env.mask_drone_cells on; joint: also env.input_searcher_joint, mask_peer_moves
#   and mask_seal_corridors, as deploy/configs/swarm_joint_8.textproto; both:
#   swarm_both.pb, its 45 inputs the solo and the joint plan side by side; links:
#   four drones, env.links with a 10-cell range, relaying; plan: shared with
#   env.floor_plan, the walls sent by the world)
source "$(dirname "$0")/common.sh"
# A generous member timeout: under a loaded ctest -j2 a slow agent must not be
# taken for a dead one (its drone would crash and the report would differ).
two=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2
     --set topology.member_timeout_ms=6000)
shared=(--set env.share_readings=true --set env.mask_drone_cells=true --set env.coverage_inputs=true
        --set env.belief_inputs=true)
[ "${2:-}" = shared ] && two+=("${shared[@]}")
masks=(--set env.mask_peer_moves=true --set env.mask_seal_corridors=true)
[ "${2:-}" = joint ] && two+=("${shared[@]}" "${masks[@]}" --set env.input_searcher_joint=true)
[ "${2:-}" = both ] && two+=("${shared[@]}" --set env.mask_peer_moves=true --set env.joint_belief_inputs=true)
suite=test
# env.links (issue 28): four drones that hear each other within 10 cells only,
# relaying; each agent merges a delta only when the world's reading says its
# link was up, as in process.
links=(--set topology.drones_per_world=4 "${shared[@]}" --set env.links.enabled=true
       --set env.links.range_cells=10)
[ "${2:-}" = links ] && two+=("${links[@]}")
# A floor plan (issue 27): every replica starts each episode with the walls the
# world sends (Observation.plan), as in process.
[ "${2:-}" = plan ] && two+=("${shared[@]}" --set env.floor_plan=true)
# Beyond the paper: two targets that walk, on their suite (the world alone knows them).
[ "${2:-}" = targets ] && two+=(--set env.targets=2 --set env.target_speed=0.25) && suite=test-multi
# GIVEN a checkpoint: the shipped two-drone policy (real, long episodes), or
# one in-process update if the tree has none
policy="$src/deploy/models/two_drones.pb"
[ "${2:-}" = both ] && policy="$src/deploy/models/swarm_both.pb"
if [ ! -f "$policy" ]; then
  "$bin" train "${two[@]}" --set learner.total_env_steps=64 --set logging.run_name=ckpt \
    > "$tmp/train.out" 2>&1 || { cat "$tmp/train.out"; fail "uavloc train"; }
  policy="$tmp/runs/ckpt/policy.pb"
fi
limit=20
# WHEN the launcher evaluates it on the first test scenarios without a trainer
"$launch" --uavloc "$bin" "${two[@]}" --vendor "${1:-cyclonedds}" --checkpoint "$policy" \
  --eval-suite $suite --limit $limit --run-dir "$tmp/eval" > "$tmp/launch.out" 2>&1
rc=$?
tail -n 30 "$tmp/launch.out"
[ "$rc" -eq 0 ] || fail "deploy/launch exited $rc"
[ ! -e "$tmp/eval/trainer.log" ] || fail "a trainer was started"
expect_in "$tmp/launch.out" "success %" "the world prints the eval table"
# THEN its JSON equals the in-process evaluation's (--force-config: the
# options above make two_drones.pb another drone than trained, on purpose)
"$bin" eval "${two[@]}" --force-config --policy "$policy" --maps $suite --limit $limit --json > "$tmp/inproc.json" ||
  fail "uavloc eval"
echo "dds:     $(cut -c1-160 "$tmp/eval/eval.json")"
echo "inproc:  $(cut -c1-160 "$tmp/inproc.json")"
cmp -s "$tmp/eval/eval.json" "$tmp/inproc.json" || fail "DDS evaluation differs from uavloc eval"
if [ "${2:-}" = shared ]; then  # the options took effect: the episodes differ without them
  "$bin" eval --config "$config" "${TINY[@]}" --set topology.drones_per_world=2 --policy "$policy" \
    --maps test --limit $limit --json > "$tmp/plain.json" || fail "uavloc eval without the options"
  ! cmp -s "$tmp/plain.json" "$tmp/inproc.json" || fail "share_readings / mask_drone_cells changed nothing"
fi
if [ "${2:-}" = joint ]; then  # the joint plans took effect: the episodes differ without them
  "$bin" eval --config "$config" "${TINY[@]}" --set topology.drones_per_world=2 "${shared[@]}" \
    "${masks[@]}" --force-config --policy "$policy" --maps test --limit $limit --json > "$tmp/solo.json" ||
    fail "uavloc eval, solo plans"
  ! cmp -s "$tmp/solo.json" "$tmp/inproc.json" || fail "input_searcher_joint changed nothing"
fi
if [ "${2:-}" = links ]; then  # the links took effect: the episodes differ with every link up
  "$bin" eval "${two[@]}" --set env.links.enabled=false --force-config --policy "$policy" \
    --maps test --limit $limit --json > "$tmp/full.json" || fail "uavloc eval, full links"
  ! cmp -s "$tmp/full.json" "$tmp/inproc.json" || fail "env.links changed nothing"
  "$bin" eval "${two[@]}" --set env.links.relay=false --force-config --policy "$policy" \
    --maps test --limit $limit --json > "$tmp/direct.json" || fail "uavloc eval, no relaying"
  ! cmp -s "$tmp/direct.json" "$tmp/inproc.json" || fail "env.links.relay changed nothing"
fi
if [ "${2:-}" = plan ]; then  # the plan took effect: the episodes differ without it
  "$bin" eval "${two[@]}" --set env.floor_plan=false --force-config --policy "$policy" \
    --maps test --limit $limit --json > "$tmp/no_plan.json" || fail "uavloc eval without the plan"
  ! cmp -s "$tmp/no_plan.json" "$tmp/inproc.json" || fail "env.floor_plan changed nothing"
fi
if [ "${2:-}" = targets ]; then
  expect_in "$tmp/inproc.json" '"targets":2' "the report counts two targets"
fi
echo "PASS: decentralized evaluation equals uavloc eval"
