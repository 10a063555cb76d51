#!/usr/bin/env bash
# Throughput and latency of the DDS runtime against the in-process trainer
# (tests/integration cover correctness; this measures). Prints markdown:
#   1. training env steps/s, 1 world x {1, 2} agents + trainer, per vendor, vs
#      `uavloc train` with the same config (median over updates after the first,
#      then over REPEATS interleaved repeats; in brackets the range of the
#      repeats' own ratios), and the agents' round trip per
#      update round (gradient written -> weights in, p50; "-" with one drone,
#      whose agent takes the optimiser step itself and waits for none);
#   2. step round trip world -> agent -> world (p50 / p99, update ticks excluded)
#      for B = 1 and B = 64, per vendor;
#   3. peak RSS (VmHWM) of every process.
# Usage: bench/bench_runtime.sh [BUILD_DIR] [UPDATES] [REPEATS]   (default build, 6, 3)
# Takes a few minutes on 2 cores; run it when `uptime` shows the machine quiet
# and report the load it ran under (printed at start and end).
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
source "$here/bench/bench_lib.sh"
bench_uavloc "${1:-}"
updates="${2:-6}"
repeats="${3:-3}"
bench_default_learner bench_runtime
echo "load before: $(uptime | sed 's/.*load/load/')"
echo "config: default learner (T=$T, L=32, 4 epochs x 4 minibatches, LSTM 256), B=$B, $updates updates, $repeats repeats"
echo
echo "| drones | in-process steps/s | fastdds steps/s | (% of in-process) | update round trip p50 (ms) | cyclonedds steps/s | (%) | update round trip p50 (ms) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
declare -A rss
for n in 1 2; do
  steps=$((updates * T * B))
  declare -A rates=() trips=() pairs=()
  # Repeats interleave the three runtimes, so a change of load on the machine
  # falls on all of them alike; each figure is the median over the repeats of
  # a run's median update.
  for ((rep = 1; rep <= repeats; rep++)); do
    "$bin" train "${base[@]}" --set topology.drones_per_world=$n --set learner.total_env_steps=$steps \
      --set logging.run_name="inproc$n.$rep" > "$tmp/inproc$n.out" 2>&1 || { cat "$tmp/inproc$n.out"; exit 1; }
    rates[inproc]+="$(median_col "$tmp/runs/inproc$n.$rep/metrics.csv" perf/steps_per_s) "
    for v in fastdds cyclonedds; do
      "$here/deploy/launch" --uavloc "$bin" "${base[@]}" --set topology.drones_per_world=$n \
        --set learner.total_env_steps=$steps --vendor $v --run-dir "$tmp/runs/$v$n.$rep" \
        > "$tmp/$v$n.out" 2>&1 || { tail -20 "$tmp/$v$n.out"; exit 1; }
      rate="$(median_col "$tmp/runs/$v$n.$rep/metrics.csv" perf/steps_per_s)"
      rates[$v]+="$rate "
      # This repeat's ratio to the in-process run just before it: the scatter
      # of the pairs, printed beside the ratio of the medians.
      pairs[$v]+="$(awk -v a="$rate" -v b="$(echo "${rates[inproc]}" | awk '{ print $NF }')" \
                     'BEGIN { printf "%.0f", 100 * a / b }') "
      trips[$v]+="$(grep -h -o 'weights in) p50 [0-9.]* ms' "$tmp/runs/$v$n.$rep"/agent*.log | awk '{ print $4 }' | median) "
      for f in "$tmp/runs/$v$n.$rep"/*.log; do
        p="$(basename "$f" .log)"
        rss["$v $n drones: $p"]="$(grep -o 'VmHWM) [0-9]*' "$f" | awk '{ print $2 }')"
      done
    done
  done
  ip="$(echo "${rates[inproc]}" | tr ' ' '\n' | grep . | median)"
  row="| $n | ${ip%.*} "
  for v in fastdds cyclonedds; do
    r="$(echo "${rates[$v]}" | tr ' ' '\n' | grep . | median)"
    trip="$(echo "${trips[$v]}" | tr ' ' '\n' | grep . | median)"
    span="$(echo "${pairs[$v]}" | tr ' ' '\n' | grep . | sort -n | awk 'NR == 1 { lo = $1 } { hi = $1 } END { print lo "–" hi }')"
    row+="| ${r%.*} | $(awk -v a="$r" -v b="$ip" 'BEGIN { printf "%.0f %%", 100 * a / b }') ($span) | $trip "
  done
  echo "$row|"
done

echo
echo "| vendor | B | step round trip p50 (ms) | p99 (ms) | ticks |"
echo "| --- | --- | --- | --- | --- |"
for v in fastdds cyclonedds; do
  for b in 1 64; do
    # 1 drone, 1 update of T = 256 steps: 255 plain step ticks, then the update.
    "$here/deploy/launch" --uavloc "$bin" "${base[@]}" --set topology.drones_per_world=1 \
      --set topology.envs_per_world=$b --set learner.rollout_steps=256 \
      --set learner.total_env_steps=$((256 * b)) --vendor $v --run-dir "$tmp/runs/rtt$v$b" \
      > "$tmp/rtt$v$b.out" 2>&1 || { tail -20 "$tmp/rtt$v$b.out"; exit 1; }
    line="$(grep -o 'step round trip p50 [0-9.]* ms p99 [0-9.]* ms over [0-9]* ticks' "$tmp/runs/rtt$v$b/world0.log")"
    echo "| $v | $b | $(echo "$line" | awk '{ print $5 " | " $8 " | " $11 }') |"
  done
done

echo
echo "| run | process | peak RSS (kB) |"
echo "| --- | --- | --- |"
for k in $(printf '%s\n' "${!rss[@]}" | sort | tr ' ' '~'); do
  key="${k//\~/ }"
  echo "| ${key%%:*} | ${key#*: } | ${rss[$key]} |"
done
echo
echo "load after: $(uptime | sed 's/.*load/load/')"
