#!/usr/bin/env python3
"""Hostile HTTP against `uavloc serve --control` (docs/serve-api.md); used by serve_fuzz.sh.

  http_fuzz.py PORT TOKEN [--seed N] [--requests N] [--seconds S] [--clients K]

Sends N seeded requests (default 3000 from K = 4 concurrent clients, stopping
early after S = 60 seconds) on fresh connections: random bytes, mutated and
truncated requests, header lines, headers and request lines over 8 KiB,
bodies over 1 KiB (with Content-Length and chunked), missing / wrong tokens
with every real command, bad JSON and unknown commands, unknown paths and
methods, half-closed and reset connections. Beside them: more than 8
/api/events streams at once (the 9th on: 503; /api/state still answers; the
slots come back once they close), slowloris clients (one header byte a
second, then silence), idle and truncated connections left open, and
pipelined requests. Every response that arrives must be the refusal its
request deserves (never 2xx for a refused thing, never 500), and the snapshot
(GET /api/state, now and then and at the end) valid JSON with no world paused.

The right TOKEN is sent only with bodies that name no command (oversize: 413,
bad JSON / unknown command: 400): a command that succeeded would disturb the
run on purpose. check_safe() enforces that on every request before it goes.

Exit 0 when nothing was wrong, 1 listing each kind of violation with a request
that triggered it. Standard library only.
"""
import json
import random
import socket
import sys
import threading
import time

COMMANDS = ["pause", "resume", "checkpoint", "eval", "stop"]
KNOWN = ["/", "/api/state", "/api/events", "/api/control"]
MAX_STREAMS = 8  # WebServer::kMaxStreams
READ_TIMEOUT_S = 5.0  # the server's read timeout (tools/web_server.cc)
KEEP_ALIVE_S = 5.0  # and its keep-alive timeout
SLACK_S = 2.0  # scheduling on a loaded 2-core machine
# Connecting beside the fuzz's clients, streams and slowloris: a SYN the full
# listen backlog drops is sent again after 1 s, so allow one resend and slack
# (a full-suite run timed out once at 1 s, with chaos tests beside it).
CONNECT_S = 1.0 + SLACK_S
SAFE_ALPHABET = b"0123456789xyzXYZ{}[]:,\" \t\r\n_-#@!"  # spells no command name


class Fuzz:
    def __init__(self, port, token, seed):
        self.port = port
        self.token = token
        self.seed = seed
        self.local = threading.local()
        self.lock = threading.Lock()
        self.counts = {}  # category -> [sent, answered]
        self.statuses = {}  # status -> count
        self.violations = {}  # kind -> [count, example]
        self.notes = {}  # kind -> [count, example]: not against the contract, worth knowing
        self.control_ok = 0  # 2xx answers to POST /api/control
        self.world_members_seen = 0
        self.eval_active_seen = False

    @property
    def rng(self):
        return self.local.rng

    def seed_thread(self, k):
        self.local.rng = random.Random(self.seed * 1000 + k)

    # --- bookkeeping ---
    def _add(self, table, kind, example):
        with self.lock:
            table.setdefault(kind, [0, example])[0] += 1

    def violate(self, kind, example=b""):
        self._add(self.violations, kind, example)

    def note(self, kind, example=b""):
        self._add(self.notes, kind, example)

    def count(self, category, status):
        with self.lock:
            c = self.counts.setdefault(category, [0, 0])
            c[0] += 1
            if status is not None:
                c[1] += 1
                self.statuses[status] = self.statuses.get(status, 0) + 1

    # --- the guard: never the right token with a command ---
    def carries_token(self, data):
        """True when some header of data has the right token as its whole value (httplib
        trims blanks around values); a wrong token that merely contains it does not count."""
        t, i = self.token.encode(), 0
        while True:
            i = data.find(t, i)
            if i < 0:
                return False
            before = data[:i].rstrip(b" \t")
            after = data[i + len(t):].lstrip(b" \t")
            if before.endswith(b":") and (after == b"" or after[:1] in b"\r\n"):
                return True
            i += 1

    def check_safe(self, data):
        if not self.carries_token(data):
            return
        low = data.lower()
        for c in COMMANDS:  # the token is hex: it cannot spell a command name itself
            if c.encode() in low:
                raise SystemExit("http_fuzz.py: refusing to send the right token with %r: %r"
                                 % (c, data[:200]))

    # --- one connection ---
    def connect(self, timeout):
        s = socket.create_connection(("127.0.0.1", self.port), timeout=timeout)
        s.settimeout(timeout)
        return s

    @staticmethod
    def parse(buf, head=False):
        """The complete responses at the start of buf: [(status, headers, body)]. A response
        to HEAD has a Content-Length but no body."""
        out = []
        while True:
            end = buf.find(b"\r\n\r\n")
            if end < 0:
                return out
            lines = buf[:end].decode("latin-1").split("\r\n")
            parts = lines[0].split(" ")
            if len(parts) < 2 or not parts[0].startswith("HTTP/") or not parts[1].isdigit():
                return out + [("garbled", {}, buf)]
            headers = {}
            for line in lines[1:]:
                k, _, v = line.partition(":")
                headers[k.strip().lower()] = v.strip()
            n = 0 if head else int(headers.get("content-length", "0") or 0)
            if len(buf) < end + 4 + n:
                return out
            out.append((int(parts[1]), headers, buf[end + 4:end + 4 + n]))
            buf = buf[end + 4 + n:]

    def exchange(self, data, half_close=None, want=1, timeout=READ_TIMEOUT_S + SLACK_S):
        """Sends data and reads until `want` responses, EOF or the timeout. half_close: None
        (never), 0 (right after sending) or S (when nothing came in S seconds).
        Returns [(status, headers, body)]."""
        self.check_safe(data)
        try:
            s = self.connect(timeout)
        except OSError as e:
            self.violate("cannot connect: %r" % e)
            return []
        buf, got = b"", []
        try:
            try:
                s.sendall(data)
                if half_close == 0:
                    s.shutdown(socket.SHUT_WR)
            except OSError:
                pass  # the server may refuse before reading it all (413, 400)
            if half_close:
                s.settimeout(half_close)
            deadline = time.time() + timeout
            while len(got) < want and time.time() < deadline:
                try:
                    d = s.recv(65536)
                except socket.timeout:
                    if not half_close:
                        break
                    s.shutdown(socket.SHUT_WR)  # nothing yet: let the server see EOF
                    s.settimeout(timeout)
                    half_close = None
                    continue
                except OSError:
                    break
                if not d:
                    break
                buf += d
                got = self.parse(buf, head=data.startswith(b"HEAD "))
        finally:
            s.close()
        return got

    # --- requests ---
    def request(self, method, path, headers=(), body=b"", close=True):
        lines = ["%s %s HTTP/1.1" % (method, path), "Host: 127.0.0.1:%d" % self.port]
        lines += list(headers)
        if body or method in ("POST", "PUT", "PATCH"):
            lines.append("Content-Length: %d" % len(body))
        if close:
            lines.append("Connection: close")
        return ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1") + body

    def wrong_header(self):
        """No token header, or one with a wrong token (never the right one)."""
        t, r = self.token, self.rng
        i = r.randrange(len(t))
        flipped = t[:i] + ("0" if t[i] != "0" else "1") + t[i + 1:]
        value = r.choice([None, "", flipped, t[:-1], t + "0", t[1:], t.upper(),
                          "%032x" % r.getrandbits(128), "x" * 32, t[:16], "0" * 4096, t[::-1]])
        if value is None:
            return []
        if value == t:  # an all-digit token's upper() or a palindrome
            value = flipped
        return ["%s: %s" % (r.choice(["X-Uavloc-Token", "x-uavloc-token", "X-UAVLOC-TOKEN"]), value)]

    def control_body(self):
        r = self.rng
        c = r.choice(COMMANDS)
        return r.choice(['{"command":"%s"}', '{"command": "%s", "suite": "test"}',
                         '{ "command" :"%s" }']).replace("%s", c).encode()

    def junk_body(self, n):
        """n bytes that spell no command name (safe beside the right token)."""
        return bytes(self.rng.choices(SAFE_ALPHABET, k=n))

    def bad_json(self):
        r = self.rng
        fixed = [b"", b"{", b"}", b"[]", b"null", b"{\"command\"", b"{\"command\":", b"{\"command\":\"",
                 b"{\"command\":5}", b"{\"command\":null}", b"{\"command\":[]}", b"{\"cmd\":\"halt\"}",
                 b"{\"command\":\"halt\"}", b"{\"command\":\"reboot\"}", b"{\"command\":\"\"}",
                 b"{\"command\":\"kill -9\"}", b"{\"command\":\"\\u0000\"}", b"\xff\xfe\x00",
                 "{\"command\":\"\u2603\"}".encode(), b"{\"command\":\"" + b"x" * 900 + b"\"}",
                 b"command=halt", b"{{{{{{{{{{{{{{{{", b"\"command\":\"halt\""]
        return r.choice(fixed) if r.random() < 0.7 else self.junk_body(r.randrange(1, 1000))

    def random_path(self):
        r = self.rng
        alphabet = "abcdefghijklmnopqrstuvwxyz0123456789/_.-"
        while True:
            p = r.choice(["/", "/api/", "/api/state/", "/static/", "/../", "/api/control/"])
            p += "".join(r.choice(alphabet) for _ in range(r.randrange(0, 40)))
            if p not in KNOWN:
                return p

    def refused_request(self, close=True):
        return self.request("POST", "/api/control", self.wrong_header(), self.control_body(), close)

    # --- the cases: (category, bytes, allowed, must answer, half_close) ---
    # allowed: a set of statuses, or "refused" (any 4xx/5xx but 500)
    def case(self):
        r = self.rng
        k = r.random()
        tok = ["X-Uavloc-Token: " + self.token]
        if k < 0.10:  # random bytes: ended by a blank line (answered at once) or half-closed
            data = r.randbytes(r.randrange(1, r.choice([2, 8, 64, 512, 4096]) + 1))
            if r.random() < 0.6:
                return "random bytes", data + b"\r\n\r\n", "refused", False, 0.3
            return "random bytes, half-closed", data, "refused", False, 0
        if k < 0.16:  # a refused request, mutated (once in a blue moon into the right token: again)
            data = None
            while data is None or self.carries_token(data):
                data = bytearray(self.refused_request())
                for _ in range(r.randrange(1, 6)):
                    i = r.randrange(len(data))
                    op = r.random()
                    if op < 0.4:
                        data[i] = r.getrandbits(8)
                    elif op < 0.7:
                        del data[i]
                    else:
                        data.insert(i, r.getrandbits(8))
                data = bytes(data)
            return "mutated refused request", data, "refused", False, 0.3
        if k < 0.23:  # truncated: a strict prefix, then EOF
            full = r.choice([self.request("GET", "/api/state"), self.request("GET", "/"),
                             self.refused_request(), self.request("GET", "/api/events")])
            return "truncated request, half-closed", full[:r.randrange(0, len(full))], "refused", False, 0
        if k < 0.28:  # one header line over 8 KiB
            path = r.choice(["/", "/api/state", "/api/control"])
            method = "POST" if path == "/api/control" else "GET"
            body = self.control_body() if method == "POST" else b""
            hdr = ["X-Big: " + "a" * r.randrange(8200, 20000)] + self.wrong_header()
            return "header line over 8 KiB", self.request(method, path, hdr, body), "refused", False, None
        if k < 0.31:  # headers over 8 KiB in all, each line short
            n = r.randrange(9 * 1024, 40 * 1024)
            hdr = ["X-Pad-%d: %s" % (i, "b" * 500) for i in range(n // 512 + 1)]
            path = r.choice(["/", "/api/state"])
            return "headers over 8 KiB in all", self.request("GET", path, hdr), "refused", False, None
        if k < 0.35:  # request line over 8 KiB
            path = r.choice(["/api/state?", "/api/control?", "/"]) + "q" * r.randrange(8300, 20000)
            method = "POST" if path.startswith("/api/control") else "GET"
            body = self.control_body() if method == "POST" else b""
            return "request line over 8 KiB", self.request(method, path, self.wrong_header(), body), \
                "refused", False, None
        if k < 0.43:  # bodies over 1 KiB
            n = r.randrange(1025, 64 * 1024)
            body = self.junk_body(n)
            right = r.random() < 0.5
            headers = tok if right else self.wrong_header()
            if r.random() < 0.5:
                data = self.request("POST", "/api/control", headers, body)
                cat = "body over 1 KiB"
            else:  # chunked: httplib's payload limit does not see those
                chunks, i = b"", 0
                while i < n:
                    c = body[i:i + r.randrange(1, 4096)]
                    chunks += b"%x\r\n%s\r\n" % (len(c), c)
                    i += len(c)
                lines = ["POST /api/control HTTP/1.1", "Host: x", "Transfer-Encoding: chunked",
                         "Connection: close"] + headers
                data = ("\r\n".join(lines) + "\r\n\r\n").encode() + chunks + b"0\r\n\r\n"
                cat = "chunked body over 1 KiB"
            cat += ", right token" if right else ", no / wrong token"
            return cat, data, {413} if right else {403, 413}, True, None
        if k < 0.58:  # every real command, no or a wrong token
            return "command, no / wrong token", self.refused_request(), {403}, True, None
        if k < 0.66:  # the right token, bad JSON or an unknown command
            return "bad JSON / unknown command, right token", \
                self.request("POST", "/api/control", tok, self.bad_json()), {400}, True, None
        if k < 0.70:
            return "bad JSON, no / wrong token", \
                self.request("POST", "/api/control", self.wrong_header(), self.bad_json()), {403}, True, None
        if k < 0.80:  # unknown paths, any method
            method = r.choice(["GET", "GET", "POST", "PUT", "DELETE"])
            body = self.control_body() if method == "POST" else b""
            return "unknown path", self.request(method, self.random_path(), self.wrong_header(), body), \
                {404}, True, None
        if k < 0.88:  # a known path, the wrong method
            path = r.choice(KNOWN)
            method = r.choice(["GET", "PUT", "DELETE"] if path == "/api/control" else ["POST", "PUT", "DELETE"])
            body = self.control_body() if method != "GET" else b""
            return "wrong method", self.request(method, path, self.wrong_header(), body), {405}, True, None
        if k < 0.92:  # methods nobody routes
            method = r.choice(["PATCH", "OPTIONS", "TRACE", "CONNECT", "FOO", "get", "P0ST", "HEAD"])
            path = r.choice(["/api/control", "/nope", "*"] + (KNOWN if method != "HEAD" else []))
            body = self.control_body() if method not in ("HEAD", "TRACE") else b""
            return "unrouted method", self.request(method, path, self.wrong_header(), body), "refused", \
                False, 0.3
        # a refused request, half-closed at once (the answer may race the EOF)
        return "refused request, half-closed", self.refused_request(close=False), {403}, False, 0

    def judge(self, category, data, allowed, status):
        if status == "garbled":
            return self.violate("%s: a garbled response" % category, data[:160])
        if 200 <= status < 300 and b"/api/control" in data[:200]:
            with self.lock:
                self.control_ok += 1
        ok = (400 <= status < 600 and status != 500) if allowed == "refused" else status in allowed
        if not ok:
            want = "4xx/5xx but 500" if allowed == "refused" else "/".join(map(str, sorted(allowed)))
            self.violate("%s: %s answered, %s expected" % (category, status, want), data[:160])

    def one(self):
        category, data, allowed, must, half = self.case()
        got = self.exchange(data, half_close=half)
        status = got[0][0] if got else None
        self.count(category, status)
        if got:
            self.judge(category, data, allowed, status)
        elif must:
            self.violate("%s: no answer" % category, data[:160])

    # --- the snapshot ---
    def state(self, why):
        got = self.exchange(self.request("GET", "/api/state"))
        if not got or got[0][0] != 200:
            self.violate("GET /api/state (%s): %s" % (why, got[0][0] if got else "no answer"))
            return None
        try:
            snap = json.loads(got[0][2])
        except ValueError as e:
            self.violate("GET /api/state (%s): no JSON (%s)" % (why, e), got[0][2][:160])
            return None
        for m in snap.get("members", []):
            if m.get("role") == "world":
                with self.lock:
                    self.world_members_seen += 1
                if m.get("state") == "paused":
                    self.violate("a world is paused (%s)" % why, json.dumps(m).encode())
        if snap.get("eval", {}).get("active"):
            self.eval_active_seen = True
        return snap

    # --- phases beside the main loop ---
    def open_stream(self):
        """A GET /api/events connection and its status (None: no answer in 3 s)."""
        s = self.connect(3)
        s.sendall(self.request("GET", "/api/events", close=False))
        buf = b""
        try:
            while b"\r\n\r\n" not in buf:
                d = s.recv(4096)
                if not d:
                    break
                buf += d
        except OSError:
            pass
        head = buf.split(b"\r\n", 1)[0].split(b" ")
        status = int(head[1]) if len(head) > 1 and head[1].isdigit() else None
        return s, status, buf

    def streams(self, extra):
        """kMaxStreams + extra streams at once: 8 x 200 event-stream with snapshot events,
        the rest 503; /api/state answers meanwhile; the slots come back once they close."""
        opened, statuses = [], []
        for _ in range(MAX_STREAMS + extra):
            s, status, buf = self.open_stream()
            opened.append((s, buf))
            statuses.append(status)
            self.count("more than 8 /api/events at once", status)
        want = [200] * MAX_STREAMS + [503] * extra
        if statuses != want:
            self.violate("%d /api/events at once: statuses %s, expected %s" % (len(statuses), statuses, want))
        t0 = time.time()
        if self.state("with %d streams open" % MAX_STREAMS) is not None and time.time() - t0 > 2:
            self.violate("GET /api/state took %.1f s with the streams open" % (time.time() - t0))
        for i, (s, buf) in enumerate(opened[:MAX_STREAMS]):
            try:
                while b"data: {" not in buf:
                    d = s.recv(65536)
                    if not d:
                        break
                    buf += d
                if b"text/event-stream" not in buf.split(b"\r\n\r\n", 1)[0]:
                    self.violate("/api/events: not text/event-stream", buf[:160])
                elif b"data: {" not in buf:
                    self.violate("/api/events: no data event", buf[:160])
            except OSError as e:
                self.violate("/api/events stream %d: %r" % (i, e))
        for s, _ in opened:
            s.close()
        # a closed stream is noticed at the server's next write (an event or the idle comment, <= 1 s)
        deadline = time.time() + 3 + SLACK_S
        while True:
            again = [self.open_stream() for _ in range(MAX_STREAMS)]
            ok = all(st == 200 for _, st, _ in again)
            for s, _, _ in again:
                s.close()
            if ok or time.time() > deadline:
                break
            time.sleep(0.5)
        self.count("/api/events after closing them", 200 if ok else 503)
        if not ok:
            self.violate("closed /api/events never gave their slots back: %s" % [st for _, st, _ in again])
        time.sleep(1.5)  # let those go too before the next phase counts streams

    def wait_closed(self, s, tag, last, data):
        """After the client's last byte at `last`: the server must answer 4xx or close within its
        read timeout, and close within read + keep-alive timeout (httplib keeps a connection
        whose request timed out alive for the next one)."""
        s.settimeout(0.2)
        buf, answered_at, closed_at = b"", None, None
        while time.time() - last < READ_TIMEOUT_S + KEEP_ALIVE_S + SLACK_S + 2:
            try:
                d = s.recv(4096)
            except socket.timeout:
                continue
            except OSError:
                d = b""
            if not d:
                closed_at = time.time()
                break
            buf += d
            if answered_at is None and self.parse(buf):
                answered_at = time.time()
        s.close()
        got = self.parse(buf)
        self.count(tag, got[0][0] if got else None)
        if got and not (400 <= got[0][0] < 500):
            self.violate("%s: answered %s" % (tag, got[0][0]), data[:160])
        ended = min(t for t in (answered_at, closed_at, time.time()) if t is not None)
        if ended - last > READ_TIMEOUT_S + SLACK_S:
            self.violate("%s: neither answered nor closed %.1f s after its last byte (read timeout %.0f s)"
                         % (tag, ended - last, READ_TIMEOUT_S), data[:160])
        if closed_at is None:
            self.violate("%s: still open %.1f s after its last byte" % (tag, time.time() - last), data[:160])
        elif answered_at is not None and closed_at - answered_at > 1:
            self.note("%s: answered 400 at the read timeout, then kept open %.0f s (keep-alive)"
                      % (tag, closed_at - answered_at), data[:160])

    def slowloris(self, seconds):
        """The request line, one header byte a second for `seconds`, then silence."""
        data = b"GET /api/state HTTP/1.1\r\nHost: x\r\n"
        try:
            s = self.connect(CONNECT_S)
            s.sendall(data)
        except OSError as e:
            return self.violate("slowloris: %r" % e)
        line = b"X-Slow: " + b"s" * 64
        last, start = time.time(), time.time()
        for i in range(seconds):
            time.sleep(1)
            try:
                s.sendall(line[i % len(line):i % len(line) + 1])
                last = time.time()
            except OSError:
                break  # closed while trickling: allowed
        if last - start > READ_TIMEOUT_S:  # the read timeout is per read, not per request
            self.note("slowloris: one header byte a second kept a connection open beyond the read timeout")
        self.wait_closed(s, "slowloris", last, data)

    def left_open(self, tag, data):
        """Connects, sends data (a truncated request, or nothing) and waits."""
        try:
            s = self.connect(CONNECT_S)
            if data:
                s.sendall(data)
        except OSError as e:
            return self.violate("%s: %r" % (tag, e))
        self.wait_closed(s, tag, time.time(), data)

    def pipelined(self):
        """2..5 requests in one write on one keep-alive connection, then GET /nope with
        Connection: close. The first answer must be right; those that follow, refusals."""
        r = self.rng
        reqs = []
        for _ in range(r.randrange(2, 6)):
            k = r.random()
            if k < 0.4:
                reqs.append((self.refused_request(close=False), {403}))
            elif k < 0.6:
                reqs.append((self.request("GET", self.random_path(), close=False), {404}))
            elif k < 0.8:
                reqs.append((self.request("PUT", "/api/state", close=False), {405}))
            else:
                reqs.append((self.request("GET", "/api/state", close=False), {200}))
        reqs.append((self.request("GET", "/nope"), {404}))
        data = b"".join(q for q, _ in reqs)
        got = self.exchange(data, want=len(reqs), timeout=KEEP_ALIVE_S + SLACK_S)
        self.count("pipelined", got[0][0] if got else None)
        if not got:
            return self.violate("pipelined: no answer", data[:160])
        self.judge("pipelined, first", reqs[0][0], reqs[0][1], got[0][0])
        for (q, allowed), g in zip(reqs[1:], got[1:]):
            # after the first, httplib may parse from the middle of a request: any refusal
            self.judge("pipelined, later", q, "refused" if allowed != {200} else set(range(200, 600)) - {500},
                       g[0])
        if len(got) < len(reqs):
            self.note("pipelined: %d of %d requests in one write answered, the connection then idles "
                      "until the keep-alive timeout" % (len(got), len(reqs)), data[:160])

    def beside(self):
        """Beside the main loop: 3 slowloris, idle and truncated connections left open, then
        pipelined connections, then the streams again."""
        self.seed_thread(99)
        threads = [threading.Thread(target=self.slowloris, args=(4 + 2 * i,)) for i in range(3)]
        for data in (b"", b"GET /api/state HTTP/1.1\r\nHost: x\r\n", b"POST /api/con",
                     b"POST /api/control HTTP/1.1\r\nContent-Length: 19\r\n\r\n{\"comm"):
            threads.append(threading.Thread(target=self.left_open,
                                            args=("idle connection" if not data else "truncated, left open", data)))
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for round in range(2):
            group = [threading.Thread(target=self.pipelined_thread, args=(10 * round + k,)) for k in range(4)]
            for t in group:
                t.start()
            for t in group:
                t.join()
        self.streams(extra=2)

    def pipelined_thread(self, k):
        self.seed_thread(200 + k)
        self.pipelined()

    def abrupt(self):
        """Connections that end at once: EOF before any byte, a reset, a reset mid-body."""
        for how in ("EOF at once", "reset", "reset mid-body"):
            try:
                s = self.connect(2)
                if how == "EOF at once":
                    s.shutdown(socket.SHUT_WR)
                    s.recv(100)
                else:
                    if how == "reset mid-body":
                        s.sendall(b"POST /api/control HTTP/1.1\r\nContent-Length: 500\r\n\r\n{\"x")
                    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
                s.close()
            except OSError:
                pass
            self.count("abrupt end (" + how + ")", None)


def main():
    args = sys.argv[1:]
    if len(args) < 2 or len(args) % 2:
        raise SystemExit(__doc__)
    port, token = int(args[0]), args[1]
    opts = {"--seed": 1, "--requests": 3000, "--seconds": 60, "--clients": 4}
    for i in range(2, len(args), 2):
        if args[i] not in opts:
            raise SystemExit(__doc__)
        opts[args[i]] = int(args[i + 1])
    f = Fuzz(port, token, opts["--seed"])
    f.seed_thread(0)
    t0 = time.time()
    if f.state("at start") is None:
        print("http_fuzz: no snapshot at start: %s" % f.violations)
        return 1
    f.streams(extra=4)
    side = threading.Thread(target=f.beside)
    side.start()
    sent = [0]
    budget = t0 + opts["--seconds"]

    def client(k):
        f.seed_thread(k + 1)
        while time.time() < budget:
            with f.lock:
                if sent[0] >= opts["--requests"]:
                    return
                sent[0] += 1
                n = sent[0]
            f.one()
            if n % 250 == 0:
                f.state("after %d requests" % n)
                f.abrupt()

    clients = [threading.Thread(target=client, args=(k,)) for k in range(opts["--clients"])]
    for t in clients:
        t.start()
    for t in clients:
        t.join()
    side.join()
    final = f.state("at the end")
    print("http_fuzz: %d requests (seed %d, %d clients) and the phases beside them in %.1f s; a world "
          "member in %d snapshots, the evaluation active: %s"
          % (sent[0], opts["--seed"], opts["--clients"], time.time() - t0, f.world_members_seen,
             f.eval_active_seen))
    print("  %-52s %6s %8s" % ("category", "sent", "answered"))
    for cat, (n, a) in sorted(f.counts.items()):
        print("  %-52s %6d %8d" % (cat, n, a))
    print("  statuses: " + ", ".join("%s x%d" % (k, v) for k, v in sorted(f.statuses.items(), key=str)))
    print("  successful control responses (2xx to POST /api/control): %d" % f.control_ok)
    if sent[0] < opts["--requests"]:
        f.violate("only %d of %d requests in the %d s budget" % (sent[0], opts["--requests"], opts["--seconds"]))
    if f.control_ok:
        f.violate("%d control commands succeeded without the token" % f.control_ok)
    if final is None:
        f.violate("no valid snapshot at the end")
    for title, table in (("notes (not against docs/serve-api.md)", f.notes), ("VIOLATIONS", f.violations)):
        if table:
            print("http_fuzz: " + title)
        for kind, (n, example) in sorted(table.items()):
            print("  %dx %s" % (n, kind))
            if example:
                print("     e.g. %r" % example)
    if f.violations:
        return 1
    print("http_fuzz: no violations")
    return 0


if __name__ == "__main__":
    sys.exit(main())
