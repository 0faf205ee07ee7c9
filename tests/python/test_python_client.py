#!/usr/bin/python3
"""The Python client (client/python/hertzchain) against the real daemon.

Every method of hertzchain.Client on a real hertzchaind (loopback port,
temporary SQLite file and XDG folders, tests/daemon/e2e_util.py), checked
against the raw HTTP API and against physics:
- streams equal the CSV the server sends, bit for bit (NumPy structured
  arrays via format=npy; lists from the CSV without NumPy), whole, in a
  window and decimated;
- the kick's energy is E0 = 1/2 m v0^2 and the series conserves it;
- errors are HertzchainError with the HTTP status, the API code, the JSON
  pointer of the field (or the query parameter) and the message;
- the token is found as the C client finds it (HERTZCHAIN_TOKEN, the
  daemon's tokens/HOST_PORT file);
- submit/wait with progress, cancel, delete, jobs, results, curves,
  scenes, sweeps (by request, by a list of specs) and their tables.

Usage: test_python_client.py HERTZCHAIND PYTHON_SOURCE_DIR [--no-numpy]
With --no-numpy, NumPy is made unimportable before hertzchain is imported,
and the same tests run on the list/dict fallback.
"""
import contextlib
import csv
import io
import json
import math
import os
import sys
import tempfile
import shutil
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
from e2e_util import Daemon, _live  # noqa: E402

EXE = sys.argv[1]
sys.path.insert(0, sys.argv[2])
NO_NUMPY = "--no-numpy" in sys.argv
if NO_NUMPY:
    sys.modules["numpy"] = None     # import numpy now raises ImportError
import hertzchain  # noqa: E402
from hertzchain import HertzchainError, JobFailed  # noqa: E402

if not NO_NUMPY:
    try:
        import numpy as np
    except ImportError:
        print("1..0 # SKIP python3-numpy is not installed (the --no-numpy"
              " run covers the client)")
        sys.exit(77)

V0 = 9.899e-5                      # the paper's kick, mm/us


def csv_columns(text):
    """{column: [float]} of a CSV body, NaN for an empty cell."""
    rows = list(csv.reader(io.StringIO(text)))
    cols = {n: [] for n in rows[0]}
    for r in rows[1:]:
        for n, v in zip(rows[0], r):
            cols[n].append(float(v) if v else float("nan"))
    return cols


def same_floats(a, b):
    """Equal, NaN for NaN, bit for bit otherwise."""
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        x, y = float(x), float(y)
        if math.isnan(x) or math.isnan(y):
            if not (math.isnan(x) and math.isnan(y)):
                return False
        elif x.hex() != y.hex():
            return False
    return True


class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="hc-py-")
        cls.d = Daemon(EXE, cls.tmp, workers=2).start()
        cls.url = "http://127.0.0.1:%d" % cls.d.port
        cls.c = hertzchain.Client(cls.url, token=cls.d.admin_token)
        spec = {"name": "python client", "chain": {"n": 10},
                "t_end_us": 3000.0,
                "record": {"every_us": 1.0, "ke_density_every_us": 5.0,
                           "grain_velocities": [1, 5, 10]}}
        cls.calls = []
        cls.job = cls.c.submit(spec, progress=cls.calls.append)

    @classmethod
    def tearDownClass(cls):
        cls.d.stop()
        for p in _live:
            if p.poll() is None:
                p.kill()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def raw(self, path):
        st, _, body = self.d.request("GET", path, token=self.d.admin_token)
        self.assertEqual(st, 200, body)
        return body

    def check_stream(self, got, stream, query):
        """got (the client's) against the server's CSV of the same rows."""
        want = csv_columns(self.raw("/v1/jobs/%d/%s?format=csv&%s"
                                    % (self.job["id"], stream, query)))
        if NO_NUMPY:
            self.assertIsInstance(got, dict)
            self.assertEqual(list(got), list(want))
            cols = got
        else:
            self.assertIsInstance(got, np.ndarray)
            self.assertEqual(list(got.dtype.names), list(want))
            self.assertEqual(got.shape, (len(want["t_us"]),))
            cols = {n: got[n].tolist() for n in got.dtype.names}
        for n in want:
            self.assertTrue(same_floats(cols[n], want[n]),
                            "%s %s: column %s" % (stream, query, n))
        return cols

    # -- submit, wait, progress, job, results ---------------------------

    def test_submit_waits_and_reports_progress(self):
        self.assertEqual(self.job["state"], "succeeded")
        self.assertTrue(self.calls, "the progress callable was called")
        self.assertEqual(self.calls[-1]["state"], "succeeded")
        fr = [(j.get("progress") or {}).get("fraction") for j in self.calls]
        fr = [f for f in fr if f is not None]
        self.assertEqual(fr, sorted(fr), "progress never goes back")
        self.assertEqual(self.c.job(self.job["id"])["state"], "succeeded")
        self.assertEqual(self.c.job(str(self.job["id"]))["id"],
                         self.job["id"])

    def test_results_are_the_kick_energy(self):
        r = self.c.results(self.job)
        self.assertEqual(r, self.d.api("GET", "/v1/jobs/%d/results"
                                       % self.job["id"]))
        # E0 = 1/2 m v0^2 of grain 1, m = 4/3 pi R^3 rho with the stored
        # spec's radius and the material table's density.
        spec = self.c.job(self.job["id"])["spec"]
        radius = spec["chain"]["radius_mm"]
        rho = [m["density_mg_mm3"] for m in self.d.api(
            "GET", "/v1/materials")["materials"]
            if m["name"] == spec["chain"]["material"]][0]
        m = 4.0 / 3.0 * math.pi * radius ** 3 * rho
        self.assertAlmostEqual(r["energy"]["initial_j"] / (0.5 * m * V0 ** 2),
                               1.0, delta=1e-12)

    def test_progress_true_prints_on_stderr(self):
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            job = self.c.submit({"chain": {"n": 4}, "t_end_us": 800.0,
                                 "cache": False}, progress=True)
        self.assertEqual(job["state"], "succeeded")
        self.assertIn("job %d succeeded" % job["id"], err.getvalue())
        self.assertIn("100.0%", err.getvalue())

    def test_submit_without_waiting_then_wait(self):
        job = self.c.submit(json.dumps({"chain": {"n": 4}, "t_end_us": 700.0,
                                        "cache": False}), wait=False)
        self.assertIn(job["state"], ("queued", "running", "succeeded"))
        self.assertEqual(self.c.wait(job["id"])["state"], "succeeded")
        path = os.path.join(self.tmp, "spec.json")
        with open(path, "w") as f:
            json.dump({"chain": {"n": 4}, "t_end_us": 600.0}, f)
        self.assertEqual(self.c.submit(path)["state"], "succeeded")

    # -- streams ------------------------------------------------------------

    def test_series_equals_the_csv(self):
        s = self.check_stream(self.c.series(self.job["id"]), "series",
                              "max_points=0")
        self.assertEqual(len(s["t_us"]), 3001)
        e0 = s["total_j"][0]
        self.assertLess(max(abs(e - e0) for e in s["total_j"]), 1e-7 * e0)
        w = self.check_stream(self.c.series(self.job, from_us=100.0,
                                            to_us=250.5),
                              "series", "from_us=100.0&to_us=250.5&max_points=0")
        # Samples every 1 us: 100 ... 250 (within a rounding of k * dt).
        self.assertEqual(len(w["t_us"]), 151)
        self.assertTrue(100.0 <= w["t_us"][0] < 100.5 and
                        249.5 < w["t_us"][-1] <= 250.5, w["t_us"][::150])
        dec = self.check_stream(self.c.series(self.job, max_points=100),
                                "series", "max_points=100")
        self.assertTrue(50 <= len(dec["t_us"]) <= 100, len(dec["t_us"]))

    def test_ke_density_and_grain_velocities_equal_the_csv(self):
        ke = self.check_stream(self.c.ke_density(self.job["id"]),
                               "ke_density", "max_points=0")
        self.assertEqual(list(ke)[1:], ["g%d_ke_fraction" % i
                                        for i in range(1, 11)])
        # The fractions sum to K/E: below 1, above 0, where sampled.
        i = len(ke["t_us"]) // 2
        total = sum(ke["g%d_ke_fraction" % g][i] for g in range(1, 11))
        self.assertTrue(0 < total <= 1.0, total)
        gv = self.check_stream(self.c.grain_velocities(self.job["id"],
                                                        max_points=40),
                               "grain_velocities", "max_points=40")
        self.assertEqual(list(gv), ["t_us", "v1_mm_us", "v5_mm_us",
                                    "v10_mm_us"])
        # Grain 1 starts with the kick.
        self.assertEqual(gv["v1_mm_us"][0], V0)

    def test_empty_window_is_empty(self):
        e = self.c.series(self.job, from_us=1e9)
        n = len(e["t_us"]) if NO_NUMPY else e.shape[0]
        self.assertEqual(n, 0)

    def test_numpy_false_gives_lists(self):
        s = self.c.series(self.job, max_points=20, numpy=False)
        self.assertIsInstance(s, dict)
        self.assertIsInstance(s["t_us"], list)
        self.check_stream(s, "series", "max_points=20") if NO_NUMPY else None
        lists = hertzchain.Client(self.url, token=self.d.admin_token,
                                  numpy=False)
        self.assertIsInstance(lists.series(self.job, max_points=20), dict)
        if NO_NUMPY:
            with self.assertRaises(ValueError):
                hertzchain.Client(self.url, numpy=True)
            self.assertFalse(hertzchain.have_numpy())

    def test_download_to_a_file(self):
        out = os.path.join(self.tmp, "ke.npy")
        self.assertEqual(self.c.download(self.job, "ke_density", out), out)
        with open(out, "rb") as f:
            data = f.read()
        st, _, want = self.d.request(
            "GET", "/v1/jobs/%d/ke_density?format=npy&max_points=0"
            % self.job["id"], token=self.d.admin_token, raw=True)
        self.assertEqual(data, want, "the file is the server's .npy")
        if not NO_NUMPY:
            a = np.load(out)
            self.check_stream(a, "ke_density", "max_points=0")
        csv_out = os.path.join(self.tmp, "series.csv")
        self.c.download(self.job["id"], "series", csv_out, format="csv",
                        from_us=10, to_us=20)
        with open(csv_out) as f:
            self.assertEqual(f.read(), self.raw(
                "/v1/jobs/%d/series?format=csv&from_us=10&to_us=20"
                "&max_points=0" % self.job["id"]))
        # A failed download leaves the earlier file and no temporary one.
        with self.assertRaises(HertzchainError) as cm:
            self.c.download(987654, "series", csv_out, format="csv")
        self.assertEqual(cm.exception.status, 404)
        with open(csv_out) as f:
            self.assertTrue(f.read().startswith("t_us,"))
        self.assertEqual(sorted(n for n in os.listdir(self.tmp)
                                if n.startswith(("series.csv", "ke.npy"))),
                         ["ke.npy", "series.csv"])
        with self.assertRaises(ValueError):
            self.c.download(self.job, "energies", csv_out)

    def test_curves(self):
        names = self.c.curves(self.job)
        self.assertEqual(names, self.d.api("GET", "/v1/jobs/%d/curves"
                                           % self.job["id"])["curves"])
        self.assertTrue(names)
        cur = self.c.curve(self.job, names[0])
        doc = self.d.api("GET", "/v1/jobs/%d/curves/%s" % (self.job["id"],
                                                           names[0]))
        self.assertEqual(list(cur), doc["columns"])
        for n, col in zip(doc["columns"], doc["data"]):
            self.assertTrue(same_floats(
                list(cur[n]), [float("nan") if v is None else v
                               for v in col]), n)

    # -- errors ------------------------------------------------------------

    def test_errors_carry_status_code_and_field(self):
        with self.assertRaises(HertzchainError) as cm:
            self.c.submit({"chain": {"n": -3}, "t_end_us": 1000.0})
        e = cm.exception
        self.assertEqual((e.status, e.code, e.path),
                         (400, "invalid_spec", "/chain/n"))
        self.assertIn("/chain/n", e.message)
        self.assertIn("invalid_spec", str(e))
        with self.assertRaises(HertzchainError) as cm:
            self.c.submit({"chain": {"n": 3}, "t_end_us": 1000.0,
                           "colour": "red"})
        self.assertEqual((cm.exception.status, cm.exception.path),
                         (400, "/colour"))
        with self.assertRaises(HertzchainError) as cm:
            self.c.series(self.job, max_points=1)
        self.assertEqual((cm.exception.status, cm.exception.code,
                          cm.exception.path),
                         (400, "bad_request", "max_points"))
        with self.assertRaises(HertzchainError) as cm:
            self.c.job(987654)
        self.assertEqual((cm.exception.status, cm.exception.code,
                          cm.exception.path), (404, "not_found", None))
        with self.assertRaises(HertzchainError) as cm:
            hertzchain.Client(self.url, token="wrong-token").job(1)
        self.assertEqual((cm.exception.status, cm.exception.code),
                         (401, "unauthorized"))
        with self.assertRaises(HertzchainError) as cm:
            # Too big for the per-job size limit: 413 naming the limit.
            self.c.submit({"chain": {"n": 200}, "t_end_us": 2e6})
        self.assertEqual((cm.exception.status, cm.exception.code),
                         (413, "too_large"))
        self.assertIn("limit", cm.exception.message)
        # Nothing listening: no status, code "unreachable".
        import socket
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()
        with self.assertRaises(HertzchainError) as cm:
            hertzchain.Client("http://127.0.0.1:%d" % port, token="x").job(1)
        self.assertEqual((cm.exception.status, cm.exception.code),
                         (None, "unreachable"))
        with self.assertRaises(ValueError):
            hertzchain.Client("ftp://example")

    def test_failed_job_raises_job_failed(self):
        # dt far too large for steel: the energy guard stops the run.
        with self.assertRaises(JobFailed) as cm:
            self.c.submit({"chain": {"n": 5}, "t_end_us": 2000.0,
                           "dt_us": 20.0, "cache": False})
        job = cm.exception.job
        self.assertEqual(job["state"], "failed")
        self.assertEqual(cm.exception.code, "job_failed")
        self.assertTrue(job["error"])
        self.assertIn(job["error"], cm.exception.message)
        with self.assertRaises(HertzchainError) as cm:
            self.c.results(job["id"])
        self.assertEqual(cm.exception.status, 409)

    # -- cancel, delete, jobs ---------------------------------------------

    def test_cancel_and_delete(self):
        long = {"name": "long", "chain": {"n": 38}, "t_end_us": 2e6,
                "dt_us": 0.05, "record": {"every_us": 100.0},
                "cache": False}
        job = self.c.submit(long, wait=False)
        deadline = time.time() + 30
        while self.c.job(job)["state"] == "queued" and time.time() < deadline:
            time.sleep(0.05)
        after = self.c.cancel(job["id"])
        self.assertEqual(after["id"], job["id"])
        with self.assertRaises(JobFailed) as cm:
            self.c.wait(job, timeout=30)
        self.assertEqual(cm.exception.job["state"], "cancelled")
        self.assertEqual(self.c.wait(job, check=False)["state"], "cancelled")
        ids = [j["id"] for j in self.c.jobs()]
        self.assertIn(job["id"], ids)
        self.assertEqual(ids, sorted(ids, reverse=True), "newest first")
        self.assertEqual(len(self.c.jobs(limit=1)), 1)
        self.assertTrue(all(j["state"] == "cancelled"
                            for j in self.c.jobs(state="cancelled")))
        gone = self.c.delete(job["id"])
        self.assertEqual(gone, {"id": job["id"], "deleted": True})
        with self.assertRaises(HertzchainError) as cm:
            self.c.job(job["id"])
        self.assertEqual(cm.exception.status, 404)

    # -- token and server lookup -------------------------------------------

    def test_token_found_as_the_cli_finds_it(self):
        saved = dict(os.environ)
        try:
            os.environ.pop("HERTZCHAIN_TOKEN", None)
            # The daemon's own file for its address (tokens/127.0.0.1_PORT).
            os.environ["XDG_CONFIG_HOME"] = os.path.join(self.tmp, "config")
            c = hertzchain.Client(self.url)
            self.assertEqual(c.token, self.d.admin_token)
            self.assertTrue(c.token_source.endswith(
                "tokens/127.0.0.1_%d" % self.d.port), c.token_source)
            self.assertEqual(c.me()["name"], "admin")
            # "localhost" also reads the loopback addresses' files.
            c = hertzchain.Client("http://localhost:%d" % self.d.port)
            self.assertEqual(c.token, self.d.admin_token)
            # HERTZCHAIN_TOKEN and HERTZCHAIN_URL win over the files.
            os.environ["HERTZCHAIN_TOKEN"] = "from-env"
            os.environ["HERTZCHAIN_URL"] = self.url + "/"
            c = hertzchain.Client()
            self.assertEqual((c.url, c.token, c.token_source),
                             (self.url, "from-env", "HERTZCHAIN_TOKEN"))
            with self.assertRaises(HertzchainError) as cm:
                c.me()
            self.assertEqual(cm.exception.status, 401)
            os.environ["HERTZCHAIN_TOKEN"] = "two words"
            with self.assertRaises(ValueError):
                hertzchain.Client(self.url)
            os.environ["HERTZCHAIN_CACERT"] = "/nonexistent/ca.pem"
            self.assertEqual(hertzchain.Client(self.url, token="t").cacert,
                             "/nonexistent/ca.pem")
        finally:
            os.environ.clear()
            os.environ.update(saved)

    # -- scenes and sweeps ---------------------------------------------------

    def test_scenes(self):
        names = [s["name"] for s in self.c.scenes()]
        self.assertIn("reference-dw19", names)
        sc = self.c.scene("reference-dw19")
        self.assertEqual(sc["kind"], "spec")
        with self.assertRaises(ValueError):
            self.c.submit(scene="wall-softness")   # a sweep scene
        with self.assertRaises(ValueError):
            self.c.submit({"chain": {"n": 3}}, scene="reference-dw19")
        # A single-run scene runs as its spec (the paper's reference chain).
        job = self.c.submit(scene="reference-dw19")
        self.assertEqual(job["state"], "succeeded")
        self.assertEqual(job["spec"]["chain"]["n"], sc["body"]["chain"]["n"])
        self.assertEqual(job["name"], sc["body"]["name"])
        with self.assertRaises(HertzchainError) as cm:
            self.c.scene("no-such-scene")
        self.assertEqual(cm.exception.status, 404)

    def test_sweep_by_axes_and_its_table(self):
        sw = self.c.sweep({"base": {"chain": {"n": 4}, "t_end_us": 800.0},
                           "axes": [{"paths": ["chain.n"],
                                     "values": [4, 6, 8]}]},
                          name="py sweep")
        self.assertEqual(sw["state"], "succeeded")
        self.assertEqual(sw["name"], "py sweep")
        t = sw["table"]
        self.assertEqual(list(t["chain.n"]), [4.0, 6.0, 8.0])
        self.assertEqual(list(t["n"]), [4.0, 6.0, 8.0])
        # The table is the server's CSV, cell for cell.
        want = list(csv.reader(io.StringIO(self.raw(
            "/v1/sweeps/%d?format=csv" % sw["id"]))))
        self.assertEqual(list(t), want[0])
        for i, name in enumerate(want[0]):
            cells = [r[i] for r in want[1:]]
            got = list(t[name])
            try:
                nums = [float(c) if c else float("nan") for c in cells]
            except ValueError:
                self.assertEqual(got, [c or None for c in cells], name)
            else:
                self.assertTrue(same_floats(got, nums), name)
        # Every run's job id in the object is a job of this user.
        for p in sw["points"]:
            for r in p["runs"]:
                self.assertEqual(self.c.job(r["job_id"])["state"],
                                 "succeeded")
        self.assertEqual(self.c.sweep_get(sw["id"])["id"], sw["id"])

    def test_sweep_by_specs_without_waiting(self):
        sw = self.c.sweep([{"name": "a", "chain": {"n": 3},
                            "t_end_us": 500.0},
                           {"name": "b", "chain": {"n": 5},
                            "t_end_us": 500.0}], wait=False)
        self.assertEqual(sw["n_runs"], 2)
        calls = []
        done = self.c.sweep_wait(sw["id"], progress=calls.append)
        self.assertEqual(done["state"], "succeeded")
        self.assertEqual(calls[-1]["state"], "succeeded")
        self.assertEqual(len(next(iter(done["table"].values()))), 2)
        with self.assertRaises(HertzchainError) as cm:
            self.c.sweep({"base": {"chain": {"n": 4}, "t_end_us": 800.0},
                          "axes": [{"paths": ["chain.colour"],
                                    "values": [1]}]})
        self.assertEqual((cm.exception.status, cm.exception.path),
                         (400, "/axes/0/paths/0"))


    def test_sweep_cancel_and_delete(self):
        sw = self.c.sweep({"base": {"chain": {"n": 38}, "t_end_us": 2e6,
                                    "dt_us": 0.05, "cache": False,
                                    "record": {"every_us": 100.0}},
                           "axes": [{"paths": ["chain.n"],
                                     "values": [30, 31, 32]}]}, wait=False)
        after = self.c.sweep_cancel(sw["id"])
        self.assertIn(after["state"], ("cancelling", "cancelled"))
        done = self.c.sweep_wait(sw["id"], timeout=60)
        self.assertEqual(done["state"], "cancelled")
        self.assertEqual(len(next(iter(done["table"].values()))), 3)
        gone = self.c.sweep_delete(sw["id"])
        self.assertTrue(gone["deleted"], gone)
        with self.assertRaises(HertzchainError) as cm:
            self.c.sweep_get(sw["id"])
        self.assertEqual(cm.exception.status, 404)

    def test_health_and_me(self):
        self.assertEqual(self.c.health()["status"], "ok")
        # No token needed; the same document as the raw API's.
        saved = dict(os.environ)
        try:
            os.environ["XDG_CONFIG_HOME"] = os.path.join(self.tmp, "none")
            os.environ.pop("HERTZCHAIN_TOKEN", None)
            anon = hertzchain.Client(self.url)
        finally:
            os.environ.clear()
            os.environ.update(saved)
        self.assertIsNone(anon.token)
        h = anon.health()
        raw = self.d.api("GET", "/v1/health")
        self.assertEqual((h["version"], h["engine"], h["workers"]),
                         (raw["version"], raw["engine"], raw["workers"]))
        with self.assertRaises(HertzchainError) as cm:
            anon.me()
        self.assertEqual((cm.exception.status, cm.exception.code),
                         (401, "unauthorized"))
        me = self.c.me()
        self.assertEqual((me["name"], me["admin"]), ("admin", True))


@unittest.skipUnless(shutil.which("openssl"), "openssl makes the certificate")
class TLSTest(unittest.TestCase):
    """https with a self-signed certificate: cacert= or HERTZCHAIN_CACERT
    trusts it; without, the certificate check fails (code unreachable)."""

    def test_https_with_cacert(self):
        import subprocess
        tmp = tempfile.mkdtemp(prefix="hc-py-tls-")
        key, cert = (os.path.join(tmp, "key.pem"),
                     os.path.join(tmp, "cert.pem"))
        subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048",
                        "-nodes", "-keyout", key, "-out", cert, "-days", "2",
                        "-subj", "/CN=127.0.0.1", "-addext",
                        "subjectAltName=IP:127.0.0.1"], check=True,
                       capture_output=True, timeout=60)
        d = Daemon(EXE, tmp, extra=["--tls-cert", cert, "--tls-key", key])
        d.start()
        try:
            url = "https://127.0.0.1:%d" % d.port
            c = hertzchain.Client(url, token=d.admin_token, cacert=cert)
            job = c.submit({"chain": {"n": 4}, "t_end_us": 500.0})
            s = c.series(job, max_points=0)
            n = len(s["t_us"]) if NO_NUMPY else s.shape[0]
            self.assertEqual(n, 501)
            with self.assertRaises(HertzchainError) as cm:
                hertzchain.Client(url, token=d.admin_token).me()
            self.assertEqual((cm.exception.status, cm.exception.code),
                             (None, "unreachable"))
            self.assertIn("CERTIFICATE", cm.exception.message.upper())
            saved = os.environ.get("HERTZCHAIN_CACERT")
            os.environ["HERTZCHAIN_CACERT"] = cert
            try:
                me = hertzchain.Client(url, token=d.admin_token).me()
                self.assertEqual(me["name"], "admin")
            finally:
                if saved is None:
                    os.environ.pop("HERTZCHAIN_CACERT")
                else:
                    os.environ["HERTZCHAIN_CACERT"] = saved
        finally:
            d.stop()
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
