#!/usr/bin/env bash
# A full disk (docs/faults.md, "A full disk"), on a small tmpfs of its own
# (root; otherwise the test says why and exits 77 = skipped). The disk fills up
# while the run writes there:
#   train      the in-process trainer (`uavloc train`);
#   dds V      the DDS trainer, world and agents (deploy/launch, their logs on
#              the same disk), on vendor V;
#   eval V     a decentralized evaluation whose world writes eval.json there.
# THEN the writer stops with one line naming the file ("…/checkpoint.pb.tmp:
# write failed: No space left on device"), exit status 1: no process dies by a
# signal; no half-written file is left (no *.tmp, every metrics.csv row whole,
# the previous eval.json unchanged) and the previous checkpoint still loads.
# A checkpoint cut in half is refused by name.
source "$(dirname "$0")/common.sh"
case="${1:-}" vendor="${2:-fastdds}"
case "$case" in train | dds | eval) ;; *) fail "usage: disk_full.sh train | dds VENDOR | eval VENDOR" ;; esac
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "mounting a small tmpfs needs root (uid $(id -u))"
disk="$tmp/disk"
mkdir -p "$disk"
mount -t tmpfs -o size=48m uavloc-disk-full "$disk" 2>"$tmp/mount.err" ||
  skip "cannot mount a tmpfs on $disk: $(cat "$tmp/mount.err")"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; wait 2>/dev/null; umount -l "$disk" 2>/dev/null; }
trap cleanup EXIT
# Long enough to outlast the filling; a checkpoint every update (64 env steps).
run_cfg=(--config "$config" "${TINY[@]}" --set learner.total_env_steps=2000000
         --set logging.checkpoint_every_env_steps=64 --set logging.tensorboard=true)
fill() { dd if=/dev/zero of="$disk/filler" bs=64k > /dev/null 2>&1; echo "disk full: $(df -k --output=avail "$disk" | tail -n 1) kB free"; }
wait_for() {  # wait_for FILE SECONDS
  for _ in $(seq $(($2 * 10))); do [ -s "$1" ] && return 0; sleep 0.1; done
  fail "no $1 after $2 s"
}
wait_pid() {  # wait_pid PID SECONDS: sets rc to its exit status, or fails
  for _ in $(seq $(($2 * 10))); do kill -0 "$1" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$1" 2>/dev/null && fail "still running $2 s after the disk filled up"
  wait "$1"; rc=$?
}
enospc="(write|open|fsync|close) failed: No space left on device"
# THEN helpers: whole files only, and the last good checkpoint loads.
expect_intact() {  # expect_intact RUN_DIR
  local tmps
  tmps="$(find "$1" -name '*.tmp')"
  [ -z "$tmps" ] || fail "half-written files left: $tmps"
  awk -F, 'NR == 1 { n = NF } NF != n { print FILENAME ": row " NR " has " NF " of " n " fields"; bad = 1 } END { exit bad }' \
    "$1/metrics.csv" || fail "a metrics.csv row was cut"
  "$bin" eval --policy "$1/checkpoint.pb" --maps test --drones 2 --limit 1 > /dev/null 2> "$tmp/eval.err" ||
    { cat "$tmp/eval.err"; fail "the last checkpoint does not load"; }
  echo "intact: no *.tmp, $(($(wc -l < "$1/metrics.csv") - 1)) whole metrics rows, checkpoint.pb ($(stat -c %s "$1/checkpoint.pb") bytes) loads"
}

case "$case" in
train)
  # GIVEN in-process training into the small disk, WHEN it fills up
  "$bin" train "${run_cfg[@]}" --set topology.vendor=INPROC --set logging.run_dir="$disk" \
    --set logging.run_name=run > "$tmp/train.out" 2> "$tmp/train.err" &
  pids+=($!)
  wait_for "$disk/run/checkpoint.pb" 30
  fill
  wait_pid "${pids[0]}" 30
  # THEN one line naming the file, exit status 1
  cat "$tmp/train.err" | grep -v "^\[" | tail -n 3
  [ "$rc" -eq 1 ] || fail "uavloc train exited $rc (want 1; > 128 is a signal)"
  expect_in "$tmp/train.err" "^uavloc train: error: $disk/run/[^ ]+: $enospc\$" "one error line naming the file"
  [ "$(grep -c "error:" "$tmp/train.err")" -eq 1 ] || fail "more than one error line"
  expect_intact "$disk/run"
  # AND a checkpoint cut in half is refused by name when resuming
  mkdir -p "$tmp/half"
  head -c $(($(stat -c %s "$disk/run/checkpoint.pb") / 2)) "$disk/run/checkpoint.pb" > "$tmp/half/checkpoint.pb"
  "$bin" train "${run_cfg[@]}" --set topology.vendor=INPROC --resume "$tmp/half" > /dev/null 2> "$tmp/half.err" &&
    fail "a truncated checkpoint was accepted"
  expect_in "$tmp/half.err" "^uavloc train: error: $tmp/half/checkpoint.pb: not a valid .*truncated" "the truncated file named"
  grep "error:" "$tmp/half.err"
  ;;
dds)
  # GIVEN the DDS runtime (trainer, world, 2 agents) with its run dir and logs on the small disk
  "$launch" --uavloc "$bin" "${run_cfg[@]}" --vendor "$vendor" --run-dir "$disk/run" --grace 10 \
    > "$tmp/launch.out" 2>&1 &
  pids+=($!)
  wait_for "$disk/run/checkpoint.pb" 40
  # WHEN the disk fills up
  fill
  wait_pid "${pids[0]}" 40
  grep -E "^\[launch\] [a-z]" "$tmp/launch.out" | grep -v ": /" | tail -n 6
  # THEN the trainer stops with one line naming the file; nobody dies by a signal
  [ "$rc" -eq 1 ] || fail "deploy/launch exited $rc (want 1: the trainer failed)"
  expect_in "$tmp/launch.out" "^\[trainer\] uavloc trainer: error: $disk/run/[^ ]+: $enospc\$" \
    "the trainer's one error line naming the file"
  grep "^\[trainer\] uavloc trainer: error:" "$tmp/launch.out"
  expect_in "$tmp/launch.out" "^\[launch\] trainer exited with status 1$" "trainer exit status 1"
  if grep -E "^\[launch\] (world|agent)[0-9.]* exited with status" "$tmp/launch.out"; then
    fail "a world or agent failed on the full disk"
  fi
  for n in world0 agent0.0 agent0.1; do expect_in "$tmp/launch.out" "^\[launch\] $n finished$" "$n ended cleanly"; done
  expect_intact "$disk/run"
  ;;
eval)
  # GIVEN a policy and a good eval.json from a first evaluation on the small disk
  "$bin" train "${run_cfg[@]}" --set learner.total_env_steps=128 --set topology.vendor=INPROC \
    --set logging.run_dir="$tmp" --set logging.run_name=policy > "$tmp/train.out" 2>&1 || fail "training the policy"
  ev=(--uavloc "$bin" --config "$config" "${TINY[@]}" --vendor "$vendor" --checkpoint "$tmp/policy/policy.pb"
      --eval-suite test --limit 2 --run-dir "$disk/eval" --grace 10)
  "$launch" "${ev[@]}" > "$tmp/eval1.out" 2>&1 || { tail -n 20 "$tmp/eval1.out"; fail "first evaluation"; }
  cp "$disk/eval/eval.json" "$tmp/eval1.json"
  # WHEN the disk is full at the second evaluation's end
  fill
  "$launch" "${ev[@]}" > "$tmp/eval2.out" 2>&1; rc=$?
  grep -E "^\[launch\] [a-z]" "$tmp/eval2.out" | grep -v ": /" | tail -n 5
  # THEN the world stops with one line naming the file, and the previous report is intact
  [ "$rc" -eq 1 ] || fail "deploy/launch exited $rc (want 1: the world failed)"
  expect_in "$tmp/eval2.out" "^\[world0\] uavloc world: error: $disk/eval/eval.json.tmp: $enospc\$" \
    "the world's one error line naming the file"
  grep "^\[world0\] uavloc world: error:" "$tmp/eval2.out"
  expect_in "$tmp/eval2.out" "^\[launch\] world0 exited with status 1$" "world exit status 1"
  cmp -s "$disk/eval/eval.json" "$tmp/eval1.json" || fail "the previous eval.json changed"
  [ -z "$(find "$disk/eval" -name '*.tmp')" ] || fail "a half-written eval.json.tmp is left"
  echo "intact: eval.json unchanged ($(stat -c %s "$tmp/eval1.json") bytes), no *.tmp"
  ;;
esac
echo "PASS: disk_full $case ${2:-}"
