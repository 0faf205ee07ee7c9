#!/usr/bin/env python3
# Benchmark: the homogeneous-materials scene (18 materials x 5 replicas)
# against one of its points (stainless steel, the same 5 replicas), each on
# a fresh daemon with 2 workers, and the scene's power laws.
#
# Issue 15 asks: the scene finishes in <= 2x the wall time of one of its
# points (the 18 materials are one dimensionless system: 5 runs, 85 jobs
# derived by exact rescaling), and tau* and sigma against rho D have
# exponent 0.400 within the fit's error.  Prints both figures and exits 1
# when either is not met.
#
#   homogeneous_bench.py HERTZCHAIND
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
import os
import shutil
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "daemon"))
from e2e_util import Daemon  # noqa: E402


def load():
    with open("/proc/loadavg") as f:
        return f.read().split()[0]


def run_sweep(exe, body):
    tmp = tempfile.mkdtemp(prefix="hc-homog-bench-")
    d = Daemon(exe, tmp, workers=2).start()
    try:
        t0 = time.time()
        sw = d.api("POST", "/v1/sweeps", body, expect=201)
        sid = sw["id"]
        # Poll the list (its items carry state and progress without the
        # table): the full sweep object parses every job's results, which
        # on 90 jobs every 50 ms would compete with the workers measured.
        while sw["state"] in ("queued", "running", "cancelling"):
            time.sleep(0.05)
            sw = next(s for s in d.api("GET", "/v1/sweeps?limit=5")["sweeps"]
                      if s["id"] == sid)
        sw = d.api("GET", "/v1/sweeps/%d" % sid)
        wall = time.time() - t0
        derived = sum(1 for p in sw["points"] for r in p["runs"]
                      if r["job_id"] and d.api("GET", "/v1/jobs/%d" % r["job_id"])
                      .get("derived"))
        return wall, sw, derived
    finally:
        d.stop()
        shutil.rmtree(tmp, ignore_errors=True)


def main():
    exe = sys.argv[1]
    tmp = tempfile.mkdtemp(prefix="hc-homog-bench-")
    d = Daemon(exe, tmp, workers=2).start()
    scene = d.api("GET", "/v1/scenes/homogeneous-materials")
    d.stop()
    shutil.rmtree(tmp, ignore_errors=True)
    body = scene["body"]
    steel = [s for s in body["specs"] if "stainless_steel" in s["name"]]
    point = {"name": "one point: steel", "specs": steel,
             "replicas": body["replicas"],
             "replica_perturbation": body["replica_perturbation"]}
    print("homogeneous_bench: load average %s" % load())
    w1, sw1, _ = run_sweep(exe, point)
    print("one point (stainless steel, %d replicas): %.1f s, %s"
          % (body["replicas"], w1, sw1["state"]))
    w, sw, derived = run_sweep(exe, {"scene": "homogeneous-materials"})
    print("the scene (%d materials x %d replicas = %d jobs): %.1f s, %s, "
          "%d derived, %d run" % (sw["n_points"], body["replicas"], sw["n_runs"],
                                  w, sw["state"], derived, sw["n_runs"] - derived))
    ratio = w / w1
    print("scene / one point = %.2f (goal <= 2)   load average %s"
          % (ratio, load()))
    ok = sw["state"] == "succeeded" and ratio <= 2.0
    for name in ("tau_star_vs_rho_d", "sigma_vs_rho_d"):
        fit = next((f for f in sw["fits"] if f["name"] == name), None)
        if not fit or not fit.get("computed"):
            print("%s: not computed (%s)" % (name, fit))
            ok = False
            continue
        e, se = fit["exponent"], fit["exponent_stderr"]
        within = abs(e - 0.4) <= max(se, 5e-4)
        print("%s: exponent %.6f +- %.2g over %d points (0.400 %s)"
              % (name, e, se, fit["points"],
                 "within its error" if within else "NOT within its error"))
        ok = ok and within
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
