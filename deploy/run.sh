#!/usr/bin/env bash
# The main job: install + build, then
#  1. the best shipped swarm through the DDS runtime at 2 and at 8 drones: one
#     world process and one agent process per drone (loopback, no trainer) run
#     the model deploy/models/index.tsv recommends with its config on the 100
#     `test` scenarios; each agent decides from its own sensor readings and its
#     own map replica, replicas merge MapDeltas peer to peer;
#  2. one drone trained in-process on a short budget (minutes), evaluated;
#  3. the README's results table (uavloc compare): the best learned policy per
#     swarm size against `belief`, `bayes`, `frontier` and the oracle on `test`
#     and `test-large`, the DDS rows checked byte for byte against in-process,
#     with the `rollout` lookahead on a few scenarios per size (it costs 30 ms
#     to seconds a decision: about 45 min on 2 cores; UAVLOC_ROLLOUT=0 leaves it
#     out), then the paper's published numbers.
#   UAVLOC_TRAIN_STEPS=N   training budget in env steps (default 1000000, ~2 min; 0 = skip)
#   UAVLOC_VENDOR=V        fastdds (default) or cyclonedds for step 1
#   UAVLOC_ROLLOUT=0       step 3 without the rollout columns
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
U=build/uavloc
steps="${UAVLOC_TRAIN_STEPS:-1000000}"
vendor="${UAVLOC_VENDOR:-fastdds}"

dds=()
for drones in 2 8; do
  # The index row of task `paper` at this size: config and model.
  read -r config model < <(awk -F'\t' -v n="$drones" '$1 == "paper" && $2 == n {print $3, $4}' \
                             deploy/models/index.tsv)
  run="runs/run_sh_dds_${drones}"
  echo
  echo "== DDS runtime ($vendor, loopback): world + $drones agent processes running $model on test"
  rm -rf "$run"; mkdir -p runs
  deploy/launch --config "$config" --vendor "$vendor" --set topology.drones_per_world="$drones" \
    --checkpoint "$model" --eval-suite test --run-dir "$run" > "$run.log" 2>&1 ||
    { tail -n 30 "$run.log"; echo "run.sh: deploy/launch failed (log: $run.log)"; exit 1; }
  sed -n '/^\[world0\] policy /,/^\[world0\] $/p' "$run.log" | grep '^\[world0\] .' |
    sed 's/^\[world0\] //'
  echo "(all process logs: $run/)"
  dds+=(--dds "$drones=$run/eval.json")
done

if [ "$steps" != "0" ]; then
  echo
  echo "== training one drone for $steps env steps (deploy/configs/single.textproto)"
  $U train --config deploy/configs/single.textproto --set learner.total_env_steps="$steps" \
    --set eval.every_env_steps=0 --set logging.run_dir=runs --set logging.run_name=run_sh_single
  $U eval --policy runs/run_sh_single/policy.pb belief --maps test --drones 1 | sed '/^$/,$d'
fi

echo
echo "== the best shipped model per swarm size against the searchers (uavloc compare)"
# The README's rollout columns: K scenarios per swarm size (--rollout N=K).
rollout_test=(--rollout 1=100 2=30 4=8 8=2) rollout_large=(--rollout 1=3 2=1 4=1 8=1)
[ "${UAVLOC_ROLLOUT:-1}" = 0 ] && rollout_test=() rollout_large=()
$U compare --maps test --drones 1 2 4 8 "${dds[@]}" "${rollout_test[@]}"
$U compare --maps test-large --drones 1 2 4 8 "${rollout_large[@]}"
cat <<'EOT'

Paper (its own maps, not ours): 1 drone 93 % success / 183.82 steps;
2 drones 86 % / 162.89 steps.
EOT
