#!/usr/bin/env python3
# hertzchain — benchmark of the Slurm executor (issue 13): a 200-run sweep
# through Slurm against the same sweep on the local pool (wall-time ratio),
# and the Slurm client calls per minute, which must not grow with the
# number of jobs in flight.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# usage: slurm_bench.py HERTZCHAIND [POINTS [REPLICAS [T_END_US]]]
# With REPLICAS > 1 each point is an ensemble job (one Slurm array each):
# 28 points x 5 replicas is the paper's Fig. 4 with error bars (140 runs).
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


def sweep_request(points, tag, replicas=1, t_end_us=20000.0):
    # Small, distinct runs (cache off): ~0.1-0.3 s of engine time each.
    req = {"name": "bench-%s" % tag,
           "base": {"chain": {"n": 30}, "t_end_us": t_end_us, "cache": False},
           "axes": [{"paths": ["chain.radius_mm"],
                     "values": [3.0 + 0.01 * k for k in range(points)]}]}
    if replicas > 1:
        req["replicas"] = replicas
        req["replica_perturbation"] = 1e-6
    return req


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


def run_sweep(d, req, sample=None):
    """Submit, wait, return (wall seconds, samples of (t, metrics))."""
    tag = req["name"]
    t0 = time.time()
    sw = d.api("POST", "/v1/sweeps", req, expect=201)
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
    points = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    replicas = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    t_end = float(sys.argv[4]) if len(sys.argv) > 4 else 20000.0
    runs = points * replicas
    ensure_cluster()
    tmp = tempfile.mkdtemp(prefix="hc-slurm-bench-")
    try:
        ncpu = os.cpu_count() or 1
        local = Daemon(exe, os.path.join(tmp, "local"), workers=ncpu)
        os.makedirs(local.tmpdir)
        local.start()
        t_local, _ = run_sweep(local, sweep_request(points, "local",
                                                     replicas, t_end))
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
        t_slurm, samples = run_sweep(slurm, sweep_request(points, "slurm",
                                                          replicas, t_end),
                                     metrics)
        m1 = metrics(slurm)
        slurm.stop()

        calls = {k: m1.get(k, 0) - m0.get(k, 0)
                 for k in ("sbatch", "squeue", "scancel")}
        minutes = t_slurm / 60.0
        hi, hi_dt = squeue_rate(samples, lambda n: n >= runs * 0.5)
        lo, lo_dt = squeue_rate(samples, lambda n: 0 < n < runs * 0.25)
        print("machine: %d CPUs (shared; figures under contention vary), "
              "one-node Slurm cluster with %d CPUs" % (ncpu, ncpu))
        what = ("%d-run sweep" % runs if replicas == 1 else
                "%d-run sweep (%d points x %d replicas, an ensemble job "
                "per point)" % (runs, points, replicas))
        print("%s of %.0f us runs, local pool (%d workers): %.1f s" %
              (what, t_end, ncpu, t_local))
        print("%s, Slurm executor (%s, poll %.1f s): %.1f s"
              % (what, "one job array" if replicas == 1 else
                 "one job array per point", poll_s, t_slurm))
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
        arrays = 1 if replicas == 1 else points
        check(calls["sbatch"] == arrays,
              "the sweep was %d sbatch (one array each)" % arrays)
        check(calls["squeue"] / minutes <= 60.0 / poll_s + 1,
              "at most one squeue per poll interval")
    except Failure as e:
        print("FAILED: %s" % e)
        sys.exit(1)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
