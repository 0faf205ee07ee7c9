#!/usr/bin/env python3
# Benchmark: the paper's seven scenes (GET /v1/scenes) run through the real
# daemon with 2 workers, one scene after the other, each as
# POST /v1/sweeps {"scene": NAME} (a single-spec scene is a one-point
# sweep), waiting for every run.  Prints each scene's wall time, runs, how
# many ran and how many were served from the cache or derived from a run of
# the same dimensionless system (issue 15), and the total.
#
#   scenes_bench.py HERTZCHAIND [--workers 2] [--before SECONDS] [SCENE ...]
#
# --before: a total measured earlier (e.g. at the scenes' previous
# settings) to print the ratio against.  The machine load (1-minute load
# average) is printed at the start and the end: the figure is a wall time
# on a shared machine.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
import os
import shutil
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "daemon"))
from e2e_util import Daemon, Failure  # noqa: E402

SCENES = ["reference-dw19", "wall-softness", "homogeneous-materials",
          "chain-length-dw19", "chain-length-homogeneous", "toy-n39", "toy-n40"]


def load():
    with open("/proc/loadavg") as f:
        return f.read().split()[0]


def cpu_seconds(d):
    return d.api("GET", "/v1/me")["cpu_seconds"]


def run_scene(d, name, timeout=3600):
    cpu0 = cpu_seconds(d)
    t0 = time.time()
    sw = d.api("POST", "/v1/sweeps", {"scene": name}, expect=201)
    sid = sw["id"]
    deadline = t0 + timeout
    while True:
        # The list's items carry the state without the table (the full
        # object parses every job's results: polled often, it would
        # compete with the workers being measured).
        sw = next(s for s in d.api("GET", "/v1/sweeps?limit=5")["sweeps"]
                  if s["id"] == sid)
        if sw["state"] not in ("queued", "running", "cancelling"):
            sw = d.api("GET", "/v1/sweeps/%d" % sid)
            break
        if time.time() > deadline:
            raise Failure("scene %s not done in %d s" % (name, timeout))
        time.sleep(0.05)
    wall = time.time() - t0
    ran = cached = derived = 0
    for p in sw["points"]:
        for r in p["runs"]:
            if r["job_id"] is None:
                continue
            job = d.api("GET", "/v1/jobs/%d" % r["job_id"])
            if job.get("derived"):
                derived += 1
            elif job.get("cached"):
                cached += 1
            else:
                ran += 1
    return (wall, cpu_seconds(d) - cpu0, sw["state"], sw["n_runs"], ran,
            cached, derived, sw["n_runs"] * max(1, sw.get("replicas", 1)))


def main():
    args = sys.argv[1:]
    if not args:
        print(__doc__)
        return 2
    exe = args.pop(0)
    workers, before, names = 2, None, []
    while args:
        a = args.pop(0)
        if a == "--workers":
            workers = int(args.pop(0))
        elif a == "--before":
            before = float(args.pop(0))
        else:
            names.append(a)
    names = names or SCENES
    tmp = tempfile.mkdtemp(prefix="hc-scenes-bench-")
    d = Daemon(exe, tmp, workers=workers).start()
    print("scenes_bench: %d workers, load average at start %s" % (workers, load()))
    # runs: the sweep's jobs (an ensemble job per point when the scene has
    # replicas); trajectories: runs x replicas.
    print("\n| scene | runs | trajectories | ran | cached | derived | state | "
          "wall (s) | worker CPU (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    total = cpu = 0.0
    ok = True
    try:
        for name in names:
            wall, c, state, n, ran, cached, derived, traj = run_scene(d, name)
            total += wall
            cpu += c
            ok = ok and state == "succeeded"
            print("| %s | %d | %d | %d | %d | %d | %s | %.1f | %.1f |"
                  % (name, n, traj, ran, cached, derived, state, wall, c))
            sys.stdout.flush()
    finally:
        d.stop()
        shutil.rmtree(tmp, ignore_errors=True)
    print("\ntotal wall time of the %d scenes: %.1f s (load average at end %s)"
          % (len(names), total, load()))
    # The workers' own CPU time: what the scenes cost whatever else runs
    # on the machine; over 2 workers it bounds the wall time on 2 idle
    # cores from below.
    print("worker CPU time: %.1f s, i.e. >= %.1f s of wall time on %d idle "
          "cores" % (cpu, cpu / workers, workers))
    if before:
        print("before: %.1f s; now / before = %.3f" % (before, total / before))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
