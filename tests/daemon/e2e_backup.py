"""`hertzchaind backup` while the daemon serves (issue 16, item 6).

Checked against the stated requirement and the runs' determinism:
- a backup taken while a job runs (after a checkpoint) succeeds without
  the daemon's lock: the daemon goes on serving during it and its running
  job finishes undisturbed;
- the copy, served by a new daemon (the documented restore), lists every
  job the database held at the snapshot, with the same ids, names and
  finished results; the job that was running resumes from its checkpoint
  ("resumed": true) and its results equal, bit for bit, those of the same
  spec run in one go (the determinism the engine guarantees);
- an existing OUT is refused and left as it was; a missing --db is
  refused without creating anything.

usage: e2e_backup.py PATH/TO/hertzchaind
"""
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Daemon, check, run_tests, spec  # noqa: E402
from e2e_crash import (CRASH_SPEC, series_text, strip_timing,  # noqa: E402
                       wait_checkpointed)


def backup(exe, db, out, env=None):
    t0 = time.time()
    r = subprocess.run([exe, "backup", "--db", db, out], capture_output=True,
                       text=True, timeout=300, env=env)
    return r, time.time() - t0


def test_backup_during_running_job_restores_and_resumes(exe, tmp):
    d = Daemon(exe, tmp, workers=1, extra=["--checkpoint-every", "0.5"])
    d.start()
    done = []
    for i in range(3):
        j = d.api("POST", "/v1/jobs", spec(n=10, t_end_us=2000.0,
                                            name="small-%d" % i, cache=False),
                  expect=201)
        d.wait_state(j["id"], ("succeeded",))
        done.append(j["id"])
    long_job = d.api("POST", "/v1/jobs", CRASH_SPEC, expect=201)
    wait_checkpointed(d, long_job["id"], 0.15)
    out = os.path.join(tmp, "backup", "hc-backup.db")
    os.mkdir(os.path.dirname(out))
    r, secs = backup(exe, d.db, out)
    check(r.returncode == 0, "backup: rc %d %s %s" % (r.returncode, r.stdout,
                                                       r.stderr))
    # The daemon kept serving and its job kept running.
    state = d.api("GET", "/v1/jobs/%d" % long_job["id"])
    check(state["state"] in ("running", "succeeded"),
          "the daemon's job after the backup: %s" % state["state"])
    mode = os.stat(out).st_mode & 0o777
    check(mode == 0o600, "the backup is mode 0600, not %o" % mode)
    check(not os.path.exists(out + ".partial"), "no .partial left")
    print("# %s (%.2f s with the daemon serving)" % (r.stdout.strip(), secs))
    original = {j["id"]: j for j in d.api("GET", "/v1/jobs?limit=200")["jobs"]}
    finished = d.wait_state(long_job["id"], ("succeeded",), timeout=180)
    check(finished["state"] == "succeeded", "the original run finished")
    ref = d.api("GET", "/v1/jobs/%d/results" % long_job["id"])
    ref_series = series_text(d, long_job["id"])
    small_results = {i: d.api("GET", "/v1/jobs/%d/results" % i) for i in done}
    check(d.stop() == 0, "the original daemon exits cleanly")

    # Restore: serve the copy, as README's "Backup and restore" says.
    rtmp = os.path.join(tmp, "restored")
    os.mkdir(rtmp)
    shutil.copy(out, os.path.join(rtmp, "test.db"))
    r2 = Daemon(exe, rtmp, workers=1)
    r2.admin_token = d.admin_token    # the copy holds the same users
    r2.start()
    listed = {j["id"]: j for j in r2.api("GET", "/v1/jobs?limit=200")["jobs"]}
    check(set(listed) == set(done) | {long_job["id"]},
          "every job of the snapshot is listed: %s vs %s"
          % (sorted(listed), sorted(set(done) | {long_job["id"]})))
    for i in done:
        check(listed[i]["name"] == original[i]["name"] and
              listed[i]["state"] == "succeeded", listed[i])
        check(r2.api("GET", "/v1/jobs/%d/results" % i) == small_results[i],
              "results of job %d survive the backup" % i)
    resumed = r2.wait_state(long_job["id"], ("succeeded", "failed"),
                            timeout=180)
    check(resumed["state"] == "succeeded", resumed.get("error"))
    res = r2.api("GET", "/v1/jobs/%d/results" % long_job["id"])
    check(res.get("resumed") is True,
          "the running job resumed from its checkpoint in the copy")
    check(strip_timing(res) == strip_timing(ref),
          "the resumed job's results equal the uninterrupted run's")
    check(series_text(r2, long_job["id"]) == ref_series,
          "the resumed job's series equals the uninterrupted run's")
    print("# restored: %d jobs listed; job %d resumed and equals the "
          "uninterrupted run bit for bit" % (len(listed), long_job["id"]))
    check(r2.stop() == 0, "clean exit")


def test_backup_refusals(exe, tmp):
    d = Daemon(exe, tmp, workers=1).start()
    out = os.path.join(tmp, "exists.db")
    with open(out, "w") as f:
        f.write("keep me")
    r, _ = backup(exe, d.db, out)
    check(r.returncode == 2 and "exists" in r.stderr, "existing OUT: %d %s"
          % (r.returncode, r.stderr))
    check(open(out).read() == "keep me", "an existing OUT is left as it was")
    missing = os.path.join(tmp, "no-such.db")
    r, _ = backup(exe, missing, os.path.join(tmp, "b.db"))
    check(r.returncode == 2 and not os.path.exists(missing) and
          not os.path.exists(os.path.join(tmp, "b.db")),
          "missing --db: %d %s" % (r.returncode, r.stderr))
    r, _ = backup(exe, d.db, os.path.join(tmp, "no-dir", "b.db"))
    check(r.returncode == 2 and "does not exist" in r.stderr,
          "missing folder: %d %s" % (r.returncode, r.stderr))
    check(d.stop() == 0, "clean exit")


if __name__ == "__main__":
    run_tests([test_backup_refusals,
               test_backup_during_running_job_restores_and_resumes],
              sys.argv[1])
