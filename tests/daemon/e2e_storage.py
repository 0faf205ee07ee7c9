#!/usr/bin/python3
"""End-to-end: storage is predicted, refused early, accounted per user and
reclaimable (issue 11).  A real hertzchaind on 127.0.0.1:0, a real SQLite
file read back independently with Python's sqlite3.

Usage: e2e_storage.py HERTZCHAIND
"""
import hashlib
import os
import sqlite3
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Daemon, check, error_of, run_tests, spec  # noqa: E402

TABLES = ("users", "tokens", "jobs", "checkpoints", "streams", "chunks",
          "chunk_meta", "curves", "sweeps", "sweep_runs")

# The requests that wrote hundreds of MB to GB (items 1 and 3).
RUNAWAY_KE = {"chain": {"n": 100000}, "t_end_us": 1000, "dt_us": 0.001,
              "record": {"ke_density_every_us": 1e-6}, "analyses": [],
              "cache": False}
RUNAWAY_SERIES = {"chain": {"n": 38}, "t_end_us": 20000, "dt_us": 0.002,
                  "record": {"every_us": 1e-6}}
BIG_CHAIN = {"chain": {"n": 100000}, "t_end_us": 100}


def snapshot(db):
    """Row counts of every table and a digest of every row of them: the
    database's content, independent of the daemon."""
    con = sqlite3.connect(db, timeout=10)
    try:
        out = {}
        h = hashlib.sha256()
        for t in TABLES:
            out[t] = con.execute("SELECT count(*) FROM %s" % t).fetchone()[0]
            for row in con.execute("SELECT * FROM %s ORDER BY rowid" % t):
                h.update(repr(row).encode())
        out["digest"] = h.hexdigest()
        return out
    finally:
        con.close()


def held_bytes(db, job_id):
    """What job job_id holds, summed from its rows (not from the daemon's
    counter)."""
    con = sqlite3.connect(db, timeout=10)
    try:
        q = [("SELECT coalesce(sum(length(steps) + length(data)), 0) FROM "
              "chunks WHERE job_id = ?"),
             ("SELECT coalesce(sum(coalesce(length(m.summary), 0) + "
              "coalesce(length(m.coarse), 0)), 0) FROM chunk_meta m "
              "JOIN chunks c ON c.id = m.chunk_id WHERE c.job_id = ?"),
             "SELECT coalesce(sum(length(json)), 0) FROM curves WHERE job_id = ?",
             "SELECT coalesce(sum(length(data)), 0) FROM checkpoints WHERE job_id = ?",
             "SELECT coalesce(length(results_json), 0) FROM jobs WHERE id = ?"]
        return sum(con.execute(s, (job_id,)).fetchone()[0] or 0 for s in q)
    finally:
        con.close()


def refused(d, path, body, code, token=None, field=None, words=()):
    """POST body: a 413 with code, fast, naming field and words; the
    database unchanged.  Returns the message."""
    before = snapshot(d.db)
    t0 = time.time()
    st, _, doc = d.request("POST", path, body, token or d.admin_token)
    dt = time.time() - t0
    e = error_of(doc)
    check(st == 413 and e["code"] == code,
          "%s: expected 413 %s, got %d %s" % (path, code, st, e))
    check(dt < 1.0, "refused in %.2f s, not < 1 s" % dt)
    if field:
        check(e.get("field") == field and e["message"].startswith(field),
              "the refusal names %s: %r" % (field, e))
    for w in words:
        check(w in e["message"], "the message names %r: %r" % (w, e["message"]))
    check(snapshot(d.db) == before, "the database changed on a refusal")
    print("# refused in %.3f s: %s" % (dt, e["message"]))
    return e["message"]


def test_runaway_requests_refused_unchanged(exe, tmp):
    d = Daemon(exe, tmp).start()
    # 10^6 + 1 rows of 100 001 KE densities: 800 GB, named by its stream.
    refused(d, "/v1/jobs", RUNAWAY_KE, "storage_limit",
            field="/record/ke_density_every_us",
            words=("ke_density", "800016800016 bytes", "1000001 rows",
                   "536870912 bytes"))
    # The series at every step of dt = 0.002 for 20 000 us: 10^7 + 1 rows.
    refused(d, "/v1/jobs", RUNAWAY_SERIES, "storage_limit",
            field="/record/every_us",
            words=("series", "10000001 rows", "1040000104 bytes"))
    # The long chain of the issue no longer stores its analyses' data (the
    # late window and grain energies are analysed, not stored): it fits.
    job = d.api("POST", "/v1/jobs", BIG_CHAIN, expect=201)
    con = sqlite3.connect(d.db, timeout=10)
    predicted = con.execute("SELECT predicted_bytes FROM jobs WHERE id = ?",
                            (job["id"],)).fetchone()[0]
    con.close()
    print("# n = 100000, t_end 100 us: predicted %d bytes" % predicted)
    check(0 < predicted < 32 << 20, "predicted %d bytes" % predicted)
    d.api("POST", "/v1/jobs/%d/cancel" % job["id"])
    d.wait_state(job["id"], ("cancelled", "succeeded", "failed"))
    d.stop()

    # A quota of 1 MiB and a floor of free disk the machine cannot have.
    d2 = Daemon(exe, tmp, extra=["--storage-quota-gb", str(1.0 / 1024)])
    d2.start()
    small = spec(n=38, t_end_us=200000.0, cache=False)
    msg = refused(d2, "/v1/jobs", small, "quota_exceeded",
                  field="/record/every_us",
                  words=("user 'admin'", "1 MiB (1048576 bytes)"))
    check("series" in msg, "the largest stream is named: %r" % msg)
    sweep = {"base": spec(n=38, t_end_us=2000.0, cache=False),
             "axes": [{"paths": ["chain.n"], "values": list(range(10, 60))}]}
    refused(d2, "/v1/sweeps", sweep, "quota_exceeded",
            words=("the sweep's 50 runs",))
    d2.stop()
    d3 = Daemon(exe, tmp, extra=["--min-free-disk-mb", "1000000000000"])
    d3.start()
    refused(d3, "/v1/jobs", spec(cache=False), "insufficient_storage",
            words=("--min-free-disk-mb", "free"))
    d3.stop()


def test_usage_accounting_and_delete(exe, tmp):
    d = Daemon(exe, tmp).start()
    bob = d.api("POST", "/v1/users", {"name": "bob"}, expect=201)["token"]
    alice = d.api("POST", "/v1/users", {"name": "alice"}, expect=201)["token"]
    me = d.api("GET", "/v1/me", token=bob)
    check(me["storage"]["stored_bytes"] == 0 and me["jobs"]["total"] == 0, me)
    check(me["storage"]["quota_bytes"] == 10 << 30 and
          me["storage"]["quota_default"] is True, me)
    check(me["limits"]["max_job_storage_bytes"] == 512 << 20, me)
    job = d.api("POST", "/v1/jobs", spec(n=20, t_end_us=5000.0, cache=False),
                token=bob, expect=201)
    d.wait_state(job["id"], ("succeeded",), token=bob)
    me = d.api("GET", "/v1/me", token=bob)
    held = held_bytes(d.db, job["id"])
    check(held > 0 and me["storage"]["stored_bytes"] == held,
          "stored_bytes %d equals the rows' bytes %d" %
          (me["storage"]["stored_bytes"], held))
    check(me["storage"]["reserved_bytes"] == 0, me)
    check(me["cpu_seconds"] > 0, "CPU seconds counted: %r" % me)
    con = sqlite3.connect(d.db, timeout=10)
    predicted = con.execute("SELECT predicted_bytes FROM jobs WHERE id = ?",
                            (job["id"],)).fetchone()[0]
    con.close()
    check(held <= predicted, "stored %d <= predicted %d" % (held, predicted))
    print("# a 20-grain 5000 us job: stored %d bytes, predicted %d" %
          (held, predicted))
    users = {u["name"]: u for u in d.api("GET", "/v1/users")["users"]}
    check(users["bob"]["storage"]["stored_bytes"] == held, users["bob"])
    check(users["alice"]["storage"]["stored_bytes"] == 0, users["alice"])
    # Only bob or an admin may delete it; alice sees no such job.
    st, _, doc = d.request("DELETE", "/v1/jobs/%d" % job["id"], token=alice)
    check(st == 404, "another user's delete is a 404, got %d %s" % (st, doc))
    d.api("POST", "/v1/users/bob/quota", {"storage_gb": 2})
    check(d.api("GET", "/v1/me", token=bob)["storage"]["quota_bytes"] ==
          2 << 30, "the admin API sets the quota")
    st, _, doc = d.request("POST", "/v1/users/bob/quota", {"storage_gb": -1},
                           token=d.admin_token)
    check(st == 400 and error_of(doc)["field"] == "/storage_gb", doc)
    st, _, doc = d.request("POST", "/v1/users/bob/quota", {"storage_gb": 1},
                           token=bob)
    check(st == 403, "a user cannot set quotas: %d" % st)
    d.api("DELETE", "/v1/jobs/%d" % job["id"], token=bob)
    me = d.api("GET", "/v1/me", token=bob)
    check(me["storage"]["stored_bytes"] == 0 and me["jobs"]["total"] == 0,
          "usage drops on delete: %r" % me)
    snap = snapshot(d.db)
    check(snap["chunks"] == 0 and snap["curves"] == 0 and
          snap["streams"] == 0, "nothing of the job is left: %r" % snap)
    d.api("GET", "/v1/jobs/%d" % job["id"], token=bob, expect=404)
    # A running job is cancelled first, then deleted.
    long_job = d.api("POST", "/v1/jobs",
                     spec(n=38, t_end_us=3e6, cache=False),
                     token=bob, expect=201)
    d.wait_state(long_job["id"], ("running",), token=bob)
    t0 = time.time()
    d.api("DELETE", "/v1/jobs/%d" % long_job["id"], token=bob)
    check(time.time() - t0 < 5, "a running job is deleted within seconds")
    check(snapshot(d.db)["jobs"] == 0, "the running job is gone")
    # The quota CLI on the database directly.
    out = subprocess.run([exe, "user", "quota", "bob", "--storage-gb", "3",
                          "--db", d.db], capture_output=True, text=True)
    check(out.returncode == 0, out.stderr)
    check(d.api("GET", "/v1/me", token=bob)["storage"]["quota_bytes"] ==
          3 << 30, "user quota --storage-gb 3")
    out = subprocess.run([exe, "user", "quota", "nobody", "--storage-gb", "3",
                          "--db", d.db], capture_output=True, text=True)
    check(out.returncode == 2 and "nobody" in out.stderr, out.stderr)
    d.stop()


def test_running_job_fails_at_its_quota_keeping_its_rows(exe, tmp):
    d = Daemon(exe, tmp, extra=["--checkpoint-every", "0.2"]).start()
    bob = d.api("POST", "/v1/users", {"name": "bob"}, expect=201)["token"]
    job = d.api("POST", "/v1/jobs",
                spec(n=38, t_end_us=2e6, cache=False,
                     record={"every_us": 1.0, "ke_density_every_us": 10.0}),
                token=bob, expect=201)
    d.wait_state(job["id"], ("running",), token=bob)
    deadline = time.time() + 60
    while held_bytes(d.db, job["id"]) < 200000 and time.time() < deadline:
        time.sleep(0.1)
    # The quota falls below what it already holds: it stops within seconds.
    d.api("POST", "/v1/users/bob/quota", {"storage_gb": 1e-6})
    done = d.wait_state(job["id"], ("failed", "succeeded"), token=bob,
                        timeout=30)
    check(done["state"] == "failed" and "quota" in (done["error"] or ""),
          "fails naming the quota: %r" % done.get("error"))
    check(held_bytes(d.db, job["id"]) > 0, "it keeps what it stored")
    # What it stored is still served.
    d.api("GET", "/v1/jobs/%d/series?max_points=100" % job["id"], token=bob)
    d.stop()


def test_cache_hits_keep_their_results_when_the_source_goes(exe, tmp):
    d = Daemon(exe, tmp).start()
    bob = d.api("POST", "/v1/users", {"name": "bob"}, expect=201)["token"]
    s = spec(n=12, t_end_us=3000.0)
    src = d.api("POST", "/v1/jobs", s, expect=201)
    d.wait_state(src["id"], ("succeeded",))
    hit = d.api("POST", "/v1/jobs", s, token=bob, expect=201)
    check(hit["cached"] is True, "served from the cache: %r" % hit)
    series = d.api("GET", "/v1/jobs/%d/series?max_points=0" % hit["id"],
                   token=bob)
    results = d.api("GET", "/v1/jobs/%d/results" % hit["id"], token=bob)
    curves = d.api("GET", "/v1/jobs/%d/curves" % hit["id"], token=bob)
    check(d.api("GET", "/v1/me", token=bob)["storage"]["stored_bytes"] ==
          held_bytes(d.db, hit["id"]), "a hit holds only its results copy")
    d.api("DELETE", "/v1/jobs/%d" % src["id"])
    d.api("GET", "/v1/jobs/%d" % src["id"], expect=404)
    check(d.api("GET", "/v1/jobs/%d/series?max_points=0" % hit["id"],
                token=bob) == series, "the hit's series survive")
    check(d.api("GET", "/v1/jobs/%d/results" % hit["id"], token=bob) ==
          results, "the hit's results survive")
    check(d.api("GET", "/v1/jobs/%d/curves" % hit["id"], token=bob) ==
          curves, "the hit's curves survive")
    me = d.api("GET", "/v1/me", token=bob)
    check(me["storage"]["stored_bytes"] == held_bytes(d.db, hit["id"]) and
          me["storage"]["stored_bytes"] > 1000,
          "the heir is charged for what it inherited: %r" % me)
    again = d.api("POST", "/v1/jobs", s, expect=201)
    check(again["cached"] is True, "the heir is the cache's new source")

    # An ensemble: its hit lists the source's replicas, and keeps them (and
    # the bytes they hold, charged to the heir's owner) when it goes.
    e = dict(spec(n=12, t_end_us=2000.0),
             ensemble={"replicas": 3, "perturbation": 1e-6})
    esrc = d.api("POST", "/v1/jobs", e, expect=201)
    d.wait_state(esrc["id"], ("succeeded",))
    reps = d.api("GET", "/v1/jobs/%d/replicas" % esrc["id"])["replicas"]
    check([r["replica"] for r in reps] == [0, 1, 2] and
          all(r["state"] == "succeeded" and r["results"] for r in reps),
          "the source's replicas: %r" % reps)
    ehit = d.api("POST", "/v1/jobs", e, token=bob, expect=201)
    check(ehit["cached"] is True, "ensemble served from the cache: %r" % ehit)
    path = "/v1/jobs/%d/replicas" % ehit["id"]
    check(d.api("GET", path, token=bob)["replicas"] == reps,
          "the hit shows its source's replicas")
    before = d.api("GET", "/v1/me", token=bob)["storage"]["stored_bytes"]
    d.api("DELETE", "/v1/jobs/%d" % esrc["id"])
    check(d.api("GET", path, token=bob)["replicas"] == reps,
          "the hit keeps the replicas when its source goes")
    con = sqlite3.connect(d.db, timeout=10)
    try:
        rep_bytes = con.execute(
            "SELECT sum(coalesce(length(checkpoint), 0) + "
            "coalesce(length(results_json), 0)) FROM job_replicas "
            "WHERE job_id = ?", (ehit["id"],)).fetchone()[0]
    finally:
        con.close()
    after = d.api("GET", "/v1/me", token=bob)["storage"]["stored_bytes"]
    check(rep_bytes > 0 and after == held_bytes(d.db, ehit["id"]) + rep_bytes
          + held_bytes(d.db, hit["id"]) and after > before,
          "the heir's owner is charged exactly for the replicas it inherited:"
          " %d -> %d, replicas %r" % (before, after, rep_bytes))
    d.stop()


def file_bytes(db):
    """The database file after a full checkpoint (WAL folded in)."""
    con = sqlite3.connect(db, timeout=10)
    try:
        con.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchall()
    finally:
        con.close()
    return os.path.getsize(db)


def test_delete_and_resubmit_does_not_grow_the_file(exe, tmp):
    d = Daemon(exe, tmp, workers=2).start()

    def batch(tag):
        ids = []
        for k in range(10):
            s = spec(n=38, t_end_us=30000.0, name="%s%d" % (tag, k),
                     cache=False, tolerance=1e-6,
                     kicks=[{"grain": 1, "velocity_mm_us": 9.899e-5 * (1 + k * 1e-3)}])
            ids.append(d.api("POST", "/v1/jobs", s, expect=201)["id"])
        for i in ids:
            d.wait_state(i, ("succeeded",), timeout=120)
        return ids

    first = batch("a")
    size1 = file_bytes(d.db)
    for i in first:
        d.api("DELETE", "/v1/jobs/%d" % i)
    size_del = file_bytes(d.db)
    batch("b")
    size2 = file_bytes(d.db)
    print("# 10 jobs: file %d bytes; after deleting them %d; after 10 like "
          "them %d (growth %.2f %%)" % (size1, size_del, size2,
                                        100.0 * (size2 - size1) / size1))
    check(size_del < size1 / 2, "deleting returns the pages: %d -> %d" %
          (size1, size_del))
    check(size2 <= 1.10 * size1, "grows by <= 10 %%: %d -> %d" % (size1, size2))
    d.stop()


def test_sweep_delete_and_prune(exe, tmp):
    d = Daemon(exe, tmp).start()
    sw = d.api("POST", "/v1/sweeps",
               {"base": spec(n=10, t_end_us=2000.0, cache=False),
                "axes": [{"paths": ["chain.n"], "values": [10, 12]}]},
               expect=201)
    deadline = time.time() + 60
    while time.time() < deadline:
        got = d.api("GET", "/v1/sweeps/%d" % sw["id"])
        if got["state"] in ("succeeded", "partial", "failed"):
            break
        time.sleep(0.1)
    d.api("DELETE", "/v1/sweeps/%d" % sw["id"])
    d.api("GET", "/v1/sweeps/%d" % sw["id"], expect=404)
    snap = snapshot(d.db)
    check(snap["jobs"] == 0 and snap["sweep_runs"] == 0 and
          snap["sweeps"] == 0 and snap["chunks"] == 0,
          "the sweep and its runs are gone: %r" % snap)
    # prune: a cancelled and a succeeded job; only the cancelled one goes.
    ok = d.api("POST", "/v1/jobs", spec(cache=False), expect=201)
    d.wait_state(ok["id"], ("succeeded",))
    gone = d.api("POST", "/v1/jobs",
                 spec(n=38, t_end_us=3e6, cache=False),
                 expect=201)
    d.wait_state(gone["id"], ("running",))
    d.api("POST", "/v1/jobs/%d/cancel" % gone["id"])
    d.wait_state(gone["id"], ("cancelled",))
    out = subprocess.run([exe, "prune", "--older-than", "0", "--state",
                          "failed,cancelled", "--db", d.db],
                         capture_output=True, text=True)
    check(out.returncode == 0 and "pruned 1 job" in out.stdout,
          "prune: %s %s" % (out.stdout, out.stderr))
    d.api("GET", "/v1/jobs/%d" % gone["id"], expect=404)
    d.api("GET", "/v1/jobs/%d" % ok["id"])
    out = subprocess.run([exe, "prune", "--older-than", "1", "--state",
                          "running", "--db", d.db],
                         capture_output=True, text=True)
    check(out.returncode == 2 and "running" in out.stderr, out.stderr)
    typo = d.db + "x"
    out = subprocess.run([exe, "prune", "--older-than", "1", "--db", typo],
                         capture_output=True, text=True)
    check(out.returncode == 2 and typo in out.stderr
          and not os.path.exists(typo),
          "a --db that names nothing is refused, not made: %d %s"
          % (out.returncode, out.stderr))
    d.stop()


def test_old_database_switches_to_incremental_vacuum(exe, tmp):
    d = Daemon(exe, tmp).start()
    d.stop()
    con = sqlite3.connect(d.db)
    con.execute("PRAGMA auto_vacuum = NONE")
    con.execute("VACUUM")
    check(con.execute("PRAGMA auto_vacuum").fetchone()[0] == 0, "made old")
    con.close()
    d.start()
    check(any("incremental auto-vacuum" in l for l in d.stdout_lines),
          "the start says it switched: %r" % d.stdout_lines)
    d.stop()
    con = sqlite3.connect(d.db)
    check(con.execute("PRAGMA auto_vacuum").fetchone()[0] == 2,
          "auto_vacuum is INCREMENTAL")
    con.close()


def test_sweep_runs_admitted_as_jobs_alone(exe, tmp):
    """A sweep's runs meet the storage limits exactly as the same jobs
    submitted alone (hc_sweep_submit holds the one check): a run over the
    per-job limit is a refused run with the job's own message while the
    others go on, and every queued run reserves the bytes the job alone
    reserves."""
    d = Daemon(exe, tmp, extra=["--max-job-storage-mb", "8"]).start()
    lengths = [1000.0, 2000.0, 400000.0]
    alone = []
    for t in lengths:
        st, _, doc = d.request("POST", "/v1/jobs",
                               spec(n=10, t_end_us=t, cache=False),
                               d.admin_token)
        alone.append((st, doc))
    check([st for st, _ in alone] == [201, 201, 413],
          "alone: the two short jobs fit 8 MiB, the long one does not: %r"
          % [st for st, _ in alone])
    con = sqlite3.connect(d.db, timeout=10)
    alone_bytes = [con.execute("SELECT predicted_bytes FROM jobs WHERE id = ?",
                               (doc["id"],)).fetchone()[0]
                   for st, doc in alone if st == 201]
    sweep = {"base": spec(n=10, cache=False),
             "axes": [{"paths": ["t_end_us"], "values": lengths}]}
    sw = d.api("POST", "/v1/sweeps", sweep, expect=201)
    runs = [p["runs"][0] for p in sw["points"]]
    check([r["state"] for r in runs[:2]] != ["refused", "refused"] and
          runs[2]["state"] == "refused" and runs[2]["job_id"] is None,
          "the long run alone is refused: %r" % runs)
    check(runs[2]["error"] == error_of(alone[2][1])["message"],
          "the run's refusal is the job's own: %r vs %r"
          % (runs[2]["error"], error_of(alone[2][1])["message"]))
    swept_bytes = [con.execute("SELECT predicted_bytes FROM jobs WHERE id = ?",
                               (r["job_id"],)).fetchone()[0]
                   for r in runs[:2]]
    con.close()
    print("# predicted bytes alone %r, in the sweep %r"
          % (alone_bytes, swept_bytes))
    check(swept_bytes == alone_bytes and all(b > 0 for b in swept_bytes),
          "each run reserves what the job alone does")
    d.stop()


if __name__ == "__main__":
    run_tests([test_runaway_requests_refused_unchanged,
               test_usage_accounting_and_delete,
               test_running_job_fails_at_its_quota_keeping_its_rows,
               test_cache_hits_keep_their_results_when_the_source_goes,
               test_delete_and_resubmit_does_not_grow_the_file,
               test_sweep_delete_and_prune,
               test_sweep_runs_admitted_as_jobs_alone,
               test_old_database_switches_to_incremental_vacuum], sys.argv[1])
