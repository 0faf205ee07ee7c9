#!/usr/bin/env python3
# hertzchain — end-to-end: connection caps and request deadlines under a
# slowloris and under many honest clients, against the real daemon.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# Loopback only: the attackers and clients bind source addresses of
# 127.0.0.0/8 (all of it is the loopback interface on Linux), so "one
# address" and "many addresses" are real distinct peers to the daemon.
# Every loop is bounded in count and time.
#
# Requirements checked (issue 12, README "Connections"):
# - 1000 slow connections from one address (a header line every second,
#   never finishing): at most --max-connections-per-address (128) are
#   held, the rest are refused within a second; the held ones are closed
#   with 408 at the header deadline (10 s) although bytes keep coming;
#   another client's /v1/health answers within 200 ms in >= 99 % of
#   requests throughout.
# - 1000 slow connections spread over 100 addresses: all held (epoll),
#   health answers as above.
# - 600 honest concurrent clients (600 addresses, 3 requests each): no
#   time-outs, no errors.
# - the global cap refuses with 503 at once; a body that trickles is cut
#   at the body deadline.
import asyncio
import os
import resource
import socket
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Daemon, check, run_tests  # noqa: E402

SLOW = 1000
HONEST = 600


def raise_nofile(need):
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    want = hard if hard != resource.RLIM_INFINITY else max(soft, need)
    if soft < want:
        resource.setrlimit(resource.RLIMIT_NOFILE, (want, hard))
    soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
    check(soft >= need, "RLIMIT_NOFILE is %d, the test needs %d" % (soft, need))


def percentile(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


class Prober(threading.Thread):
    """Another client: GET /v1/health on a fresh connection every 50 ms
    from 127.0.0.1; records each latency (None: failed or timed out)."""

    def __init__(self, port):
        super().__init__(daemon=True)
        self.port = port
        self.stop = threading.Event()
        self.samples = []

    def one(self):
        t0 = time.monotonic()
        try:
            s = socket.create_connection(("127.0.0.1", self.port), timeout=5,
                                         source_address=("127.0.0.1", 0))
            s.sendall(b"GET /v1/health HTTP/1.1\r\nHost: t\r\n"
                      b"Connection: close\r\n\r\n")
            data = b""
            while True:
                d = s.recv(4096)
                if not d:
                    break
                data += d
            s.close()
            if not data.startswith(b"HTTP/1.1 200"):
                return None
            return time.monotonic() - t0
        except OSError:
            return None

    def run(self):
        while not self.stop.is_set():
            self.samples.append(self.one())
            self.stop.wait(0.05)


async def slow_conn(port, src, hold_s, result):
    """Open a connection from src, send a request line and then one header
    line a second, never the blank line; record how it ended."""
    t0 = time.monotonic()
    try:
        reader, writer = await asyncio.wait_for(
            asyncio.open_connection("127.0.0.1", port, local_addr=(src, 0)),
            5)
    except (OSError, asyncio.TimeoutError) as e:
        result.append(("connect_failed", time.monotonic() - t0, repr(e)))
        return
    end = None
    reply = b""

    async def read_all():
        nonlocal reply
        try:
            while True:
                d = await reader.read(4096)
                if not d:
                    return
                reply += d
        except OSError:
            return

    rd = asyncio.ensure_future(read_all())
    try:
        writer.write(b"GET /v1/health HTTP/1.1\r\nHost: t\r\n")
        await writer.drain()
        i = 0
        while time.monotonic() - t0 < hold_s and not rd.done():
            await asyncio.wait([rd], timeout=1.0)
            if rd.done():
                break
            writer.write(b"X-Slow-%d: %d\r\n" % (i, i))
            await writer.drain()
            i += 1
    except OSError:
        pass
    try:
        await asyncio.wait_for(rd, max(0.1, hold_s - (time.monotonic() - t0)))
    except asyncio.TimeoutError:
        rd.cancel()
    end = time.monotonic() - t0
    writer.close()
    if not rd.done() or (rd.cancelled() and not reply):
        result.append(("held_to_end", end, reply))
    elif reply.startswith(b"HTTP/1.1 408"):
        result.append(("closed_408", end, reply))
    elif reply.startswith(b"HTTP/1.1 503"):
        result.append(("refused_503", end, reply))
    else:
        result.append(("closed", end, reply))


async def slowloris(port, sources, hold_s):
    result = []
    tasks = []
    for k, src in enumerate(sources):
        tasks.append(asyncio.ensure_future(slow_conn(port, src, hold_s,
                                                     result)))
        if k % 100 == 99:
            await asyncio.sleep(0.01)   # do not drop SYNs of our own
    await asyncio.gather(*tasks)
    return result


def time_to_refusal(port, src):
    """Seconds from connect until the server closes a connection from src
    (blocking socket: no event loop of ours in the figure); None if it
    stayed open 5 s."""
    t0 = time.monotonic()
    s = socket.create_connection(("127.0.0.1", port), timeout=5,
                                 source_address=(src, 0))
    try:
        s.sendall(b"GET /v1/health HTTP/1.1\r\n")
        while s.recv(4096):
            pass
    except socket.timeout:
        return None
    except OSError:
        pass
    finally:
        s.close()
    return time.monotonic() - t0


def run_slowloris(d, sources, hold_s, refusal_probe_from=None):
    prober = Prober(d.port)
    prober.start()
    time.sleep(0.5)
    refusals = []

    def probe_refusals():
        time.sleep(3.0)       # the slow connections are all in by now
        for _ in range(20):
            refusals.append(time_to_refusal(d.port, refusal_probe_from))
            time.sleep(0.05)

    t = threading.Thread(target=probe_refusals, daemon=True)
    if refusal_probe_from:
        t.start()
    result = asyncio.run(slowloris(d.port, sources, hold_s))
    if refusal_probe_from:
        t.join()
    prober.stop.set()
    prober.join()
    return result, prober.samples, refusals


def summarise(result):
    kinds = {}
    for kind, t, _ in result:
        kinds.setdefault(kind, []).append(t)
    return kinds


def check_health(samples, what):
    ok = [s for s in samples if s is not None]
    fast = [s for s in ok if s <= 0.200]
    frac = len(fast) / max(1, len(samples))
    print("# %s: /v1/health %d requests, %d failed, %.1f %% within 200 ms, "
          "p50 %.1f ms, p99 %.1f ms, max %.1f ms"
          % (what, len(samples), len(samples) - len(ok), 100 * frac,
             1e3 * percentile(ok, 0.5), 1e3 * percentile(ok, 0.99),
             1e3 * max(ok)))
    check(len(samples) >= 100, "only %d health probes ran" % len(samples))
    check(frac >= 0.99, "%s: only %.1f %% of /v1/health within 200 ms"
          % (what, 100 * frac))


def test_slowloris_one_address(exe, tmp):
    raise_nofile(SLOW + 200)
    d = Daemon(exe, tmp).start()
    result, samples, refusals = run_slowloris(d, ["127.0.0.2"] * SLOW, 14.0,
                                              "127.0.0.2")
    kinds = summarise(result)
    print("# one address: %s" % {k: len(v) for k, v in kinds.items()})
    held = kinds.get("closed_408", [])
    refused = [t for k in ("closed", "refused_503") for t in kinds.get(k, [])]
    check(not kinds.get("connect_failed"), "connects failed: %s"
          % [r for r in result if r[0] == "connect_failed"][:3])
    check(not kinds.get("held_to_end"),
          "%d connections outlived the 10 s header deadline"
          % len(kinds.get("held_to_end", [])))
    check(len(held) <= 128, "%d connections from one address were held; "
          "the cap is 128" % len(held))
    check(len(held) >= 120, "only %d connections were held (cap 128)"
          % len(held))
    check(len(refused) == SLOW - len(held), "kinds: %s" % kinds.keys())
    check(None not in refusals, "a 129th connection was held: %s" % refusals)
    print("# refused: the asyncio client saw p50 %.0f ms, p99 %.0f ms after "
          "starting 1000 connects at once; a blocking probe during the attack "
          "max %.1f ms (20 tries); held ones closed with 408 after "
          "%.2f..%.2f s"
          % (1e3 * percentile(refused, 0.5), 1e3 * percentile(refused, 0.99),
             1e3 * max(refusals), min(held), max(held)))
    check(max(refusals) < 0.5, "refusals are slow: %s" % refusals)
    # The deadline is not moved by the header line sent every second.
    check(min(held) >= 9.5 and max(held) <= 12.0,
          "408s came after %.2f..%.2f s, the deadline is 10 s"
          % (min(held), max(held)))
    check_health(samples, "1000 slow connections from one address")
    check(d.stop() == 0, "daemon exit")
    # 872 refusals and 128 cuts: a few lines and their summaries, not 1000.
    with open(os.path.join(tmp, "daemon.log")) as f:
        log = f.read().splitlines()
    print("# daemon log: %d lines for %d refused/cut connections"
          % (len(log), SLOW))
    check(len(log) <= 30, "the log has %d lines:\n%s"
          % (len(log), "\n".join(log[:40])))
    check(any("more like" in line for line in log),
          "no summary of suppressed lines:\n%s" % "\n".join(log))


def test_slowloris_many_addresses(exe, tmp):
    raise_nofile(SLOW + 200)
    d = Daemon(exe, tmp).start()
    sources = ["127.0.3.%d" % (1 + k % 100) for k in range(SLOW)]
    result, samples, _ = run_slowloris(d, sources, 6.0)
    kinds = summarise(result)
    print("# 100 addresses x 10: %s" % {k: len(v) for k, v in kinds.items()})
    check(len(kinds.get("held_to_end", [])) == SLOW,
          "not all %d slow connections were held: %s"
          % (SLOW, {k: len(v) for k, v in kinds.items()}))
    check_health(samples, "1000 slow connections from 100 addresses")
    check(d.stop() == 0, "daemon exit")


async def honest_client(port, src, n, lat, errors):
    for _ in range(n):
        t0 = time.monotonic()
        try:
            reader, writer = await asyncio.wait_for(
                asyncio.open_connection("127.0.0.1", port,
                                        local_addr=(src, 0)), 10)
            writer.write(b"GET /v1/health HTTP/1.1\r\nHost: t\r\n"
                         b"Connection: close\r\n\r\n")
            data = await asyncio.wait_for(reader.read(), 10)
            writer.close()
            if not data.startswith(b"HTTP/1.1 200"):
                errors.append(data[:80])
            else:
                lat.append(time.monotonic() - t0)
        except asyncio.TimeoutError:
            errors.append("timeout")
        except OSError as e:
            errors.append(repr(e))


async def honest(port, n_clients, n_each):
    lat, errors = [], []
    srcs = ["127.4.%d.%d" % (k // 200, 1 + k % 200) for k in range(n_clients)]
    await asyncio.gather(*[honest_client(port, s, n_each, lat, errors)
                           for s in srcs])
    return lat, errors


def test_honest_concurrent_clients(exe, tmp):
    raise_nofile(HONEST + 200)
    d = Daemon(exe, tmp).start()
    t0 = time.monotonic()
    lat, errors = asyncio.run(honest(d.port, HONEST, 3))
    wall = time.monotonic() - t0
    print("# %d concurrent clients x 3: %d ok, %d errors (%s), p50 %.0f ms, "
          "p99 %.0f ms, max %.0f ms, %.1f s in all"
          % (HONEST, len(lat), len(errors), errors[:3],
             1e3 * percentile(lat, 0.5), 1e3 * percentile(lat, 0.99),
             1e3 * max(lat), wall))
    check(not errors, "%d of %d requests failed or timed out: %s"
          % (len(errors), 3 * HONEST, errors[:5]))
    check(d.stop() == 0, "daemon exit")


def test_global_cap_refuses_with_503(exe, tmp):
    d = Daemon(exe, tmp, extra=["--max-connections", "40"]).start()
    idle = []
    for k in range(40):
        idle.append(socket.create_connection(
            ("127.0.0.1", d.port), timeout=5,
            source_address=("127.0.5.%d" % (1 + k), 0)))
    time.sleep(0.3)
    t0 = time.monotonic()
    s = socket.create_connection(("127.0.0.1", d.port), timeout=5,
                                 source_address=("127.0.6.1", 0))
    data = b""
    try:
        while True:
            b = s.recv(4096)
            if not b:
                break
            data += b
    except ConnectionResetError:
        pass
    took = time.monotonic() - t0
    check(data.startswith(b"HTTP/1.1 503") and b"Retry-After: 1" in data,
          "41st connection got %r" % data[:100])
    check(took < 1.0, "the refusal took %.2f s" % took)
    for c in idle:
        c.close()
    time.sleep(0.5)
    st, _, doc = d.request("GET", "/v1/health")
    check(st == 200, "health after the idle ones closed: %d" % st)
    st, _, text = d.request("GET", "/metrics", token=d.admin_token)
    check(st == 200 and "hertzchain_http_connections_refused_total 1" in text,
          "the refusals are counted: %s" % text[-600:])
    check(d.stop() == 0, "daemon exit")


def test_body_deadline_not_reset_by_bytes(exe, tmp):
    d = Daemon(exe, tmp, extra=["--body-timeout", "2"]).start()
    s = socket.create_connection(("127.0.0.1", d.port), timeout=10)
    s.sendall(b"POST /v1/jobs HTTP/1.1\r\nHost: t\r\n"
              b"Authorization: Bearer " + d.admin_token.encode() +
              b"\r\nContent-Type: application/json\r\n"
              b"Content-Length: 1000\r\n\r\n")
    t0 = time.monotonic()
    closed_at = None
    for _ in range(20):           # one byte every 0.25 s, at most 5 s
        try:
            s.sendall(b" ")
            s.settimeout(0.25)
            if s.recv(4096) == b"":
                closed_at = time.monotonic() - t0
                break
        except socket.timeout:
            continue
        except OSError:
            closed_at = time.monotonic() - t0
            break
    check(closed_at is not None, "a body trickling for 5 s was not cut")
    check(1.8 <= closed_at <= 3.5, "cut after %.2f s; deadline 2 s"
          % closed_at)
    print("# trickled body cut after %.2f s (deadline 2 s)" % closed_at)
    check(d.stop() == 0, "daemon exit")


if __name__ == "__main__":
    run_tests([test_global_cap_refuses_with_503,
               test_body_deadline_not_reset_by_bytes,
               test_slowloris_one_address,
               test_slowloris_many_addresses,
               test_honest_concurrent_clients], sys.argv[1])
