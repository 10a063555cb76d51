#!/usr/bin/env bash
# Soak (docs/soak.md): two worlds x two drones + trainer on loopback
# under `deploy/launch --restart on-failure`, a kill -9 of a random process
# every ~KILL s, for at least MINUTES. Every SAMPLE s each process's RSS, open
# file descriptors and threads and the run directory's size go into a TSV —
# in all ("run_dir") and without the training record that grows by one row per
# update by design (metrics.csv, eval.csv, TensorBoard events: "run_dir_but_record").
# After the warm-up none may grow by more than 10 % (bench/soak_check.sh), and
# training must reach its budget with a final policy that loads.
#   soak.sh VENDOR [--minutes M] [--steps N] [--kill S] [--sample S] [--out TSV]
#           [--warmup S] [--settle S] [--limit PCT] [--by-role]   (passed to bench/soak_check.sh)
# By hand (defaults: 30 minutes, a kill every ~60 s, a sample every 10 s):
#   nice -n 10 tests/integration/soak.sh fastdds --minutes 30 --steps 1500000
# (--steps must last at least --minutes: the script fails if the budget is
# reached earlier, and says so). ctest runs a short form (integration.soak_*).
here="$(cd "$(dirname "$0")" && pwd)"
: "${UAVLOC_SOURCE_DIR:=$(cd "$here/../.." && pwd)}" "${UAVLOC_BIN:=$UAVLOC_SOURCE_DIR/build/uavloc}"
: "${UAVLOC_TEST_TMP:=/tmp/uavloc-soak-${1:-fastdds}}" "${UAVLOC_DOMAIN:=199}"
export UAVLOC_SOURCE_DIR UAVLOC_BIN UAVLOC_TEST_TMP UAVLOC_DOMAIN
source "$here/common.sh"
vendor="${1:-fastdds}"; shift
minutes=30 steps=1500000 kill_every=60 sample=10 out="$tmp/soak.tsv" check=()
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --kill) kill_every="$2"; shift 2 ;;
    --sample) sample="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --warmup | --settle | --limit) check+=("$1" "$2"); shift 2 ;;
    --by-role) check+=("$1"); shift ;;
    *) fail "unknown option '$1' (see the header of $0)" ;;
  esac
done
case "$vendor" in fastdds | cyclonedds) ;; *) fail "VENDOR is fastdds or cyclonedds, not '$vendor'" ;; esac
[[ "$minutes:$steps:$kill_every:$sample" =~ ^[0-9.]+:[0-9]+:[0-9]+:[0-9]+$ ]] ||
  fail "--minutes, --steps, --kill and --sample take numbers"
ours="uavloc (world|agent|trainer) --config .*topology.domain_id=$domain( |$)"
run="$tmp/soak" log="$tmp/launch.out"
# The chaos test's small but real learning setup (B = 8, T = 32, 2 worlds:
# 512 env steps per update), a checkpoint every 4 updates.
cfg=(--config "$config" --set topology.worlds=2 --set topology.drones_per_world=2
     --set topology.envs_per_world=8 --set learner.rollout_steps=32 --set learner.seq_len=16
     --set learner.epochs=2 --set learner.minibatches=2 --set learner.total_env_steps="$steps"
     --set eval.every_env_steps=0 --set logging.checkpoint_every_env_steps=2048
     --set logging.tensorboard=true
     --set topology.domain_id="$domain" --set topology.heartbeat_ms=200
     --set topology.member_timeout_ms=1500 --set topology.round_timeout_ms=5000 --set seed=5)
launcher=""
cleanup() { [ -n "$launcher" ] && kill -TERM "$launcher" 2>/dev/null; wait 2>/dev/null; }
trap cleanup EXIT

# name_of_args ARGS: trainer, worldW or agentW.D from a uavloc command line.
name_of_args() {
  local role w d
  role="$(sed -nE 's/.*uavloc (world|agent|trainer) .*/\1/p' <<< "$1")"
  w="$(sed -nE 's/.*--world-id ([0-9]+).*/\1/p' <<< "$1")"
  d="$(sed -nE 's/.*--drone ([0-9]+).*/\1/p' <<< "$1")"
  case "$role" in trainer) echo trainer ;; world) echo "world$w" ;; *) echo "agent$w.$d" ;; esac
}
# sample_all T: one TSV row per process (and one for the run directory).
sample_all() {
  local pid args age rss threads fds
  for pid in $(pgrep -f -- "$ours"); do
    args="$(tr '\0' ' ' < "/proc/$pid/cmdline" 2>/dev/null)" || continue
    read -r age rss threads < <(ps -o etimes=,rss=,nlwp= -p "$pid") || continue
    fds="$(ls "/proc/$pid/fd" 2>/dev/null | wc -l)"
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$(name_of_args "$args")" "$pid" "$age" "$rss" "$fds" "$threads"
  done
  local all record
  all="$(du -sb "$run" 2>/dev/null | cut -f1)"
  record="$(cat "$run"/metrics.csv "$run"/eval.csv "$run"/events.out.* 2>/dev/null | wc -c)"
  printf '%s\trun_dir\t-\t-\t%s\t-\t-\n' "$1" "$((${all:-0} / 1024))"
  printf '%s\trun_dir_but_record\t-\t-\t%s\t-\t-\n' "$1" "$(((${all:-0} - ${record:-0}) / 1024))"
}

# GIVEN the supervised runtime training
"$launch" --uavloc "$bin" "${cfg[@]}" --vendor "$vendor" --run-dir "$run" --grace 10 \
  --restart on-failure --restart-delay 1 --max-restarts 6 --restart-window 120 > "$log" 2>&1 &
launcher=$!
t0=$EPOCHSECONDS
printf 't_s\tprocess\tpid\tage_s\trss_kb\tfds\tthreads\n' > "$out"
echo "soak: $vendor, $steps env steps, at least $minutes min, a kill every ~$kill_every s, samples every $sample s into $out"
# WHEN a random process is killed every ~KILL s (RANDOM seeded: the same schedule each run)
RANDOM=11
# Whether metrics.csv has reached the budget (awk: a metrics.csv written
# before run_log.cc kept 10 digits says 2.2e+06).
budget_reached() {
  local done_steps
  done_steps="$(csv_last "$run/metrics.csv" env_steps 2>/dev/null)"
  awk -v r="${done_steps:-0}" -v s="$steps" 'BEGIN { exit !(r + 0 >= s + 0) }'
}
next_kill=$((t0 + kill_every)) next_sample=$t0 kills=0
while kill -0 "$launcher" 2>/dev/null; do
  now=$EPOCHSECONDS
  if [ "$now" -ge "$next_sample" ]; then sample_all $((now - t0)) >> "$out"; next_sample=$((next_sample + sample)); fi
  # Kills stop once the budget is reached: the trainer then stops the
  # runtime, and a process killed during that shutdown is not restarted
  # (launch reports it as failed). The chaos is for the training.
  if [ "$now" -ge "$next_kill" ] && ! budget_reached; then
    mapfile -t pids < <(pgrep -f -- "$ours")
    if [ "${#pids[@]}" -gt 0 ]; then
      victim="${pids[$((RANDOM % ${#pids[@]}))]}"
      args="$(tr '\0' ' ' < "/proc/$victim/cmdline" 2>/dev/null)"
      echo "soak: +$((now - t0)) s kill -9 $(name_of_args "$args") (pid $victim) at $(csv_last "$run/metrics.csv" env_steps) env steps"
      kill -KILL "$victim" 2>/dev/null && kills=$((kills + 1))
    fi
    next_kill=$((now + kill_every * 3 / 4 + RANDOM % (kill_every / 2 + 1)))
  fi
  sleep 1
done
wait "$launcher"; rc=$?; launcher=""
elapsed=$((EPOCHSECONDS - t0))
grep -E "^\[launch\]" "$log" | grep -Ev ": /" | tail -n 8
# THEN training reached its budget, no earlier than MINUTES, and the final policy loads
[ "$rc" -eq 0 ] || { tail -n 40 "$log"; fail "deploy/launch exited $rc"; }
reached="$(csv_last "$run/metrics.csv" env_steps)"
budget_reached || fail "budget not reached ($reached of $steps env steps)"
awk -v e="$elapsed" -v m="$minutes" 'BEGIN { exit !(e >= 60 * m) }' ||
  fail "the budget was reached after $elapsed s, before $minutes min: raise --steps"
[ -s "$run/policy.pb" ] || fail "no final policy"
"$bin" eval --policy "$run/policy.pb" --maps test --drones 2 --limit 1 > /dev/null 2>&1 ||
  fail "the final policy does not load"
[ "$kills" -ge 1 ] || fail "no process was killed"
[ "$(grep -c . "$out")" -gt 2 ] || fail "no samples in $out"
updates="$(csv_rows "$run/metrics.csv")"
record="$(cat "$run"/metrics.csv "$run"/eval.csv "$run"/events.out.* 2>/dev/null | wc -c)"
echo "soak: $kills kills, $elapsed s, $reached env steps, final policy loads; the training record" \
  "(metrics.csv, events) holds $record bytes for $updates updates ($((record / (updates > 0 ? updates : 1))) bytes per update)"
# ... and nothing grew after the warm-up
"$src/bench/soak_check.sh" "$out" "${check[@]}"
