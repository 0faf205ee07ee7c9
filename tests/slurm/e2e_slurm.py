#!/usr/bin/env python3
# hertzchain — the Slurm executor end to end: the real daemon on loopback
# (`serve --executor slurm`), the real one-node Slurm cluster
# (tests/slurm/cluster.sh), the real sbatch/squeue/scancel/scontrol.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# What issue 13 asks, each checked against an independent judge: Slurm's
# own squeue for what Slurm holds, a local daemon's run of the same spec for
# the stored bytes, the database for how many times each job ran.
#
# usage: e2e_slurm.py HERTZCHAIND
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
sys.path.insert(0, HERE)

from e2e_util import Daemon, Failure, check, run_tests, spec  # noqa: E402
from slurm_util import ensure_cluster, squeue  # noqa: E402

FINAL = ("succeeded", "failed", "cancelled")


class SlurmDaemon(Daemon):
    """A daemon with --executor slurm and its spool in the test's folder."""

    def __init__(self, exe, tmpdir, extra=(), poll_s="0.3"):
        self.spool = os.path.join(tmpdir, "spool")
        os.makedirs(self.spool, exist_ok=True)
        super().__init__(exe, tmpdir, extra=[
            "--executor", "slurm", "--slurm-spool", self.spool,
            "--slurm-poll-s", poll_s] + list(extra))
        self.prefix = None

    def start(self, timeout=20):
        super().start(timeout)
        for line in self.stdout_lines:
            if "Slurm executor: jobs named " in line:
                self.prefix = line.split("jobs named ", 1)[1].split("<id>")[0]
                self.root = line.split("files in ", 1)[1].strip()
        check(self.prefix and self.prefix.startswith("hc-"),
              "the daemon names its Slurm jobs: %s" % self.stdout_lines)
        return self


def wait_final(d, job_id, timeout=180):
    return d.wait_state(job_id, FINAL, timeout=timeout)


def stream_bytes(d, job_id, stream):
    status, _, body = d.request(
        "GET", "/v1/jobs/%d/%s?max_points=0&format=csv" % (job_id, stream),
        token=d.admin_token, raw=True)
    check(status == 200, "%s of job %d: %d" % (stream, job_id, status))
    return body


def results_without_clocks(d, job_id):
    r = d.api("GET", "/v1/jobs/%d/results" % job_id)
    # Wall-clock figures differ between any two runs, local ones too.
    for k in ("wall_seconds", "ns_per_grain_step", "analysis_seconds",
              "resumed"):
        r.pop(k, None)
    return r


def local_reference(exe, tmp, specs):
    """Run specs on a local-executor daemon; {spec name: job id} and the
    daemon (stopped by the caller)."""
    ref = Daemon(exe, os.path.join(tmp, "local"), workers=2)
    os.makedirs(ref.tmpdir, exist_ok=True)
    ref.start()
    ids = {}
    for s in specs:
        ids[s["name"]] = ref.api("POST", "/v1/jobs", s, expect=201)["id"]
    for i in ids.values():
        j = wait_final(ref, i)
        check(j["state"] == "succeeded", "local reference job: %s" % j)
        check(j["executor"] == {"kind": "local"}, "local: %s" % j["executor"])
    return ref, ids


def same_as_local(d, job_id, ref, ref_id):
    for stream in ("series", "ke_density"):
        a = stream_bytes(d, job_id, stream)
        b = stream_bytes(ref, ref_id, stream)
        check(len(a) > 1000 and a == b,
              "%s of Slurm job %d (%d bytes) is byte for byte the local "
              "run's (%d bytes)" % (stream, job_id, len(a), len(b)))
    check(results_without_clocks(d, job_id) == results_without_clocks(ref, ref_id),
          "results equal the local run's (clocks aside)")
    ca = d.api("GET", "/v1/jobs/%d/curves" % job_id)["curves"]
    cb = ref.api("GET", "/v1/jobs/%d/curves" % ref_id)["curves"]
    check(ca == cb and ca, "same curves: %s vs %s" % (ca, cb))
    for name in ca:
        check(d.api("GET", "/v1/jobs/%d/curves/%s" % (job_id, name)) ==
              ref.api("GET", "/v1/jobs/%d/curves/%s" % (ref_id, name)),
              "curve %s equals the local run's" % name)


def test_job_runs_in_slurm_with_progress_and_local_bytes(exe, tmp):
    long_spec = spec(n=100, t_end_us=100000.0, name="long", cache=False)
    d = SlurmDaemon(exe, tmp).start()
    jid = d.api("POST", "/v1/jobs", long_spec, expect=201)["id"]
    seen_running_in_slurm = False
    fractions = []
    deadline = time.time() + 180
    while time.time() < deadline:
        j = d.api("GET", "/v1/jobs/%d" % jid)
        if j["state"] in FINAL:
            break
        ex = j["executor"]
        if j["state"] == "running" and ex.get("slurm_job_id"):
            check(ex["kind"] == "slurm", "executor: %s" % ex)
            q = squeue(d.prefix)
            if q.get(ex["slurm_job_id"], ("",))[0] == "RUNNING":
                seen_running_in_slurm = True
                check(q[ex["slurm_job_id"]][1] == "%s%d" % (d.prefix, jid),
                      "Slurm's job name is hc-<server>-<id>: %s" % (q,))
            fractions.append(j["progress"]["fraction"])
        time.sleep(0.2)
    check(j["state"] == "succeeded", "the Slurm job succeeded: %s" % j)
    check(seen_running_in_slurm, "squeue showed the job RUNNING")
    mid = [f for f in fractions if 0 < f < 1]
    check(len(set(mid)) >= 2,
          "progress moved while it ran (fractions seen: %s)" % fractions[-20:])
    check(j["executor"]["kind"] == "slurm" and j["executor"]["slurm_job_id"],
          "the job object names its Slurm job: %s" % j["executor"])
    # The directory goes right after the import is recorded (never before:
    # a crash in between must still find the outputs).
    gone_by = time.time() + 20
    while (os.path.exists(os.path.join(d.root, "job-%d" % jid)) and
           time.time() < gone_by):
        time.sleep(0.1)
    check(not os.path.exists(os.path.join(d.root, "job-%d" % jid)),
          "the spool holds nothing of an imported job")
    ref, ids = local_reference(exe, tmp, [long_spec])
    same_as_local(d, jid, ref, ids["long"])
    ref.stop()
    d.stop()


def test_sweep_is_one_job_array(exe, tmp):
    d = SlurmDaemon(exe, tmp, extra=["--slurm-max-in-flight", "32"]).start()
    req = {"name": "twenty", "base": {"chain": {"n": 10}, "t_end_us": 3000.0,
                                       "cache": False},
           "axes": [{"paths": ["chain.radius_mm"],
                     "values": [3.0 + 0.1 * k for k in range(20)]}]}
    sw = d.api("POST", "/v1/sweeps", req, expect=201)
    deadline = time.time() + 300
    while time.time() < deadline:
        sw = d.api("GET", "/v1/sweeps/%d" % sw["id"])
        if sw["state"] in ("succeeded", "partial", "failed", "cancelled"):
            break
        time.sleep(0.5)
    check(sw["state"] == "succeeded" and sw["progress"]["succeeded"] == 20,
          "the 20-run sweep completed: %s" % sw["progress"])
    ids = [r["job_id"] for p in sw["points"] for r in p["runs"]]
    sids = [d.api("GET", "/v1/jobs/%d" % i)["executor"]["slurm_job_id"]
            for i in ids]
    arrays = {s.split("_")[0] for s in sids}
    tasks = sorted(int(s.split("_")[1]) for s in sids)
    check(len(arrays) == 1 and tasks == list(range(20)),
          "one job array with tasks 0..19: %s" % sids)
    q = squeue(d.prefix)
    names = {q[s][1] for s in sids if s in q}
    check(len(names) == 1, "squeue shows one array name: %s" % names)
    d.stop()


def test_cancel_removes_the_slurm_job(exe, tmp):
    d = SlurmDaemon(exe, tmp).start()
    jid = d.api("POST", "/v1/jobs", spec(n=100, t_end_us=1e6, name="cancel-me",
                                         cache=False), expect=201)["id"]
    sid = None
    deadline = time.time() + 120
    while time.time() < deadline:
        j = d.api("GET", "/v1/jobs/%d" % jid)
        sid = j["executor"].get("slurm_job_id")
        if sid and squeue(d.prefix).get(sid, ("",))[0] == "RUNNING":
            break
        time.sleep(0.2)
    check(sid and squeue(d.prefix)[sid][0] == "RUNNING", "running in Slurm")
    d.api("POST", "/v1/jobs/%d/cancel" % jid, expect=200)
    j = wait_final(d, jid, timeout=30)
    check(j["state"] == "cancelled", "cancelled: %s" % j)
    deadline = time.time() + 30
    while time.time() < deadline:
        st = squeue(d.prefix).get(sid, ("gone",))[0]
        if st in ("CANCELLED", "gone"):
            break
        time.sleep(0.3)
    check(st in ("CANCELLED", "gone"),
          "Slurm no longer runs the job (state %s)" % st)
    # Cancelled behind the daemon's back (an admin's scancel): the job
    # fails with Slurm's word for it.
    jid2 = d.api("POST", "/v1/jobs", spec(n=100, t_end_us=1e6, name="x",
                                          cache=False), expect=201)["id"]
    deadline = time.time() + 120
    while time.time() < deadline:
        sid2 = d.api("GET", "/v1/jobs/%d" % jid2)["executor"].get(
            "slurm_job_id")
        if sid2 and squeue(d.prefix).get(sid2, ("",))[0] == "RUNNING":
            break
        time.sleep(0.2)
    subprocess.run(["scancel", sid2], check=True)
    j = wait_final(d, jid2, timeout=60)
    check(j["state"] == "failed" and "CANCELLED" in (j["error"] or ""),
          "an outside scancel fails the job with Slurm's state: %s"
          % j["error"])
    d.stop()


def test_kill9_restart_each_job_succeeds_once(exe, tmp):
    d = SlurmDaemon(exe, tmp).start()
    specs = [spec(n=60, t_end_us=60000.0 + 1000 * k, name="k%d" % k,
                  cache=False) for k in range(4)]
    ids = [d.api("POST", "/v1/jobs", s, expect=201)["id"] for s in specs]
    deadline = time.time() + 60
    while time.time() < deadline:
        handed = [d.api("GET", "/v1/jobs/%d" % i)["executor"].get("slurm_job_id")
                  for i in ids]
        if all(handed):
            break
        time.sleep(0.2)
    check(all(handed), "all handed to Slurm: %s" % handed)
    d.kill9()
    # While the daemon is down Slurm goes on: wait until some jobs have
    # finished (imported at the restart) and some have not (re-attached).
    deadline = time.time() + 120
    while time.time() < deadline:
        q = squeue(d.prefix)
        done = [s for s in handed if q.get(s, ("",))[0] == "COMPLETED"]
        if done:
            break
        time.sleep(0.2)
    check(done, "a job finished while the daemon was down: %s" % q)
    d2 = SlurmDaemon(exe, tmp)
    d2.start()
    for i in ids:
        j = wait_final(d2, i)
        check(j["state"] == "succeeded", "job %d succeeded: %s" % (i, j))
    after = [d2.api("GET", "/v1/jobs/%d" % i)["executor"]["slurm_job_id"]
             for i in ids]
    check(after == handed, "the same Slurm jobs, none submitted again: %s vs %s"
          % (handed, after))
    q = squeue(d2.prefix)
    per_name = {}
    for jid_s, (state, name) in q.items():
        per_name.setdefault(name, []).append((jid_s, state))
    for i in ids:
        name = "%s%d" % (d2.prefix, i)
        check(len(per_name.get(name, [])) == 1,
              "Slurm ran %s exactly once: %s" % (name, per_name.get(name)))
    db = sqlite3.connect(os.path.join(tmp, "test.db"))
    rows = db.execute("SELECT id, state, slurm_job_id FROM jobs ORDER BY id"
                      ).fetchall()
    db.close()
    check([r[1] for r in rows] == ["succeeded"] * 4 and len(rows) == 4,
          "four jobs, each succeeded once: %s" % rows)
    d2.stop()


def test_requeue_resumes_bit_identically(exe, tmp):
    s = spec(n=150, t_end_us=150000.0, name="requeued", cache=False)
    d = SlurmDaemon(exe, tmp, extra=["--checkpoint-every", "0.5"]).start()
    jid = d.api("POST", "/v1/jobs", s, expect=201)["id"]
    jobdir = None
    deadline = time.time() + 180
    while time.time() < deadline:
        j = d.api("GET", "/v1/jobs/%d" % jid)
        sid = j["executor"].get("slurm_job_id")
        if sid and jobdir is None:
            jobdir = [os.path.join(r, x) for r, ds, _ in os.walk(d.spool)
                      for x in ds if x == "job-%d" % jid][0]
        if (sid and j["progress"]["fraction"] > 0.2 and
                os.path.exists(os.path.join(jobdir, "checkpoint.bin"))):
            break
        time.sleep(0.2)
    check(j["state"] == "running" and j["progress"]["fraction"] < 0.9,
          "running with a checkpoint: %s" % j["progress"])
    r = subprocess.run(["scontrol", "requeue", sid], capture_output=True,
                       text=True)
    check(r.returncode == 0, "scontrol requeue: %s" % r.stderr)
    j = wait_final(d, jid, timeout=300)
    check(j["state"] == "succeeded", "the requeued job succeeded: %s" % j)
    res = d.api("GET", "/v1/jobs/%d/results" % jid)
    check(res.get("resumed") is True,
          "the run resumed from its checkpoint (results.json resumed: %s)"
          % res.get("resumed"))
    ref, ids = local_reference(exe, tmp, [s])
    same_as_local(d, jid, ref, ids["requeued"])
    ref.stop()
    d.stop()


def test_spool_gone_is_a_clear_failure(exe, tmp):
    # At start: refused, naming the option and the path.
    gone = os.path.join(tmp, "nowhere")
    p = subprocess.run([exe, "serve", "--listen", "127.0.0.1:0", "--db",
                        os.path.join(tmp, "x.db"), "--init", "--executor",
                        "slurm", "--slurm-spool", gone],
                       capture_output=True, text=True, timeout=30,
                       env=dict(os.environ, HOME=tmp,
                                XDG_CONFIG_HOME=os.path.join(tmp, "c"),
                                XDG_DATA_HOME=os.path.join(tmp, "d")))
    check(p.returncode != 0 and "--slurm-spool" in p.stderr and gone in p.stderr,
          "a missing spool stops the start: rc %d, %s" % (p.returncode,
                                                          p.stderr))
    # While serving: the job fails with the spool named, nothing hangs.
    d = SlurmDaemon(exe, tmp).start()
    shutil.rmtree(d.spool)
    jid = d.api("POST", "/v1/jobs", spec(name="nospool", cache=False),
                expect=201)["id"]
    j = wait_final(d, jid, timeout=30)
    msg = j["error"]["message"] if isinstance(j["error"], dict) else j["error"]
    check(j["state"] == "failed" and d.spool in (msg or ""),
          "failed naming the spool: %s" % j["error"])
    d.stop()


def test_spool_full_is_a_clear_failure(exe, tmp):
    # A 1 MiB file system as the spool: the run's outputs do not fit.
    spool = os.path.join(tmp, "spool")
    os.makedirs(spool)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs",
                        spool], capture_output=True, text=True)
    check(r.returncode == 0, "mount a 1 MiB tmpfs (as root): %s" % r.stderr)
    try:
        d = SlurmDaemon(exe, tmp).start()
        jid = d.api("POST", "/v1/jobs", spec(n=50, t_end_us=30000.0,
                                             name="full", cache=False),
                    expect=201)["id"]
        j = wait_final(d, jid, timeout=120)
        check(j["state"] == "failed" and "spool directory (%s) is full"
              % spool in (j["error"] or ""),
              "a full spool fails the job saying so: %s" % j["error"])
        # Full before the hand-over: the job fails at once, the spool named.
        with open(os.path.join(spool, "filler"), "wb") as f:
            try:
                while True:
                    f.write(b"\0" * 65536)
                    f.flush()
            except OSError:
                pass
        jid = d.api("POST", "/v1/jobs", spec(name="full2", cache=False),
                    expect=201)["id"]
        j = wait_final(d, jid, timeout=60)
        check(j["state"] == "failed" and spool in (j["error"] or "") and
              "No space left on device" in (j["error"] or ""),
              "a spool full at hand-over is named: %s" % j["error"])
        check(d.api("GET", "/v1/health")["status"] == "ok", "still serving")
        d.stop()
    finally:
        subprocess.run(["umount", spool])


if __name__ == "__main__":
    ensure_cluster()
    only = sys.argv[2:]   # test names to run (default: all)
    run_tests([t for t in [test_job_runs_in_slurm_with_progress_and_local_bytes,
               test_sweep_is_one_job_array,
               test_cancel_removes_the_slurm_job,
               test_kill9_restart_each_job_succeeds_once,
               test_requeue_resumes_bit_identically,
               test_spool_gone_is_a_clear_failure,
               test_spool_full_is_a_clear_failure]
               if not only or t.__name__ in only],
              sys.argv[1])
