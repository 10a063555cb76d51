#!/usr/bin/env bash
# Training throughput between two hosts without and with 10 % random UDP
# datagram loss, per vendor, side by side (docs/multihost.md). Two network
# namespaces on one bridge (tests/integration/netns.sh, needs root and
# nftables): the trainer on host 1, world 0 + 2 agents on host 2,
# deploy/configs/two_drones.textproto. Loss = nftables drops PCT % of the UDP
# datagrams each host sends on its link (both directions). Fast DDS runs UDP
# only (deploy/dds/fastdds_profile.xml). For every repeat and vendor the no-loss
# and the loss run go back to back; the table shows medians over repeats of:
#   env steps/s     median perf/steps_per_s of the updates after the first
#   ratio           to the same vendor's no-loss figure
#   grad->weights   the agents' round trip "gradient written -> weights in" p50 / p99 (ms; the
#                   larger of the two agents)
#   re-sent         gradients the agents re-sent (after 2 s without new weights)
#                   and weights the trainer re-sent
#   datagrams       UDP datagrams both hosts sent to the other / nftables dropped
# Usage: bench/bench_loss.sh BUILD_DIR [STEPS] [REPEATS] [PCT]
#        (defaults: build, 100000 env steps, 3 repeats, 10 %)
# UAVLOC_BIN overrides BUILD_DIR/uavloc; VENDORS="fastdds" (or "cyclonedds")
# runs one vendor only; UAVLOC_FASTDDS_XML=F gives Fast DDS profile F instead of
# deploy/dds/fastdds_profile.xml (A/B of QoS settings). A run that has not finished after
# 10 minutes is stopped and shown as such.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
steps="${2:-100000}" repeats="${3:-3}" pct="${4:-10}"
bin="${UAVLOC_BIN:-$build/uavloc}"
[ -x "$bin" ] || { echo "no $bin (build first)" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "bench_loss: needs root (network namespaces)" >&2; exit 2; }
src="$here" domain="${UAVLOC_DOMAIN:-230}"
tmp="$(mktemp -d /tmp/uavloc_bench_loss.XXXXXX)"
fail() { echo "bench_loss: $*" >&2; exit 1; }
csv_rows() { [ -f "$1" ] && echo $(( $(wc -l < "$1") - 1 )) || echo 0; }
source "$here/tests/integration/netns.sh"
# A/B of Fast DDS profiles: UAVLOC_FASTDDS_XML=other.xml (default fastdds_profile.xml)
[ -n "${UAVLOC_FASTDDS_XML:-}" ] && export FASTRTPS_DEFAULT_PROFILES_FILE="$UAVLOC_FASTDDS_XML"
netns_up 2 || exit 1
trap 'nh_cleanup; rm -rf "$tmp"' EXIT
config="$here/deploy/configs/two_drones.textproto"
base=(--config "$config" --set learner.total_env_steps="$steps" --set eval.every_env_steps=0
      --set logging.checkpoint_every_env_steps=0 --set logging.quiet=true
      --set logging.run_dir="$tmp/runs" --set topology.domain_id="$domain")

source "$here/bench/bench_lib.sh"
# run TAG VENDOR LOSS: one training run; appends "tag rate p50 p99 gresent wresent dropped ok".
run() {
  local tag="$1" v="$2" loss="$3" p
  nh_loss 1 "$loss"; nh_loss 2 "$loss"
  nh_start 1 "$tag.trainer" "$bin" trainer "${base[@]}" --vendor "$v" --set logging.run_name="$tag"
  nh_start 2 "$tag.world0" "$bin" world "${base[@]}" --vendor "$v"
  nh_start 2 "$tag.agent0" "$bin" agent "${base[@]}" --vendor "$v" --drone 0
  nh_start 2 "$tag.agent1" "$bin" agent "${base[@]}" --vendor "$v" --drone 1
  local ok=1
  nh_wait "$tag.trainer" 600 || ok=0
  for p in world0 agent0 agent1; do nh_wait "$tag.$p" 20 || ok=0; done
  local d=$(( $(nh_counter host 1) + $(nh_counter host 2) ))
  local sent=$(( $(nh_counter host 1 sent) + $(nh_counter host 2 sent) ))
  for p in trainer world0 agent0 agent1; do kill -KILL "${NH_PID[$tag.$p]}" 2>/dev/null; done
  local m="$tmp/runs/$tag/metrics.csv" rate="-"
  [ "$(csv_rows "$m")" -ge 2 ] && rate="$(median_col "$m" perf/steps_per_s)"
  local lat; lat="$(grep -h -E -o 'weights in\) p50 [0-9.]+ ms p99 [0-9.]+ ms' \
      "$tmp/$tag".agent*.log | awk '{ if ($4 > a) a = $4; if ($7 > b) b = $7 } END { print (NR ? a " " b : "- -") }')"
  local gres; gres="$(cat "$tmp/$tag".agent*.log | grep -o 'gradients re-sent [0-9]*' | awk '{ s += $3 } END { print s + 0 }')"
  local wres; wres="$(grep -o 'weights re-sent [0-9]*' "$tmp/$tag.trainer.log" | awk '{ print $3 }')"
  echo "$tag $rate $lat $gres ${wres:--} $d $ok $sent" >> "$tmp/results"
  echo "  $tag: $rate env steps/s, grad->weights p50/p99 $lat ms, re-sent $gres/${wres:--}, datagrams sent $sent, dropped $d$([ $ok = 1 ] || echo ", STOPPED after 10 min")" >&2
}

echo "load before: $(uptime | sed 's/.*load/load/')"
echo "$steps env steps of $(basename "$config") per run, trainer on host 1, world + 2 agents on host 2, $repeats repeat(s), loss $pct %"
for ((r = 1; r <= repeats; r++)); do
  for v in ${VENDORS:-fastdds cyclonedds}; do
    run "$v.0.$r" "$v" 0
    run "$v.$pct.$r" "$v" "$pct"
  done
done
echo "load after: $(uptime | sed 's/.*load/load/')"
echo
echo "| vendor | datagram loss | env steps/s | ratio to no loss | gradient → weights p50 (ms) | p99 (ms) | gradients re-sent | weights re-sent | datagrams sent | dropped |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for v in ${VENDORS:-fastdds cyclonedds}; do
  base_rate="$(awk -v t="^$v[.]0[.]" '$1 ~ t { print $2 }' "$tmp/results" | median)"
  for l in 0 "$pct"; do
    sel() { awk -v t="^$v[.]$l[.]" -v k="$1" '$1 ~ t { print $k }' "$tmp/results" | median; }
    rate="$(sel 2)"
    ratio="$(awk -v a="$rate" -v b="$base_rate" 'BEGIN { if (b + 0 > 0 && a != "-") printf "%.0f %%", 100 * a / b; else print "-" }')"
    stopped="$(awk -v t="^$v[.]$l[.]" '$1 ~ t && $8 == 0 { n++ } END { print n + 0 }' "$tmp/results")"
    note=""; [ "$stopped" -gt 0 ] && note=" ($stopped run(s) stopped after 10 min)"
    rate="$(awk -v a="$rate" 'BEGIN { if (a == "-") print a; else printf "%.0f", a }')"
    printf '| %s | %s %% | %s%s | %s | %s | %s | %s | %s | %s | %s |\n' "$v" "$l" "$rate" "$note" "$ratio" \
      "$(sel 3)" "$(sel 4)" "$(sel 5)" "$(sel 6)" "$(sel 9)" "$(sel 7)"
  done
done
