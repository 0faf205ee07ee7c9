#!/usr/bin/env python3
# hertzchain — ensembles on the Slurm executor end to end: the real daemon
# (`serve --executor slurm`), the real one-node cluster, real sbatch/squeue/
# scancel (issues 13 and 14: "an ensemble as a Slurm array").
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# Judges: a local-executor daemon's run of the same ensemble spec for the
# stored bytes and the aggregates; Slurm's own squeue for what Slurm holds
# (one array per ensemble job, task r = replica r, each task run once);
# the database for how many times each replica ran.
#
# usage: e2e_slurm_ensemble.py HERTZCHAIND [TEST…]
import json
import os
import sqlite3
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
sys.path.insert(0, HERE)

from e2e_util import check, run_tests, spec  # noqa: E402
from slurm_util import ensure_cluster, squeue  # noqa: E402
from e2e_slurm import (FINAL, SlurmDaemon, local_reference,  # noqa: E402
                       results_without_clocks, stream_bytes, wait_final)


def ensemble_spec(name, k=3, t_end_us=20000.0, n=40):
    return spec(n=n, t_end_us=t_end_us, name=name, cache=False,
                ensemble={"replicas": k, "perturbation": 1e-6})


def replicas_without_clocks(d, job_id):
    reps = d.api("GET", "/v1/jobs/%d/replicas" % job_id)["replicas"]
    out = []
    for r in reps:
        res = dict(r["results"] or {})
        for k in ("wall_seconds", "ns_per_grain_step", "analysis_seconds",
                  "resumed"):
            res.pop(k, None)
        out.append((r["replica"], r["state"], res))
    return out


def tasks_of(d, job_id):
    """squeue's tasks of job id's array: {index: state}."""
    name = "%s%d" % (d.prefix, job_id)
    return {int(jid.split("_")[1]): st for jid, (st, nm) in
            squeue(d.prefix).items() if nm == name and "_" in jid}


def test_ensemble_is_one_array_with_local_bytes(exe, tmp):
    s = ensemble_spec("ens3")
    d = SlurmDaemon(exe, tmp).start()
    jid = d.api("POST", "/v1/jobs", s, expect=201)["id"]
    j = wait_final(d, jid, timeout=120)
    check(j["state"] == "succeeded", "the ensemble on Slurm succeeded: %s" % j)
    sid = j["executor"].get("slurm_job_id", "")
    check(j["executor"]["kind"] == "slurm" and sid.isdigit(),
          "the job names its Slurm job array: %s" % j["executor"])
    tasks = tasks_of(d, jid)
    check(sorted(tasks) == [0, 1, 2] and
          all(st == "COMPLETED" for st in tasks.values()),
          "squeue: one array %s, tasks 0..2 completed: %s" % (sid, tasks))
    ref, ids = local_reference(exe, tmp, [s])
    rid = ids["ens3"]
    a = results_without_clocks(d, jid)
    b = results_without_clocks(ref, rid)
    check(a.get("ensemble", {}).get("with_results") == 3,
          "the aggregate covers 3 replicas: %s" % a.get("ensemble", {}).keys())
    check(a == b, "the ensemble's results (aggregates over the replicas) "
          "equal the local executor's")
    ra, rb = replicas_without_clocks(d, jid), replicas_without_clocks(ref, rid)
    check(len(ra) == 3 and ra == rb,
          "every replica's state and results equal the local ones")
    check(ra[1][2] != ra[0][2], "replicas differ (the nudge)")
    for stream in ("series", "ke_density"):
        x, y = stream_bytes(d, jid, stream), stream_bytes(ref, rid, stream)
        check(len(x) > 1000 and x == y,
              "replica 0's %s is byte for byte the local one's (%d bytes)"
              % (stream, len(x)))
    ca = d.api("GET", "/v1/jobs/%d/curves" % jid)["curves"]
    check(ca and ca == ref.api("GET", "/v1/jobs/%d/curves" % rid)["curves"],
          "same curves")
    ref.stop()
    gone_by = time.time() + 10
    while (os.path.exists(os.path.join(d.root, "job-%d" % jid)) and
           time.time() < gone_by):
        time.sleep(0.1)
    check(not os.path.exists(os.path.join(d.root, "job-%d" % jid)),
          "the spool holds nothing of an imported ensemble")
    d.stop()


def test_ensemble_progress_and_cancel(exe, tmp):
    d = SlurmDaemon(exe, tmp).start()
    jid = d.api("POST", "/v1/jobs", ensemble_spec("cancel-ens", t_end_us=3e5,
                                                  n=60), expect=201)["id"]
    fractions, totals = [], []
    deadline = time.time() + 60
    running = {}
    while time.time() < deadline:
        j = d.api("GET", "/v1/jobs/%d" % jid)
        check(j["state"] not in FINAL, "still running: %s" % j["state"])
        running = {r: st for r, st in tasks_of(d, jid).items()
                   if st == "RUNNING"}
        p = j["progress"]
        if running and 0 < p["fraction"] < 1:
            fractions.append(p["fraction"])
            totals.append(p["steps_total"])
        if len(set(fractions)) >= 3:
            break
        time.sleep(0.3)
    check(len(set(fractions)) >= 3, "the job's progress moved while its "
          "replicas ran: %s" % fractions)
    # The job's steps_total is the sum over its 3 replicas (each runs the
    # same t_end at the same dt, to a step).
    one = None
    for r in running:
        pf = os.path.join(d.root, "job-%d" % jid, "replica-%d" % r,
                          "progress.json")
        if os.path.exists(pf):
            with open(pf) as f:
                one = json.load(f)["steps_total"]
            break
    check(one and abs(totals[-1] - 3 * one) <= 3,
          "job steps_total %s = 3 x a replica's %s" % (totals[-1:], one))
    d.api("POST", "/v1/jobs/%d/cancel" % jid, expect=200)
    j = wait_final(d, jid, timeout=30)
    check(j["state"] == "cancelled", "the ensemble is cancelled: %s" % j)
    deadline = time.time() + 30
    while time.time() < deadline:
        left = {r: st for r, st in tasks_of(d, jid).items()
                if st in ("RUNNING", "PENDING", "COMPLETING")}
        if not left:
            break
        time.sleep(0.3)
    check(not left, "no task of the array runs or waits in Slurm: %s" % left)
    reps = d.api("GET", "/v1/jobs/%d/replicas" % jid)["replicas"]
    check([r["state"] for r in reps] == ["cancelled"] * 3,
          "every replica cancelled: %s" % [r["state"] for r in reps])
    d.stop()


def test_ensemble_kill9_reattach_runs_each_replica_once(exe, tmp):
    d = SlurmDaemon(exe, tmp).start()
    # Replica runs of a few seconds: some end while the daemon is down.
    s = ensemble_spec("reattach", t_end_us=60000.0, n=60)
    jid = d.api("POST", "/v1/jobs", s, expect=201)["id"]
    deadline = time.time() + 30
    sid = None
    while time.time() < deadline and not sid:
        sid = d.api("GET", "/v1/jobs/%d" % jid)["executor"].get("slurm_job_id")
        time.sleep(0.1)
    check(sid, "handed to Slurm")
    d.kill9()
    deadline = time.time() + 60
    while time.time() < deadline:
        t = tasks_of(d, jid)
        if any(st == "COMPLETED" for st in t.values()):
            break
        time.sleep(0.2)
    check(any(st == "COMPLETED" for st in t.values()),
          "a replica finished while the daemon was down: %s" % t)
    d2 = SlurmDaemon(exe, tmp).start()
    j = wait_final(d2, jid, timeout=120)
    check(j["state"] == "succeeded", "the ensemble succeeded: %s" % j)
    check(j["executor"]["slurm_job_id"] == sid,
          "the same Slurm array, none submitted again: %s vs %s"
          % (sid, j["executor"]["slurm_job_id"]))
    q = squeue(d2.prefix)
    mine = sorted(jid_s for jid_s, (st, nm) in q.items()
                  if nm == "%s%d" % (d2.prefix, jid))
    check(mine == ["%s_%d" % (sid, r) for r in range(3)],
          "Slurm ran each replica exactly once: %s" % mine)
    db = sqlite3.connect(os.path.join(tmp, "test.db"))
    rows = db.execute("SELECT replica, state FROM job_replicas WHERE "
                      "job_id = ? ORDER BY replica", (jid,)).fetchall()
    db.close()
    check(rows == [(0, "succeeded"), (1, "succeeded"), (2, "succeeded")],
          "three replicas, each succeeded once: %s" % rows)
    res = d2.api("GET", "/v1/jobs/%d/results" % jid)
    check(res["ensemble"]["with_results"] == 3, "aggregate over 3")
    d2.stop()


def test_ensemble_requeued_replica_resumes_bit_identically(exe, tmp):
    s = ensemble_spec("requeue-ens", k=2, t_end_us=60000.0, n=60)
    d = SlurmDaemon(exe, tmp, extra=["--checkpoint-every", "0.5"]).start()
    jid = d.api("POST", "/v1/jobs", s, expect=201)["id"]
    ck = os.path.join(d.root, "job-%d" % jid, "replica-1", "checkpoint.bin")
    deadline = time.time() + 60
    while time.time() < deadline and not os.path.exists(ck):
        time.sleep(0.1)
    check(os.path.exists(ck), "replica 1 keeps a checkpoint in its directory")
    sid = d.api("GET", "/v1/jobs/%d" % jid)["executor"]["slurm_job_id"]
    r = subprocess.run(["scontrol", "requeue", "%s_1" % sid],
                       capture_output=True, text=True)
    check(r.returncode == 0, "scontrol requeue %s_1: %s" % (sid, r.stderr))
    j = wait_final(d, jid, timeout=120)
    check(j["state"] == "succeeded", "the ensemble succeeded: %s" % j)
    reps = d.api("GET", "/v1/jobs/%d/replicas" % jid)["replicas"]
    check(reps[1]["results"].get("resumed") is True,
          "replica 1 resumed from its checkpoint")
    ref, ids = local_reference(exe, tmp, [s])
    rid = ids["requeue-ens"]
    check(replicas_without_clocks(d, jid) == replicas_without_clocks(ref, rid)
          and results_without_clocks(d, jid) ==
          results_without_clocks(ref, rid),
          "replicas and aggregates equal the local executor's")
    ref.stop()
    d.stop()


def test_sweep_with_replicas_runs_within_the_throttle(exe, tmp):
    # 2 points x 3 replicas with --slurm-max-in-flight 2: each point's
    # ensemble is one array of 3, larger than the throttle, so it goes
    # alone (its array's %2 lets 2 run) and the second waits for the first.
    d = SlurmDaemon(exe, tmp, extra=["--slurm-max-in-flight", "2"]).start()
    req = {"name": "sw-reps", "base": {"chain": {"n": 30},
                                       "t_end_us": 10000.0, "cache": False},
           "replicas": 3, "replica_perturbation": 1e-6,
           "axes": [{"paths": ["chain.radius_mm"], "values": [3.0, 3.2]}]}
    sw = d.api("POST", "/v1/sweeps", req, expect=201)
    most_running = most_held = 0
    deadline = time.time() + 120
    while time.time() < deadline:
        q = squeue(d.prefix).values()
        most_running = max(most_running, sum(st == "RUNNING" for st, _ in q))
        most_held = max(most_held, sum(st in ("RUNNING", "PENDING",
                                              "CONFIGURING") for st, _ in q))
        sw = d.api("GET", "/v1/sweeps/%d" % sw["id"])
        if sw["state"] in ("succeeded", "partial", "failed", "cancelled"):
            break
        time.sleep(0.2)
    check(sw["state"] == "succeeded", "the sweep succeeded: %s" % sw["state"])
    ids = [r["job_id"] for p in sw["points"] for r in p["runs"]]
    check(len(ids) == 2, "one ensemble job per point: %s" % ids)
    arrays = set()
    for i in ids:
        j = d.api("GET", "/v1/jobs/%d" % i)
        arrays.add(j["executor"]["slurm_job_id"])
        check(d.api("GET", "/v1/jobs/%d/results" % i)["ensemble"]
              ["with_results"] == 3, "point job %d aggregates 3" % i)
    check(len(arrays) == 2, "each point's ensemble is its own array: %s"
          % arrays)
    check(most_running <= 2, "never more than --slurm-max-in-flight 2 tasks "
          "running (saw %d)" % most_running)
    check(most_held <= 3, "one array of 3 in Slurm at a time (saw %d tasks "
          "pending or running)" % most_held)
    d.stop()


if __name__ == "__main__":
    ensure_cluster()
    only = sys.argv[2:]
    run_tests([t for t in [test_ensemble_is_one_array_with_local_bytes,
                           test_ensemble_progress_and_cancel,
                           test_ensemble_kill9_reattach_runs_each_replica_once,
                           test_ensemble_requeued_replica_resumes_bit_identically,
                           test_sweep_with_replicas_runs_within_the_throttle]
               if not only or t.__name__ in only], sys.argv[1])
