#!/usr/bin/python3
"""Benchmark of stored and streamed series (issue 11, items 2, 6 and 7),
against a real hertzchaind on a loopback port with a real SQLite file.

1. Compression: an explicit full-rate job (38 grains, series every 1 us,
   KE density every 10 us, 300 000 us) and the bytes its chunks take in the
   database (data, steps and summaries) against their raw size (8 bytes per
   value and per step).  Goal: <= 45 %.
2. Streaming: a job of 10^6 series rows; four concurrent full CSV downloads
   (curl), the daemon's RSS sampled every 5 ms meanwhile.  Goals: the RSS
   rises by <= 64 MB in all, >= 100 MB/s of CSV in total.  Then the same
   four as .npy (format=npy): rows/s against the CSV's, RSS.
3. Decimation: GET series?max_points=2000 of those 10^6 rows, 30 times.
   Goal: <= 20 ms.
4. The load test's clients (e2e_load.py: 32 x 200 mixed requests, their
   decimated reads on the 10^6-row job), then the downloads again; the
   daemon's RSS after all that.  Goal: <= 512 MB.

Prints the figures (a benchmark: it fails only when the daemon cannot be
driven or answers wrongly, never on the timings, which depend on the
machine's load; say how loaded it was when quoting them).

Usage: stream_bench.py HERTZCHAIND
"""
import http.client
import os
import shutil
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
from e2e_util import Daemon, check  # noqa: E402
import e2e_load  # noqa: E402


def rss_mb(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def stored_ratio(db_path, job):
    db = sqlite3.connect(db_path)
    rows = db.execute(
        "SELECT c.stream, sum(c.nrows * (s.ncols + 1) * 8),"
        " sum(length(c.steps) + length(c.data)),"
        " sum(coalesce(length(m.summary), 0) + coalesce(length(m.coarse), 0)),"
        " sum(c.nrows), s.ncols"
        " FROM chunks c JOIN streams s ON s.job_id = c.job_id"
        " AND s.stream = c.stream LEFT JOIN chunk_meta m ON m.chunk_id = c.id"
        " WHERE c.job_id = ? GROUP BY c.stream ORDER BY c.stream",
        (job,)).fetchall()
    db.close()
    return rows


def downloads(d, job, n, url_query):
    """n concurrent curl downloads; returns (bytes, seconds, peak RSS)."""
    url = "http://127.0.0.1:%d/v1/jobs/%d/series?%s" % (d.port, job,
                                                        url_query)
    peak = [rss_mb(d.proc.pid)]
    stop = threading.Event()

    def sample():
        while not stop.is_set():
            peak[0] = max(peak[0], rss_mb(d.proc.pid))
            time.sleep(0.005)

    sampler = threading.Thread(target=sample)
    sampler.start()
    t0 = time.time()
    procs = [subprocess.Popen(
        ["curl", "-sS", "-o", "/dev/null", "-w", "%{http_code} %{size_download}",
         "-H", "Authorization: Bearer " + d.admin_token, url],
        stdout=subprocess.PIPE, text=True) for _ in range(n)]
    outs = [p.communicate()[0].split() for p in procs]
    elapsed = time.time() - t0
    stop.set()
    sampler.join()
    for o in outs:
        check(o and o[0] == "200", "download answered %s" % o)
    return sum(int(o[1]) for o in outs), elapsed, peak[0]


def main():
    exe = sys.argv[1]
    if not shutil.which("curl"):
        print("curl not found (Debian package curl)")
        return 77
    tmp = tempfile.mkdtemp(prefix="hc-stream-bench-")
    d = Daemon(exe, tmp, workers=2, extra=["--max-queued", "10000"]).start()
    try:
        walls = {"left": {"d_prefactor": 19}, "right": {"d_prefactor": 19}}
        full = {"name": "full rate", "chain": {"n": 38}, "walls": walls,
                "t_end_us": 300000.0, "dt_us": 0.01,
                "record": {"every_us": 1.0, "ke_density_every_us": 10.0},
                "analyses": [], "cache": False}
        big = {"name": "1e6 rows", "chain": {"n": 38}, "walls": walls,
               "t_end_us": 999999.0, "dt_us": 0.1,
               "record": {"every_us": 1.0, "ke_density_every_us": 0},
               "analyses": [], "cache": False}
        t0 = time.time()
        jf = d.api("POST", "/v1/jobs", full, expect=201)["id"]
        jb = d.api("POST", "/v1/jobs", big, expect=201)["id"]
        check(d.wait_state(jf, ("succeeded", "failed"), timeout=1800)["state"]
              == "succeeded", "the full-rate job succeeded")
        check(d.wait_state(jb, ("succeeded", "failed"), timeout=1800)["state"]
              == "succeeded", "the 10^6-row job succeeded")
        print("# jobs ran in %.1f s" % (time.time() - t0))

        print("## 1. compression: full-rate job, N = 38, 300 000 us")
        raw_all = stored_all = 0
        names = {0: "series", 1: "ke_density"}
        for stream, raw, stored, summ, nrows, ncols in stored_ratio(d.db, jf):
            raw_all += raw
            stored_all += stored + summ
            print("%-12s %7d rows x %2d cols: raw %10d B, data+steps %10d B,"
                  " summaries %8d B: %.1f %% of raw (%.2fx)"
                  % (names.get(stream, stream), nrows, ncols, raw, stored,
                     summ, 100.0 * (stored + summ) / raw,
                     raw / (stored + summ)))
        print("all streams: %d of %d B = %.1f %% of raw (goal <= 45 %%)"
              % (stored_all, raw_all, 100.0 * stored_all / raw_all))

        print("## 2. four concurrent full CSV downloads of 10^6 rows")
        base = rss_mb(d.proc.pid)
        nbytes, secs, peak = downloads(d, jb, 4, "max_points=0&format=csv")
        print("%d B in %.2f s: %.0f MB/s in total (goal >= 100); RSS %.1f MB"
              " before, peak %.1f MB: +%.1f MB (goal <= 64)"
              % (nbytes, secs, nbytes / secs / 1e6, base, peak, peak - base))
        check(nbytes > 4 * 1e6 * 100, "the downloads are whole")

        print("## 2b. the same four downloads as NumPy .npy (format=npy)")
        base = rss_mb(d.proc.pid)
        nb_npy, secs_npy, peak = downloads(d, jb, 4, "max_points=0&format=npy")
        rows = 4 * 1000000
        print("%d B in %.2f s: %.0f MB/s, %.2f M rows/s in total (CSV %.2f M"
              " rows/s: npy %.2fx as fast, %.2fx the bytes); RSS %.1f MB"
              " before, peak %.1f MB: +%.1f MB"
              % (nb_npy, secs_npy, nb_npy / secs_npy / 1e6,
                 rows / secs_npy / 1e6, rows / secs / 1e6, secs / secs_npy,
                 nb_npy / nbytes, base, peak, peak - base))
        check(nb_npy >= rows * 12 * 8, "the .npy downloads are whole")

        print("## 3. decimated read of 10^6 rows, max_points = 2000")
        conn = http.client.HTTPConnection("127.0.0.1", d.port, timeout=60)
        auth = {"Authorization": "Bearer " + d.admin_token}
        times = []
        for _ in range(30):
            t = time.perf_counter()
            conn.request("GET", "/v1/jobs/%d/series?max_points=2000" % jb,
                         headers=auth)
            r = conn.getresponse()
            body = r.read()
            times.append(1e3 * (time.perf_counter() - t))
            check(r.status == 200 and b'"decimated":true' in body,
                  "a decimated reply")
        conn.close()
        print("median %.1f ms, min %.1f ms, max %.1f ms (goal <= 20 ms)"
              % (statistics.median(times), min(times), max(times)))

        print("## 4. the load test's clients, then the downloads again")
        errors, counts, threads = [], [], []
        t0 = time.time()
        for c in range(e2e_load.CLIENTS):
            t = threading.Thread(target=e2e_load.client, args=(
                d.port, d.admin_token, c % 2 == 0, [jb, jf], c, errors,
                counts))
            threads.append(t)
            t.start()
        for t in threads:
            t.join()
        print("%d requests in %.1f s, %d errors; RSS %.1f MB"
              % (sum(sum(c.values()) for c in counts), time.time() - t0,
                 len(errors), rss_mb(d.proc.pid)))
        check(not errors, "load errors: %s" % errors[:3])
        nbytes, secs, peak = downloads(d, jb, 4, "max_points=0&format=csv")
        print("downloads again: %.0f MB/s, peak RSS %.1f MB; after: %.1f MB"
              " (goal <= 512)" % (nbytes / secs / 1e6, peak,
                                  rss_mb(d.proc.pid)))
    finally:
        d.stop()
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
