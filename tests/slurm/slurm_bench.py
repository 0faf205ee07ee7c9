#!/usr/bin/env python3
# hertzchain — benchmark of the Slurm executor (issue 13): a 200-run sweep
# through Slurm against the same sweep on the local pool (wall-time ratio),
# and the Slurm client calls per minute, which must not grow with the
# number of jobs in flight.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# usage: slurm_bench.py HERTZCHAIND [RUNS]
# Prints figures; fails (exit 1) only when a sweep does not complete or the
# squeue rate grows with the jobs in flight.  Uses SLURM_CONF's cluster or
# starts one (tests/slurm/cluster.sh) like the e2e test.
import os
import shutil
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
sys.path.insert(0, HERE)

from e2e_util import Daemon, Failure, check  # noqa: E402
from slurm_util import ensure_cluster  # noqa: E402


def sweep_request(runs, tag):
    # Small, distinct runs (cache off): ~0.1-0.3 s of engine time each.
    return {"name": "bench-%s" % tag,
            "base": {"chain": {"n": 30}, "t_end_us": 20000.0, "cache": False},
            "axes": [{"paths": ["chain.radius_mm"],
                      "values": [3.0 + 0.01 * k for k in range(runs)]}]}


def metrics(d):
    status, _, text = d.request("GET", "/metrics", token=d.admin_token)
    check(status == 200, "metrics: %d" % status)
    out = {}
    for line in text.splitlines():
        if line.startswith("hertzchain_slurm_calls_total{command=\""):
            cmd = line.split('"')[1]
            out[cmd] = float(line.rsplit(" ", 1)[1])
        elif line.startswith("hertzchain_slurm_jobs_in_flight "):
            out["in_flight"] = float(line.rsplit(" ", 1)[1])
    return out


def run_sweep(d, runs, tag, sample=None):
    """Submit, wait, return (wall seconds, samples of (t, metrics))."""
    t0 = time.time()
    sw = d.api("POST", "/v1/sweeps", sweep_request(runs, tag), expect=201)
    samples = []
    while True:
        sw = d.api("GET", "/v1/sweeps/%d" % sw["id"])
        if sample:
            samples.append((time.time() - t0, sample(d)))
        if sw["state"] in ("succeeded", "partial", "failed", "cancelled"):
            break
        time.sleep(0.5)
    wall = time.time() - t0
    check(sw["state"] == "succeeded",
          "sweep %s: %s %s" % (tag, sw["state"], sw["progress"]))
    return wall, samples


def squeue_rate(samples, pick):
    """squeue calls per minute over the samples whose in-flight count
    satisfies pick."""
    sel = [(t, m) for t, m in samples if pick(m.get("in_flight", 0))]
    if len(sel) < 2 or sel[-1][0] - sel[0][0] < 5:
        return None, 0
    dt = sel[-1][0] - sel[0][0]
    calls = sel[-1][1]["squeue"] - sel[0][1]["squeue"]
    return 60.0 * calls / dt, dt


def main():
    exe = sys.argv[1]
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    ensure_cluster()
    tmp = tempfile.mkdtemp(prefix="hc-slurm-bench-")
    try:
        ncpu = os.cpu_count() or 1
        local = Daemon(exe, os.path.join(tmp, "local"), workers=ncpu)
        os.makedirs(local.tmpdir)
        local.start()
        t_local, _ = run_sweep(local, runs, "local")
        local.stop()

        poll_s = 1.0
        sd = os.path.join(tmp, "slurm")
        os.makedirs(os.path.join(sd, "spool"))
        slurm = Daemon(exe, sd, extra=[
            "--executor", "slurm", "--slurm-spool", os.path.join(sd, "spool"),
            "--slurm-poll-s", str(poll_s), "--slurm-max-in-flight",
            str(runs)])
        slurm.start()
        m0 = metrics(slurm)
        t_slurm, samples = run_sweep(slurm, runs, "slurm", metrics)
        m1 = metrics(slurm)
        slurm.stop()

        calls = {k: m1.get(k, 0) - m0.get(k, 0)
                 for k in ("sbatch", "squeue", "scancel")}
        minutes = t_slurm / 60.0
        hi, hi_dt = squeue_rate(samples, lambda n: n >= runs * 0.5)
        lo, lo_dt = squeue_rate(samples, lambda n: 0 < n < runs * 0.25)
        print("machine: %d CPUs (shared; figures under contention vary), "
              "one-node Slurm cluster with %d CPUs" % (ncpu, ncpu))
        print("%d-run sweep, local pool (%d workers): %.1f s" %
              (runs, ncpu, t_local))
        print("%d-run sweep, Slurm executor (one job array, poll %.1f s): "
              "%.1f s" % (runs, poll_s, t_slurm))
        print("wall time ratio Slurm / local: %.2f" % (t_slurm / t_local))
        print("Slurm client calls: sbatch %d, squeue %d, scancel %d over "
              "%.1f min = %.1f calls/min (squeue %.1f/min; the poll allows "
              "at most %.0f/min)" %
              (calls["sbatch"], calls["squeue"], calls["scancel"], minutes,
               sum(calls.values()) / minutes, calls["squeue"] / minutes,
               60.0 / poll_s))
        if hi is not None and lo is not None:
            print("squeue calls/min with >= %d jobs in flight: %.1f (over "
                  "%.0f s); with < %d in flight: %.1f (over %.0f s); ratio "
                  "%.2f" % (runs // 2, hi, hi_dt, runs // 4, lo, lo_dt,
                            hi / lo))
            check(hi <= lo * 1.5 + 1,
                  "the squeue rate does not grow with the jobs in flight")
        check(calls["sbatch"] == 1, "the sweep was one sbatch (one array)")
        check(calls["squeue"] / minutes <= 60.0 / poll_s + 1,
              "at most one squeue per poll interval")
    except Failure as e:
        print("FAILED: %s" % e)
        sys.exit(1)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
