#!/usr/bin/env bash
# What `uavloc serve` costs a run (docs/serve-api.md, docs/operating.md). Prints
# markdown: training env steps/s of 1 world x 2 agents + trainer on loopback
# (B = 32, T = 128, the default learner; median over updates after the first,
# then over REPEATS repeats), per vendor, without and with `uavloc serve`
# attached for the whole run and a client reading /api/events throughout
# (curl -sN); with / without is the median of the repeats' own ratios (each
# repeat runs the two back to back, so they share the machine's load), in
# brackets their range; serve's CPU (% of one core over the run) and the event
# bytes the client read. Repeats alternate the order (without first, then
# with first) so that a drift of the load within a repeat falls on both.
# Usage: bench/bench_serve.sh [BUILD_DIR] [UPDATES] [REPEATS]   (default build, 8, 6)
# About 9 minutes on 2 cores. Other work on the machine swamps a cost of a
# few per cent: run it when `uptime` shows the machine quiet (the load is
# printed at start and end) and read serve's CPU beside the ratio.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
source "$here/bench/bench_lib.sh"
bench_uavloc "${1:-}"
updates="${2:-8}"
repeats="${3:-6}"
command -v curl > /dev/null || { echo "no curl (the /api/events client)" >&2; exit 2; }
bench_default_learner bench_serve
steps=$((updates * T * B))
two=("${base[@]}" --set topology.drones_per_world=2 --set learner.total_env_steps=$steps)
serve_pid="" curl_pid=""
trap 'kill $curl_pid 2>/dev/null; [ -n "$serve_pid" ] && kill -INT $serve_pid 2>/dev/null; rm -rf "$tmp"' EXIT
echo "load before: $(uptime | sed 's/.*load/load/')"
echo "config: default learner (T=$T, L=32, 4 epochs x 4 minibatches, LSTM 256), B=$B, 2 drones, $updates updates, $repeats repeats"

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
# cpu_ticks PID: user + system CPU of a process so far, in clock ticks.
cpu_ticks() { awk '{ sub(/.*\) /, ""); print $12 + $13 }' "/proc/$1/stat"; }
hz="$(getconf CLK_TCK)"
# run VENDOR NAME 0|1: one training run into $tmp/runs/NAME, with serve and an
# events client when 1. Sets rate (median env steps/s), runcpu (CPU ms of
# the run's processes, all of deploy/launch's tree, per 1000 env steps) and,
# with serve, servecpu (serve's CPU ms per 1000 env steps), cpu (serve's % of
# one core over the run) and nbytes (what the client read).
run() {
  local v="$1" name="$2" serve="$3" port c0 t0 env_steps TIMEFORMAT='%3U %3S'
  if [ "$serve" = 1 ]; then
    port="$(free_port)"
    "$bin" serve "${two[@]}" --vendor "$v" --port "$port" > "$tmp/$name.serve" 2>&1 &
    serve_pid=$!
    for _ in $(seq 50); do grep -q "^uavloc serve: http" "$tmp/$name.serve" && break; sleep 0.1; done
    grep -q "^uavloc serve: http" "$tmp/$name.serve" || { cat "$tmp/$name.serve"; exit 1; }
    curl -sN -o "$tmp/$name.events" "http://127.0.0.1:$port/api/events" &
    curl_pid=$!
    c0="$(cpu_ticks "$serve_pid")" t0="$(date +%s.%N)"
  fi
  # bash's time: user + system CPU of launch and every process it waited for
  { time "$here/deploy/launch" --uavloc "$bin" "${two[@]}" --vendor "$v" --run-dir "$tmp/runs/$name" \
      > "$tmp/$name.out" 2>&1; } 2> "$tmp/$name.time" || { tail -20 "$tmp/$name.out"; exit 1; }
  rate="$(median_col "$tmp/runs/$name/metrics.csv" perf/steps_per_s)"
  env_steps="$(awk -F, 'NR > 1 { n = $1 } END { print n }' "$tmp/runs/$name/metrics.csv")"  # env_steps, last row
  runcpu="$(awk -v n="$env_steps" '{ printf "%.1f", 1e6 * ($1 + $2) / n }' "$tmp/$name.time")"
  if [ "$serve" = 1 ]; then
    local c1 t1
    c1="$(cpu_ticks "$serve_pid")" t1="$(date +%s.%N)"
    cpu="$(awk -v a="$c0" -v b="$c1" -v s="$t0" -v e="$t1" -v hz="$hz" 'BEGIN { printf "%.1f", 100 * (b - a) / hz / (e - s) }')"
    servecpu="$(awk -v a="$c0" -v b="$c1" -v hz="$hz" -v n="$env_steps" 'BEGIN { printf "%.1f", 1e6 * (b - a) / hz / n }')"
    kill "$curl_pid"; wait "$curl_pid" 2>/dev/null; curl_pid=""
    kill -INT "$serve_pid"; wait "$serve_pid" || { cat "$tmp/$name.serve"; exit 1; }; serve_pid=""
    nbytes="$(wc -c < "$tmp/$name.events")"
    [ "$nbytes" -gt 0 ] || { echo "the /api/events client of $name read nothing" >&2; exit 1; }
  fi
}
# column WORDS: the median of a list of numbers; span WORDS: "lo–hi".
column() { echo "$1" | tr ' ' '\n' | grep . | median; }
span() { echo "$1" | tr ' ' '\n' | grep . | sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 } END { print lo "–" hi }'; }

echo
echo "| vendor | env steps/s without serve | with serve + /api/events client | with / without (range) | run CPU ms / 1000 env steps without | with (run + serve) | with / without (range) | serve CPU (% of a core) | events read (KiB per run) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
declare -A without=() with=() pairs=() cwithout=() cwith=() cpairs=() cpus=() evbytes=()
last=() clast=()
for ((rep = 1; rep <= repeats; rep++)); do
  for v in fastdds cyclonedds; do
    order=(0 1)
    [ $((rep % 2)) = 0 ] && order=(1 0)
    for w in "${order[@]}"; do
      run "$v" "$v.$rep.$w" "$w"
      if [ "$w" = 1 ]; then
        total="$(awk -v a="$runcpu" -v b="$servecpu" 'BEGIN { printf "%.1f", a + b }')"
        with[$v]+="$rate " cwith[$v]+="$total " cpus[$v]+="$cpu " evbytes[$v]+="$nbytes "
        clast[1]="$total"
      else
        without[$v]+="$rate " cwithout[$v]+="$runcpu "
        clast[0]="$runcpu"
      fi
      last[$w]="$rate"
    done
    pairs[$v]+="$(awk -v a="${last[1]}" -v b="${last[0]}" 'BEGIN { printf "%.3f", a / b }') "
    cpairs[$v]+="$(awk -v a="${clast[1]}" -v b="${clast[0]}" 'BEGIN { printf "%.3f", a / b }') "
  done
done
for v in fastdds cyclonedds; do
  wo="$(column "${without[$v]}")" wi="$(column "${with[$v]}")"
  kib="$(column "${evbytes[$v]}")"
  echo "| $v | ${wo%.*} | ${wi%.*} | $(column "${pairs[$v]}") ($(span "${pairs[$v]}")) | $(column "${cwithout[$v]}") | $(column "${cwith[$v]}") | $(column "${cpairs[$v]}") ($(span "${cpairs[$v]}")) | $(column "${cpus[$v]}") | $((kib / 1024)) |"
done
echo
echo "per repeat, env steps/s without / with, then CPU ms per 1000 env steps without / with:"
for v in fastdds cyclonedds; do
  echo "  $v: ${without[$v]}/ ${with[$v]}"
  echo "  $v: ${cwithout[$v]}/ ${cwith[$v]}"
done
echo "load after: $(uptime | sed 's/.*load/load/')"
