#!/usr/bin/env python3
# hertzchain — the Slurm executor's calls to Slurm, counted and disturbed:
# sbatch retried on a transient failure (and given up with Slurm's message),
# one squeue per poll interval whatever the number of jobs in flight, and
# sacct's absence (accounting disabled, as on the one-node CI cluster)
# falling back to the output directory.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# The daemon finds Slurm's commands on PATH; each test puts a directory
# first on the daemon's PATH whose sbatch/squeue/scancel/sacct log every
# call (time and name) and then exec the real command.  The sbatch one
# fails, before exec'ing, as many times as its FAILS file says, with the
# message Slurm's sbatch prints when the controller does not answer in time
# — a test double of the external command's failure, the real command
# otherwise; the cluster, the daemon and its database are real.
#
# usage: e2e_slurm_calls.py HERTZCHAIND [TEST…]
import os
import shutil
import sqlite3
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
sys.path.insert(0, HERE)

from e2e_util import check, run_tests, spec  # noqa: E402
from slurm_util import ensure_cluster, squeue  # noqa: E402
from e2e_slurm import SlurmDaemon, wait_final  # noqa: E402

TRANSIENT = ("sbatch: error: Batch job submission failed: Socket timed out "
             "on send/recv operation")
COMMANDS = ("sbatch", "squeue", "scancel", "sacct")


def make_wrappers(tmp):
    """tmp/bin with the logging wrappers; returns (bin dir, log path)."""
    bindir = os.path.join(tmp, "bin")
    os.makedirs(bindir)
    log = os.path.join(tmp, "calls.log")
    for cmd in COMMANDS:
        real = shutil.which(cmd)
        check(real, "%s is installed" % cmd)
        fail = ""
        if cmd == "sbatch":
            fail = ('n=$(cat "%(d)s/count" 2>/dev/null || echo 0)\n'
                    'if [ "$n" -lt "$(cat "%(d)s/FAILS" 2>/dev/null || '
                    'echo 0)" ]; then\n'
                    '    echo $((n + 1)) >"%(d)s/count"\n'
                    '    echo "%(msg)s" >&2\n'
                    '    exit 1\n'
                    'fi\n' % {"d": bindir, "msg": TRANSIENT})
        path = os.path.join(bindir, cmd)
        with open(path, "w") as f:
            f.write('#!/bin/sh\necho "$(date +%%s.%%N) %s" >>"%s"\n%s'
                    'exec "%s" "$@"\n' % (cmd, log, fail, real))
        os.chmod(path, 0o755)
    return bindir, log


def set_fails(bindir, n):
    with open(os.path.join(bindir, "FAILS"), "w") as f:
        f.write("%d\n" % n)
    try:
        os.unlink(os.path.join(bindir, "count"))
    except FileNotFoundError:
        pass


def calls(log, cmd=None, since=0.0, until=None):
    """Times of the logged calls of cmd (all commands: None)."""
    if not os.path.exists(log):
        return []
    out = []
    with open(log) as f:
        for line in f:
            t, c = line.split()
            t = float(t)
            if (cmd is None or c == cmd) and t >= since and (
                    until is None or t <= until):
                out.append(t)
    return out


class WrappedDaemon(SlurmDaemon):
    """A Slurm daemon whose PATH starts with the wrappers' directory."""

    def __init__(self, exe, tmpdir, bindir, **kw):
        self.bindir = bindir
        super().__init__(exe, tmpdir, **kw)

    def env(self):
        env = super().env()
        env["PATH"] = self.bindir + os.pathsep + env.get("PATH", "")
        return env


def health_slurm(d):
    return d.api("GET", "/v1/health")["slurm"]


def test_sbatch_retried_on_transient_failure(exe, tmp):
    bindir, log = make_wrappers(tmp)
    d = WrappedDaemon(exe, tmp, bindir).start()
    # Two failures, then the real sbatch: the job runs, submitted once.
    set_fails(bindir, 2)
    jid = d.api("POST", "/v1/jobs", spec(n=20, t_end_us=3000.0, name="retry",
                                         cache=False), expect=201)["id"]
    j = wait_final(d, jid, timeout=60)
    check(j["state"] == "succeeded", "submitted on the third try: %s" % j)
    check(len(calls(log, "sbatch")) == 3 and
          health_slurm(d)["sbatch_calls"] == 3,
          "three sbatch calls (2 failed, 1 accepted): %d logged, %s counted"
          % (len(calls(log, "sbatch")), health_slurm(d)["sbatch_calls"]))
    name = "%s%d" % (d.prefix, jid)
    q = [x for x, (st, nm) in squeue(d.prefix).items() if nm == name]
    check(q == [j["executor"]["slurm_job_id"]],
          "Slurm holds the job once: %s" % q)
    # Always failing: bounded tries, then the job fails with Slurm's words.
    set_fails(bindir, 1000)
    before = len(calls(log, "sbatch"))
    t0 = time.time()
    jid = d.api("POST", "/v1/jobs", spec(n=20, t_end_us=3000.0, name="never",
                                         cache=False), expect=201)["id"]
    j = wait_final(d, jid, timeout=60)
    tries = len(calls(log, "sbatch")) - before
    err = j["error"] or ""
    check(j["state"] == "failed" and "Socket timed out on send/recv "
          "operation" in err and "4 times" in err,
          "gave up with Slurm's message: %s" % err)
    check(tries == 4, "4 tries, then no more: %d" % tries)
    check(time.time() - t0 < 20, "gave up within the backoff's bound")
    d.stop()


def test_sbatch_refusal_is_not_retried(exe, tmp):
    # A partition Slurm does not have: the real sbatch refuses at once, and
    # a retry cannot help.
    bindir, log = make_wrappers(tmp)
    d = WrappedDaemon(exe, tmp, bindir,
                      extra=["--slurm-partition", "nosuchpart"]).start()
    jid = d.api("POST", "/v1/jobs", spec(name="bad-part", cache=False),
                expect=201)["id"]
    j = wait_final(d, jid, timeout=30)
    err = j["error"] or ""
    check(j["state"] == "failed" and "Invalid partition" in err,
          "failed with Slurm's reason: %s" % err)
    check(len(calls(log, "sbatch")) == 1, "one sbatch, no retry: %d"
          % len(calls(log, "sbatch")))
    d.stop()


def test_one_squeue_per_interval_whatever_in_flight(exe, tmp):
    poll = 0.5
    bindir, log = make_wrappers(tmp)
    d = WrappedDaemon(exe, tmp, bindir, poll_s=str(poll),
                      extra=["--slurm-max-in-flight", "100"]).start()
    try:
        # Runs of minutes: nothing leaves flight while it is measured
        # (cancelled at the end).
        long_spec = spec(n=60, t_end_us=2e6, name="one", cache=False)
        d.api("POST", "/v1/jobs", long_spec, expect=201)

        def window(seconds, want_in_flight):
            deadline = time.time() + 60
            while (health_slurm(d)["in_flight"] < want_in_flight and
                   time.time() < deadline):
                time.sleep(0.1)
            check(health_slurm(d)["in_flight"] >= want_in_flight,
                  "%d jobs in flight" % want_in_flight)
            t0 = time.time()
            time.sleep(seconds)
            return calls(log, "squeue", since=t0, until=time.time())

        few = window(3.0, 1)
        sbatch_before = len(calls(log, "sbatch"))
        req = {"name": "many", "base": {"chain": {"n": 60}, "t_end_us": 2e6,
                                        "cache": False},
               # Distinct systems (a radius-only axis is one dimensionless
               # system, whose runs the daemon derives from one run).
               "axes": [{"paths": ["chain.n"],
                         "values": [20 + k for k in range(60)]}]}
        d.api("POST", "/v1/sweeps", req, expect=201)
        many = window(3.0, 60)
        check(health_slurm(d)["in_flight"] >= 60, "60 jobs in flight")
        check(len(calls(log, "sbatch")) - sbatch_before == 1,
              "the 60-run sweep is one sbatch")
        for name, ts in (("1 in flight", few), ("60 in flight", many)):
            gaps = [b - a for a, b in zip(ts, ts[1:])]
            check(len(ts) >= 3 and min(gaps) >= 0.95 * poll,
                  "%s: one squeue per interval of %.1f s (calls at gaps %s)"
                  % (name, poll, [round(g, 2) for g in gaps]))
        ratio = len(many) / len(few)
        print("# squeue calls in 3 s: %d with 1 job in flight, %d with 60 "
              "(ratio %.2f); sbatch %d, scancel %d"
              % (len(few), len(many), ratio, len(calls(log, "sbatch")),
                 len(calls(log, "scancel"))))
        check(0.5 <= ratio <= 1.5, "the squeue rate does not grow with the "
              "jobs in flight: %d vs %d calls" % (len(many), len(few)))
    finally:
        d.stop()
        ids = list(squeue(d.prefix))
        if ids:
            subprocess.run(["scancel"] + ids)


def forget_two_jobs(exe, tmp, bindir):
    """Two jobs handed over, the daemon killed (-9), both jobs forgotten by
    Slurm without results (cancelled there, and the database's ids pointing
    to ids Slurm never had, as after MinJobAge).  Returns their ids."""
    d = WrappedDaemon(exe, tmp, bindir).start()
    ids = [d.api("POST", "/v1/jobs", spec(n=60, t_end_us=3e5, name="g%d" % k,
                                          cache=False), expect=201)["id"]
           for k in range(2)]
    deadline = time.time() + 30
    sids = []
    while time.time() < deadline:
        sids = [d.api("GET", "/v1/jobs/%d" % i)["executor"].get("slurm_job_id")
                for i in ids]
        if all(sids):
            break
        time.sleep(0.1)
    check(all(sids), "handed over: %s" % sids)
    d.kill9()
    subprocess.run(["scancel"] + sids, check=True)
    deadline = time.time() + 30
    while time.time() < deadline:
        q = squeue(d.prefix)
        if all(q.get(x, ("gone",))[0] in ("CANCELLED", "gone") for x in sids):
            break
        time.sleep(0.2)
    db = sqlite3.connect(os.path.join(tmp, "test.db"))
    for k, i in enumerate(ids):
        db.execute("UPDATE jobs SET slurm_job_id = ? WHERE id = ?",
                   (str(67100000 + k), i))
    db.commit()
    db.close()
    return ids


def test_sacct_disabled_falls_back_to_the_output_directory(exe, tmp):
    bindir, log = make_wrappers(tmp)
    ids = forget_two_jobs(exe, tmp, bindir)
    d2 = WrappedDaemon(exe, tmp, bindir).start()
    for i in ids:
        j = wait_final(d2, i, timeout=30)
        err = j["error"] or ""
        check(j["state"] == "failed" and "left the Slurm queue without "
              "results" in err and "accounting is disabled" in err,
              "judged from its directory, saying why: %s" % err)
    time.sleep(1.5)
    n = len(calls(log, "sacct"))
    check(n == 1 and health_slurm(d2)["sacct_calls"] == 1,
          "sacct asked once for both jobs, then never again: %d" % n)
    d2.stop()


def test_sacct_states_are_used_where_accounting_is_enabled(exe, tmp):
    # The one-node cluster has no accounting: here sacct is a double that
    # answers as sacct --parsable2 does with accounting (JobID|State|
    # ExitCode, one line per job asked for), a TIMEOUT for each.
    bindir, log = make_wrappers(tmp)
    ids = forget_two_jobs(exe, tmp, bindir)
    with open(os.path.join(bindir, "sacct"), "w") as f:
        f.write('#!/bin/sh\necho "$(date +%%s.%%N) sacct" >>"%s"\n'
                'for a; do case $a in --jobs=*) ids=${a#--jobs=} ;; esac; '
                'done\n'
                'echo "$ids" | tr , "\\n" | while read -r j; do '
                'echo "$j|TIMEOUT|0:15"; done\n' % log)
    d2 = WrappedDaemon(exe, tmp, bindir).start()
    for i in ids:
        j = wait_final(d2, i, timeout=30)
        err = j["error"] or ""
        check(j["state"] == "failed" and "ended TIMEOUT" in err and
              "exit code 0:15, from sacct" in err,
              "failed with sacct's state: %s" % err)
    check(len(calls(log, "sacct")) == 1, "one sacct call for both jobs")
    d2.stop()


if __name__ == "__main__":
    ensure_cluster()
    only = sys.argv[2:]
    run_tests([t for t in [test_sbatch_retried_on_transient_failure,
                           test_sbatch_refusal_is_not_retried,
                           test_one_squeue_per_interval_whatever_in_flight,
                           test_sacct_disabled_falls_back_to_the_output_directory,
                           test_sacct_states_are_used_where_accounting_is_enabled]
               if not only or t.__name__ in only], sys.argv[1])
