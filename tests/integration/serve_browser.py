#!/usr/bin/env python3
"""The page of `uavloc serve` in headless Chromium against a live run (test helper).

tests/integration/serve.sh starts a two-drone loopback training run and
`uavloc serve --control`, then runs
  serve_browser.py URL_WITH_TOKEN SCREENSHOT_OR_EMPTY -- UAVLOC STATUS-ARGS...
where `UAVLOC status STATUS-ARGS... --json` lists the run's members. Checks
(docs/serve-api.md, tools/web/index.html): the members table lists 4 members;
the map canvas changes; the curves gain points; pause through the page pauses
the world and resume lets it run again; without the token, pause is refused
(403) and the world keeps running. Every wait is bounded. Exits 0 on success,
1 with a "FAIL: ..." line otherwise. Needs selenium 4 (Debian python3-selenium),
/usr/bin/chromium and /usr/bin/chromedriver (serve.sh skips without them).
"""
import json
import os
import subprocess
import sys
import time
import urllib.parse

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"


class Failed(Exception):
    pass


def log(msg):
    print("serve_browser: " + msg, flush=True)


def wait_for(what, predicate, timeout_s, every_s=0.25):
    """predicate() until it returns something truthy, or Failed after timeout_s."""
    deadline = time.monotonic() + timeout_s
    last_error = None
    while time.monotonic() < deadline:
        try:
            value = predicate()
            if value:
                return value
        except Exception as e:  # a page between two renders, a stale element
            last_error = e
        time.sleep(every_s)
    raise Failed(f"{what} (waited {timeout_s} s{'; last error: ' + str(last_error) if last_error else ''})")


class Status:
    """`uavloc status --json` of the run: world 0's state and progress."""

    def __init__(self, argv):
        self.argv = argv

    def world(self):
        """World 0's member record; asks again when a listen missed it (a fresh
        participant's discovery can take longer than one listen under load)."""
        for _ in range(4):
            r = subprocess.run(self.argv + ["--json", "--listen-ms", "2000"], capture_output=True,
                               text=True, timeout=30)
            if r.returncode == 0:
                for m in json.loads(r.stdout).get("members", []):
                    if m.get("role") == "world" and int(m.get("id", 0)) == 0:
                        return m
        raise Failed("uavloc status did not list world 0")

    def state_progress(self):
        m = self.world()
        return m.get("state"), int(m.get("progress", 0))


def members(d):
    """The members table's rows as lists of cell texts (read in one script: the
    table is rebuilt whenever a member's numbers change)."""
    return d.execute_script(
        "return [...document.querySelectorAll('#members tr.member')].map(r => [...r.cells].map(c => c.textContent));")


def text(d, element_id):
    return d.execute_script("const e = document.getElementById(arguments[0]); return e ? e.textContent : '';",
                            element_id)


def points(d, chart):
    return int(d.execute_script(
        "const p = document.querySelector(arguments[0] + ' .points'); return p ? p.textContent : '-1';",
        "#" + chart))


def map_data(d):
    return d.execute_script("return document.getElementById('map').toDataURL('image/png');")


def click(d, command):
    d.find_element(By.CSS_SELECTOR, f'button[data-cmd="{command}"]').click()


def control_result(d, command, timeout_s=45):
    """The text of #control-result once the answer to COMMAND is in."""
    def answered():
        t = text(d, "control-result")
        return t if t.startswith(("ok:", "refused", "error")) and command in t else ""
    return wait_for(f"an answer to {command} in #control-result", answered, timeout_s)


def js_errors(d):
    return [e for e in d.get_log("browser") if e.get("source") == "javascript"]


def scenario(d, url, screenshot, status):
    # GIVEN the page of a running swarm, opened with the token
    d.get(url)
    rows = wait_for("4 members in #members", lambda: len(members(d)) == 4 and members(d), 20)
    roles = sorted(r[0] for r in rows)
    log(f"members: {[' '.join(r) for r in rows]}; conn: {text(d, 'conn')}")
    if roles != ["agent", "agent", "trainer", "world"]:
        raise Failed(f"members' roles {roles}")
    wait_for("a world in the header", lambda: text(d, "head").startswith("world 0 · env"), 20)
    wait_for("'connected' in #conn", lambda: text(d, "conn").startswith("connected"), 10)
    opts = d.execute_script("return [...document.querySelectorAll('#world option')].map(o => o.textContent);")
    if opts != ["world 0"]:
        raise Failed(f"world selector lists {opts}")

    # THEN the map is drawn and changes as the drones move
    first = map_data(d)
    size = d.execute_script("const c = document.getElementById('map'); return [c.width, c.height];")
    log(f"map canvas {size[0]} x {size[1]}; header: {text(d, 'head')}")
    if size[1] <= 60:
        raise Failed("the map canvas shows no map")
    time.sleep(3)
    wait_for("the map canvas to change", lambda: map_data(d) != first, 15, 0.5)

    # AND the curves gain points
    p0 = (points(d, "curve-success"), points(d, "curve-rate"))
    wait_for(f"more curve points than {p0}",
             lambda: points(d, "curve-success") > p0[0] or points(d, "curve-rate") > p0[1], 25, 0.5)
    log(f"curve points {p0} -> {(points(d, 'curve-success'), points(d, 'curve-rate'))}")

    # WHEN the operator clicks pause THEN every member acknowledged and the world is paused
    if not d.find_element(By.CSS_SELECTOR, 'button[data-cmd="pause"]').is_displayed():
        raise Failed("no pause button with control on")
    click(d, "pause")
    answer = control_result(d, "pause")
    log(f"pause: {answer}")
    if not answer.startswith("ok:"):
        raise Failed(f"pause answered {answer!r}")
    state, t1 = wait_for("world 0 paused in uavloc status",
                         lambda: (lambda s: s if s[0] == "paused" else None)(status.state_progress()), 20, 0.5)
    time.sleep(2)
    state, t2 = status.state_progress()
    log(f"paused: world state {state}, progress {t1} -> {t2}")
    if state != "paused" or t2 != t1:
        raise Failed(f"world not held by pause: {state}, progress {t1} -> {t2}")
    wait_for("'paused' in the members table",
             lambda: any(r[0] == "world" and r[4] == "paused" for r in members(d)), 10)

    # WHEN resume THEN the world runs again
    click(d, "resume")
    answer = control_result(d, "resume")
    log(f"resume: {answer}")
    if not answer.startswith("ok:"):
        raise Failed(f"resume answered {answer!r}")
    def running_on():
        state, t = status.state_progress()
        return (state, t) if state == "running" and t > t2 else None
    state, t3 = wait_for("world 0 running again with its progress growing", running_on, 25, 0.5)
    log(f"resumed: world state {state}, progress {t2} -> {t3}")

    if screenshot:  # the figure of docs (UAVLOC_SCREENSHOT=1 only)
        time.sleep(4)
        d.save_screenshot(screenshot)
        log(f"screenshot {screenshot}")

    # WHEN the page is opened without the token THEN pause is refused and the world runs on
    parts = urllib.parse.urlsplit(url)
    d.get(urllib.parse.urlunsplit((parts.scheme, parts.netloc, parts.path, "", "")))
    wait_for("the control buttons without the token",
             lambda: d.find_element(By.CSS_SELECTOR, 'button[data-cmd="pause"]').is_displayed(), 20)
    click(d, "pause")
    answer = control_result(d, "pause", 20)
    log(f"pause without the token: {answer}")
    if "403" not in answer:
        raise Failed(f"pause without the token answered {answer!r}, not a 403 refusal")
    time.sleep(1)
    _, t4 = status.state_progress()
    # Progress, not a fixed pause: under load (CI, 2 cores, both vendors' runs
    # side by side) a second and a half can fall inside one training update.
    # Every state seen on the way must be "running" (wait_for retries what
    # its predicate raises, so the states are checked after it).
    seen = []
    def runs_on():
        state, t = status.state_progress()
        seen.append((state, t))
        return (state, t) if state == "running" and t > t4 else None
    state, t5 = wait_for("world 0's progress growing after the refused pause", runs_on, 20, 0.5)
    stopped = [x for x in seen if x[0] != "running"]
    if stopped:
        raise Failed(f"the world stopped after a refused pause: {stopped[0][0]}, progress {t4} -> {stopped[0][1]}")
    log(f"after the refused pause: world state {state}, progress {t4} -> {t5}")

    errors = js_errors(d)
    if errors:
        raise Failed(f"JavaScript errors on the page: {errors}")


def main():
    if len(sys.argv) < 5 or sys.argv[3] != "--":
        print(__doc__, file=sys.stderr)
        return 2
    url, screenshot, status = sys.argv[1], sys.argv[2], Status(sys.argv[4:])
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
              "--window-size=1400,900", "--no-first-run", "--disable-extensions"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    try:
        d.set_page_load_timeout(20)
        d.set_script_timeout(10)
        scenario(d, url, screenshot, status)
    except Exception as e:  # Failed, or selenium's own (a timeout, a lost browser)
        print(f"FAIL: {type(e).__name__}: {getattr(e, 'msg', None) or e}", flush=True)
        try:
            print("page text:\n" + d.find_element(By.TAG_NAME, "body").text, flush=True)
            print(f"browser log: {d.get_log('browser')}", flush=True)
            d.save_screenshot(os.path.join(os.environ.get("UAVLOC_TEST_TMP", "/tmp"), "serve_failure.png"))
        except Exception:
            pass
        return 1
    finally:
        d.quit()
    log("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
