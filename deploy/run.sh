#!/usr/bin/env bash
# The main job: install + build, then
#  1. the 2-drone swarm through the DDS runtime: one world process and one agent
#     process per drone (loopback, no trainer) run deploy/models/two_drones.pb
#     on the 100 `test` scenarios; each agent decides from its own sensor
#     readings and its own map replica, replicas merge MapDeltas peer to peer;
#  2. a single-drone policy trained in-process on a short budget (minutes);
#  3. the table on `test` for 1 and 2 drones: the trained and shipped policies
#     next to the baselines, then the paper's published numbers.
#   UAVLOC_TRAIN_STEPS=N   training budget in env steps (default 1000000, ~2 min; 0 = skip)
#   UAVLOC_VENDOR=V        fastdds (default) or cyclonedds for step 1
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
U=build/uavloc
steps="${UAVLOC_TRAIN_STEPS:-1000000}"
vendor="${UAVLOC_VENDOR:-fastdds}"
swarm_model=deploy/models/two_drones.pb

for drones in 2 1; do
  echo
  echo "== DDS runtime ($vendor, loopback): world + $drones agent process(es) running $swarm_model on test"
  deploy/launch --config deploy/configs/two_drones.textproto --vendor "$vendor" \
    --set topology.drones_per_world="$drones" --checkpoint "$swarm_model" --eval-suite test \
    --run-dir "runs/run_sh_dds_${drones}" 2>/dev/null |
    sed -n '/^\[world0\] policy /,/^\[world0\] $/p' | grep '^\[world0\] .' | sed 's/^\[world0\] //'
  echo "(all process logs: runs/run_sh_dds_${drones}/)"
done

policies=(frontier belief oracle)
if [ "$steps" != "0" ]; then
  echo
  echo "== training a single-drone policy for $steps env steps (deploy/configs/single.textproto)"
  $U train --config deploy/configs/single.textproto --set learner.total_env_steps="$steps" \
    --set eval.every_env_steps=0 --set logging.run_dir=runs --set logging.run_name=run_sh_single
  policies+=(runs/run_sh_single/policy.pb)
fi
for m in deploy/models/single_drone.pb deploy/models/two_drones.pb \
         deploy/models/single_drone_coverage.pb deploy/models/two_drones_coverage.pb \
         deploy/models/single_drone_design_obs.pb deploy/models/two_drones_design_obs.pb \
         deploy/models/drones_4.pb; do
  [ -f "$m" ] && policies+=("$m")
done

for drones in 1 2; do
  echo
  echo "== in-process evaluation, test suite, $drones drone(s)"
  $U eval --policy "${policies[@]}" --maps test --drones "$drones" | sed '/^$/,$d'
done
cat <<'EOT'

Paper (its own maps, not ours): 1 drone 93 % success / 183.82 steps;
2 drones 86 % / 162.89 steps.
EOT
