#!/usr/bin/python3
"""Benchmark: POST /v1/sweeps of a 10 000-run sweep against the real
hertzchaind (issue 10: the reply within 1.5 s on the 2-core machine; it
took about 20 s when each run was its own transaction and fsync).

The sweep is a 100 × 100 product (chain.n × t_end_us) of small specs, so
every run is a distinct queued job (--max-queued above 10 000: no run is
refused).  Prints the POST's wall time (which includes building the 201
reply: the whole sweep document), runs per second, the reply's size, and
a GET of the same sweep for comparison; then checks that the database
holds the 10 000 jobs.  The machine is shared: say so with the figures
(the load average is printed, and the CPU seconds the HTTP threads spent,
which contention inflates far less than the wall time).  A benchmark, not a timed test: it fails
only when the daemon cannot be driven.

Usage: sweep_submit_bench.py HERTZCHAIND [REPEATS]
"""
import json
import os
import shutil
import sqlite3
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "daemon"))
from e2e_util import Daemon, spec  # noqa: E402


def request_10k(tag):
    base = spec(n=10, t_end_us=100.0, name="bench", cache=False,
                record={"every_us": 10.0}, analyses=[])
    return {"name": "bench %s" % tag, "base": base, "axes": [
        {"paths": ["chain.n"], "values": list(range(2, 102))},
        {"paths": ["t_end_us"], "values": [100.0 + k for k in range(100)]}]}


def cpu_seconds(pid, prefix=None):
    """CPU seconds (user + system) of the process's threads, or of those
    whose name starts with prefix (libmicrohttpd's "MHD-…": the handlers)."""
    total = 0
    tick = os.sysconf("SC_CLK_TCK")
    for tid in os.listdir("/proc/%d/task" % pid):
        try:
            with open("/proc/%d/task/%s/stat" % (pid, tid)) as f:
                text = f.read()
        except OSError:
            continue
        comm = text[text.index("(") + 1:text.rindex(")")]
        if prefix and not comm.startswith(prefix):
            continue
        fields = text.rsplit(")", 1)[1].split()
        total += int(fields[11]) + int(fields[12])
    return total / tick


def main():
    exe = sys.argv[1]
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    tmp = tempfile.mkdtemp(prefix="hc-bench-")
    d = Daemon(exe, tmp, workers=1, extra=["--max-queued", "100000"]).start()
    try:
        print("load average before: %.2f %.2f %.2f" % os.getloadavg())
        posts = []
        for k in range(repeats):
            body = json.dumps(request_10k(k))
            c0 = cpu_seconds(d.proc.pid, "MHD")
            t0 = time.time()
            st, _, raw = d.request("POST", "/v1/sweeps", body=body,
                                   token=d.admin_token, timeout=300, raw=True)
            # The POST has returned once its whole reply is read; parsing
            # 25 MB in Python is the client's time, not the daemon's.
            dt = time.time() - t0
            cpu = cpu_seconds(d.proc.pid, "MHD") - c0
            doc = json.loads(raw)
            if st != 201:
                print("POST /v1/sweeps: %d %s" % (st, str(doc)[:300]))
                return 1
            n = doc["n_runs"]
            refused = sum(1 for p in doc["points"] for r in p["runs"]
                          if r["state"] == "refused")
            posts.append(dt)
            print("POST /v1/sweeps, %d runs: %.3f s wall (%.0f runs/s), "
                  "%.3f s CPU of the HTTP threads, %d refused, reply %.1f MB"
                  % (n, dt, n / dt, cpu, refused, len(raw) / 1e6))
            t0 = time.time()
            st, _, _ = d.request("GET", "/v1/sweeps/%d" % doc["id"],
                                 token=d.admin_token, timeout=300, raw=True)
            print("GET  /v1/sweeps/%d: %.3f s" % (doc["id"], time.time() - t0))
        print("load average after: %.2f %.2f %.2f" % os.getloadavg())
        con = sqlite3.connect(d.db, timeout=30)
        jobs = con.execute("SELECT count(*) FROM jobs").fetchone()[0]
        con.close()
        print("jobs stored: %d (expected %d)" % (jobs, 10000 * repeats))
        print("best POST: %.3f s (goal <= 1.5 s)" % min(posts))
        return 0 if jobs == 10000 * repeats else 1
    finally:
        d.stop()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
