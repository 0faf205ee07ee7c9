#!/usr/bin/python3
"""format=npy on the stream endpoints, end to end (issue 16, item 4).

Against the real hertzchaind on a loopback port with a real SQLite file:
- NumPy reads every stream's .npy as exactly the rows of its CSV (the CSV
  prints %.17g, which round-trips every double, so equality is bit for
  bit), with the CSV's column names as the dtype's fields, for the whole
  run, a window, a decimated read and the default; headers and length;
- a window without rows is a valid 0-row .npy;
- the header's validity where no test job reaches (10^6 ... 2^64 - 1 rows,
  3001 columns: version 2.0, names that need escaping), judged by NumPy's
  own header parser on the bytes common/npy.c writes (npy_header_dump);
- 10^6 rows (96 MB of .npy) stream with the daemon's memory bounded;
- an unknown format is a 400 naming format; the CLI's --npy.

NumPy (python3-numpy) is needed; the test is skipped (77) without it.

Usage: e2e_npy.py HERTZCHAIND NPY_HEADER_DUMP HERTZCHAIN
"""
import csv
import http.client
import io
import os
import pty
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_util import Daemon, check, error_of, run_tests  # noqa: E402

try:
    import numpy as np
except ImportError:
    print("1..0 # SKIP python3-numpy is not installed")
    sys.exit(77)

DUMP = sys.argv[2] if len(sys.argv) > 2 else None
CLIENT = sys.argv[3] if len(sys.argv) > 3 else None
# np.load's guard against huge headers (10000 bytes by default) is about
# pickled dtypes, which these headers never hold.
BIG_HEADER = 1 << 26


def load_npy(body):
    return np.load(io.BytesIO(body), max_header_size=BIG_HEADER)


def csv_rows(text):
    """(header, float64 matrix) of a CSV reply; an empty field is NaN."""
    rows = list(csv.reader(io.StringIO(text)))
    header = rows[0]
    data = np.array([[float(x) if x else np.nan for x in r] for r in rows[1:]],
                    dtype="<f8").reshape(len(rows) - 1, len(header))
    return header, data


def same_bits(a, b):
    """Whether two float64 arrays hold the same values (NaN equal NaN),
    bit for bit elsewhere (so -0.0 differs from 0.0)."""
    a = np.ascontiguousarray(a, dtype="<f8")
    b = np.ascontiguousarray(b, dtype="<f8")
    if a.shape != b.shape:
        return False
    fa, fb = np.isnan(a), np.isnan(b)
    return bool((fa == fb).all() and
                (a[~fa].view("<u8") == b[~fb].view("<u8")).all())


def fetch(d, path):
    st, resp, body = d.request("GET", path, token=d.admin_token, raw=True)
    check(st == 200, "GET %s: %d %s" % (path, st, body[:300]))
    return resp, body


def check_npy_reply(d, job, stream, query):
    """The .npy of stream?query against the CSV and the JSON of the same
    query."""
    base = "/v1/jobs/%d/%s?%s" % (job, stream, query + "&" if query else "")
    resp, body = fetch(d, base + "format=npy")
    check(resp.getheader("Content-Type") == "application/octet-stream",
          resp.getheader("Content-Type"))
    check(resp.getheader("Content-Disposition") ==
          'attachment; filename="job-%d-%s.npy"' % (job, stream),
          resp.getheader("Content-Disposition"))
    check(resp.getheader("Content-Length") == str(len(body)),
          "Content-Length %s for %d bytes" % (resp.getheader("Content-Length"),
                                              len(body)))
    check(body[:6] == b"\x93NUMPY", body[:10])
    hlen = int.from_bytes(body[8:10], "little") + 10 if body[6] == 1 else \
        int.from_bytes(body[8:12], "little") + 12
    check(hlen % 64 == 0, "the data starts at %d, not a multiple of 64" % hlen)
    arr = load_npy(body)
    _, _, text = d.request("GET", base + "format=csv", token=d.admin_token)
    header, data = csv_rows(text)
    doc = d.api("GET", base + "format=json")
    check(list(arr.dtype.names) == header == doc["columns"],
          (arr.dtype.names, header, doc["columns"]))
    check(all(arr.dtype[n] == np.dtype("<f8") for n in header), arr.dtype)
    check(arr.shape == (doc["points"],) == (data.shape[0],),
          (arr.shape, doc["points"], data.shape))
    for i, name in enumerate(header):
        check(same_bits(arr[name], data[:, i]),
              "%s %s column %s differs from the CSV" % (stream, query, name))
    check(len(body) == hlen + 8 * len(header) * arr.shape[0],
          "no bytes beyond the records")
    return arr, doc


def test_npy_equals_csv_every_stream(exe, tmp):
    d = Daemon(exe, tmp).start()
    spec = {"name": "npy", "chain": {"n": 10}, "t_end_us": 3000.0,
            "record": {"every_us": 1.0, "ke_density_every_us": 5.0,
                       "grain_velocities": [1, 5, 10]}}
    job = d.api("POST", "/v1/jobs", spec, expect=201)["id"]
    check(d.wait_state(job, ("succeeded", "failed"))["state"] == "succeeded",
          "the job succeeded")
    for stream, ncols in (("series", 12), ("ke_density", 11),
                          ("grain_velocities", 4)):
        arr, doc = check_npy_reply(d, job, stream, "max_points=0")
        check(len(arr.dtype.names) == ncols, (stream, arr.dtype.names))
        check(not doc["decimated"] and arr.shape[0] == doc["total_points"]
              and arr.shape[0] > 500, (stream, arr.shape, doc["total_points"]))
        # t_us increases strictly: records are rows, in time order.
        check((np.diff(arr["t_us"]) > 0).all(), stream + " t_us increases")
        arr, doc = check_npy_reply(d, job, stream, "max_points=100")
        check(doc["decimated"] and 50 <= arr.shape[0] <= 100,
              (stream, arr.shape))
        arr, _ = check_npy_reply(d, job, stream,
                                 "from_us=100&to_us=300&max_points=0")
        check(arr.shape[0] > 0 and arr["t_us"].min() >= 100 and
              arr["t_us"].max() <= 300, (stream, arr["t_us"][:3]))
        check_npy_reply(d, job, stream, "")
    # Physics, not only format: the series' total energy is the kick's
    # kinetic energy, conserved to the default tolerance.
    ser = load_npy(fetch(d, "/v1/jobs/%d/series?format=npy&max_points=0"
                         % job)[1])
    e0 = ser["total_j"][0]
    check(np.abs(ser["total_j"] - e0).max() <= 1e-7 * e0,
          "energy conserved: %g" % (np.abs(ser["total_j"] - e0).max() / e0))
    # An unknown format is a 400 naming the parameter.
    st, _, doc = d.request("GET", "/v1/jobs/%d/series?format=npz" % job,
                           token=d.admin_token)
    e = error_of(doc)
    check(st == 400 and e["field"] == "format" and "npy" in e["message"],
          (st, doc))
    check(d.stop() == 0, "clean stop")


def test_npy_zero_rows(exe, tmp):
    d = Daemon(exe, tmp).start()
    job = d.api("POST", "/v1/jobs", {"chain": {"n": 4}, "t_end_us": 500.0},
                expect=201)["id"]
    d.wait_state(job, ("succeeded",))
    for stream in ("series", "ke_density"):
        arr, doc = check_npy_reply(d, job, stream,
                                   "from_us=1e9&to_us=2e9&max_points=0")
        check(arr.shape == (0,) and doc["points"] == 0 and
              arr.dtype.names[0] == "t_us", (stream, arr.shape, arr.dtype))
    check(d.stop() == 0, "clean stop")


def header_of(nrows, names):
    """Parse what npy_header_dump writes with NumPy's own header reader."""
    out = subprocess.run([DUMP, str(nrows)] + names, check=True,
                         stdout=subprocess.PIPE).stdout
    f = io.BytesIO(out)
    version = np.lib.format.read_magic(f)
    reader = (np.lib.format.read_array_header_1_0 if version == (1, 0)
              else np.lib.format.read_array_header_2_0)
    shape, fortran, dtype = reader(f, max_header_size=BIG_HEADER)
    check(f.tell() == len(out), "the header is all that was written")
    check(len(out) % 64 == 0, "header of %d bytes" % len(out))
    return version, shape, fortran, dtype, out


def test_npy_header_widths_and_counts(exe, tmp):
    series = ["t_us", "kinetic_j", "potential_j", "total_j"]
    wide = ["t_us"] + ["g%d_ke_fraction" % i for i in range(1, 3001)]
    odd = ["t_us", "it's", "back\\slash", "caf\u00e9"]
    for nrows in (0, 1, 10**6, 2**53 + 1, 2**64 - 1):
        for names, want_version in ((series, (1, 0)), (wide, (2, 0))):
            version, shape, fortran, dtype, _ = header_of(nrows, names)
            check(version == want_version, (len(names), version))
            check(shape == (nrows,) and fortran is False, (shape, fortran))
            check(list(dtype.names) == names and
                  all(dtype[n] == np.dtype("<f8") for n in names),
                  dtype.names[:5])
    # Quotes and backslashes are escaped; a non-ASCII byte becomes \xNN
    # (one latin-1 character per UTF-8 byte: names are ASCII in practice).
    _, _, _, dtype, _ = header_of(2, odd)
    check(list(dtype.names[:3]) == odd[:3] and
          dtype.names[3] == "caf\u00e9".encode().decode("latin-1"),
          dtype.names)
    # A version 2.0 file with its data loads with np.load as written.
    _, _, _, _, head = header_of(3, wide)
    values = np.arange(3 * len(wide), dtype="<f8") / 7.0
    arr = load_npy(head + values.tobytes())
    check(arr.shape == (3,) and same_bits(arr["g3000_ke_fraction"],
                                          values.reshape(3, -1)[:, 3000]),
          arr.shape)


def rss_kib(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS")


def test_npy_million_rows_stream_in_bounded_memory(exe, tmp):
    d = Daemon(exe, tmp).start()
    spec = {"name": "1e6 rows", "chain": {"n": 5}, "t_end_us": 999999.0,
            "dt_us": 0.1, "walls": {"left": {"d_prefactor": 19},
                                    "right": {"d_prefactor": 19}},
            "record": {"every_us": 1.0, "ke_density_every_us": 0},
            "analyses": [], "cache": False}
    job = d.api("POST", "/v1/jobs", spec, expect=201)["id"]
    check(d.wait_state(job, ("succeeded", "failed"), timeout=240)["state"]
          == "succeeded", "the 10^6-row job succeeded")
    base = rss_kib(d.proc.pid)
    peak = [base]
    stop = threading.Event()

    def sample():
        while not stop.is_set():
            peak[0] = max(peak[0], rss_kib(d.proc.pid))
            time.sleep(0.005)

    sampler = threading.Thread(target=sample)
    sampler.start()
    conn = http.client.HTTPConnection("127.0.0.1", d.port, timeout=120)
    conn.request("GET", "/v1/jobs/%d/series?format=npy&max_points=0" % job,
                 headers={"Authorization": "Bearer " + d.admin_token})
    resp = conn.getresponse()
    check(resp.status == 200, resp.status)
    length = int(resp.getheader("Content-Length"))
    parts = []
    got = 0
    while True:
        b = resp.read(1 << 20)
        if not b:
            break
        parts.append(b)
        got += len(b)
    conn.close()
    stop.set()
    sampler.join()
    body = b"".join(parts)
    del parts
    check(got == length, "%d of %d bytes" % (got, length))
    arr = load_npy(body)
    check(arr.shape == (1000000,), arr.shape)
    check((np.diff(arr["t_us"]) > 0).all(), "t_us increases")
    rise = peak[0] - base
    print("# 1e6 rows: %.1f MB of .npy; daemon RSS %.1f MB before, +%.1f MB"
          " peak" % (length / 1e6, base / 1024, rise / 1024))
    # The reply is 96 MB; the daemon holds one chunk and a 64 KiB piece.
    # Under AddressSanitizer freed blocks wait in its quarantine before
    # reuse, so each chunk decoded costs fresh pages: 30 MB measured in
    # .ci/run's ASan build; the native bound is the requirement.
    limit = 64 if "ASAN_OPTIONS" in os.environ else 16
    check(rise < limit * 1024, "daemon RSS rose by %d KiB (limit %d MB)"
          % (rise, limit))
    # A window of it, cut by the server, is the same records as the CSV
    # and the same bits as that slice of the whole download.
    win, _ = check_npy_reply(d, job, "series",
                             "from_us=500000&to_us=520000&max_points=0")
    i = np.searchsorted(arr["t_us"], win["t_us"][0])
    check(arr[i:i + win.shape[0]].tobytes() == win.tobytes(),
          "the window is the same bytes as the whole download's slice")
    check(d.stop() == 0, "clean stop")


def test_cli_npy(exe, tmp):
    d = Daemon(exe, tmp).start()
    spec = {"chain": {"n": 6}, "t_end_us": 1500.0,
            "record": {"every_us": 1.0, "ke_density_every_us": 5.0}}
    job = d.api("POST", "/v1/jobs", spec, expect=201)["id"]
    d.wait_state(job, ("succeeded",))
    env = dict(d.env(), HERTZCHAIN_URL="http://127.0.0.1:%d" % d.port,
               HERTZCHAIN_TOKEN=d.admin_token)

    def cli(*args):
        return subprocess.run([CLIENT] + list(args), env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)

    for cmd, stream in (("series", "series"), ("ke-density", "ke_density")):
        out = os.path.join(tmp, stream + ".npy")
        r = cli(cmd, str(job), "--npy", "-o", out)
        check(r.returncode == 0, r)
        arr = np.load(out)
        r = cli(cmd, str(job), "--csv", "-o", out + ".csv")
        check(r.returncode == 0, r)
        with open(out + ".csv") as f:
            header, data = csv_rows(f.read())
        # Both complete (a file gets every point) and equal.
        check(arr.shape[0] == data.shape[0] and arr.shape[0] > 250,
              (arr.shape, data.shape))
        check(list(arr.dtype.names) == header, arr.dtype.names)
        for i, n in enumerate(header):
            check(same_bits(arr[n], data[:, i]), "%s %s" % (cmd, n))
    # --npy to a pipe: the same bytes; --max-points decimates it.
    r = cli("series", str(job), "--npy")
    check(r.returncode == 0 and r.stdout == open(
        os.path.join(tmp, "series.npy"), "rb").read(), "stdout = the file")
    r = cli("series", str(job), "--npy", "--max-points", "40")
    check(r.returncode == 0 and 20 <= load_npy(r.stdout).shape[0] <= 40,
          "decimated .npy")
    r = cli("series", str(job), "--npy", "--csv")
    check(r.returncode == 2 and b"--npy" in r.stderr, r)
    # Binary on a terminal is refused, naming -o (stdout a pseudo-terminal).
    master, slave = pty.openpty()
    try:
        r = subprocess.run([CLIENT, "series", str(job), "--npy"], env=env,
                           stdout=slave, stderr=subprocess.PIPE)
    finally:
        os.close(slave)
        os.close(master)
    check(r.returncode == 2 and b"-o FILE" in r.stderr, r)
    check(d.stop() == 0, "clean stop")


if __name__ == "__main__":
    run_tests([test_npy_equals_csv_every_stream, test_npy_zero_rows,
               test_npy_header_widths_and_counts,
               test_npy_million_rows_stream_in_bounded_memory, test_cli_npy],
              sys.argv[1])
