"""Shared helpers of the end-to-end tests: start the real hertzchaind on an
ephemeral loopback port with a real SQLite file, and talk HTTP to it.

Python standard library only (http.client, subprocess, sqlite3 for reading
the database the daemon wrote).
"""
import http.client
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time


# Wall-clock limits of the tests are multiplied by this (HC_TEST_TIME_SCALE,
# default 1): .ci/run sets 10 for the ThreadSanitizer build, whose daemon
# runs 10-20x slower.  A latency promise (a cancel within a second) is
# checked at its real figure natively; under a sanitizer only that it holds.
TIME_SCALE = float(os.environ.get("HC_TEST_TIME_SCALE", "1") or "1")


class Failure(Exception):
    pass


# Daemons started by the running test, killed by run_tests whatever happens.
_live = []


def check(cond, what):
    """Fail the test with what unless cond holds."""
    if not cond:
        raise Failure(what)


class Daemon:
    """One hertzchaind serve process on 127.0.0.1:0 with its own database,
    XDG folders and web folder in a temporary directory."""

    def __init__(self, exe, tmpdir, workers=1, extra=(), web=None):
        self.exe = exe
        self.tmpdir = tmpdir
        self.db = os.path.join(tmpdir, "test.db")
        self.workers = workers
        self.extra = list(extra)
        self.web = web
        self.proc = None
        self.port = None
        self.admin_token = None
        self.stdout_lines = []

    def env(self):
        env = dict(os.environ)
        env["XDG_CONFIG_HOME"] = os.path.join(self.tmpdir, "config")
        env["XDG_DATA_HOME"] = os.path.join(self.tmpdir, "data")
        env["HOME"] = self.tmpdir
        return env

    def start(self, timeout=20):
        args = [self.exe, "serve", "--listen", "127.0.0.1:0", "--db",
                self.db, "--workers", str(self.workers)] + self.extra
        if not os.path.exists(self.db):
            args.append("--init")   # an explicit --db is never made up
        if self.web:
            args += ["--web", self.web]
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE,
                                     stderr=open(os.path.join(
                                         self.tmpdir, "daemon.log"), "ab"),
                                     env=self.env(), text=True)
        _live.append(self.proc)
        deadline = time.time() + timeout * TIME_SCALE
        while time.time() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                raise Failure("daemon exited before listening (rc %s); log:\n%s"
                              % (self.proc.wait(), self.log()))
            self.stdout_lines.append(line)
            if line.startswith("admin token: "):
                self.admin_token = line.split(": ", 1)[1].strip()
            # stdout is a pipe here, so the daemon writes the first-start
            # token to files and names them instead of printing it.
            if line.startswith("token written to ") and \
                    self.admin_token is None:
                path = line[len("token written to "):].rsplit(" (", 1)[0]
                with open(path) as f:
                    self.admin_token = f.read().strip()
            if line.startswith(("listening on http://127.0.0.1:",
                                "listening on https://127.0.0.1:")):
                self.port = int(line.rsplit(":", 1)[1])
                break
        else:
            raise Failure("daemon did not print its URL in %ds" % timeout)
        if self.admin_token is None:
            # Not a first start: the token file written by the first one.
            path = os.path.join(self.tmpdir, "config", "hertzchain", "token")
            with open(path) as f:
                self.admin_token = f.read().strip()
        return self

    def log(self):
        try:
            with open(os.path.join(self.tmpdir, "daemon.log")) as f:
                return f.read()[-4000:]
        except OSError:
            return ""

    def stop(self, sig=signal.SIGTERM, timeout=30):
        """Send sig and wait; returns the exit code."""
        if self.proc is None:
            return None
        self.proc.send_signal(sig)
        try:
            rc = self.proc.wait(timeout * TIME_SCALE)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            raise Failure("daemon did not exit within %ds of signal %d"
                          % (timeout, sig))
        self.proc.stdout.close()
        self.proc = None
        return rc

    def kill9(self):
        self.proc.kill()
        self.proc.wait()
        self.proc.stdout.close()
        self.proc = None

    def request(self, method, path, body=None, token=None,
                content_type="application/json", headers=None, raw=False,
                timeout=30):
        """One request on a fresh connection; returns (status, headers,
        parsed JSON or text)."""
        conn = http.client.HTTPConnection("127.0.0.1", self.port,
                                          timeout=timeout * TIME_SCALE)
        h = dict(headers or {})
        if token:
            h["Authorization"] = "Bearer " + token
        data = None
        if body is not None:
            data = body if isinstance(body, (bytes, str)) else json.dumps(body)
            if isinstance(data, str):
                data = data.encode()
            if content_type:
                h["Content-Type"] = content_type
        conn.request(method, path, body=data, headers=h)
        resp = conn.getresponse()
        payload = resp.read()
        conn.close()
        ctype = resp.getheader("Content-Type", "")
        if raw:
            return resp.status, resp, payload
        if ctype.startswith("application/json"):
            return resp.status, resp, json.loads(payload)
        return resp.status, resp, payload.decode("utf-8", "replace")

    def api(self, method, path, body=None, token=None, expect=200, **kw):
        """A request whose status must be expect; returns the document."""
        status, resp, doc = self.request(method, path, body,
                                         token or self.admin_token, **kw)
        if status != expect:
            raise Failure("%s %s: expected %d, got %d: %s\nlog:\n%s"
                          % (method, path, expect, status, doc, self.log()))
        return doc

    def wait_state(self, job_id, states, token=None, timeout=60):
        """Poll the job until its state is one of states."""
        deadline = time.time() + timeout * TIME_SCALE
        while time.time() < deadline:
            job = self.api("GET", "/v1/jobs/%d" % job_id, token=token)
            if job["state"] in states:
                return job
            time.sleep(0.05)
        raise Failure("job %d did not reach %s in %ds (last: %s)"
                      % (job_id, states, timeout, job))

    def jobs_rows(self):
        """Rows of the jobs table, read straight from the database file."""
        con = sqlite3.connect(self.db, timeout=10)
        try:
            return con.execute("SELECT count(*) FROM jobs").fetchone()[0]
        finally:
            con.close()


def spec(n=10, t_end_us=2000.0, name="tiny", **extra):
    """A small valid v1 spec: n steel grains, the paper's kick."""
    s = {"name": name, "chain": {"n": n}, "t_end_us": t_end_us}
    s.update(extra)
    return s


def error_of(doc):
    """The error object of an error reply, checked for the contract's
    shape."""
    check(isinstance(doc, dict) and "error" in doc,
          "error reply has no error object: %r" % (doc,))
    e = doc["error"]
    check(isinstance(e.get("code"), str) and isinstance(e.get("message"), str),
          "error object lacks code/message: %r" % (e,))
    return e


def run_tests(tests, exe):
    """Run each test function with a fresh temporary directory; print TAP-ish
    lines; exit non-zero on the first failure."""
    failed = 0
    for t in tests:
        tmp = tempfile.mkdtemp(prefix="hc-e2e-")
        t0 = time.time()
        try:
            t(exe, tmp)
            print("ok - %s (%.1fs)" % (t.__name__, time.time() - t0))
            shutil.rmtree(tmp, ignore_errors=True)
        except Exception as e:  # noqa: BLE001 - report every failure
            failed += 1
            print("not ok - %s: %s: %s (files kept in %s)"
                  % (t.__name__, type(e).__name__, e, tmp))
        finally:
            for p in _live:
                if p.poll() is None:
                    p.kill()
                    p.wait()
            del _live[:]
        sys.stdout.flush()
    sys.exit(1 if failed else 0)
