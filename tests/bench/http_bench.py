#!/usr/bin/python3
"""Benchmark: GET /v1/jobs/{id} at 64 concurrent connections (wrk) against
a real hertzchaind whose workers are all busy integrating.

Goal (issue 4): >= 5000 requests/s and p99 < 20 ms on the 2-core machine.
Prints the figures; a benchmark, not a timed test: it fails only when the
daemon cannot be driven (non-2xx replies, wrk missing).

Usage: http_bench.py HERTZCHAIND [SECONDS]
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "daemon"))
from e2e_util import Daemon, spec  # noqa: E402


def main():
    exe = sys.argv[1]
    seconds = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    wrk = shutil.which("wrk")
    if not wrk:
        print("wrk not found (Debian package wrk)")
        return 77
    tmp = tempfile.mkdtemp(prefix="hc-bench-")
    d = Daemon(exe, tmp, workers=2).start()
    try:
        long_spec = spec(n=38, t_end_us=2e6, cache=False,
                         record={"every_us": 10.0})
        ids = [d.api("POST", "/v1/jobs", dict(long_spec, name="busy%d" % k),
                     expect=201)["id"] for k in range(2)]
        for j in ids:
            d.wait_state(j, ("running",))
        url = "http://127.0.0.1:%d/v1/jobs/%d" % (d.port, ids[0])
        out = subprocess.run([wrk, "-t2", "-c64", "-d%ds" % seconds,
                              "--latency", "-H",
                              "Authorization: Bearer " + d.admin_token, url],
                             capture_output=True, text=True, check=True)
        print(out.stdout)
        rps = float(re.search(r"Requests/sec:\s+([\d.]+)", out.stdout)[1])
        p99 = re.search(r"99%\s+([\d.]+)(us|ms|s)", out.stdout)
        p99_ms = float(p99[1]) * {"us": 1e-3, "ms": 1.0, "s": 1e3}[p99[2]]
        non2xx = re.search(r"Non-2xx or 3xx responses:\s+(\d+)", out.stdout)
        busy = all(d.api("GET", "/v1/jobs/%d" % j)["state"] == "running"
                   for j in ids)
        print("GET /v1/jobs/{id}, 64 connections, %ds, workers busy: %s"
              % (seconds, busy))
        print("requests/s: %.0f  (goal >= 5000)" % rps)
        print("p99 latency: %.2f ms  (goal < 20 ms)" % p99_ms)
        for j in ids:
            d.api("POST", "/v1/jobs/%d/cancel" % j)
        if non2xx:
            print("non-2xx replies: %s" % non2xx[1])
            return 1
        return 0
    finally:
        d.stop()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
