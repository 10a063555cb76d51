#!/usr/bin/env bash
# What DDS Security costs, and which secure vendor pairings work (docs/security.md).
# Prints markdown:
#   1. training env steps/s, 1 world x 2 agents + trainer (B = 32, T = 128, the
#      default learner), median over updates after the first, without and with
#      security, per vendor;
#   2. step round trip world -> agent -> world (p50 / p99 over 255 ticks, 1 drone)
#      for B = 1 and B = 64, without and with security, per vendor;
#   3. secure pairings: a world0 probe (uavloc_secure_probe) heartbeating and a
#      probe with another identity reading, each vendor on each side, for three
#      certificate pairs: matched (and how fast) or not within 15 s, and which
#      side's certificate has the lower subject hash (it starts the handshake).
# Usage: bench/bench_security.sh [BUILD_DIR] [UPDATES] [all|cost|pairing]
#        (default build, 4, all). Table 3 names the subject hashes when python3
#        has the cryptography module (Debian python3-cryptography).
# A few minutes on 2 cores; the load it ran under is printed at start and end.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
updates="${2:-4}"
what="${3:-all}"  # all | cost (tables 1-2) | pairing (table 3)
bin="$build/uavloc" probe="$build/tests/integration/uavloc_secure_probe"
[ -x "$bin" ] && [ -x "$probe" ] || { echo "no $bin or $probe (build first)" >&2; exit 2; }
source "$here/bench/bench_lib.sh"
bench_default_learner bench_security
"$here/deploy/security/make_pki.sh" "$tmp/pki" --worlds 2 --drones 2 > /dev/null || exit 1
echo "load before: $(uptime | sed 's/.*load/load/')"
echo "config: default learner (T=$T, L=32, 4 epochs x 4 minibatches, LSTM 256), B=$B, $updates updates"

pct() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%+.0f %%", 100 * (a - b) / b }'; }
# run NAME VENDOR SECURE(0|1) [args]: deploy/launch into $tmp/runs/NAME.
run() {
  local name="$1" v="$2" s="$3" sec=(); shift 3
  [ "$s" = 1 ] && sec=(--secure "$tmp/pki")
  "$here/deploy/launch" --uavloc "$bin" "${base[@]}" --vendor "$v" "${sec[@]}" \
    --run-dir "$tmp/runs/$name" "$@" > "$tmp/$name.out" 2>&1 || { tail -20 "$tmp/$name.out"; exit 1; }
}

if [ "$what" != pairing ]; then
echo
echo "| vendor | steps/s without security | with security | change |"
echo "| --- | --- | --- | --- |"
for v in fastdds cyclonedds; do
  for s in 0 1; do
    run "train$v$s" "$v" "$s" --set topology.drones_per_world=2 \
      --set learner.total_env_steps=$((updates * T * B))
    r[$s]="$(median_col "$tmp/runs/train$v$s/metrics.csv" perf/steps_per_s)"
  done
  echo "| $v | ${r[0]%.*} | ${r[1]%.*} | $(pct "${r[1]}" "${r[0]}") |"
done

echo
echo "| vendor | B | round trip p50 / p99 (ms) without | with security | p50 change |"
echo "| --- | --- | --- | --- | --- |"
for v in fastdds cyclonedds; do
  for b in 1 64; do
    for s in 0 1; do
      # 1 drone, 1 update of T = 256 steps: 255 plain step ticks, then the update.
      run "rtt$v$b$s" "$v" "$s" --set topology.drones_per_world=1 --set topology.envs_per_world=$b \
        --set learner.rollout_steps=256 --set learner.total_env_steps=$((256 * b))
      line="$(grep -o 'step round trip p50 [0-9.]* ms p99 [0-9.]* ms' "$tmp/runs/rtt$v$b$s/world0.log")"
      p50[$s]="$(echo "$line" | awk '{ print $5 }')" p99[$s]="$(echo "$line" | awk '{ print $8 }')"
    done
    echo "| $v | $b | ${p50[0]} / ${p99[0]} | ${p50[1]} / ${p99[1]} | $(pct "${p50[1]}" "${p50[0]}") |"
  done
done

fi

if [ "$what" != cost ]; then
echo
echo "| world0 (subject hash) on | other identity (subject hash) on | lower hash (initiates) | secure match | time to match |"
echo "| --- | --- | --- | --- | --- |"
# The first 6 bytes of SHA-256 over the DER subject of NAME's certificate: DDS
# Security derives the GUID prefix from it, and the lower GUID starts the handshake.
subject_hash() {
  python3 -c 'import sys, hashlib; from cryptography import x509
c = x509.load_pem_x509_certificate(open(sys.argv[1], "rb").read())
print(hashlib.sha256(c.subject.public_bytes()).hexdigest()[:12])' "$tmp/pki/$1/identity.pem" 2>/dev/null || echo "?"
}
# A pairing: world0 heartbeats (Member), the other identity reads them, for at most 15 s.
pair() {
  local wv="$1" id="$2" av="$3" t0 line wp hw ha low
  hw="$(subject_hash world0)" ha="$(subject_hash "$id")"
  low="$([[ "$hw" < "$ha" ]] && echo "world0 ($wv)" || echo "$id ($av)")"
  t0="$(date +%s.%N)"
  "$probe" --vendor "$wv" --domain "$domain" --pki "$tmp/pki" --identity world0 --seconds 15 \
    --publish member --subscribe "" > "$tmp/w.out" 2>&1 &
  wp=$!
  "$probe" --vendor "$av" --domain "$domain" --pki "$tmp/pki" --identity "$id" --seconds 15 \
    --publish "" --subscribe member --until-matched 1 > "$tmp/a.out" 2>&1
  line="$(grep "uavloc/member " "$tmp/a.out")"
  kill -TERM $wp 2>/dev/null; wait $wp 2>/dev/null
  local row="| $wv ($hw) | $id ($ha) on $av | $low"
  if echo "$line" | grep -q "reader matched [1-9]"; then
    echo "$row | yes | $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f s", b - a }') |"
  else
    echo "$row | **no** (15 s) | - |"
  fi
}
for id in agent0.0 agent1.0 trainer; do
  for wv in fastdds cyclonedds; do
    for av in fastdds cyclonedds; do pair "$wv" "$id" "$av"; done
  done
done
fi
echo
echo "load after: $(uptime | sed 's/.*load/load/')"
