#!/usr/bin/python3
"""End-to-end: the v1 API of a real hertzchaind (schema/api-v1.md).

Usage: e2e_api.py HERTZCHAIND
Each test starts its own daemon on 127.0.0.1:0 with a fresh SQLite file.
"""
import http.client
import json
import math
import os
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import (TIME_SCALE, Daemon, check, error_of, run_tests,  # noqa: E402
                      spec)

V0 = 9.899e-5  # the paper's kick, mm/us


def steel(d):
    mats = d.api("GET", "/v1/materials")["materials"]
    return next(m for m in mats if m["name"] == "stainless_steel")


def test_submit_progress_results(exe, tmp):
    d = Daemon(exe, tmp).start()
    job = d.api("POST", "/v1/jobs", spec(n=10, t_end_us=3000.0, cache=False),
                expect=201)
    check(job["state"] in ("queued", "running", "succeeded"), job["state"])
    check(job["owner"] == "admin" and job["cached"] is False, job)
    check(job["links"]["series"] == "/v1/jobs/%d/series" % job["id"], job)
    check(job["spec"]["chain"]["n"] == 10, "spec echoed with defaults")
    done = d.wait_state(job["id"], ("succeeded", "failed"))
    check(done["state"] == "succeeded", "job failed: %s" % done["error"])
    check(done["progress"]["fraction"] == 1.0, done["progress"])
    check(done["started_at"] and done["finished_at"], done)

    res = d.api("GET", "/v1/jobs/%d/results" % job["id"])
    check(res["n"] == 10 and res["engine"].startswith("hertzchain-engine"),
          res)
    check(abs(res["t_end_us"] - 3000.0) <= res["dt_us"], res["t_end_us"])

    # The series: energy is the kick's kinetic energy, 1/2 m v0^2, and is
    # conserved by the integrator to far better than 1e-6.
    m = steel(d)
    mass = 4.0 / 3.0 * math.pi * 6.0 ** 3 * m["density_mg_mm3"]
    e0 = 0.5 * mass * V0 ** 2
    ser = d.api("GET", "/v1/jobs/%d/series?max_points=0" % job["id"])
    cols = ser["columns"]
    check(cols[0] == "t_us" and "total_j" in cols, cols)
    check(ser["points"] == ser["total_points"] and not ser["decimated"], ser)
    check(len(ser["data"]) == len(cols), "column-oriented data")
    total = ser["data"][cols.index("total_j")]
    check(len(total) == ser["points"] > 2000, "every_us=1 over 3000 us")
    check(abs(total[0] - e0) / e0 < 1e-9, "E(0) = %g, 1/2 m v0^2 = %g"
          % (total[0], e0))
    check(max(abs(e - e0) for e in total) / e0 < 1e-6, "energy conserved")

    # Decimation keeps the peaks: the max of every column survives.
    dec = d.api("GET", "/v1/jobs/%d/series?max_points=200" % job["id"])
    check(dec["decimated"] and dec["points"] <= 200, dec["points"])
    for c, name in enumerate(cols[1:], 1):
        check(max(dec["data"][c]) == max(ser["data"][c]),
              "peak of %s lost by decimation" % name)
    # A window.
    win = d.api("GET", "/v1/jobs/%d/series?from_us=100&to_us=200&max_points=0"
                % job["id"])
    t = win["data"][0]
    check(t and min(t) >= 100 and max(t) <= 200 and len(t) >= 99, len(t))
    # CSV, by parameter and by Accept header.
    st, resp, text = d.request("GET", "/v1/jobs/%d/series?format=csv"
                               "&max_points=0" % job["id"],
                               token=d.admin_token)
    check(st == 200 and resp.getheader("Content-Type").startswith("text/csv"),
          st)
    lines = text.strip().split("\n")
    check(lines[0].split(",") == cols and len(lines) == ser["points"] + 1,
          lines[0])
    st, resp, text2 = d.request("GET", "/v1/jobs/%d/series?max_points=0"
                                % job["id"], token=d.admin_token,
                                headers={"Accept": "text/csv"})
    check(st == 200 and text2 == text, "Accept: text/csv")

    curves = d.api("GET", "/v1/jobs/%d/curves" % job["id"])["curves"]
    check(isinstance(curves, list), curves)
    for name in curves[:2]:
        c = d.api("GET", "/v1/jobs/%d/curves/%s" % (job["id"], name))
        check(c["name"] == name, c)
    d.api("GET", "/v1/jobs/%d/curves/no_such_curve" % job["id"], expect=404)
    check(d.stop() == 0, "SIGTERM exits 0")


def test_events_stream(exe, tmp):
    d = Daemon(exe, tmp).start()
    job = d.api("POST", "/v1/jobs", spec(n=20, t_end_us=60000.0, cache=False,
                                          record={"every_us": 10.0}),
                expect=201)
    conn = http.client.HTTPConnection("127.0.0.1", d.port,
                                      timeout=60 * TIME_SCALE)
    conn.request("GET", "/v1/jobs/%d/events" % job["id"],
                 headers={"Authorization": "Bearer " + d.admin_token})
    resp = conn.getresponse()
    check(resp.status == 200, resp.status)
    check(resp.getheader("Content-Type") == "text/event-stream",
          resp.getheader("Content-Type"))
    events, name, t0 = [], None, time.time()
    while time.time() - t0 < 60 * TIME_SCALE:
        line = resp.readline().decode()
        if not line:
            break  # the server ended the stream
        line = line.rstrip("\n")
        if line.startswith("event: "):
            name = line[7:]
        elif line.startswith("data: "):
            events.append((name, json.loads(line[6:])))
    conn.close()
    check(events and events[0][0] == "state", "opens with a state event")
    check(events[-1][0] == "state" and events[-1][1]["state"] == "succeeded",
          "ends after the final state: %s" % (events[-1],))
    fr = [e["fraction"] for n, e in events if n == "progress"]
    check(fr == sorted(fr), "progress never goes back")
    check(all(0.0 <= f <= 1.0 for f in fr), fr)
    # A finished job's stream is its final state, then the end.
    st, _, text = d.request("GET", "/v1/jobs/%d/events" % job["id"],
                            token=d.admin_token)
    check(st == 200 and text.count("event: state") == 1
          and "succeeded" in text, text[:200])
    # Several streams of a running job stay open side by side (none holds
    # a server thread), and a stopping daemon ends them and exits 0.
    run = d.api("POST", "/v1/jobs", spec(n=30, t_end_us=5e6, cache=False,
                                          record={"every_us": 50.0}),
                expect=201)
    streams = []
    for _ in range(8):
        c = http.client.HTTPConnection("127.0.0.1", d.port, timeout=30)
        c.request("GET", "/v1/jobs/%d/events" % run["id"],
                  headers={"Authorization": "Bearer " + d.admin_token})
        r = c.getresponse()
        check(r.status == 200 and r.readline().startswith(b"event: state"),
              "stream opens")
        streams.append((c, r))
    check(d.api("GET", "/v1/health", token="")["status"] == "ok",
          "the server answers while 8 streams wait")
    t0 = time.time()
    check(d.stop() == 0, "SIGTERM with open streams exits 0")
    check(time.time() - t0 < 10 * TIME_SCALE, "and promptly")
    for c, r in streams:
        try:
            r.read()  # the server ended the stream: EOF, not a hang
        except (OSError, http.client.HTTPException):
            pass
        c.close()


def test_error_paths(exe, tmp):
    d = Daemon(exe, tmp).start()
    ok = d.api("POST", "/v1/jobs", spec(n=5, t_end_us=500.0), expect=201)
    d.wait_state(ok["id"], ("succeeded",))
    rows = d.jobs_rows()

    # 401: missing, wrong, malformed token, other scheme: same reply, and
    # nothing about what exists (an unknown /v1 path answers 401 too).
    replies = []
    for h in (None, "Bearer " + "0" * 64, "Bearer", "Basic YWRtaW46eA==",
              "Bearer " + d.admin_token + "x"):
        for path in ("/v1/jobs/%d" % ok["id"], "/v1/jobs/99999",
                     "/v1/nothing/here"):
            st, resp, doc = d.request("GET", path, headers={
                "Authorization": h} if h else {})
            check(st == 401, "%s %s -> %d" % (h, path, st))
            check(error_of(doc)["code"] == "unauthorized", doc)
            replies.append(json.dumps(doc, sort_keys=True))
    check(len(set(replies)) == 1, "every 401 is the same reply")
    # health needs no token.
    st, _, h = d.request("GET", "/v1/health")
    check(st == 200 and h["status"] == "ok" and h["workers"] == 1, h)

    # 404: unknown job, malformed id, unknown route (with a token).
    for path in ("/v1/jobs/99999", "/v1/jobs/abc", "/v1/jobs/0",
                 "/v1/jobs/99999/series", "/v1/nothing"):
        st, _, doc = d.request("GET", path, token=d.admin_token)
        check(st == 404 and error_of(doc)["code"] == "not_found",
              "%s -> %d" % (path, st))
    # 405, with Allow.
    st, resp, doc = d.request("PUT", "/v1/jobs/%d" % ok["id"],
                              body={}, token=d.admin_token)
    check(st == 405 and error_of(doc)["code"] == "method_not_allowed", st)
    check(resp.getheader("Allow") == "GET, DELETE", resp.getheader("Allow"))
    st, resp, doc = d.request("PUT", "/v1/jobs", body={}, token=d.admin_token)
    check(st == 405 and "POST" in resp.getheader("Allow"), st)

    # 413: declared too large, before parsing; and streamed (chunked)
    # without a Content-Length.
    # The declared size alone decides: the 413 comes back before a single
    # body byte has been sent.
    big = b"{" + b" " * (1 << 20) + b"}"
    sock = socket.create_connection(("127.0.0.1", d.port), timeout=30)
    sock.sendall(("POST /v1/jobs HTTP/1.1\r\nHost: x\r\n"
                  "Authorization: Bearer %s\r\n"
                  "Content-Type: application/json\r\n"
                  "Content-Length: %d\r\n\r\n"
                  % (d.admin_token, len(big))).encode())
    resp = http.client.HTTPResponse(sock)
    resp.begin()
    doc = json.loads(resp.read())
    sock.close()
    check(resp.status == 413 and error_of(doc)["code"] == "too_large",
          resp.status)
    check("1048576" in doc["error"]["message"], "the message states the limit")
    conn = http.client.HTTPConnection("127.0.0.1", d.port, timeout=30)
    conn.request("POST", "/v1/jobs", body=iter([big[:600000], big[600000:]]),
                 headers={"Authorization": "Bearer " + d.admin_token,
                          "Content-Type": "application/json"},
                 encode_chunked=True)
    resp = conn.getresponse()
    check(resp.status == 413, "chunked oversized body -> %d" % resp.status)
    conn.close()

    # 415.
    for ct in ("text/plain", None, "application/jsonx"):
        st, _, doc = d.request("POST", "/v1/jobs", body=spec(),
                               token=d.admin_token, content_type=ct)
        check(st == 415 and error_of(doc)["code"] ==
              "unsupported_media_type", "%s -> %d" % (ct, st))
    st, _, doc = d.request("POST", "/v1/jobs", body=spec(n=5, t_end_us=100.0),
                           token=d.admin_token,
                           content_type="application/json; charset=utf-8")
    check(st == 201, "charset parameter is fine: %d" % st)
    rows += 1

    # 400: malformed, deeply nested, wrongly typed, unknown fields, bad
    # ranges: each names its field where there is one.
    bad = [
        (b"{\"chain\": {\"n\": 10", None),
        (b"[" * 100000 + b"]" * 100000, None),
        (b"\xff\xfe{}", None),
        (b"[1, 2, 3]", None),
        (json.dumps({"chain": {"n": "ten"}, "t_end_us": 10}), "/chain/n"),
        (json.dumps({"chain": {"n": 10}, "t_end_us": "soon"}), "/t_end_us"),
        (json.dumps({"chain": {"n": 10}, "t_end_us": 10, "colour": 1}),
         "/colour"),
        (json.dumps({"chain": {"n": 10, "segments": [{"first": 1,
                                                       "last": 45}]},
                     "t_end_us": 10}), "/chain/segments/0/last"),
        (json.dumps({"chain": {"n": 10}}), None),
        (json.dumps({"chain": {"n": 10}, "t_end_us": -1}), "/t_end_us"),
    ]
    for body, field in bad:
        st, _, doc = d.request("POST", "/v1/jobs", body=body,
                               token=d.admin_token)
        e = error_of(doc)
        check(st == 400, "%r -> %d %s" % (body[:40], st, doc))
        check(e["code"] in ("bad_request", "invalid_spec"), e)
        if field:
            check(e.get("field") == field, "field %r, wanted %r (%s)"
                  % (e.get("field"), field, e["message"]))
            check(e["message"].startswith(field), e["message"])
    # Bad query parameters name themselves.
    for q, field in (("max_points=abc", "max_points"), ("max_point=0",
                     "max_point"), ("format=xml", "format"),
                     ("from_us=5&to_us=1", "from_us")):
        st, _, doc = d.request("GET", "/v1/jobs/%d/series?%s" % (ok["id"], q),
                               token=d.admin_token)
        check(st == 400 and error_of(doc).get("field") == field,
              "%s -> %d %s" % (q, st, doc))
    st, _, doc = d.request("GET", "/v1/jobs?limit=500", token=d.admin_token)
    check(st == 400 and doc["error"]["field"] == "limit", doc)
    # Results before success: 409.
    run = d.api("POST", "/v1/jobs", spec(n=5, t_end_us=100000.0, cache=False),
                expect=201)
    rows += 1
    st, _, doc = d.request("GET", "/v1/jobs/%d/results" % run["id"],
                           token=d.admin_token)
    check(st == 409 and error_of(doc)["code"] == "conflict", st)
    d.api("POST", "/v1/jobs/%d/cancel" % run["id"])

    # The daemon still serves, and no failed request left a row behind.
    check(d.api("GET", "/v1/health", token="")["status"] == "ok", "alive")
    check(d.jobs_rows() == rows, "jobs table: %d rows, expected %d"
          % (d.jobs_rows(), rows))
    check(d.stop() == 0, "clean exit")


def test_list_paging(exe, tmp):
    d = Daemon(exe, tmp).start()
    ids = [d.api("POST", "/v1/jobs", spec(n=5, t_end_us=50.0 + k,
                                           name="j%d" % k), expect=201)["id"]
           for k in range(5)]
    for j in ids:
        d.wait_state(j, ("succeeded",))
    seen, cursor, pages = [], None, 0
    while True:
        q = "/v1/jobs?limit=2" + ("&cursor=" + cursor if cursor else "")
        page = d.api("GET", q)
        check(len(page["jobs"]) <= 2, "limit respected")
        check(all("spec" not in j for j in page["jobs"]), "items omit spec")
        seen += [j["id"] for j in page["jobs"]]
        pages += 1
        cursor = page["next_cursor"]
        if cursor is None:
            break
        check(isinstance(cursor, str), cursor)
    check(seen == sorted(ids, reverse=True), "newest first, each once: %s"
          % seen)
    check(pages == 3, "5 jobs in pages of 2")
    st = d.api("GET", "/v1/jobs?state=succeeded")["jobs"]
    check(len(st) == 5, "state filter")
    check(d.api("GET", "/v1/jobs?state=queued")["jobs"] == [], "none queued")
    # HEAD answers like GET, without a body.
    status, resp, body = d.request("HEAD", "/v1/jobs/%d" % ids[0],
                                   token=d.admin_token, raw=True)
    check(status == 200 and body == b"", "HEAD")
    d.stop()


def test_limits(exe, tmp):
    d = Daemon(exe, tmp, workers=1, extra=["--max-queued", "2",
                                           "--max-job-size", "1e9"]).start()
    # Size: 38 grains x ~4.5e7 steps (1e5 us at the default tolerance) is
    # 1.7e9 grain-steps, over the limit: 413 stating it, nothing stored.
    st, _, doc = d.request("POST", "/v1/jobs", body=spec(n=38, t_end_us=1e5),
                           token=d.admin_token)
    check(st == 413 and error_of(doc)["code"] == "too_large", (st, doc))
    check("1e+09" in doc["error"]["message"], doc["error"]["message"])
    check(d.jobs_rows() == 0, "a refused job leaves no row")
    # Queue: one running, two queued, the third queued one is refused.
    big = spec(n=20, t_end_us=9e4, cache=False, record={"every_us": 50.0})
    first = d.api("POST", "/v1/jobs", dict(big, name="r"), expect=201)
    d.wait_state(first["id"], ("running",))
    for k in range(2):
        d.api("POST", "/v1/jobs", dict(big, name="q%d" % k), expect=201)
    st, _, doc = d.request("POST", "/v1/jobs", body=dict(big, name="x"),
                           token=d.admin_token)
    check(st == 429 and error_of(doc)["code"] == "too_many_jobs", (st, doc))
    check("2" in doc["error"]["message"], doc["error"]["message"])
    check(d.jobs_rows() == 3, "the refused job left no row")
    # Another user has a queue of their own.
    bob = d.api("POST", "/v1/users", {"name": "bob"}, expect=201)["token"]
    d.api("POST", "/v1/jobs", dict(big, name="b"), token=bob, expect=201)
    for j in d.api("GET", "/v1/jobs")["jobs"]:
        d.api("POST", "/v1/jobs/%d/cancel" % j["id"])
    d.stop()


def test_users_isolated(exe, tmp):
    d = Daemon(exe, tmp).start()
    me = d.api("GET", "/v1/me")
    check(me["name"] == "admin" and me["admin"] is True, me)
    check(me["storage"]["stored_bytes"] == 0 and me["jobs"]["total"] == 0, me)
    alice = d.api("POST", "/v1/users", {"name": "alice"}, expect=201)
    bob = d.api("POST", "/v1/users", {"name": "bob", "admin": False},
                expect=201)
    check(len(alice["token"]) == 64 and alice["admin"] is False, alice)
    st, _, doc = d.request("POST", "/v1/users", body={"name": "alice"},
                           token=d.admin_token)
    check(st == 409, "duplicate name -> %d" % st)
    for body, field in (({"name": 5}, "/name"), ({"name": "x", "root": 1},
                        "/root"), ({"name": "x", "admin": "yes"}, "/admin"),
                        ({"name": "../etc"}, "/name")):
        st, _, doc = d.request("POST", "/v1/users", body=body,
                               token=d.admin_token)
        check(st == 400 and error_of(doc).get("field") == field,
              "%s -> %d %s" % (body, st, doc))

    a_job = d.api("POST", "/v1/jobs", spec(n=5, t_end_us=300.0, name="a"),
                  token=alice["token"], expect=201)
    b_job = d.api("POST", "/v1/jobs", spec(n=6, t_end_us=300.0, name="b"),
                  token=bob["token"], expect=201)
    check(a_job["owner"] == "alice" and b_job["owner"] == "bob", "owners")
    missing = d.request("GET", "/v1/jobs/99999", token=bob["token"])[2]
    for path in ("", "/series", "/results", "/events", "/curves"):
        st, _, doc = d.request("GET", "/v1/jobs/%d%s" % (a_job["id"], path),
                               token=bob["token"])
        check(st == 404, "bob sees alice's job%s: %d" % (path, st))
        if path == "":
            check(doc["error"]["code"] == missing["error"]["code"],
                  "like a missing job")
    st, _, _ = d.request("POST", "/v1/jobs/%d/cancel" % a_job["id"],
                         token=bob["token"])
    check(st == 404, "bob cannot cancel alice's job")
    ids = lambda tok: {j["id"] for j in d.api("GET", "/v1/jobs",
                                              token=tok)["jobs"]}
    check(ids(alice["token"]) == {a_job["id"]}, "alice lists only hers")
    check(ids(bob["token"]) == {b_job["id"]}, "bob lists only his")
    check({a_job["id"], b_job["id"]} <= ids(d.admin_token), "admin sees all")
    # Non-admins cannot manage users.
    for m, p, b in (("GET", "/v1/users", None), ("POST", "/v1/users",
                    {"name": "eve"}), ("POST", "/v1/users/alice/revoke",
                                       None)):
        st, _, doc = d.request(m, p, body=b, token=bob["token"])
        check(st == 403 and doc["error"]["code"] == "forbidden",
              "%s %s -> %d" % (m, p, st))
    # A new token works alongside the old; revoking ends both at once.
    tok2 = d.api("POST", "/v1/users/bob/tokens", expect=201)["token"]
    check(d.api("GET", "/v1/me", token=tok2)["name"] == "bob", "new token")
    rev = d.api("POST", "/v1/users/bob/revoke")
    check(rev["revoked"] is True and rev["name"] == "bob", rev)
    for t in (bob["token"], tok2):
        check(d.request("GET", "/v1/me", token=t)[0] == 401, "revoked")
    d.api("POST", "/v1/users/nobody/revoke", expect=404)
    users = {u["name"]: u for u in d.api("GET", "/v1/users")["users"]}
    check(set(users) == {"admin", "alice", "bob"} and users["bob"]["revoked"],
          users)

    # The command-line tools work on the database while the daemon runs.
    env = d.env()
    out = subprocess.run([exe, "user", "add", "carol", "--db", d.db],
                         capture_output=True, text=True, env=env, timeout=30)
    check(out.returncode == 0, out.stderr)
    carol = out.stdout.strip()
    check(d.api("GET", "/v1/me", token=carol)["name"] == "carol",
          "CLI-made token accepted by the running daemon")
    out = subprocess.run([exe, "token", "new", "carol", "--db", d.db],
                         capture_output=True, text=True, env=env, timeout=30)
    check(out.returncode == 0 and len(out.stdout.strip()) == 64, out.stderr)
    out = subprocess.run([exe, "user", "list", "--db", d.db],
                         capture_output=True, text=True, env=env, timeout=30)
    check(out.returncode == 0 and "carol" in out.stdout, out.stdout)
    out = subprocess.run([exe, "user", "revoke", "carol", "--db", d.db],
                         capture_output=True, text=True, env=env, timeout=30)
    check(out.returncode == 0, out.stderr)
    check(d.request("GET", "/v1/me", token=carol)[0] == 401,
          "CLI revoke takes effect at once")
    out = subprocess.run([exe, "user", "add", "carol", "--db", d.db],
                         capture_output=True, text=True, env=env, timeout=30)
    check(out.returncode == 2 and out.stderr, "name taken: exit 2")
    d.stop()


def test_cancel(exe, tmp):
    d = Daemon(exe, tmp, workers=1).start()
    long_spec = spec(n=30, t_end_us=5e6, cache=False,
                     record={"every_us": 10.0})
    a = d.api("POST", "/v1/jobs", dict(long_spec, name="long"), expect=201)
    d.wait_state(a["id"], ("running",))
    b = d.api("POST", "/v1/jobs", dict(long_spec, name="queued"), expect=201)
    check(b["state"] == "queued", "one worker is busy: %s" % b["state"])
    c = d.api("POST", "/v1/jobs/%d/cancel" % b["id"])
    check(c["state"] == "cancelled" and c["started_at"] is None, c)
    # Live progress while it runs (polling).
    deadline = time.time() + 30
    while True:
        p = d.api("GET", "/v1/jobs/%d" % a["id"])["progress"]
        if p["steps"] > 0 or time.time() > deadline:
            break
        time.sleep(0.05)
    check(0 < p["fraction"] < 1 and p["t_us"] > 0 and p["steps"] > 0, p)
    check(p["steps_total"] > p["steps"] and p["steps_per_s"] > 0, p)
    check(p["eta_s"] > 0 and 0 <= p["energy_rel_error"] < 1e-6, p)
    check(abs(p["fraction"] - p["steps"] / p["steps_total"]) < 1e-9, p)
    t0 = time.time()
    r = d.api("POST", "/v1/jobs/%d/cancel" % a["id"])
    done = d.wait_state(a["id"], ("cancelled",), timeout=5)
    check(time.time() - t0 < 1.5 * TIME_SCALE,
          "a running job stops within a second")
    check(d.api("GET", "/v1/jobs/%d" % b["id"])["started_at"] is None,
          "the cancelled queued job never started")
    ser = d.api("GET", "/v1/jobs/%d/series?max_points=0" % a["id"])
    check(ser["points"] > 0, "the cancelled run keeps what it recorded")
    # Cancelling a finished job returns it unchanged.
    again = d.api("POST", "/v1/jobs/%d/cancel" % a["id"])
    check(again["state"] == "cancelled" and again["finished_at"] ==
          done["finished_at"], again)
    del r
    d.stop()


def test_cache_reuse(exe, tmp):
    d = Daemon(exe, tmp).start()
    s = spec(n=8, t_end_us=800.0, name="first")
    a = d.api("POST", "/v1/jobs", s, expect=201)
    d.wait_state(a["id"], ("succeeded",))
    # Same physics, another name and key order: a cache hit.
    s2 = {"t_end_us": 800.0, "chain": {"n": 8}, "name": "second"}
    b = d.api("POST", "/v1/jobs", s2, expect=201)
    check(b["state"] == "succeeded" and b["cached"] is True
          and b["cached_from"] == a["id"], b)
    ra = d.api("GET", "/v1/jobs/%d/results" % a["id"])
    rb = d.api("GET", "/v1/jobs/%d/results" % b["id"])
    check(ra["energy"] == rb["energy"], "cached results are the original's")
    sa = d.api("GET", "/v1/jobs/%d/series?max_points=0" % a["id"])
    sb = d.api("GET", "/v1/jobs/%d/series?max_points=0" % b["id"])
    check(sa["data"] == sb["data"], "cached series")
    # "cache": false runs again.
    c = d.api("POST", "/v1/jobs", dict(s, cache=False), expect=201)
    check(c["cached"] is False, c)
    d.wait_state(c["id"], ("succeeded",))
    d.stop()


def test_static_health_materials_metrics(exe, tmp):
    web = os.path.join(tmp, "web")
    os.makedirs(os.path.join(web, "js"))
    files = {"index.html": "<!doctype html><title>hc</title>",
             "js/app.js": "export const x = 1;", "style.css": "body{}",
             ".secret": "no"}
    for name, text in files.items():
        with open(os.path.join(web, name), "w") as f:
            f.write(text)
    d = Daemon(exe, tmp, web=web).start()
    for path, ctype, body in (("/", "text/html", files["index.html"]),
                              ("/index.html", "text/html", None),
                              ("/js/app.js", "text/javascript", None),
                              ("/style.css", "text/css", None)):
        st, resp, text = d.request("GET", path)
        check(st == 200 and resp.getheader("Content-Type").startswith(ctype),
              "%s -> %d %s" % (path, st, resp.getheader("Content-Type")))
        if body:
            check(text == body, text)
    for path in ("/.secret", "/../test.db", "/js/../../test.db", "/nope.js",
                 "/js"):
        check(d.request("GET", path)[0] == 404, path)
    check(d.request("POST", "/index.html", body="x",
                    content_type="text/plain")[0] == 405, "POST static")

    h = d.api("GET", "/v1/health", token="")
    check(h["engine"].startswith("hertzchain-engine") and "version" in h, h)
    mats = d.api("GET", "/v1/materials")["materials"]
    check(len(mats) == 18, "the paper's 18 materials")
    for m in mats:
        # rho*D with D = 3/4 * 2 (1 - s^2)/Y for two bodies of m.
        dd = 1.5 * (1 - m["poisson_ratio"] ** 2) / m["youngs_modulus_gpa"]
        check(abs(m["rho_d"] - m["density_mg_mm3"] * dd) <= 1e-12 * dd, m)

    j = d.api("POST", "/v1/jobs", spec(n=5, t_end_us=200.0), expect=201)
    d.wait_state(j["id"], ("succeeded",))
    # /metrics is the operator's: an admin token (e2e_hardening checks the
    # 401/403 and --metrics-public).
    st, resp, text = d.request("GET", "/metrics", token=d.admin_token)
    check(st == 200 and resp.getheader("Content-Type").startswith(
        "text/plain"), st)
    check('hertzchain_jobs{state="succeeded"} 1' in text, text[:400])
    for name in ("hertzchain_queue_depth ", "hertzchain_simulated_steps_per_"
                 "second ", 'hertzchain_http_requests_total{route="job_get",'
                 'code="200"}', 'hertzchain_http_request_duration_seconds_'
                 'bucket{route="job_submit",le="+Inf"} 1'):
        check(name in text, "metrics lack %s" % name)
    d.stop()

# The paper's appendix: rho*D of every material exactly as printed, and
# D_g = 0.0071 mm us^2/mg of stainless steel (its Eq. (2), rounded).
PAPER_RHO_D = {
    "diamond": "0.00415", "quartz": "0.00445", "boron_carbide": "0.00805",
    "magnesium_oxide": "0.0209", "pyrex": "0.0479",
    "stainless_steel": "0.0551", "red_oak_wood": "0.0786",
    "plutonium": "0.293", "polyurethane_ii": "0.367", "pvc": "0.450",
    "polyurethane_iii": "0.698", "polyurethane_i": "1.01",
    "teflon": "1.76", "parylene_teflon": "4.644", "cork": "7.91",
    "polyolefin_elastomer": "26.5", "rubber_hard": "46.2",
    "silicone_rubber": "52.4"}


def test_spec_tables(exe, tmp):
    """GET /v1/materials, /v1/spec/defaults and /v1/analyses: what a client
    (the web form) builds a spec from, so it keeps no copy of its own."""
    d = Daemon(exe, tmp).start()
    mats = d.api("GET", "/v1/materials")["materials"]
    check(sorted(m["name"] for m in mats) == sorted(PAPER_RHO_D),
          "the appendix's materials")
    for m in mats:
        printed = PAPER_RHO_D[m["name"]]
        decimals = len(printed.split(".")[1])
        check("%.*f" % (decimals, m["rho_d_us2_mm2"]) == printed,
              "%s: rho*D %r, the paper prints %s"
              % (m["name"], m["rho_d_us2_mm2"], printed))
        check(m["rho_d"] == m["rho_d_us2_mm2"], m)
        check(abs(m["d_mm_us2_mg"] * m["density_mg_mm3"]
                  - m["rho_d_us2_mm2"]) <= 1e-12 * m["rho_d_us2_mm2"], m)
    st = next(m for m in mats if m["name"] == "stainless_steel")
    check(abs(st["d_mm_us2_mg"] - 0.0071) < 1e-4, st)

    # The defaults are the README's table, and exactly what the server
    # fills into a spec that gives only the required members.
    dd = d.api("GET", "/v1/spec/defaults")
    check(dd["required"] == ["/chain/n", "/t_end_us"], dd["required"])
    df = dd["spec"]
    check(df["chain"]["radius_mm"] == 6.0
          and df["chain"]["material"] == "stainless_steel", df["chain"])
    check(df["kicks"] == [{"grain": 1, "velocity_mm_us": V0}], df["kicks"])
    check(df["contact_exponent"] == 2.5 and df["tolerance"] == 1e-8
          and "dt_us" not in df, df)
    check(df["record"]["late_fraction"] == 0.1
          and "every_us" not in df["record"]
          and "ke_density_every_us" not in df["record"], df["record"])
    # The stored intervals come from the row budget (t_end and n).
    bud = dd["record_budget"]
    check(bud["series_rows"] == 20000 and bud["ke_density_rows"] == 4000
          and bud["ke_density_values"] == 256000 and bud["min_every_us"] == 1
          and "/record/every_us" in bud["fields"], bud)
    check(df["analysis_options"] == {
        "ke_interval_us": 100, "dct_window_us": 100000, "dct_cut_hz": 200,
        "histogram_bins": 60, "rebound_fraction": 0.1, "sample_every_us": 1},
        df["analysis_options"])
    job = d.api("POST", "/v1/jobs", {"chain": {"n": 7}, "t_end_us": 300.0},
                expect=201)
    stored = job["spec"]
    # 300 us within 20 000 rows at 1 us; 7 grains: 4000 KE rows, 300/4000
    # raised to the 1 us floor.
    check(stored["record"]["every_us"] == 1.0
          and stored["record"]["ke_density_every_us"] == 1.0
          and stored["record"]["grain_velocities_every_us"] == 1.0,
          stored["record"])
    for key, value in df.items():
        if key in ("chain", "record"):
            check(all(stored[key][k] == v for k, v in value.items()),
                  "default %s: served %r, applied %r" % (key, value,
                                                         stored[key]))
            check(key != "chain" or stored["chain"]["n"] == 7, stored[key])
        else:
            check(stored[key] == value, "default %s: served %r, applied %r"
                  % (key, value, stored[key]))

    # The analyses: every name is one a spec may list, an unknown one is
    # refused, and the options each owns are the defaults above.
    an = d.api("GET", "/v1/analyses")["analyses"]
    names = [a["name"] for a in an]
    check(names == ["erfc_fit", "ke_fluctuation", "energy_partition",
                    "maxwell_boltzmann", "contacts", "wall_impulse",
                    "wall_rebound", "dct", "ergodicity"], names)
    owned = {}
    for a in an:
        check(a["description"] and isinstance(a["needs"], str), a)
        for k, v in a["options"].items():
            # One owner per option, but the analyses' sampling interval,
            # which every analysis of the series reads, is listed under
            # each of them.
            check((k not in owned or k == "sample_every_us")
                  and df["analysis_options"][k] == v, a)
            owned[k] = a["name"]
    check(sorted(owned) == sorted(df["analysis_options"]), owned)
    d.api("POST", "/v1/jobs", spec(n=5, t_end_us=100.0, analyses=names,
                                   record={"grain_velocities": [3]}),
          expect=201)
    err = error_of(d.api("POST", "/v1/jobs", spec(analyses=["fft"]),
                         expect=400))
    check(err["field"] == "/analyses/0", err)
    # The default set of a chain without walls and listed grains is the
    # analyses that need nothing but grains (the job above ran with 7).
    done = d.wait_state(job["id"], ("succeeded", "failed"))
    check(done["state"] == "succeeded", done)
    res = d.api("GET", "/v1/jobs/%d/results" % job["id"])
    free = d.api("POST", "/v1/jobs", {"chain": {"n": 7}, "t_end_us": 300.0,
                                      "walls": {"left": {"absent": True},
                                                "right": {"absent": True}}},
                 expect=201)
    done = d.wait_state(free["id"], ("succeeded", "failed"))
    check(done["state"] == "succeeded", done)
    fres = d.api("GET", "/v1/jobs/%d/results" % free["id"])
    for a in an:
        want_free = a["needs"] in ("", "at least 2 grains")
        check((a["name"] in fres) == want_free,
              "%s (needs %r) in a wall-less job's results: %s"
              % (a["name"], a["needs"], a["name"] in fres))
        want_walls = a["needs"] != "listed grains (record.grain_velocities)"
        check((a["name"] in res) == want_walls,
              "%s (needs %r) in a walled job's results" % (a["name"],
                                                            a["needs"]))
    d.stop()


if __name__ == "__main__":
    run_tests([test_submit_progress_results, test_events_stream,
               test_error_paths, test_list_paging, test_limits,
               test_users_isolated, test_cancel,
               test_cache_reuse, test_static_health_materials_metrics,
               test_spec_tables],
              sys.argv[1])
