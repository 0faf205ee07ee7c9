#!/usr/bin/env python3
"""End-to-end: kill -9 of the daemon in the middle of a 10 000-run sweep
POST leaves the whole sweep or nothing of it (issue 10).

  e2e_sweep_crash.py HERTZCHAIND

Each round starts a daemon on a fresh database, sends the POST on a raw
socket and kills the daemon with SIGKILL at some moment of it: when the
write-ahead log starts growing (the transaction is writing pages), when it
has grown by several MB, and at fixed fractions of the time a complete
POST took.  Then, on the file the dead daemon left: integrity_check is
"ok", and either no sweep, no run and no job exist, or exactly one sweep
with all 10 000 runs, each with its queued job; never a run without a job
(which the API reports as "refused").  At least one kill must land before
the reply (or the test proves nothing), and a restarted daemon serves the
database it finds.
"""
import json
import os
import signal
import socket
import sqlite3
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "daemon"))
from e2e_util import Daemon, check, run_tests, spec

N_SIDE = 100           # 100 x 100 points = 10 000 runs


def request_10k():
    base = spec(n=10, t_end_us=100.0, name="crash", cache=False,
                record={"every_us": 10.0}, analyses=[])
    return {"name": "crash", "base": base, "axes": [
        {"paths": ["chain.n"], "values": list(range(2, 2 + N_SIDE))},
        {"paths": ["t_end_us"], "values": [100.0 + k for k in range(N_SIDE)]}]}


def send_post(d, body):
    """Send the POST on a raw socket; return it (the reply is read later,
    or never)."""
    sock = socket.create_connection(("127.0.0.1", d.port), timeout=600)
    sock.sendall(("POST /v1/sweeps HTTP/1.1\r\nHost: x\r\n"
                  "Authorization: Bearer %s\r\n"
                  "Content-Type: application/json\r\n"
                  "Content-Length: %d\r\n\r\n" % (d.admin_token, len(body))
                  ).encode() + body)
    return sock


def replied(sock):
    """Whether a reply's status line arrived (non-blocking)."""
    sock.setblocking(False)
    try:
        return len(sock.recv(16)) > 0
    except (BlockingIOError, ConnectionError, OSError):
        return False


def wal_size(d):
    try:
        return os.path.getsize(d.db + "-wal")
    except OSError:
        return 0


def inspect(db):
    """(integrity, sweeps, runs, runs without a job, jobs, queued jobs)."""
    con = sqlite3.connect(db, timeout=30)
    try:
        integrity = con.execute("PRAGMA integrity_check").fetchone()[0]
        q = lambda sql: con.execute(sql).fetchone()[0]  # noqa: E731
        return (integrity, q("SELECT count(*) FROM sweeps"),
                q("SELECT count(*) FROM sweep_runs"),
                q("SELECT count(*) FROM sweep_runs WHERE job_id IS NULL"),
                q("SELECT count(*) FROM jobs"),
                q("SELECT count(*) FROM jobs WHERE state = 'queued'"))
    finally:
        con.close()


def whole_or_nothing(db, what):
    integrity, sweeps, runs, jobless, jobs, queued = inspect(db)
    check(integrity == "ok", "%s: integrity_check: %s" % (what, integrity))
    n = N_SIDE * N_SIDE
    nothing = (sweeps, runs, jobs) == (0, 0, 0)
    # Once committed the jobs are queued and the worker may have run some.
    whole = (sweeps, runs, jobless, jobs) == (1, n, 0, n) and queued <= n
    check(nothing or whole, "%s: neither the whole sweep nor nothing: "
          "%d sweeps, %d runs (%d without a job), %d jobs (%d queued)"
          % (what, sweeps, runs, jobless, jobs, queued))
    return "whole" if whole else "nothing"


def start(exe, tmp, k):
    """A daemon with one worker, and the queue limit raised so that no run
    is refused."""
    sub = os.path.join(tmp, "round%d" % k)
    os.makedirs(sub)
    return Daemon(exe, sub, workers=1,
                  extra=["--max-queued", "100000"]).start()


def test_kill9_mid_post(exe, tmp):
    body = json.dumps(request_10k()).encode()
    # A complete POST first: how long it takes here and now, and the whole
    # sweep is what it leaves.
    d = start(exe, tmp, 0)
    t0 = time.time()
    sock = send_post(d, body)
    sock.settimeout(600)
    first = sock.recv(64)
    full = time.time() - t0
    sock.close()
    check(first.startswith(b"HTTP/1.1 201"), "complete POST: %r" % first)
    d.kill9()
    check(whole_or_nothing(d.db, "after the reply") == "whole",
          "a replied POST left its whole sweep")
    print("# a complete 10 000-run POST took %.2f s here" % full)

    outcomes, before_reply = [], 0
    triggers = [("wal>0", 1), ("wal>4MB", 4 << 20)] + [
        ("t=%.2f" % f, f) for f in (0.2, 0.4, 0.6, 0.8, 0.95)]
    for k, (name, arg) in enumerate(triggers, start=1):
        d = start(exe, tmp, k)
        base = wal_size(d)
        t0 = time.time()
        sock = send_post(d, body)
        if name.startswith("wal"):
            while wal_size(d) < base + arg and time.time() - t0 < 3 * full:
                time.sleep(0.002)
        else:
            time.sleep(arg * full)
        got_reply = replied(sock)
        d.proc.send_signal(signal.SIGKILL)
        d.proc.wait()
        d.proc.stdout.close()
        d.proc = None
        sock.close()
        before_reply += not got_reply
        outcome = whole_or_nothing(d.db, "kill -9 at %s" % name)
        outcomes.append("%s: %s%s" % (name, outcome,
                                      "" if got_reply else " (no reply yet)"))
        # A restarted daemon serves what it finds: no run is "refused".
        d.start()
        sws = d.api("GET", "/v1/sweeps")["sweeps"]
        for sw in sws:
            check(sw["progress"]["failed"] == 0, "refused runs after a crash: "
                  "%s" % sw["progress"])
        check(d.stop() == 0, "restarted daemon exits cleanly")
    print("# " + "; ".join(outcomes))
    check(before_reply >= 1, "no kill landed before the reply: %s" % outcomes)


if __name__ == "__main__":
    run_tests([test_kill9_mid_post], sys.argv[1])
