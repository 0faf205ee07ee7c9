#!/usr/bin/python3
"""Load test: 32 client threads x 200 mixed requests (submit, list, get,
series) against a real hertzchaind while two jobs run on its two workers.
Requirement: every request answers its success status, and "database is
locked" never surfaces (not in a reply, not in the daemon's log).

Usage: e2e_load.py HERTZCHAIND
"""
import http.client
import json
import os
import random
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Daemon, check, run_tests, spec  # noqa: E402

CLIENTS = 32
REQUESTS = 200


def client(port, token, admin, job_ids, seed, errors, all_counts):
    """REQUESTS requests on one keep-alive connection.  Admin clients read
    every job; the others read only the jobs they submitted (another
    user's job would rightly answer 404)."""
    rnd = random.Random(seed)
    own = []
    counts = {}  # this thread's own: dict updates are not atomic
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    auth = {"Authorization": "Bearer " + token}
    for i in range(REQUESTS):
        r = rnd.random()
        if r < 0.15:
            kind, method, path, expect = "submit", "POST", "/v1/jobs", 201
            body = json.dumps(spec(n=5 + rnd.randrange(20),
                                   t_end_us=float(100 + rnd.randrange(900)),
                                   name="load-%d-%d" % (seed, i)))
            headers = dict(auth, **{"Content-Type": "application/json"})
        elif r < 0.40:
            kind, method, path, expect = "list", "GET", "/v1/jobs?limit=20", \
                200
            body, headers = None, auth
        elif r < 0.75 and (admin or own):
            kind, method, expect = "get", "GET", 200
            path = "/v1/jobs/%d" % rnd.choice(job_ids if admin else own)
            body, headers = None, auth
        elif not admin:
            kind, method, path, expect = "list", "GET", \
                "/v1/jobs?state=queued&limit=5", 200
            body, headers = None, auth
        else:
            kind, method, expect = "series", "GET", 200
            path = "/v1/jobs/%d/series?max_points=500" % job_ids[0]
            body, headers = None, auth
        try:
            conn.request(method, path, body=body, headers=headers)
            resp = conn.getresponse()
            payload = resp.read()
            if resp.status != expect or b"locked" in payload:
                errors.append("%s %s -> %d %s" % (method, path, resp.status,
                                                  payload[:200]))
            elif kind == "submit":
                own.append(json.loads(payload)["id"])
            counts[kind] = counts.get(kind, 0) + 1
        except (OSError, http.client.HTTPException) as e:
            errors.append("%s %s: %r" % (method, path, e))
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    conn.close()
    all_counts.append(counts)


def test_load_mixed_while_jobs_run(exe, tmp):
    d = Daemon(exe, tmp, workers=2, extra=["--max-queued", "10000"]).start()
    done = d.api("POST", "/v1/jobs", spec(n=20, t_end_us=5000.0, cache=False),
                 expect=201)
    d.wait_state(done["id"], ("succeeded",))
    long_spec = spec(n=38, t_end_us=5e6, cache=False,
                     record={"every_us": 5.0})
    running = [d.api("POST", "/v1/jobs", dict(long_spec, name="long%d" % k),
                     expect=201)["id"] for k in range(2)]
    for j in running:
        d.wait_state(j, ("running",))
    users = [d.admin_token] + [d.api("POST", "/v1/users", {"name": "u%d" % k},
                                     expect=201)["token"] for k in range(3)]

    errors, per_thread, threads = [], [], []
    ids = [done["id"]] + running
    t0 = time.time()
    for c in range(CLIENTS):
        t = threading.Thread(target=client, args=(
            d.port, users[c % len(users)], c % len(users) == 0, ids, c,
            errors, per_thread))
        threads.append(t)
        t.start()
    for t in threads:
        t.join()
    elapsed = time.time() - t0
    counts = {}
    for c in per_thread:
        for k, v in c.items():
            counts[k] = counts.get(k, 0) + v
    total = sum(counts.values())
    print("# %d requests in %.1fs (%.0f/s): %s" % (total, elapsed,
                                                   total / elapsed, counts))
    check(not errors, "%d errors, first: %s" % (len(errors), errors[:3]))
    check(total == CLIENTS * REQUESTS, "every request was made")
    for j in running:
        check(d.api("GET", "/v1/jobs/%d" % j)["state"] == "running",
              "the long jobs ran throughout")
        d.api("POST", "/v1/jobs/%d/cancel" % j)
    check(d.stop() == 0, "clean exit")
    check("locked" not in d.log(), "daemon log mentions a lock: %s"
          % d.log()[-500:])


if __name__ == "__main__":
    run_tests([test_load_mixed_while_jobs_run], sys.argv[1])
