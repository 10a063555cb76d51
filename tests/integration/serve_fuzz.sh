#!/usr/bin/env bash
# `uavloc serve --control` under hostile HTTP (docs/serve-api.md): $1 = vendor.
# GIVEN decentralized evaluations running back to back (deploy/launch
# --checkpoint two_drones.pb --eval-suite test --limit 20, as eval.sh) and
# `uavloc serve --control` attached, WHEN http_fuzz.py sends 3000 seeded
# hostile requests (random bytes, truncated and mutated requests, headers and
# request lines over 8 KiB, bodies over 1 KiB, missing / wrong tokens with
# every command, bad JSON, unknown commands, paths and methods, more than 8
# event streams, slowloris, idle, half-closed and pipelined connections)
# THEN every answer is the refusal its request deserves and no command
# succeeds (the right token goes only with bodies that name no command), no
# world is ever paused (uavloc status, polled throughout, and the snapshots),
# serve still answers GET /api/state with JSON and stops cleanly, and every
# evaluation's eval.json equals the in-process `uavloc eval` byte for byte.
# Skipped (exit 77) without python3. UAVLOC_FUZZ_SEED picks another seed.
source "$(dirname "$0")/common.sh"
vendor="${1:?usage: serve_fuzz.sh VENDOR}"
seed="${UAVLOC_FUZZ_SEED:-1}"
command -v python3 > /dev/null || { echo "SKIP: no python3 (tests/integration/http_fuzz.py needs it)"; exit 77; }
two=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2
     --set topology.member_timeout_ms=6000)
tool=("${two[@]}" --vendor "$vendor")
policy="$src/deploy/models/two_drones.pb"
if [ ! -f "$policy" ]; then
  "$bin" train "${two[@]}" --set learner.total_env_steps=64 --set logging.run_name=ckpt \
    > "$tmp/train.out" 2>&1 || { cat "$tmp/train.out"; fail "uavloc train"; }
  policy="$tmp/runs/ckpt/policy.pb"
fi
limit=20
# The figures every evaluation must reproduce (--force-config as eval.sh).
"$bin" eval "${two[@]}" --force-config --policy "$policy" --maps test --limit $limit --json \
  > "$tmp/inproc.json" || fail "uavloc eval"

serve_pid="" evals_pid="" status_pid=""
cleanup() {
  touch "$tmp/done"
  [ -n "$serve_pid" ] && kill -INT "$serve_pid" 2>/dev/null && wait "$serve_pid" 2>/dev/null
  [ -s "$tmp/launch.pid" ] && kill "$(cat "$tmp/launch.pid")" 2>/dev/null
  [ -n "$evals_pid" ] && wait "$evals_pid" 2>/dev/null
  [ -n "$status_pid" ] && wait "$status_pid" 2>/dev/null
}
trap cleanup EXIT  # a failing check must not leave a run behind on the shared domain

start_serve "${tool[@]}"
port="$serve_port" token="$serve_token"

# Evaluations back to back until the fuzz is over (one takes a few seconds);
# a paused world would hold its evaluation past the timeout.
evals() {
  local i=0
  while [ ! -e "$tmp/done" ]; do
    i=$((i + 1))
    timeout 60 "$launch" --uavloc "$bin" "${tool[@]}" --checkpoint "$policy" --eval-suite test \
      --limit $limit --run-dir "$tmp/eval$i" > "$tmp/launch$i.out" 2>&1 &
    echo $! > "$tmp/launch.pid"
    wait $!
    echo "$i $?" >> "$tmp/evals.rc"
  done
}
evals &
evals_pid=$!
# uavloc status throughout: no world may ever be paused.
statuses() {
  local i=0
  while [ ! -e "$tmp/done" ]; do
    i=$((i + 1))
    "$bin" status "${tool[@]}" --json --listen-ms 1500 > "$tmp/status.$i.json" 2> /dev/null
  done
}
statuses &
status_pid=$!
# The fuzz starts once the first evaluation is on the page.
for _ in $(seq 100); do
  python3 -c 'import json, sys, urllib.request
s = json.load(urllib.request.urlopen(sys.argv[1], timeout=5))
sys.exit(0 if any(m["role"] == "world" for m in s["members"]) else 1)' "http://127.0.0.1:$port/api/state" 2> /dev/null &&
    break
  sleep 0.2
done

# WHEN the fuzz runs (it exits 1 listing what was wrong)
timeout 120 python3 "$src/tests/integration/http_fuzz.py" "$port" "$token" --seed "$seed" --requests 3000 \
  --seconds 60 > "$tmp/fuzz.out" 2>&1
fuzz_rc=$?
cat "$tmp/fuzz.out"
touch "$tmp/done"
wait "$evals_pid"; evals_pid=""
wait "$status_pid"; status_pid=""
# THEN serve lives on and answers with a snapshot
kill -0 "$serve_pid" 2>/dev/null || { tail -n 20 "$tmp/serve.err"; fail "uavloc serve died under the fuzz"; }
python3 -c 'import json, sys, urllib.request; json.load(urllib.request.urlopen(sys.argv[1], timeout=10))' \
  "http://127.0.0.1:$port/api/state" || fail "GET /api/state gave no JSON after the fuzz"
expect_in "$tmp/fuzz.out" "successful control responses \(2xx to POST /api/control\): 0$" "no command succeeded"
expect_in "$tmp/fuzz.out" "the evaluation active: True" "the fuzz overlapped an evaluation"
# no world paused, in any status listen
python3 - "$tmp" <<'EOF' || fail "uavloc status saw a world paused, or none"
import glob, json, sys
listens = heard = 0
for f in sorted(glob.glob(sys.argv[1] + "/status.*.json")):
    try:
        report = json.load(open(f))
    except ValueError:
        continue  # a listen cut short by the end of the test
    listens += 1
    worlds = [m for m in report.get("members", []) if m.get("role") == "world"]
    heard += bool(worlds)
    for m in worlds:
        if m.get("state") == "paused":
            sys.exit("%s: world %s paused" % (f, m.get("id")))
print("status: %d listens, a world in %d, paused in none" % (listens, heard))
sys.exit(0 if heard else 1)
EOF
# serve ends cleanly on SIGINT
kill -INT "$serve_pid"; wait "$serve_pid"; rc=$?; serve_pid=""
[ "$rc" -eq 0 ] || { tail -n 20 "$tmp/serve.err"; fail "uavloc serve exited $rc on SIGINT"; }
# every evaluation's figures are the in-process ones
n=0
while read -r i rc; do
  [ "$rc" -eq 0 ] || { tail -n 20 "$tmp/launch$i.out"; fail "evaluation $i: deploy/launch exited $rc"; }
  [ ! -e "$tmp/eval$i/trainer.log" ] || fail "evaluation $i started a trainer"
  cmp -s "$tmp/eval$i/eval.json" "$tmp/inproc.json" || {
    echo "dds:     $(cut -c1-160 "$tmp/eval$i/eval.json")"; echo "inproc:  $(cut -c1-160 "$tmp/inproc.json")"
    fail "evaluation $i under the fuzz differs from uavloc eval"; }
  n=$((n + 1))
done < "$tmp/evals.rc"
echo "inproc:  $(cut -c1-160 "$tmp/inproc.json")"
[ "$n" -ge 2 ] || fail "only $n evaluation(s) ran beside the fuzz"
echo "evaluations: $n beside the fuzz, each eval.json equal to uavloc eval's"
# last, so that a violation is reported beside the checks above
[ "$fuzz_rc" -eq 0 ] || fail "http_fuzz.py exited $fuzz_rc (VIOLATIONS above; the run itself was undisturbed)"
echo "PASS: serve $vendor under $(grep -o '^http_fuzz: [0-9]* requests' "$tmp/fuzz.out" | awk '{ print $2 }') hostile requests; $n evaluations equal uavloc eval"
