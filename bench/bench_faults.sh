#!/usr/bin/env bash
# Each fault once per vendor (tests/integration/restart.sh: trainer, world and
# two agents started by hand, one process killed with kill -9 after two
# updates and started again 3 s later), then a table of the recovery time the
# restarted side reports and what the fault cost.
#   bench/bench_faults.sh [BUILD_DIR] [DOMAIN] [--config F [--steps N]]
#     defaults: build, 220, the tiny test budget. With --config the shipped
#     config F runs for N env steps (default 300000) and the process is killed
#     20 s in, as a user would do by hand.
# "recovery" is the restarted process's own figure: world — start to the first
# tick its agents answered; trainer — start to the first round it closed;
# agent — start to its first action in the running world. The 3 s the process
# is down, and the member timeout its peers wait before declaring it gone, are
# not part of it.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="$here/build" domain=220 pos=0
while [ $# -gt 0 ]; do
  case "$1" in
    --config) export UAVLOC_RESTART_CONFIG="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; shift 2 ;;
    --steps) export UAVLOC_RESTART_STEPS="$2"; shift 2 ;;
    *) if [ $pos -eq 0 ]; then build="$(cd "$1" && pwd)"; else domain="$1"; fi; pos=$((pos + 1)); shift ;;
  esac
done
printf '| %-8s | %-10s | %-9s | %s |\n' fault vendor recovery "lost"
printf '| %-8s | %-10s | %-9s | %s |\n' --- --- --- ---
for vendor in fastdds cyclonedds; do
  for role in world trainer agent; do
    line=$(UAVLOC_BIN="$build/uavloc" UAVLOC_SOURCE_DIR="$here" UAVLOC_DOMAIN="$domain" \
             UAVLOC_TEST_TMP="/tmp/uavloc_bench_faults/$role.$vendor" \
             bash "$here/tests/integration/restart.sh" "$role" "$vendor" 2>&1 | grep "^fault:\|^FAIL")
    if [[ "$line" == FAIL* ]]; then
      printf '| %-8s | %-10s | %-9s | %s |\n' "$role" "$vendor" "failed" "$line"
      continue
    fi
    rec=$(sed -E 's/.*recovery=([^ ]* ms|\?).*/\1/' <<< "$line")
    lost=$(sed -E 's/.* lost=//' <<< "$line")
    printf '| %-8s | %-10s | %-9s | %s |\n' "$role" "$vendor" "$rec" "$lost"
  done
done
