# Shared by the loopback integration tests of the DDS runtime (sourced).
# CMake (tests/integration/CMakeLists.txt) sets UAVLOC_BIN, UAVLOC_POLICY_DIFF,
# UAVLOC_SOURCE_DIR, UAVLOC_TEST_TMP and UAVLOC_DOMAIN — a DDS domain of its
# own per test, so `ctest -j2` never lets two tests talk to each other.
set -uo pipefail
src="${UAVLOC_SOURCE_DIR:?}" bin="${UAVLOC_BIN:?}" tmp="${UAVLOC_TEST_TMP:?}" domain="${UAVLOC_DOMAIN:?}"
launch="$src/deploy/launch"
config="$src/deploy/configs/loopback_fastdds.textproto"
rm -rf "$tmp" && mkdir -p "$tmp"

# The tiny budget of every test: B = 4 envs, T = 16, L = 8, 1 epoch x 2
# minibatches (64 env steps and 2 rounds per update), quick liveness timeouts.
TINY=(--set topology.envs_per_world=4 --set learner.rollout_steps=16 --set learner.seq_len=8
      --set learner.epochs=1 --set learner.minibatches=2
      --set eval.every_env_steps=0 --set eval.max_scenarios=1
      --set logging.checkpoint_every_env_steps=0 --set logging.run_dir="$tmp/runs"
      --set topology.domain_id="$domain" --set topology.heartbeat_ms=200
      --set topology.member_timeout_ms=1500 --set topology.round_timeout_ms=5000)

fail() { echo "FAIL: $*" >&2; exit 1; }
# expect_in FILE PATTERN WHAT: grep -E PATTERN in FILE or fail naming WHAT.
expect_in() { grep -Eq -- "$2" "$1" || { tail -n 40 "$1" >&2; fail "$3 (no /$2/ in $1)"; }; }
csv_rows() { [ -f "$1" ] && echo $(( $(wc -l < "$1") - 1 )) || echo 0; }
# Last value of column NAME in a RunLog CSV.
csv_last() { awk -F, -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next } { v = $k } END { print v }' "$1"; }
# Every value of column $2 of CSV $1, one per line (nothing when there is no such column).
csv_col() { awk -F, -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next } k { print $k }' "$1"; }

# Starts `uavloc serve ARGS... --control` in the background on a free loopback
# port and reads its first line: sets serve_pid, serve_port, serve_url
# (http://127.0.0.1:P/?token=T) and serve_token, or fails. (A race with another
# process taking the port is caught too: serve then exits naming the port.)
start_serve() {
  serve_port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
  "$bin" serve "$@" --port "$serve_port" --control > "$tmp/serve.out" 2> "$tmp/serve.err" &
  serve_pid=$!
  for _ in $(seq 100); do
    [ -s "$tmp/serve.out" ] || ! kill -0 "$serve_pid" 2>/dev/null && break
    sleep 0.1
  done
  cat "$tmp/serve.out"
  serve_url="$(head -n1 "$tmp/serve.out" | sed -nE 's|^uavloc serve: (http://127\.0\.0\.1:[0-9]+/\?token=[0-9a-f]{32}) \(control on: .*\)$|\1|p')"
  [ -n "$serve_url" ] || { cat "$tmp/serve.err"; fail "no 'uavloc serve: URL?token=...' first line"; }
  serve_token="${serve_url##*token=}"
}
