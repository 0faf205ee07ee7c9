#!/usr/bin/env python3
# hertzchain — end-to-end: the leaks, static files and HTTP details of
# issue 12 (items 4-6), each probe of the issue against the real daemon.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# - /metrics needs an admin token unless --metrics-public;
# - a cache hit on another user's spec does not name that user's job;
# - revoking a user cancels their queued and running jobs;
# - symlinks (to a file or a folder) and FIFOs under the web root are 404,
#   and a FIFO never blocks anyone;
# - conflicting Content-Length headers are 400;
# - security headers on every reply, no-store on the API;
# - failed authentication is limited per address (429 + Retry-After);
# - listening beyond loopback without TLS warns, naming the risk;
# - --tls-cert/--tls-key serve HTTPS; the client speaks it with --cacert
#   or HERTZCHAIN_CACERT.
import http.client
import os
import shutil
import socket
import ssl
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Daemon, check, error_of, run_tests, spec  # noqa: E402

CLIENT = None
# Scripts only from the daemon itself; inline styles and data:/blob:
# images because the web UI uses them (README, "Security").
CSP = ("default-src 'self'; object-src 'none'; base-uri 'none'; "
       "frame-ancestors 'none'")


def get_from(port, path, src, token=None, timeout=10):
    """GET path from source address src; (status, headers dict, body)."""
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout,
                                   source_address=(src, 0))
    h = {"Authorization": "Bearer " + token} if token else {}
    c.request("GET", path, headers=h)
    r = c.getresponse()
    body = r.read()
    c.close()
    return r.status, dict((k.lower(), v) for k, v in r.getheaders()), body


def add_user(d, name):
    return d.api("POST", "/v1/users", {"name": name}, expect=201)["token"]


def test_metrics_need_an_admin(exe, tmp):
    d = Daemon(exe, tmp).start()
    alice = add_user(d, "alice")
    st, _, doc = d.request("GET", "/metrics")
    check(st == 401, "no token: %d" % st)
    st, _, doc = d.request("GET", "/metrics", token=alice)
    check(st == 403 and "--metrics-public" in error_of(doc)["message"],
          "a user's token: %d %s" % (st, doc))
    st, _, text = d.request("GET", "/metrics", token=d.admin_token)
    check(st == 200 and "hertzchain_jobs" in text, "admin: %d" % st)
    d.stop()
    d2 = Daemon(exe, tmp, extra=["--metrics-public"]).start()
    st, _, text = d2.request("GET", "/metrics")
    check(st == 200 and "hertzchain_jobs" in text, "--metrics-public: %d"
          % st)
    d2.stop()


def test_cache_hit_hides_other_users_job(exe, tmp):
    d = Daemon(exe, tmp).start()
    alice, bob = add_user(d, "alice"), add_user(d, "bob")
    s = spec(n=6, t_end_us=500.0, name="shared")
    a = d.api("POST", "/v1/jobs", s, token=alice, expect=201)
    d.wait_state(a["id"], ("succeeded",), token=alice)
    b = d.api("POST", "/v1/jobs", s, token=bob, expect=201)
    for doc in (b, d.api("GET", "/v1/jobs/%d" % b["id"], token=bob),
                d.api("GET", "/v1/jobs", token=bob)["jobs"][0]):
        check(doc["cached"] is True and "cached_from" not in doc and
              doc["owner"] == "bob",
              "bob's cache hit reveals alice's job: %s" % doc)
        check("alice" not in str(doc), "nothing of alice's: %s" % doc)
    # bob's own repeat names bob's own earlier job... which is itself a
    # hit on alice's, so again nothing; alice's own repeat names hers.
    a2 = d.api("POST", "/v1/jobs", s, token=alice, expect=201)
    check(a2["cached"] and a2.get("cached_from") == a["id"],
          "alice's own hit names her job: %s" % a2)
    # The results are served to bob all the same.
    r = d.api("GET", "/v1/jobs/%d/results" % b["id"], token=bob)
    check("energy" in r, "bob reads his cached results")
    d.stop()


def test_revoke_cancels_queued_and_running_jobs(exe, tmp):
    d = Daemon(exe, tmp, workers=1).start()
    bob = add_user(d, "bob")
    # 50 grains x 4.5e8 steps: tens of seconds of work, under the size
    # limit of 1e11 grain-steps.
    long = spec(n=50, t_end_us=1e6, name="long", cache=False)
    running = d.api("POST", "/v1/jobs", long, token=bob, expect=201)
    d.wait_state(running["id"], ("running",), token=bob)
    queued = d.api("POST", "/v1/jobs", dict(long, name="queued"),
                   token=bob, expect=201)
    u = d.api("POST", "/v1/users/bob/revoke", expect=200)
    check(u["revoked"] and u["jobs_cancelled"] == 2, "revoke: %s" % u)
    for j in (running, queued):
        job = d.wait_state(j["id"], ("cancelled",), timeout=30)
        check(job["state"] == "cancelled", job)
    st, _, _ = d.request("GET", "/v1/me", token=bob)
    check(st == 401, "a revoked token: %d" % st)
    d.stop()


def test_cli_revoke_reaches_the_running_daemon(exe, tmp):
    # `hertzchaind user revoke` works on the database, not through the
    # daemon: the queued job is cancelled in the revoke's transaction and
    # the running one stops at its next checkpoint (every 1 s here).
    d = Daemon(exe, tmp, workers=1, extra=["--checkpoint-every", "1"]).start()
    carol = add_user(d, "carol")
    long = spec(n=50, t_end_us=1e6, name="long", cache=False)
    running = d.api("POST", "/v1/jobs", long, token=carol, expect=201)
    d.wait_state(running["id"], ("running",), token=carol)
    queued = d.api("POST", "/v1/jobs", dict(long, name="queued"),
                   token=carol, expect=201)
    out = subprocess.run([exe, "user", "revoke", "carol", "--db", d.db],
                         capture_output=True, text=True, env=d.env(),
                         timeout=30)
    check(out.returncode == 0 and "1 queued job cancelled" in out.stdout,
          (out.returncode, out.stdout, out.stderr))
    t0 = time.monotonic()
    job = d.wait_state(running["id"], ("cancelled",), timeout=30)
    check(job["state"] == "cancelled", job)
    check(time.monotonic() - t0 < 15, "stopped within a few checkpoints")
    check(job["progress"]["steps"] > 0, "its progress is kept: %s" % job)
    q = d.api("GET", "/v1/jobs/%d" % queued["id"])
    check(q["state"] == "cancelled" and q["started_at"] is None, q)
    d.stop()


def test_static_files_only_regular_inside(exe, tmp):
    web = os.path.join(tmp, "web")
    os.makedirs(os.path.join(web, "js"))
    with open(os.path.join(web, "index.html"), "w") as f:
        f.write("<!doctype html><title>t</title>")
    with open(os.path.join(web, "js", "app.js"), "w") as f:
        f.write("console.log(1);\n")
    outside = os.path.join(tmp, "outside")
    os.mkdir(outside)
    with open(os.path.join(outside, "secret.txt"), "w") as f:
        f.write("secret\n")
    os.symlink("/etc/passwd", os.path.join(web, "passwd.txt"))
    os.symlink(outside, os.path.join(web, "sub"))
    os.symlink(os.path.join(outside, "secret.txt"),
               os.path.join(web, "js", "link.js"))
    os.mkfifo(os.path.join(web, "pipe.js"))
    d = Daemon(exe, tmp, web=web).start()
    st, h, body = get_from(d.port, "/js/app.js", "127.0.0.1")
    check(st == 200 and body == b"console.log(1);\n", "a regular file: %d"
          % st)
    for path in ("/passwd.txt", "/sub/secret.txt", "/js/link.js",
                 "/pipe.js", "/js", "/../outside/secret.txt"):
        t0 = time.monotonic()
        st, _, body = get_from(d.port, path, "127.0.0.1", timeout=5)
        took = time.monotonic() - t0
        check(st == 404 and b"root:" not in body and b"secret" not in body,
              "%s: %d %r" % (path, st, body[:80]))
        check(took < 2.0, "%s took %.1f s" % (path, took))
    # Many FIFO requests at once leave nobody blocked.
    res = []
    ts = [threading.Thread(target=lambda: res.append(
        get_from(d.port, "/pipe.js", "127.0.0.1", timeout=5)[0]))
        for _ in range(16)]
    for t in ts:
        t.start()
    st, _, _ = get_from(d.port, "/v1/health", "127.0.0.1", timeout=5)
    for t in ts:
        t.join()
    check(st == 200 and res == [404] * 16, "health %d, fifo %s" % (st, res))
    d.stop()


def raw(port, data, timeout=5):
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    s.sendall(data)
    out = b""
    try:
        while True:
            b = s.recv(4096)
            if not b:
                break
            out += b
    except (socket.timeout, ConnectionResetError):
        pass
    s.close()
    return out


def test_conflicting_content_length_refused(exe, tmp):
    d = Daemon(exe, tmp).start()
    body = b'{"chain":{"n":4},"t_end_us":100}'
    auth = b"Authorization: Bearer " + d.admin_token.encode() + b"\r\n"
    base = (b"POST /v1/jobs HTTP/1.1\r\nHost: t\r\n" + auth +
            b"Content-Type: application/json\r\n")
    out = raw(d.port, base + b"Content-Length: %d\r\nContent-Length: 5\r\n"
              b"\r\n" % len(body) + body)
    check(out.startswith(b"HTTP/1.1 400") and b"Content-Length" in out,
          "two Content-Lengths: %r" % out[:200])
    out = raw(d.port, base + b"Content-Length: %d\r\nTransfer-Encoding: "
              b"chunked\r\n\r\n" % len(body) + body)
    check(out.startswith(b"HTTP/1.1 400"),
          "Content-Length with chunked: %r" % out[:200])
    check(d.jobs_rows() == 0, "nothing was submitted")
    out = raw(d.port, base + b"Content-Length: %d\r\nConnection: close\r\n"
              b"\r\n" % len(body) + body)
    check(out.startswith(b"HTTP/1.1 201"), "one length: %r" % out[:200])
    d.stop()


def test_security_headers_everywhere(exe, tmp):
    d = Daemon(exe, tmp).start()
    cases = [("/v1/health", None, True), ("/v1/jobs", d.admin_token, True),
             ("/v1/jobs/999", d.admin_token, True), ("/v1/jobs", None, True),
             ("/", None, False), ("/nothing-here.js", None, False),
             ("/metrics", d.admin_token, True)]
    for path, tok, api in cases:
        st, h, _ = get_from(d.port, path, "127.0.0.1", token=tok)
        check(h.get("content-security-policy") == CSP,
              "%s (%d): CSP %r" % (path, st, h.get("content-security-policy")))
        check(h.get("x-content-type-options") == "nosniff", path)
        check(h.get("referrer-policy") == "no-referrer", path)
        check(h.get("x-frame-options") == "DENY", path)
        if api:
            check(h.get("cache-control") == "no-store",
                  "%s: Cache-Control %r" % (path, h.get("cache-control")))
    d.stop()


def test_failed_auth_limited_per_address(exe, tmp):
    d = Daemon(exe, tmp).start()
    bad = "0" * 64
    statuses = [get_from(d.port, "/v1/me", "127.0.0.7", token=bad)[0]
                for _ in range(30)]
    check(statuses == [401] * 30, "the first 30 guesses: %s" % statuses)
    t0 = time.monotonic()
    n429 = 0
    while time.monotonic() - t0 < 1.0:       # a second of guessing
        st, h, body = get_from(d.port, "/v1/me", "127.0.0.7", token=bad)
        check(st == 429, "guess after the burst: %d" % st)
        n429 += 1
    check(int(h["retry-after"]) >= 1, "Retry-After %r" % h.get("retry-after"))
    # Blocked means blocked: a valid token from that address is not even
    # looked at, while other addresses are unaffected.
    st, _, _ = get_from(d.port, "/v1/me", "127.0.0.7", token=d.admin_token)
    check(st == 429, "the valid token from the blocked address: %d" % st)
    st, _, _ = get_from(d.port, "/v1/me", "127.0.0.8", token=d.admin_token)
    check(st == 200, "another address: %d" % st)
    print("# 30 failures allowed, then %d guesses in 1 s all 429 "
          "(Retry-After %s s)" % (n429, h["retry-after"]))
    d.stop()
    # One line per kind, not one per guess, in the log.
    with open(os.path.join(tmp, "daemon.log")) as f:
        lines = f.read().splitlines()
    check(len(lines) < 20, "the log has %d lines" % len(lines))


def test_listen_beyond_loopback_warns(exe, tmp):
    d = Daemon(exe, tmp)
    proc = subprocess.Popen([exe, "serve", "--listen", "0.0.0.0:0", "--db",
                             d.db, "--init", "--workers", "1"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=d.env())
    try:
        for line in proc.stdout:
            if line.startswith("listening on"):
                break
        proc.terminate()
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    check("WARNING" in err and "without TLS" in err and "clear text" in err,
          "no warning: %r" % err)
    # On loopback: no such warning.
    d2 = Daemon(exe, tmp).start()
    d2.stop()
    check("without TLS" not in d2.log(), "a loopback daemon warned")


def make_cert(tmp):
    key, cert = os.path.join(tmp, "key.pem"), os.path.join(tmp, "cert.pem")
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048",
                    "-nodes", "-keyout", key, "-out", cert, "-days", "2",
                    "-subj", "/CN=127.0.0.1", "-addext",
                    "subjectAltName=IP:127.0.0.1"], check=True,
                   capture_output=True, timeout=60)
    return key, cert


def test_tls_serves_https(exe, tmp):
    key, cert = make_cert(tmp)
    d = Daemon(exe, tmp, extra=["--tls-cert", cert, "--tls-key", key])
    d.start()
    check(any(line.startswith("listening on https://127.0.0.1:")
              for line in d.stdout_lines), "URL: %s" % d.stdout_lines)
    ctx = ssl.create_default_context(cafile=cert)
    c = http.client.HTTPSConnection("127.0.0.1", d.port, context=ctx,
                                    timeout=10)
    c.request("GET", "/v1/me", headers={"Authorization": "Bearer " +
                                        d.admin_token})
    r = c.getresponse()
    check(r.status == 200 and b"admin" in r.read(), "https GET: %d" % r.status)
    c.close()
    # Plain HTTP on the TLS port gets nothing useful.
    out = raw(d.port, b"GET /v1/health HTTP/1.1\r\nHost: t\r\n\r\n")
    check(not out.startswith(b"HTTP/1.1 200"), "plain http answered")
    env = d.env()
    url = "https://127.0.0.1:%d" % d.port
    out = subprocess.run([CLIENT, "--server", url, "--cacert", cert,
                          "user", "list"], capture_output=True, text=True,
                         env=env, timeout=60)
    check(out.returncode == 0 and "admin" in out.stdout,
          "client --cacert: %d %s" % (out.returncode, out.stderr))
    out = subprocess.run([CLIENT, "--server", url, "user", "list"],
                         capture_output=True, text=True, env=env, timeout=60)
    check(out.returncode == 3, "an unknown CA must fail: %d %s"
          % (out.returncode, out.stderr))
    env["HERTZCHAIN_CACERT"] = cert
    out = subprocess.run([CLIENT, "--server", url, "health"],
                         capture_output=True, text=True, env=env, timeout=60)
    check(out.returncode == 0, "HERTZCHAIN_CACERT: %s" % out.stderr)
    d.stop()


if __name__ == "__main__":
    CLIENT = sys.argv[2]
    tests = [test_metrics_need_an_admin, test_cache_hit_hides_other_users_job,
             test_revoke_cancels_queued_and_running_jobs,
             test_cli_revoke_reaches_the_running_daemon,
             test_static_files_only_regular_inside,
             test_conflicting_content_length_refused,
             test_security_headers_everywhere,
             test_failed_auth_limited_per_address,
             test_listen_beyond_loopback_warns, test_tls_serves_https]
    if not shutil.which("openssl"):
        print("# openssl is missing: the TLS test cannot make a certificate")
    run_tests(tests, sys.argv[1])
