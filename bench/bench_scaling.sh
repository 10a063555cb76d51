#!/usr/bin/env bash
# The scaling curve of training (issue 15, item 3): 1, 2, 4 and 8 agent
# processes (worlds x drones: 1x1, 1x2, 2x2, 2x4) plus the trainer, per vendor,
# next to `uavloc train` with the same worlds, drones and envs. Prints markdown:
# env steps/s (wall, all updates but the first: perf/steps_per_s medians) and
# agent steps per CPU second (env steps x drones — one policy step of one
# drone each — over the user+sys CPU of every process of the run, start-up
# included). On 2 cores the wall rate cannot grow past 2x; what shows whether
# adding agent processes scales is the cost per agent step staying flat.
# Usage: bench/bench_scaling.sh [BUILD_DIR] [UPDATES] [VENDORS]
#        (defaults: build, 4, "fastdds cyclonedds")
# B = 8 envs per world, T = 64, the default learner otherwise. Minutes on 2
# cores; the load it ran under is printed at start and end.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
source "$here/bench/bench_lib.sh"
bench_uavloc "${1:-}"
updates="${2:-4}"
vendors="${3:-fastdds cyclonedds}"
bench_default_learner bench_scaling
T=64 B=8
base+=(--set topology.envs_per_world=$B --set learner.rollout_steps=$T)

# cpu_run OUT CMD...: runs CMD (stdout+stderr to OUT); prints the user+sys CPU
# seconds of it and every child it waited for (GNU time's %U + %S).
cpu_run() {
  local out="$1"; shift
  /usr/bin/time -f "%U %S" -o "$out.time" "$@" > "$out" 2>&1 || { tail -n 20 "$out" >&2; return 1; }
  awk '{ printf "%.2f", $1 + $2 }' "$out.time"
}
per_cpu() { awk -v s="$1" -v c="$2" 'BEGIN { printf "%.0f", (c > 0 ? s / c : 0) }'; }

echo "load before: $(uptime | sed 's/.*load/load/')"
echo "config: default learner but T=$T, B=$B envs per world, $updates updates"
echo
head="| agents (worlds x drones) | in-process env steps/s | agent steps per CPU s |"
sep="| --- | --- | --- |"
for v in $vendors; do head+=" $v env steps/s | agent steps per CPU s |"; sep+=" --- | --- |"; done
echo "$head"; echo "$sep"
for wd in 1x1 1x2 2x2 2x4; do
  w="${wd%x*}" d="${wd#*x}" n=$((${wd%x*} * ${wd#*x}))
  steps=$((updates * T * B * w))  # an update is T ticks of every env of every world
  shape=(--set topology.worlds=$w --set topology.drones_per_world=$d --set learner.total_env_steps=$steps)
  cpu="$(cpu_run "$tmp/inproc$wd.out" "$bin" train "${base[@]}" "${shape[@]}" \
    --set logging.run_name="inproc$wd")" || exit 1
  r="$(median_col "$tmp/runs/inproc$wd/metrics.csv" perf/steps_per_s)"
  row="| $n ($wd) | ${r%.*} | $(per_cpu $((steps * d)) "$cpu") |"
  for v in $vendors; do
    cpu="$(cpu_run "$tmp/$v$wd.out" "$here/deploy/launch" --uavloc "$bin" "${base[@]}" "${shape[@]}" \
      --vendor "$v" --run-dir "$tmp/runs/$v$wd")" || exit 1
    r="$(median_col "$tmp/runs/$v$wd/metrics.csv" perf/steps_per_s)"
    row+=" ${r%.*} | $(per_cpu $((steps * d)) "$cpu") |"
  done
  echo "$row"
done
echo
echo "load after: $(uptime | sed 's/.*load/load/')"
