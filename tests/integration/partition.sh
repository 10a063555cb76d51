#!/usr/bin/env bash
# Network partitions between hosts (network namespaces, netns.sh); nothing is
# restarted. $1:
#   heal     trainer on host 1, world 0 + 2 agents on host 2; host 2 is unplugged
#            for 10 s mid-training (member and round timeouts longer than that):
#            the run stalls, resumes by itself when the link returns, keeps both
#            agents in every round and completes. Fast DDS, then Cyclone DDS.
#   rejoin   trainer on host 1, world 0 + 2 agents on host 2, world 1 + 2 agents
#            on host 3; host 3 is unplugged for 6 s, longer than
#            topology.member_timeout_ms (1.5 s): the trainer's rounds go on with
#            host 2's agents only, and host 3's agents rejoin the rounds after the
#            link returns; training completes. Fast DDS, then Cyclone DDS.
source "$(dirname "$0")/common.sh"
source "$(dirname "$0")/netns.sh"
mode="${1:-}"
case "$mode" in
  heal) netns_up 2 ;;
  rejoin) netns_up 3 ;;
  *) fail "usage: partition.sh heal|rejoin" ;;
esac

# Column NAME of every metrics row, one per line.
csv_col() { awk -F, -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next } { print $k }' "$1"; }
# wait_rows FILE N SECONDS: until the RunLog has N rows.
wait_rows() {
  for _ in $(seq $(($3 * 10))); do [ "$(csv_rows "$1")" -ge "$2" ] && return 0; sleep 0.1; done
  tail -n 5 "$tmp"/*.log; fail "no $2 metrics rows within $3 s"
}
# finish TAG NAMES...: the trainer ends within 60 s, the others 15 s after it, all with 0.
finish() {
  local tag="$1" p; shift
  nh_wait "$tag.trainer" 60 || { tail -n 5 "$tmp/$tag".*.log; fail "$tag: trainer still running"; }
  [ "$nh_rc" -eq 0 ] || { tail -n 20 "$tmp/$tag.trainer.log"; fail "$tag: trainer exited $nh_rc"; }
  for p in "$@"; do
    nh_wait "$tag.$p" 15 || fail "$tag: $p still running 15 s after the trainer"
    [ "$nh_rc" -eq 0 ] || { tail -n 20 "$tmp/$tag.$p.log"; fail "$tag: $p exited $nh_rc"; }
  done
}

heal() {
  local v="$1" tag="heal_$1" updates=8
  local c=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2 --vendor "$v"
           --set learner.total_env_steps=$((updates * 64))
           --set topology.member_timeout_ms=20000 --set topology.round_timeout_ms=30000)
  local m="$tmp/runs/$tag/metrics.csv"
  nh_start 1 "$tag.trainer" "$bin" trainer "${c[@]}" --set logging.run_name="$tag"
  nh_start 2 "$tag.world0" "$bin" world "${c[@]}"
  nh_start 2 "$tag.agent0.0" "$bin" agent "${c[@]}" --drone 0
  nh_start 2 "$tag.agent0.1" "$bin" agent "${c[@]}" --drone 1
  # GIVEN a run that has finished two updates WHEN host 2 is unplugged for 10 s
  wait_rows "$m" 2 30
  nh_link 2 down
  local before; before="$(csv_rows "$m")"
  sleep 10
  nh_link 2 up
  echo "$tag: host 2 unplugged for 10 s after update $before"
  # THEN training completes, every round with both agents, one update took the 10 s
  finish "$tag" world0 agent0.0 agent0.1
  [ "$before" -lt "$updates" ] || fail "$tag: the run ended before the partition"
  [ "$(csv_rows "$m")" -eq "$updates" ] || fail "$tag: expected $updates updates"
  csv_col "$m" runtime/agents_per_round | grep -qv '^2$' && fail "$tag: a round without both agents"
  csv_col "$m" perf/update_s | awk '$1 >= 9 { s = 1 } END { exit !s }' ||
    fail "$tag: no update took the 10 s partition (was it partitioned?)"
  expect_in "$tmp/$tag.trainer.log" "trained $((updates * 64)) env steps" "$tag: trainer completes"
  echo "$tag: update seconds $(csv_col "$m" perf/update_s | tr '\n' ' ')"
}

rejoin() {
  local v="$1" tag="rejoin_$1" total=$((100 * 128))
  local c=(--config "$config" "${TINY[@]}" --set topology.worlds=2 --set topology.drones_per_world=2
           --vendor "$v" --set learner.total_env_steps=$total)
  local m="$tmp/runs/$tag/metrics.csv"
  nh_start 1 "$tag.trainer" "$bin" trainer "${c[@]}" --set logging.run_name="$tag"
  nh_start 2 "$tag.world0" "$bin" world "${c[@]}" --world-id 0
  nh_start 2 "$tag.agent0.0" "$bin" agent "${c[@]}" --world-id 0 --drone 0
  nh_start 2 "$tag.agent0.1" "$bin" agent "${c[@]}" --world-id 0 --drone 1
  nh_start 3 "$tag.world1" "$bin" world "${c[@]}" --world-id 1
  nh_start 3 "$tag.agent1.0" "$bin" agent "${c[@]}" --world-id 1 --drone 0
  nh_start 3 "$tag.agent1.1" "$bin" agent "${c[@]}" --world-id 1 --drone 1
  # GIVEN a run with all 4 agents in its rounds (the first rounds may start
  # before every agent has joined) WHEN host 3 is unplugged for 6 s
  wait_rows "$m" 2 30
  for _ in $(seq 300); do [ "$(csv_last "$m" runtime/agents_per_round)" = 4 ] && break; sleep 0.1; done
  [ "$(csv_last "$m" runtime/agents_per_round)" = 4 ] || fail "$tag: no update with all 4 agents"
  nh_link 3 down
  local before; before="$(csv_rows "$m")"
  sleep 6
  local during; during="$(csv_rows "$m")"
  nh_link 3 up
  echo "$tag: host 3 unplugged for 6 s after update $before; $((during - before)) updates meanwhile"
  # THEN rounds go on with host 2's agents, host 3's come back, training completes
  finish "$tag" world0 agent0.0 agent0.1 world1 agent1.0 agent1.1
  local apr; apr="$(csv_col "$m" runtime/agents_per_round | tr '\n' ' ')"
  echo "$tag: agents per round, by update: $apr"
  [ "$during" -gt "$before" ] || fail "$tag: no update while host 3 was away"
  csv_col "$m" runtime/agents_per_round | sed -n "$((before + 1)),${during}p" | grep -q '^2$' ||
    fail "$tag: no update with host 2's agents only during the partition"
  [ "$(csv_last "$m" runtime/agents_per_round)" = 4 ] || fail "$tag: host 3's agents did not rejoin"
  expect_in "$tmp/$tag.trainer.log" "trained [0-9]+ env steps" "$tag: trainer completes"
  [ "$(csv_last "$m" env_steps)" -ge "$total" ] || fail "$tag: env_steps below the budget"
  expect_in "$tmp/$tag.agent1.0.log" "the trainer's heartbeats stopped" "$tag: agent 1.0 saw the partition"
}

"$mode" fastdds
"$mode" cyclonedds
echo "PASS: partition $mode"
