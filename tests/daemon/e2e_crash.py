#!/usr/bin/python3
"""End-to-end: crash safety of a real hertzchaind.

- kill -9 in the middle of a run; the next start resumes the job from its
  checkpoint and its series and results equal those of the same spec run
  without interruption (series JSON byte for byte at max_points=0, results
  identical except the timing fields).
- SIGTERM: exit 0, the job stays running in the database, the next start
  finishes it, with the same series as an uninterrupted run.
- A second daemon on the same database refuses to start.

Usage: e2e_crash.py HERTZCHAIND
"""
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Daemon, check, run_tests, spec  # noqa: E402

# Fields of results.json that measure this process, not the physics.
TIMING = {"wall_seconds", "ns_per_grain_step", "analysis_seconds",
          "resumed"}

# About 4 s of integration on this machine (38 grains, 2e5 us, ~450 steps
# per us at the default tolerance): long enough to be killed in the middle
# after a checkpoint.
CRASH_SPEC = spec(n=38, t_end_us=2e5, name="crash", cache=False,
                  record={"every_us": 20.0})


def strip_timing(doc):
    if isinstance(doc, dict):
        return {k: strip_timing(v) for k, v in doc.items() if k not in TIMING}
    if isinstance(doc, list):
        return [strip_timing(v) for v in doc]
    return doc


def series_text(d, job_id):
    """The whole series as the daemon sends it, with the job id (the only
    thing that may differ between two jobs) taken out."""
    st, _, body = d.request("GET", "/v1/jobs/%d/series?max_points=0" % job_id,
                            token=d.admin_token, raw=True)
    check(st == 200, "series of %d: %d" % (job_id, st))
    prefix = b'{"job_id":%d,' % job_id
    check(body.startswith(prefix), body[:60])
    return body[len(prefix):]


def wait_checkpointed(d, job_id, min_fraction, timeout=60):
    """Wait until the job runs and its stored progress (written with each
    checkpoint) passed min_fraction."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        con_rows = d.api("GET", "/v1/jobs/%d" % job_id)
        if con_rows["state"] != "running" and con_rows["state"] != "queued":
            raise AssertionError("job ended before the interruption: %s"
                                 % con_rows["state"])
        import sqlite3
        con = sqlite3.connect(d.db, timeout=10)
        try:
            row = con.execute("SELECT count(*) FROM checkpoints WHERE job_id=?",
                              (job_id,)).fetchone()
        finally:
            con.close()
        if row[0] and con_rows["progress"]["fraction"] >= min_fraction:
            return con_rows
        time.sleep(0.1)
    raise AssertionError("no checkpoint of job %d within %ds" % (job_id,
                                                                  timeout))


def reference_run(d):
    """The same spec, never interrupted."""
    ref = d.api("POST", "/v1/jobs", CRASH_SPEC, expect=201)
    check(ref["cached"] is False, "cache: false really runs")
    done = d.wait_state(ref["id"], ("succeeded", "failed"), timeout=120)
    check(done["state"] == "succeeded", done["error"])
    return ref["id"]


def test_kill9_resume_bit_identical(exe, tmp):
    d = Daemon(exe, tmp, workers=1, extra=["--checkpoint-every", "0.5"])
    d.start()
    job = d.api("POST", "/v1/jobs", CRASH_SPEC, expect=201)
    wait_checkpointed(d, job["id"], 0.2)
    d.kill9()

    d.start()
    resumed = d.wait_state(job["id"], ("succeeded", "failed"), timeout=120)
    check(resumed["state"] == "succeeded", resumed["error"])
    res = d.api("GET", "/v1/jobs/%d/results" % job["id"])
    check(res.get("resumed") is True, "the job resumed from its checkpoint")

    ref_id = reference_run(d)
    ref = d.api("GET", "/v1/jobs/%d/results" % ref_id)
    check(ref.get("resumed") is False, "the reference ran in one go")
    check(strip_timing(res) == strip_timing(ref),
          "results differ:\n%s\n%s" % (strip_timing(res), strip_timing(ref)))
    a, b = series_text(d, job["id"]), series_text(d, ref_id)
    check(a == b, "series differ (%d vs %d bytes)" % (len(a), len(b)))
    check(len(a) > 10000, "a real series was compared")
    check(d.stop() == 0, "clean exit")


def test_sigterm_checkpoints_and_resumes(exe, tmp):
    d = Daemon(exe, tmp, workers=1, extra=["--checkpoint-every", "30"])
    d.start()
    job = d.api("POST", "/v1/jobs", CRASH_SPEC, expect=201)
    deadline = time.time() + 60
    while d.api("GET", "/v1/jobs/%d" % job["id"])["progress"]["fraction"] \
            < 0.2:
        check(time.time() < deadline, "job did not progress")
        time.sleep(0.1)
    t0 = time.time()
    rc = d.stop(signal.SIGTERM)
    check(rc == 0, "SIGTERM exits 0, got %s" % rc)
    check(time.time() - t0 < 10, "stops promptly")
    # The long checkpoint interval means only the stop wrote one.
    import sqlite3
    con = sqlite3.connect(d.db)
    state, = con.execute("SELECT state FROM jobs WHERE id=?",
                         (job["id"],)).fetchone()
    ck, = con.execute("SELECT count(*) FROM checkpoints WHERE job_id=?",
                      (job["id"],)).fetchone()
    con.close()
    check(ck == 1, "the stop wrote a checkpoint")
    check(state in (1, "running"), "left running for the next start: %r"
          % (state,))

    d.start()
    done = d.wait_state(job["id"], ("succeeded", "failed"), timeout=120)
    check(done["state"] == "succeeded", done["error"])
    check(d.api("GET", "/v1/jobs/%d/results" % job["id"])["resumed"] is True,
          "resumed")
    ref_id = reference_run(d)
    check(series_text(d, job["id"]) == series_text(d, ref_id),
          "series equal an uninterrupted run's")
    check(d.stop(signal.SIGINT) == 0, "SIGINT exits 0 too")


def test_second_daemon_refused(exe, tmp):
    d = Daemon(exe, tmp).start()
    env = d.env()
    t0 = time.time()
    out = subprocess.run([exe, "serve", "--listen", "127.0.0.1:0", "--db",
                          d.db], capture_output=True, text=True, env=env,
                         timeout=30)
    check(out.returncode == 3, "a second daemon must not start: exit 3 "
          "(database error), got %d" % out.returncode)
    check(time.time() - t0 < 10, "refuses at once")
    check("in use" in out.stderr and str(d.proc.pid) in out.stderr,
          "clear message naming the holder: %r" % out.stderr)
    check("listening" not in out.stdout, out.stdout)
    # The first one is unaffected.
    check(d.api("GET", "/v1/health", token="")["status"] == "ok", "alive")
    check(d.stop() == 0, "clean exit")
    # Once it is gone, a new one starts on the same database.
    d.start()
    check(d.api("GET", "/v1/me")["name"] == "admin", "same users")
    d.stop()


if __name__ == "__main__":
    run_tests([test_second_daemon_refused, test_kill9_resume_bit_identical,
               test_sigterm_checkpoints_and_resumes], sys.argv[1])
