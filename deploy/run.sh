#!/usr/bin/env bash
# The main job: install + build, train a single-drone policy on a short budget
# (minutes), then print the evaluation table on the `test` suite — the freshly
# trained policy and the shipped pre-trained one next to the baselines, for
# 1 and 2 drones, beside the paper's published numbers.
#   UAVLOC_TRAIN_STEPS=N  training budget in env steps (default 300000; 0 = skip)
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
U=build/uavloc
steps="${UAVLOC_TRAIN_STEPS:-300000}"

policies=(frontier belief oracle)
if [ "$steps" != "0" ]; then
  echo "== training a single-drone policy for $steps env steps (deploy/configs/single.textproto)"
  $U train --config deploy/configs/single.textproto --set learner.total_env_steps="$steps" \
    --set eval.every_env_steps=0 --set logging.run_dir=runs --set logging.run_name=run_sh_single
  policies+=(runs/run_sh_single/policy.pb)
fi
[ -f deploy/models/single_drone.pb ] && policies+=(deploy/models/single_drone.pb)
[ -f deploy/models/two_drones.pb ] && policies+=(deploy/models/two_drones.pb)

for drones in 1 2; do
  echo
  echo "== test suite, $drones drone(s)"
  for p in "${policies[@]}"; do
    $U eval --policy "$p" --maps test --drones "$drones"
  done
done
cat <<'EOT'

Paper (its own maps, not ours): 1 drone 93 % success / 183.82 steps;
2 drones 86 % / 162.89 steps.
EOT
