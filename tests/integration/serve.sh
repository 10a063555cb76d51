#!/usr/bin/env bash
# `uavloc serve` in a browser (docs/serve-api.md, tools/web/index.html): $1 = vendor.
# GIVEN a two-drone loopback training run (world + 2 agents + trainer) and
# `uavloc serve --control` on a free port, WHEN headless Chromium opens the
# printed URL (serve_browser.py, selenium), THEN the members table lists the 4
# members, the map canvas changes, the curves gain points, pause from the page
# pauses the world (uavloc status: paused) and resume lets it run again, and
# without the token pause is refused (403) and the world runs on.
# UAVLOC_SCREENSHOT=1 also writes docs/figures/serve.png (never in CI).
# Skipped (exit 77) without chromium, chromedriver or python3-selenium.
source "$(dirname "$0")/common.sh"
vendor="${1:?usage: serve.sh VENDOR}"
two=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2)
tool=("${two[@]}" --vendor "$vendor")
run="$tmp/run"

skip() { echo "SKIP: $*"; exit 77; }
[ -x /usr/bin/chromium ] || skip "no /usr/bin/chromium (Debian package chromium, deploy/setup.sh)"
[ -x /usr/bin/chromedriver ] || skip "no /usr/bin/chromedriver (Debian package chromium-driver)"
py=""  # a python3 with Debian's selenium (a pyenv python3 on PATH may lack it)
for p in python3 /usr/bin/python3; do
  "$p" -c 'import selenium.webdriver' 2>/dev/null && { py="$p"; break; }
done
[ -n "$py" ] || skip "no python3 with selenium (Debian package python3-selenium)"
"$bin" serve --help > /dev/null 2>&1 || fail "uavloc serve --help"

serve_pid="" launch_pid=""
cleanup() {
  [ -n "$serve_pid" ] && kill -INT "$serve_pid" 2>/dev/null && wait "$serve_pid" 2>/dev/null
  [ -n "$launch_pid" ] && kill "$launch_pid" 2>/dev/null && wait "$launch_pid" 2>/dev/null
}
trap cleanup EXIT  # a failing check must not leave a run behind on the shared domain

# A training run far longer than the test (stopped at the end, or by the trap).
"$launch" --uavloc "$bin" "${two[@]}" --set learner.total_env_steps=100000000 \
  --vendor "$vendor" --run-dir "$run" --grace 10 > "$tmp/launch.out" 2>&1 &
launch_pid=$!

start_serve "${tool[@]}"
url="$serve_url"
"$py" -c 'import json, sys, urllib.request; json.load(urllib.request.urlopen(sys.argv[1], timeout=10))' \
  "${url%%\?*}api/state" || fail "GET /api/state gave no JSON"

shot=""
[ "${UAVLOC_SCREENSHOT:-0}" = 1 ] && shot="$src/docs/figures/serve.png"
timeout 150 "$py" "$src/tests/integration/serve_browser.py" "$url" "$shot" -- "$bin" status "${tool[@]}" \
  2>&1 | tee "$tmp/browser.out"
rc=${PIPESTATUS[0]}
if [ "$rc" -ne 0 ]; then
  tail -n 20 "$tmp/serve.err" "$tmp/launch.out"
  # the page's own verdict last, where a shortened CI log still shows it
  why="$(grep -m1 '^FAIL' "$tmp/browser.out")"
  if ! kill -0 "$serve_pid" 2>/dev/null; then
    wait "$serve_pid"; rc=$?; serve_pid=""
    fail "uavloc serve died during the test (exit $rc; its stderr above)"
  fi
  fail "the page against the live run (serve_browser.py exited $rc: ${why:-no FAIL line; timed out?})"
fi

# serve ends cleanly on SIGINT, the run was never disturbed
kill -INT "$serve_pid"; wait "$serve_pid"; rc=$?; serve_pid=""
[ "$rc" -eq 0 ] || { cat "$tmp/serve.err"; fail "uavloc serve exited $rc on SIGINT"; }
kill -0 "$launch_pid" 2>/dev/null || { tail -n 20 "$tmp/launch.out"; fail "the run ended under the page"; }
for p in world0 agent0.0 agent0.1; do
  ! grep -q "silent for\|declared gone\|crashes" "$run/$p.log" || fail "$p: someone was declared gone"
done
echo "PASS: serve $vendor"
