#!/usr/bin/python3
"""End-to-end tests of the `hertzchain` client against a real `hertzchaind`.

Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.

Usage: test_client.py --client PATH [--daemon PATH] --group offline|server

offline: what the client decides on its own (usage errors, help, an
unreachable server): no daemon needed.
server: starts the real daemon on an ephemeral loopback port with a fresh
SQLite file, HOME/XDG_* pointing at temporary directories (the tests never
touch the real home), and drives every command through the real binary.

The stated requirements checked here are those of issue 5: commands and
their output formats, the exit codes 0/1/2/3/4, errors on stderr with the
server's message and field, the progress bar only on a terminal, streamed
CSV downloads whose header is the API's columns.  The downloaded series are
also checked against physics: the total energy of a kicked chain equals the
kick's kinetic energy ½·m·v0² (mg·mm²/µs² is exactly 1 J).
"""

import argparse
import csv
import io
import json
import math
import os
import pty
import re
import select
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import urllib.request

CLIENT = None
DAEMON = None

# The series columns of schema/api-v1.md, in order.
SERIES_COLUMNS = ["t_us", "kinetic_j", "potential_j", "total_j", "vmax_mm_us",
                  "vmax_grain", "contacts_grain_grain", "contacts_grain_wall",
                  "force_left", "force_right", "impulse_left", "impulse_right"]

V0 = 9.899e-5  # the paper's kick speed, mm/µs


def free_port():
    """A loopback port nobody listens on (bound, then released)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def clean_env(tmp):
    """An environment whose HOME and XDG dirs are under tmp, without any
    HERTZCHAIN_* variable inherited from the caller."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("HERTZCHAIN_")}
    for name in ("home", "config", "data"):
        os.makedirs(os.path.join(tmp, name), exist_ok=True)
    env["HOME"] = os.path.join(tmp, "home")
    env["XDG_CONFIG_HOME"] = os.path.join(tmp, "config")
    env["XDG_DATA_HOME"] = os.path.join(tmp, "data")
    return env


class Result:
    def __init__(self, proc):
        self.rc = proc.returncode
        self.out = proc.stdout
        self.err = proc.stderr

    def json(self):
        return json.loads(self.out)

    def __repr__(self):
        return "rc=%d\nstdout:\n%s\nstderr:\n%s" % (self.rc, self.out[:3000],
                                                    self.err[:3000])


def run_client(args, env, stdin=None, timeout=120):
    proc = subprocess.run([CLIENT] + list(args), env=env, input=stdin,
                          capture_output=True, text=True, timeout=timeout)
    return Result(proc)


class OfflineTest(unittest.TestCase):
    """Everything the client must get right before it talks to a server."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="hc-client-offline-")
        cls.env = clean_env(cls.tmp)
        # Nothing listens there: any request fails to connect.
        cls.env["HERTZCHAIN_URL"] = "http://127.0.0.1:%d" % free_port()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def hc(self, *args, stdin=None):
        return run_client(args, self.env, stdin=stdin)

    def assertUsage(self, r, pattern):
        self.assertEqual(r.rc, 2, r)
        self.assertEqual(r.out, "", r)  # errors never go to stdout
        self.assertRegex(r.err, pattern)

    def test_no_command_is_a_usage_error(self):
        r = self.hc()
        self.assertUsage(r, "missing command")
        self.assertIn("Commands:", r.err)

    def test_unknown_command_is_a_usage_error(self):
        self.assertUsage(self.hc("frobnicate"), "unknown command 'frobnicate'")

    def test_unknown_option_is_a_usage_error(self):
        self.assertUsage(self.hc("list", "--colour"), "unknown option --colour")

    def test_missing_argument_is_a_usage_error(self):
        for cmd in ("show", "wait", "results", "series", "ke-density",
                    "grain-velocities", "cancel"):
            with self.subTest(cmd=cmd):
                self.assertUsage(self.hc(cmd), "missing job ID")
        self.assertUsage(self.hc("submit"), "missing SPEC.json")
        self.assertUsage(self.hc("user", "add"), "missing NAME")
        self.assertUsage(self.hc("token", "new"), "missing NAME")
        self.assertUsage(self.hc("user"), "missing subcommand")
        self.assertUsage(self.hc("list", "--state"), "--state needs a value")

    def test_dt_and_tolerance_together_are_refused(self):
        r = self.hc("submit", "--n", "5", "--t-end", "100", "--dt", "0.01",
                    "--tolerance", "1e-8")
        self.assertUsage(r, "--dt or --tolerance, not both")

    def test_quick_spec_needs_n_and_t_end(self):
        self.assertUsage(self.hc("submit", "--n", "5"), "--n and --t-end")
        self.assertUsage(self.hc("submit", "--t-end", "5"), "--n and --t-end")

    def test_bad_numbers_are_usage_errors(self):
        self.assertUsage(self.hc("submit", "--n", "five", "--t-end", "10"),
                         "--n: 'five' is not an integer")
        self.assertUsage(self.hc("submit", "--n", "5", "--t-end", "1e400"),
                         "--t-end")
        self.assertUsage(self.hc("submit", "--n", "5", "--t-end", "10",
                                 "--kick", "3"), "GRAIN:VELOCITY")
        self.assertUsage(self.hc("show", "abc"), "'abc' is not a job id")
        self.assertUsage(self.hc("show", "0"), "'0' is not a job id")
        self.assertUsage(self.hc("series", "1", "--max-points", "-3"),
                         "--max-points")
        self.assertUsage(self.hc("list", "--limit", "0"), "--limit")

    def test_spec_file_and_flags_conflict(self):
        self.assertUsage(self.hc("submit", "x.json", "--n", "5"),
                         "not both")

    def test_invalid_json_spec_is_a_usage_error_with_its_position(self):
        r = self.hc("submit", "-", stdin='{"chain": {"n": 5,}}')
        self.assertUsage(r, r"stdin:1:\d+: not valid JSON")

    def test_missing_spec_file_is_a_usage_error(self):
        self.assertUsage(self.hc("submit", "/nonexistent/spec.json"),
                         "cannot open /nonexistent/spec.json")

    def test_oversized_spec_is_refused_before_sending(self):
        big = '{"name": "%s"}' % ("x" * (1024 * 1024 + 10))
        self.assertUsage(self.hc("submit", "-", stdin=big), "1 MiB")

    def test_csv_and_json_together_are_refused(self):
        self.assertUsage(self.hc("series", "3", "--csv", "--json"),
                         "one of --csv, --json and --npy")
        self.assertUsage(self.hc("series", "3", "--npy", "--json"),
                         "one of --csv, --json and --npy")

    def test_non_http_server_url_is_a_usage_error(self):
        self.assertUsage(self.hc("--server", "ftp://example", "health"),
                         "not an http")

    def test_help_for_every_command(self):
        r = self.hc("help")
        self.assertEqual(r.rc, 0, r)
        commands = ["submit", "list", "show", "wait", "results", "series",
                    "ke-density", "grain-velocities", "cancel", "delete",
                    "materials", "health", "me", "user", "token"]
        for cmd in commands:
            with self.subTest(cmd=cmd):
                self.assertRegex(r.out, r"\n  %s " % re.escape(cmd))
                a = self.hc("help", cmd)
                b = self.hc(cmd, "--help")
                self.assertEqual(a.rc, 0, a)
                self.assertEqual(b.rc, 0, b)
                self.assertIn("usage: hertzchain %s" % cmd, a.out)
                self.assertEqual(a.out, b.out)
                self.assertIn("Exit status", a.out)
        self.assertUsage(self.hc("help", "nosuch"), "unknown command")

    def test_help_submit_mentions_scenes(self):
        out = self.hc("help", "submit").out
        self.assertIn("hertzchain submit --scene NAME", out)
        self.assertIn("sweep scenes", out)

    def test_sweep_needs_a_base_spec(self):
        # Sweeps (client/cmd_sweep.c): without a base spec it is a usage error.
        self.assertUsage(self.hc("sweep"), "takes one base SPEC.json")

    def test_unreachable_server_is_exit_3(self):
        for args in (["health"], ["list"], ["show", "1"], ["materials"],
                     ["series", "1"], ["submit", "--n", "5", "--t-end", "10"],
                     ["wait", "1"], ["cancel", "1"], ["--json", "health"]):
            with self.subTest(args=args):
                t0 = time.time()
                r = self.hc(*args)
                # Refused connections fail at once (no retry loop).
                self.assertLess(time.time() - t0, 5)
                self.assertEqual(r.rc, 3, r)
                self.assertEqual(r.out, "", r)
                self.assertIn("cannot reach http://127.0.0.1:", r.err)

    def test_server_flag_beats_environment(self):
        port = free_port()
        r = self.hc("--server", "http://127.0.0.1:%d/" % port, "health")
        self.assertEqual(r.rc, 3, r)
        # The trailing '/' is dropped: no "//v1" in the URL.
        self.assertIn("http://127.0.0.1:%d/v1/health" % port, r.err)

    def test_series_output_file_is_not_created_on_failure(self):
        out = os.path.join(self.tmp, "never.csv")
        r = self.hc("series", "1", "-o", out)
        self.assertEqual(r.rc, 3, r)
        self.assertFalse(os.path.exists(out))
        self.assertEqual([f for f in os.listdir(self.tmp) if "never" in f], [])


class Daemon:
    """The real hertzchaind on a loopback port with a fresh database."""

    def __init__(self, tmp):
        self.tmp = tmp
        self.env = clean_env(tmp)
        self.lines = []
        self.proc = subprocess.Popen(
            [DAEMON, "serve", "--listen", "127.0.0.1:0",
             "--db", os.path.join(tmp, "t.db"), "--init", "--workers", "2"],
            env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            text=True)
        self.url = None
        got = threading.Event()

        def drain():
            # Keep reading so the daemon never blocks on a full pipe.
            for line in self.proc.stdout:
                self.lines.append(line)
                m = re.search(r"listening on (http://127\.0\.0\.1:\d+)", line)
                if m and not self.url:
                    self.url = m.group(1)
                    got.set()
            got.set()

        self.reader = threading.Thread(target=drain, daemon=True)
        self.reader.start()
        if not got.wait(30) or not self.url:
            self.stop()
            raise RuntimeError("hertzchaind did not start:\n" +
                               "".join(self.lines))
        path = os.path.join(self.env["XDG_CONFIG_HOME"], "hertzchain", "token")
        for _ in range(100):
            if os.path.exists(path):
                break
            time.sleep(0.05)
        with open(path) as f:
            self.token = f.read().strip()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.reader.join(5)


def steel_mass_mg(materials, radius_mm=6.0):
    rho = next(m["density_mg_mm3"] for m in materials
               if m["name"] == "stainless_steel")
    return 4.0 / 3.0 * math.pi * radius_mm ** 3 * rho


class ServerTest(unittest.TestCase):
    """The client against the real daemon."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="hc-client-server-")
        cls.daemon = Daemon(cls.tmp)
        cls.env = dict(cls.daemon.env)
        # Only the URL comes from the environment: the token is read from
        # the file the daemon wrote under $XDG_CONFIG_HOME, as a user's is.
        cls.env["HERTZCHAIN_URL"] = cls.daemon.url
        # One small job shared by the read-only tests: 5 steel grains
        # between D_w = 19 walls, 2000 µs at dt = 0.01 µs (2e5 steps).
        r = cls.hc_cls("submit", "--n", "5", "--material", "stainless_steel",
                       "--wall-d", "19", "--t-end", "2000", "--dt", "0.01",
                       "--name", "client test chain", "--json")
        if r.rc != 0:
            cls.daemon.stop()
            raise RuntimeError("cannot submit the shared job: %r" % r)
        cls.job = r.json()
        cls.job_id = cls.job["id"]
        w = cls.hc_cls("wait", str(cls.job_id))
        if w.rc != 0:
            cls.daemon.stop()
            raise RuntimeError("the shared job did not succeed: %r" % w)

    @classmethod
    def tearDownClass(cls):
        cls.daemon.stop()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    @classmethod
    def hc_cls(cls, *args, stdin=None, env=None):
        return run_client(args, env or cls.env, stdin=stdin)

    def hc(self, *args, stdin=None, env=None):
        return run_client(args, env or self.env, stdin=stdin)

    def ok(self, *args, **kw):
        r = self.hc(*args, **kw)
        self.assertEqual(r.rc, 0, r)
        return r

    def write_spec(self, name, spec):
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            json.dump(spec, f)
        return path

    # -- health, materials ------------------------------------------------

    def test_health(self):
        r = self.ok("health")
        self.assertRegex(r.out, r"status: ok")
        j = self.ok("health", "--json").json()
        self.assertEqual(j["status"], "ok")
        # No token needed: a wrong one does not matter.
        self.ok("--token", "wrong", "health")

    def test_materials_table_and_json(self):
        r = self.ok("materials")
        header = r.out.splitlines()[0].split()
        # Every numeric column names its unit (issue 16): ρD in µs²/mm².
        self.assertEqual(header, ["NAME", "YOUNGS_MODULUS_GPA", "POISSON_RATIO",
                                  "DENSITY_MG_MM3", "RHO_D_US2_MM2"])
        self.assertIn("stainless_steel", r.out)
        mats = self.ok("materials", "--json").json()["materials"]
        # The column holds ρ·D of schema/api-v1.md: density times the
        # Hertz prefactor D = 3(1 − ν²)/(2E) in mm·µs²/mg (1 GPa is exactly
        # 1 mg/(mm·µs²)), so ρD in µs²/mm².
        steel = next(m for m in mats if m["name"] == "stainless_steel")
        d = 3 * (1 - steel["poisson_ratio"] ** 2) / (
            2 * steel["youngs_modulus_gpa"])
        row = next(l.split() for l in r.out.splitlines()
                   if l.startswith("stainless_steel "))
        self.assertAlmostEqual(float(row[4]) / (steel["density_mg_mm3"] * d),
                               1.0, delta=1e-5)
        # The paper's appendix table has 18 materials.
        self.assertEqual(len(mats), 18)
        names = [m["name"] for m in mats]
        for n in ("stainless_steel", "diamond", "silicone_rubber"):
            self.assertIn(n, names)
        # One table row per material.
        self.assertEqual(len(r.out.splitlines()), 2 + 18)

    # -- submit, wait, show, results -------------------------------------

    def test_quick_spec_is_the_v1_spec_the_flags_say(self):
        spec = self.job["spec"]
        self.assertEqual(spec["chain"]["n"], 5)
        self.assertEqual(spec["walls"]["left"]["d_prefactor"], 19)
        self.assertEqual(spec["walls"]["right"]["d_prefactor"], 19)
        self.assertEqual(spec["t_end_us"], 2000)
        self.assertEqual(spec["dt_us"], 0.01)
        self.assertEqual(self.job["name"], "client test chain")

    def test_quick_spec_kicks_record_analyses(self):
        r = self.ok("submit", "--n", "6", "--t-end", "50", "--dt", "0.01",
                    "--kick", "1:1e-4", "--kick", "6:-1e-4",
                    "--record-every", "5", "--radius", "3",
                    "--grain-velocities", "2,5",
                    "--wall-material", "stainless_steel",
                    "--analyses", "contacts,wall_impulse", "--json")
        spec = r.json()["spec"]
        kicks = sorted((k["grain"], k["velocity_mm_us"]) for k in spec["kicks"])
        self.assertEqual(kicks, [(1, 1e-4), (6, -1e-4)])
        self.assertEqual(spec["record"]["every_us"], 5)
        self.assertEqual(spec["record"]["grain_velocities"], [2, 5])
        self.assertEqual(spec["chain"]["radius_mm"], 3)
        self.assertEqual(set(spec["analyses"]), {"contacts", "wall_impulse"})
        left = spec["walls"]["left"]
        self.assertEqual(left.get("material") if isinstance(left.get("material"), str)
                         else left["material"]["name"], "stainless_steel")
        self.ok("wait", str(r.json()["id"]))

    def test_wait_reports_success(self):
        r = self.ok("wait", str(self.job_id))
        self.assertEqual(r.out, "%d succeeded\n" % self.job_id)
        # stderr is a pipe here: no progress bar, nothing at all.
        self.assertEqual(r.err, "")
        j = self.ok("wait", str(self.job_id), "--json").json()
        self.assertEqual([x["state"] for x in j["jobs"]], ["succeeded"])

    def test_results_have_the_run_figures(self):
        res = self.ok("results", str(self.job_id), "--json").json()
        self.assertEqual(res["dt_us"], 0.01)
        self.assertEqual(res["n"], 5)
        # t_end / dt steps (the last step may be rounded).
        self.assertLessEqual(abs(res["steps"] - 200000), 1)
        self.assertLess(res["energy"]["max_rel_error"], 1e-2)
        human = self.ok("results", str(self.job_id)).out
        self.assertRegex(human, r"(?m)^dt_us: 0\.01$")
        self.assertRegex(human, r"(?m)^energy\.max_rel_error: ")

    def test_show_human_and_json(self):
        r = self.ok("show", str(self.job_id))
        self.assertRegex(r.out, r"^job %d\n" % self.job_id)
        self.assertRegex(r.out, r"state: +succeeded")
        self.assertIn("spec:\n", r.out)
        self.assertRegex(r.out, r"chain\.n: 5")
        self.assertIn("results:\n", r.out)
        j = self.ok("show", str(self.job_id), "--json").json()
        self.assertEqual(j["job"]["id"], self.job_id)
        self.assertEqual(j["results"]["dt_us"], 0.01)

    def test_submit_wait_prints_id_then_results(self):
        r = self.ok("submit", "--n", "5", "--t-end", "500", "--dt", "0.01",
                    "--wall-d", "19", "--wait")
        lines = r.out.splitlines()
        self.assertRegex(lines[0], r"^\d+$")
        self.assertIn("state:    succeeded", r.out)
        self.assertIn("results:", r.out)
        self.assertRegex(r.out, r"(?m)^  energy\.max_rel_error: ")
        self.assertRegex(r.out, r"(?m)^  analyses: ")
        self.assertIn("(every figure: hertzchain results %s)" % lines[0], r.out)
        self.assertEqual(r.err, "")
        j = self.ok("submit", "--n", "5", "--t-end", "400", "--dt", "0.01",
                    "--wait", "--json").json()
        self.assertEqual(j["job"]["state"], "succeeded")
        self.assertEqual(j["results"]["n"], 5)

    def headline(self, out, label):
        """The numbers on the summary line that starts with label."""
        m = re.search(r"(?m)^  %s +(.*)$" % re.escape(label), out)
        self.assertIsNotNone(m, "no %r line in:\n%s" % (label, out))
        return m.group(1)

    def assertShows(self, text, value, rel=1e-5):
        """text starts with value to %.6g, as the summary prints it."""
        got = float(re.match(r"[-+0-9.eE]+", text).group(0))
        self.assertAlmostEqual(got / value, 1.0, delta=rel, msg=text)

    def test_submit_wait_summary_has_the_headline_results(self):
        # issue 16: --wait shows the physics, not only the run metadata.
        # The paper's reference chain, long enough for Eq. (3) to describe
        # |v_max| (R^2 0.63) and for grain 5's DCT to have one band that
        # stands out (peak_defined); a 2000 us run has neither.
        spec = {"chain": {"n": 38, "material": "stainless_steel"},
                "walls": {"left": {"d_prefactor": 19},
                          "right": {"d_prefactor": 19}},
                "t_end_us": 100000, "tolerance": 1e-6,
                "record": {"grain_velocities": [5]}}
        r = self.ok("submit", self.write_spec("headline.json", spec), "--wait")
        jid = r.out.splitlines()[0]
        self.assertRegex(jid, r"^\d+$")
        res = self.ok("results", jid, "--json").json()
        erfc = res["erfc_fit"]
        self.assertTrue(erfc["converged"])
        tau = self.headline(r.out, "τ*:")
        self.assertShows(tau, erfc["tau_star_us"])
        self.assertRegex(tau, r" ± [0-9.e+-]+ µs, R² ")
        self.assertShows(tau.split("± ")[1], erfc["stderr"]["tau_star_us"],
                         rel=0.05)
        self.assertShows(tau.split("R² ")[1], erfc["r2"], rel=1e-3)
        sigma = self.headline(r.out, "σ:")
        self.assertShows(sigma, erfc["sigma_us"])
        self.assertShows(self.headline(r.out, "late K/E:"),
                         res["energy_partition"]["ke_fraction"])
        self.assertShows(self.headline(r.out, "κ_final:"),
                         res["ke_fluctuation"]["kappa_final"])
        kt = self.headline(r.out, "kT ratio:")
        self.assertShows(kt, res["maxwell_boltzmann"]["ke_ratio"])
        self.assertIn("kT ", kt)
        dct = self.headline(r.out, "DCT g5:")
        self.assertShows(dct, res["dct"][0]["peak_hz"])
        self.assertIn("Hz", dct)
        # dct[].peak_hz means what it says (issue 16): the frequency where
        # the stored smoothed power is largest inside the strongest band,
        # i.e. that band's peak_hz; centre_hz is the band's centre.
        d0 = res["dct"][0]
        band = d0["bands"][0]
        self.assertEqual(d0["peak_hz"], band["peak_hz"])
        self.assertEqual(d0["centre_hz"], band["centre_hz"])
        req = urllib.request.Request(
            self.daemon.url + "/v1/jobs/%s/curves/dct_grain_5" % jid,
            headers={"Authorization": "Bearer " + self.daemon.token})
        with urllib.request.urlopen(req, timeout=60) as reply:
            curve = json.load(reply)
        cols = curve["columns"]          # column-oriented: data[c][row]
        f = curve["data"][cols.index("frequency_hz")]
        p = curve["data"][cols.index("power_smoothed_mm4_us4")]
        inside = [(pw, fr) for fr, pw in zip(f, p)
                  if band["lo_hz"] <= fr <= band["hi_hz"]]
        self.assertTrue(inside)
        self.assertAlmostEqual(max(inside)[1], d0["peak_hz"], delta=1e-6)
        # The wall rebound needs a pulse that ends within the data; here it
        # is not computed, so no dwell line (and the analyses line says so).
        if res["wall_rebound"]["computed"]:
            self.assertShows(self.headline(r.out, "dwell:"),
                             res["wall_rebound"]["dwell_us"])
        else:
            self.assertNotRegex(r.out, r"(?m)^  dwell:")
            self.assertIn("wall_rebound (not computed)", r.out)
        # A fit with too few points says so, with the results' own reason.
        short = {"chain": {"n": 2}, "t_end_us": 5, "dt_us": 0.01,
                 "analyses": ["erfc_fit"]}
        r = self.ok("submit", self.write_spec("short.json", short), "--wait")
        res = self.ok("results", r.out.splitlines()[0], "--json").json()
        self.assertFalse(res["erfc_fit"]["computed"])
        line = self.headline(r.out, "erfc fit:")
        self.assertEqual(line, "not computed: " + res["erfc_fit"]["message"])
        self.assertNotIn("τ*:", r.out)

    def test_submit_spec_file_and_stdin(self):
        spec = {"name": "from a file", "chain": {"n": 4}, "t_end_us": 100,
                "dt_us": 0.01}
        path = self.write_spec("file.json", spec)
        r = self.ok("submit", path)
        self.assertRegex(r.out, r"^\d+\n$")
        job = self.ok("show", r.out.strip(), "--json").json()["job"]
        self.assertEqual(job["name"], "from a file")
        r2 = self.ok("submit", "-", stdin=json.dumps(spec))
        self.assertRegex(r2.out, r"^\d+\n$")
        self.assertNotEqual(r.out, r2.out)
        self.ok("wait", r.out.strip(), r2.out.strip())

    def test_invalid_spec_names_the_field(self):
        path = self.write_spec("bad.json", {
            "chain": {"n": 38, "segments": [{"first": 19, "last": 45,
                                             "radius_mm": 3.0}]},
            "t_end_us": 100})
        r = self.hc("submit", path)
        self.assertEqual(r.rc, 2, r)
        self.assertEqual(r.out, "")
        self.assertIn("/chain/segments/0/last", r.err)
        self.assertIn("HTTP 400", r.err)
        r = self.hc("submit", "--n", "5", "--t-end", "-3")
        self.assertEqual(r.rc, 2, r)
        self.assertIn("/t_end_us", r.err)
        r = self.hc("submit", "--n", "5", "--t-end", "10",
                    "--material", "cheese")
        self.assertEqual(r.rc, 2, r)
        self.assertIn("/chain/material", r.err)

    def test_unknown_job_is_exit_2_with_the_servers_message(self):
        for args in (["show", "987654"], ["results", "987654"],
                     ["series", "987654"], ["wait", "987654"],
                     ["cancel", "987654"]):
            with self.subTest(args=args):
                r = self.hc(*args)
                self.assertEqual(r.rc, 2, r)
                self.assertEqual(r.out, "")
                self.assertIn("HTTP 404 not_found", r.err)

    # -- list --------------------------------------------------------------

    def test_list_table_and_json(self):
        r = self.ok("list")
        header = r.out.splitlines()[0].split()
        self.assertEqual(header, ["ID", "NAME", "OWNER", "STATE", "PROGRESS",
                                  "CREATED"])
        self.assertRegex(r.out, r"(?m)^%d +client test chain +\S+ +succeeded"
                         % self.job_id)
        # An unnamed job is "job N", as the web names it (issue 16).
        unnamed = self.ok("submit", "--n", "2", "--t-end", "10", "--dt",
                          "0.01", "--wait").out.splitlines()[0]
        self.assertRegex(self.ok("list").out,
                         r"(?m)^%s +job %s +\S+ +" % (unnamed, unnamed))
        j = self.ok("list", "--json").json()
        self.assertIn(self.job_id, [x["id"] for x in j["jobs"]])
        ids = [x["id"] for x in j["jobs"]]
        self.assertEqual(ids, sorted(ids, reverse=True))  # newest first
        s = self.ok("list", "--state", "succeeded", "--json").json()
        self.assertTrue(s["jobs"])
        self.assertEqual({x["state"] for x in s["jobs"]}, {"succeeded"})
        one = self.ok("list", "--limit", "1", "--json").json()
        self.assertEqual(len(one["jobs"]), 1)
        every = self.ok("list", "--all", "--json").json()
        self.assertGreaterEqual(len(every["jobs"]), len(j["jobs"]))
        self.assertIsNone(every["next_cursor"])
        # Following cursors page by page gives the same jobs, in order.
        paged = self.ok("list", "--all", "--limit", "2", "--json").json()
        self.assertEqual([x["id"] for x in paged["jobs"]],
                         [x["id"] for x in every["jobs"]])
        first = self.ok("list", "--limit", "2", "--json").json()
        if len(every["jobs"]) > 2:
            self.assertIsNotNone(first["next_cursor"])

    def test_control_characters_from_the_server_are_escaped(self):
        # A job name holding ESC (clear screen, set the title), BEL, CR and
        # LF: printed raw it would drive the terminal and forge a line of
        # the table ("99 forged root succeeded").  The API keeps the name
        # as given; the CLI shows it escaped, and --json stays valid JSON
        # with the exact name.
        name = "evil\x1b[2J\x1b]0;owned\x07\rOK\n99 forged root succeeded\x7f\u009b"
        r = self.ok("submit", "--n", "3", "--t-end", "50", "--dt", "0.01",
                    "--wall-d", "19", "--name", name, "--json")
        jid = r.json()["id"]
        self.ok("wait", str(jid))
        raw = ("\x1b", "\x07", "\r", "\x7f", "\u009b")
        escaped = ("evil\\x1b[2J\\x1b]0;owned\\x07\\rOK\\n"
                   "99 forged root succeeded\\x7f\\u009b")
        listing = self.ok("list").out
        show = self.ok("show", str(jid)).out
        for out in (listing, show):
            for c in raw:
                self.assertNotIn(c, out)
            self.assertIn(escaped, out)
        # One line per job and no forged row: the name's LF is not a line.
        rows = [l for l in listing.splitlines()[2:] if l.strip()]
        self.assertFalse([l for l in rows if l.startswith("99 ")], listing)
        self.assertRegex(listing, r"(?m)^%d +%s +" % (jid, re.escape(escaped)))
        self.assertRegex(show, r"(?m)^  name: +%s$" % re.escape(escaped))
        # Machine output is JSON with the name byte for byte.
        j = self.ok("list", "--json").json()
        self.assertIn(name, [x.get("name") for x in j["jobs"]])
        self.assertEqual(self.ok("show", str(jid), "--json").json()["job"]["name"],
                         name)
        # The server's error replies reach stderr escaped too: it names the
        # unknown member (field and message) as the request spelled it.
        spec = self.write_spec("ctl-field.json",
                               {"chain": {"n": 3}, "t_end_us": 10,
                                "bad\x1b[31m\rkey": 1})
        bad = self.hc("submit", spec)
        self.assertEqual(bad.rc, 2, bad)
        self.assertNotIn("\x1b", bad.err)
        self.assertNotIn("\r", bad.err)
        self.assertIn("bad\\x1b[31m\\rkey", bad.err)

    # -- streams -----------------------------------------------------------

    def read_csv(self, path):
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        return rows[0], [[float(x) for x in row] for row in rows[1:]]

    def test_series_csv_file_has_the_api_columns_and_conserves_energy(self):
        out = os.path.join(self.tmp, "series.csv")
        r = self.ok("series", str(self.job_id), "-o", out, "--csv")
        self.assertEqual(r.out, "")
        header, rows = self.read_csv(out)
        self.assertEqual(header, SERIES_COLUMNS)
        # A file gets every recorded point unless --max-points is given
        # (issue 16): as many rows as the server says it holds.
        total = json.loads(self.ok("series", str(self.job_id), "--json",
                                   "--max-points", "0").out)["total_points"]
        self.assertEqual(len(rows), total)
        self.assertGreater(total, 2000)
        # The terminal (stdout) keeps the server's default decimation...
        shown = list(csv.reader(io.StringIO(
            self.ok("series", str(self.job_id)).out)))
        self.assertLess(len(shown) - 1, total)
        self.assertLessEqual(len(shown) - 1, 2000)
        # ... and an explicit --max-points decimates the file too.
        few = os.path.join(self.tmp, "series-few.csv")
        self.ok("series", str(self.job_id), "-o", few, "--max-points", "50")
        self.assertLessEqual(len(self.read_csv(few)[1]), 50)
        self.assertIn("every point with -o FILE",
                      self.ok("help", "series").out)
        # Physics: the only energy is the kick's, ½·m·v0², in J (mg·mm²/µs²).
        mats = self.ok("materials", "--json").json()["materials"]
        e0 = 0.5 * steel_mass_mg(mats) * V0 ** 2
        total = [row[header.index("total_j")] for row in rows]
        for e in total:
            self.assertAlmostEqual(e / e0, 1.0, delta=1e-2)
        t = [row[0] for row in rows]
        self.assertEqual(t, sorted(t))
        self.assertLessEqual(t[-1], 2000.0 + 1e-9)

    def test_series_full_window_and_json(self):
        j = json.loads(self.ok("series", str(self.job_id), "--json",
                               "--max-points", "0").out)
        self.assertEqual(j["columns"], SERIES_COLUMNS)
        self.assertEqual(j["points"], j["total_points"])
        self.assertFalse(j["decimated"])
        out = os.path.join(self.tmp, "full.csv")
        self.ok("series", str(self.job_id), "--max-points", "0", "-o", out)
        header, rows = self.read_csv(out)
        self.assertEqual(len(rows), j["total_points"])
        # Every 1 µs over 2000 µs.
        self.assertGreaterEqual(len(rows), 2000)
        # A window: every row inside it.
        w = self.ok("series", str(self.job_id), "--from-us", "100",
                    "--to-us", "200", "--max-points", "0").out
        rows = list(csv.reader(io.StringIO(w)))
        self.assertEqual(rows[0], SERIES_COLUMNS)
        ts = [float(x[0]) for x in rows[1:]]
        self.assertTrue(ts)
        self.assertTrue(all(100 <= x <= 200 for x in ts), ts[:5])

    def test_series_to_stdout_is_csv_by_default(self):
        r = self.ok("series", str(self.job_id), "--max-points", "10")
        rows = list(csv.reader(io.StringIO(r.out)))
        self.assertEqual(rows[0], SERIES_COLUMNS)
        self.assertLessEqual(len(rows) - 1, 10)

    def max_rss_kib(self, args):
        """Run the client and return (rc, its peak resident set in KiB)."""
        proc = subprocess.Popen([CLIENT] + args, env=self.env,
                                stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        return proc.returncode, usage.ru_maxrss  # KiB on Linux

    def test_large_download_streams_to_the_file(self):
        # 200 000 series rows (~40 MB of CSV): 5 grains at dt = 0.05 µs,
        # the series asked for every 1 µs (the row budget's default would
        # keep 20 000).
        r = self.ok("submit", "--n", "5", "--t-end", "200000", "--dt", "0.05",
                    "--wall-d", "19", "--record-every", "1", "--wait",
                    "--json")
        jid = str(r.json()["job"]["id"])
        big = os.path.join(self.tmp, "big.csv")
        small = os.path.join(self.tmp, "small.csv")
        rc, rss_small = self.max_rss_kib(["series", jid, "--max-points", "10",
                                          "-o", small])
        self.assertEqual(rc, 0)
        rc, rss_big = self.max_rss_kib(["series", jid, "--max-points", "0",
                                        "-o", big])
        self.assertEqual(rc, 0)
        size_kib = os.path.getsize(big) / 1024
        with open(big) as f:
            self.assertEqual(sum(1 for _ in f), 1 + 200001)
        self.assertGreater(size_kib, 20000)
        # Nothing of that size is held in memory: the peak grows by far
        # less than the file (libcurl's buffers are tens of KiB).
        self.assertLess(rss_big - rss_small, size_kib / 4,
                        (rss_small, rss_big, size_kib))

    def test_failed_download_keeps_the_earlier_file(self):
        out = os.path.join(self.tmp, "keep.csv")
        with open(out, "w") as f:
            f.write("earlier\n")
        r = self.hc("series", "987654", "-o", out)
        self.assertEqual(r.rc, 2, r)
        with open(out) as f:
            self.assertEqual(f.read(), "earlier\n")
        self.assertEqual([x for x in os.listdir(self.tmp) if ".part" in x], [])

    def test_ke_density_and_grain_velocities(self):
        spec = {"chain": {"n": 5}, "walls": {"left": {"d_prefactor": 19},
                                             "right": {"d_prefactor": 19}},
                "t_end_us": 1000, "dt_us": 0.01,
                "record": {"every_us": 1.0, "ke_density_every_us": 10.0,
                           "grain_velocities": [1, 3]}}
        r = self.ok("submit", self.write_spec("streams.json", spec), "--wait",
                    "--json")
        jid = str(r.json()["job"]["id"])
        out = os.path.join(self.tmp, "ke.csv")
        self.ok("ke-density", jid, "-o", out, "--max-points", "0")
        header, rows = self.read_csv(out)
        # Each column names what it holds (issue 16): K_i/E, dimensionless.
        self.assertEqual(header, ["t_us"] + ["g%d_ke_fraction" % i
                                             for i in range(1, 6)])
        self.assertGreater(len(rows), 50)
        # Each g_i is a share of the total energy: their sum is K/E ≤ 1.
        for row in rows:
            s = sum(row[1:])
            self.assertTrue(all(g >= 0 for g in row[1:]), row)
            self.assertLessEqual(s, 1 + 1e-6, row)
        # At t = 0 all the energy is the kick's: grain 1 holds all of it.
        self.assertAlmostEqual(rows[0][1], 1.0, places=6)
        gv = self.ok("grain-velocities", jid, "--max-points", "0").out
        rows = list(csv.reader(io.StringIO(gv)))
        self.assertEqual(rows[0], ["t_us", "v1_mm_us", "v3_mm_us"])
        self.assertAlmostEqual(float(rows[1][1]), V0, delta=V0 * 1e-9)
        j = json.loads(self.ok("ke-density", jid, "--json").out)
        self.assertEqual(j["columns"][0], "t_us")

    # -- cancel and failure: exit 1 ----------------------------------------

    def test_cancel_then_wait_is_exit_1(self):
        # 38 grains for 1e7 µs at 0.01 µs: far longer than the test runs.
        r = self.ok("submit", "--n", "38", "--t-end", "10000000", "--dt",
                    "0.01", "--record-every", "1000")
        jid = r.out.strip()
        # While it runs, show gives its live progress.
        for _ in range(100):
            job = self.ok("show", jid, "--json").json()["job"]
            if job["state"] == "running" and job["progress"]["fraction"]:
                break
            time.sleep(0.1)
        if job["state"] == "running":
            human = self.ok("show", jid).out
            self.assertRegex(human, r"state: +running")
            self.assertRegex(human, r"progress: \[[#.]{24}\] +\d+\.\d%  t ")
        r = self.hc("results", jid)
        self.assertEqual(r.rc, 3, r)     # not ready: the server's 409
        self.assertIn("HTTP 409", r.err)
        c = self.ok("cancel", jid)
        # The state after the cancel took effect, not the one before it
        # (issue 16): the job is already final when cancel returns.
        self.assertEqual(c.out, "%s cancelled\n" % jid)
        self.assertEqual(self.ok("show", jid, "--json").json()["job"]["state"],
                         "cancelled")
        w = self.hc("wait", jid)
        self.assertEqual(w.rc, 1, w)
        self.assertEqual(w.out, "%s cancelled\n" % jid)
        self.assertIn("job %s cancelled" % jid, w.err)
        # Cancelling a finished job is harmless and leaves it as it is.
        c = self.ok("cancel", jid, "--json").json()
        self.assertEqual(c["jobs"][0]["state"], "cancelled")
        r = self.hc("results", jid)
        self.assertEqual(r.rc, 1, r)     # it never will have results
        self.assertIn("cancelled: it has no results", r.err)
        c = self.ok("cancel", str(self.job_id))
        self.assertEqual(c.out, "%d succeeded\n" % self.job_id)

    def test_busy_port_names_listen_and_leaves_no_database(self):
        # issue 16: a second daemon on this test's port says which --listen
        # address is taken and does not leave the new database behind.
        addr = self.daemon.url[len("http://"):]
        folder = os.path.join(self.tmp, "busy")
        os.makedirs(folder)
        db = os.path.join(folder, "new.db")
        p = subprocess.run([DAEMON, "serve", "--listen", addr, "--db", db,
                            "--init"], capture_output=True, text=True,
                           env=self.env, timeout=60)
        self.assertEqual(p.returncode, 3, p.stderr)
        self.assertNotIn("listening", p.stdout)
        self.assertIn("--listen", p.stderr)
        self.assertIn(addr, p.stderr)
        self.assertIn("in use", p.stderr)
        self.assertEqual(os.listdir(folder), [])
        self.assertFalse(os.path.exists(db))

    def test_sweep_scenes_are_readable_text(self):
        # issue 16: one scene without --json is text, not raw JSON.
        r = self.ok("sweep", "scenes", "toy-n39")
        self.assertRegex(r.out, r"(?m)^name +toy-n39$")
        self.assertRegex(r.out, r"(?m)^kind +spec$")
        self.assertRegex(r.out, r"(?m)^  chain\.n: 39$")
        self.assertRegex(r.out, r"(?m)^  record\.grain_velocities: \[19\]$")
        self.assertFalse(r.out.lstrip().startswith("{"), r.out[:200])
        doc = self.ok("sweep", "scenes", "toy-n39", "--json").json()
        self.assertEqual(doc["name"], "toy-n39")
        self.assertEqual(doc["body"]["chain"]["n"], 39)
        ws = self.ok("sweep", "scenes", "wall-softness").out
        self.assertRegex(ws, r"(?m)^kind +sweep$")
        self.assertIn("sweep request:\n", ws)
    def test_me_shows_usage_and_delete_frees_it(self):
        r = self.ok("submit", "--n", "8", "--t-end", "2000", "--wait",
                    "--json", "--name", "to delete")
        jid = str(r.json()["job"]["id"])
        me = self.ok("me", "--json").json()
        self.assertGreater(me["storage"]["stored_bytes"], 0, me)
        human = self.ok("me").out
        self.assertRegex(human, r"storage: +[0-9.]+ \S*B stored")
        self.assertIn("quota", human)
        self.assertRegex(human, r"jobs: +\d+ queued, \d+ running")
        before = me["storage"]["stored_bytes"]
        d = self.ok("delete", jid)
        self.assertEqual(d.out, "%s deleted\n" % jid)
        after = self.ok("me", "--json").json()["storage"]["stored_bytes"]
        self.assertLess(after, before)
        r = self.hc("show", jid)
        self.assertEqual(r.rc, 2, r)          # gone: an unknown job
        r = self.hc("delete", jid)
        self.assertEqual(r.rc, 2, r)
        self.assertIn("HTTP 404", r.err)
        r = self.hc("sweep", "delete", "999999")
        self.assertEqual(r.rc, 2, r)

    def test_failing_job_is_exit_1_with_its_error(self):
        # dt = 20 µs against a steel-steel contact of ~60 µs: the energy
        # guard (≈ 1 % when dt is given) must stop the run.
        r = self.hc("submit", "--n", "5", "--t-end", "100000", "--dt", "20",
                    "--kick", "1:0.05", "--wait")
        self.assertEqual(r.rc, 1, r)
        jid = r.out.splitlines()[0]
        self.assertIn("state:    failed", r.out)
        self.assertRegex(r.err, r"job %s failed: \S" % jid)
        w = self.hc("wait", jid, "--json")
        self.assertEqual(w.rc, 1, w)
        self.assertEqual(w.json()["jobs"][0]["state"], "failed")
        self.assertTrue(w.json()["jobs"][0]["error"])
        r = self.hc("results", jid, "--json")
        self.assertEqual(r.rc, 1, r)
        self.assertEqual(r.out, "")

    # -- authentication: exit 4 ----------------------------------------------

    def test_wrong_or_missing_token_is_exit_4(self):
        r = self.hc("--token", "not-a-token", "list")
        self.assertEqual(r.rc, 4, r)
        self.assertEqual(r.out, "")
        self.assertIn("HTTP 401", r.err)
        env = dict(self.env, HERTZCHAIN_TOKEN="wrong")
        self.assertEqual(self.hc("list", env=env).rc, 4)
        # No token anywhere: an empty config dir.
        empty = os.path.join(self.tmp, "empty-config")
        os.makedirs(empty, exist_ok=True)
        env = dict(self.env, XDG_CONFIG_HOME=empty)
        r = self.hc("show", str(self.job_id), env=env)
        self.assertEqual(r.rc, 4, r)
        self.assertIn("hint:", r.err)

    def test_token_precedence_flag_env_file(self):
        good = self.daemon.token
        # --token beats HERTZCHAIN_TOKEN.
        env = dict(self.env, HERTZCHAIN_TOKEN="wrong")
        self.assertEqual(self.hc("--token", good, "list", env=env).rc, 0)
        # HERTZCHAIN_TOKEN beats the file.
        cfg = os.path.join(self.tmp, "bad-config", "hertzchain")
        os.makedirs(cfg, exist_ok=True)
        with open(os.path.join(cfg, "token"), "w") as f:
            f.write("wrong\n")
        env = dict(self.env, XDG_CONFIG_HOME=os.path.dirname(cfg),
                   HERTZCHAIN_TOKEN=good)
        self.assertEqual(self.hc("list", env=env).rc, 0)
        del env["HERTZCHAIN_TOKEN"]
        self.assertEqual(self.hc("list", env=env).rc, 4)
        # Without XDG_CONFIG_HOME the file is ~/.config/hertzchain/token.
        home = os.path.join(self.tmp, "home2")
        os.makedirs(os.path.join(home, ".config", "hertzchain"), exist_ok=True)
        with open(os.path.join(home, ".config", "hertzchain", "token"), "w") as f:
            f.write(good + "\n")
        env = dict(self.env, HOME=home)
        del env["XDG_CONFIG_HOME"]
        self.assertEqual(self.hc("list", env=env).rc, 0)

    def test_users_and_tokens(self):
        r = self.ok("user", "add", "bob", "--json").json()
        self.assertEqual(r["name"], "bob")
        self.assertFalse(r["admin"])
        bob = r["token"]
        table = self.ok("user", "list").out
        # The same columns in the same order as `hertzchaind user list`
        # (issue 16), asked of the daemon on a database of its own.
        other = os.path.join(self.tmp, "users-only.db")
        # A --db that names nothing is a usage error (a typo never makes
        # an empty database) until --init asks for one.
        add = subprocess.run([DAEMON, "user", "add", "zed", "--db", other],
                             capture_output=True, text=True, env=self.env,
                             timeout=60)
        self.assertEqual(add.returncode, 2, add.stderr)
        self.assertIn(other, add.stderr)
        self.assertFalse(os.path.exists(other))
        add = subprocess.run([DAEMON, "user", "add", "zed", "--db", other,
                              "--init"],
                             capture_output=True, text=True, env=self.env,
                             timeout=60)
        self.assertEqual(add.returncode, 0, add.stderr)
        daemon = subprocess.run([DAEMON, "user", "list", "--db", other],
                                capture_output=True, text=True, env=self.env,
                                timeout=60)
        self.assertEqual(daemon.returncode, 0, daemon.stderr)
        # The daemon adds its usage columns (storage) after these.
        ours = table.splitlines()[0].split()
        theirs = daemon.stdout.splitlines()[0].split()
        self.assertEqual(theirs[:len(ours)], ours)
        self.assertEqual(ours, ["NAME", "ADMIN", "REVOKED", "CREATED"])
        self.assertRegex(table, r"(?m)^bob +no ")
        # Bob sees none of the admin's jobs; one of them is a 404 to him.
        j = self.ok("--token", bob, "list", "--json").json()
        self.assertEqual(j["jobs"], [])
        r = self.hc("--token", bob, "show", str(self.job_id))
        self.assertEqual(r.rc, 2, r)
        # Admin commands need an admin: 403 is exit 4.
        r = self.hc("--token", bob, "user", "list")
        self.assertEqual(r.rc, 4, r)
        self.assertIn("HTTP 403", r.err)
        # A second token works alongside the first.
        t2 = self.ok("token", "new", "bob").out.strip()
        self.assertTrue(t2 and t2 != bob)
        self.ok("--token", t2, "list")
        t3 = self.ok("token", "new", "bob", "--json").json()
        self.assertEqual(t3["name"], "bob")
        self.ok("--token", t3["token"], "list")
        human = self.ok("user", "add", "carol", "--admin").out
        self.assertIn("user carol created (admin)", human)
        carol = human.splitlines()[1]
        self.ok("--token", carol, "user", "list")   # an admin's token
        rv = self.ok("user", "revoke", "carol", "--json").json()
        self.assertEqual(rv["name"], "carol")
        self.assertEqual(self.hc("--token", carol, "list").rc, 4)
        # Revoking stops every token of bob.
        self.ok("user", "revoke", "bob")
        self.assertEqual(self.hc("--token", bob, "list").rc, 4)
        self.assertEqual(self.hc("--token", t2, "list").rc, 4)
        self.assertEqual(self.hc("--token", t3["token"], "list").rc, 4)
        users = self.ok("user", "list", "--json").json()["users"]
        bob_row = next(u for u in users if u["name"] == "bob")
        self.assertTrue(bob_row["revoked"])

    # -- --json everywhere -------------------------------------------------

    def test_json_on_every_command_parses(self):
        jid = str(self.job_id)
        for args in (["health"], ["materials"], ["list"], ["show", jid],
                     ["wait", jid], ["results", jid], ["series", jid],
                     ["cancel", jid], ["user", "list"],
                     ["submit", "--n", "3", "--t-end", "10", "--dt", "0.01"]):
            with self.subTest(args=args):
                r = self.ok(*(args + ["--json"]))
                json.loads(r.out)
                r = self.ok(*(["--json"] + args))   # global option first
                json.loads(r.out)

    # -- the progress bar ----------------------------------------------------

    def run_under_pty(self, args):
        """Run the client with stderr on a pseudo-terminal (stdout a pipe);
        returns (rc, stdout, what the terminal received)."""
        master, slave = pty.openpty()
        try:
            proc = subprocess.Popen([CLIENT] + args, env=self.env,
                                    stdout=subprocess.PIPE, stderr=slave,
                                    text=True)
            os.close(slave)
            slave = None
            chunks = []
            deadline = time.time() + 120
            while time.time() < deadline:
                rl, _, _ = select.select([master], [], [], 0.5)
                if rl:
                    try:
                        data = os.read(master, 65536)
                    except OSError:  # EIO: the child closed the terminal
                        break
                    if not data:
                        break
                    chunks.append(data)
                elif proc.poll() is not None:
                    break
            out = proc.stdout.read()
            proc.wait(30)
            return proc.returncode, out, b"".join(chunks).decode("utf-8",
                                                                 "replace")
        finally:
            if slave is not None:
                os.close(slave)
            os.close(master)

    def test_progress_bar_on_a_terminal_only(self):
        # ~1e7 steps of 38 grains: long enough to be seen running.
        r = self.ok("submit", "--n", "38", "--t-end", "100000", "--dt", "0.01",
                    "--wall-d", "19", "--record-every", "10")
        jid = r.out.strip()
        rc, out, tty = self.run_under_pty(["wait", jid])
        self.assertEqual(rc, 0, tty)
        self.assertEqual(out, "%s succeeded\n" % jid)
        frames = [f for f in re.split(r"[\r\n]", tty) if f.strip()]
        self.assertTrue(frames, tty)
        # The final frame: complete, with the simulated time.
        final = frames[-1]
        self.assertIn("job %s succeeded" % jid, final)
        self.assertIn("100.0%", final)
        self.assertIn("[" + "#" * 24 + "]", final)
        self.assertRegex(final, r"t 100000/100000 µs")
        # Frames drawn while running show the percentage; the rate and the
        # ETA come together, once the server has measured a rate.
        running = [f for f in frames if " running " in f]
        for f in running:
            self.assertRegex(f, r"\] +\d+\.\d%")
            self.assertEqual("steps/s" in f, "ETA" in f, f)
        if any(not re.search(r"\]   0\.0%", f) for f in running):
            self.assertTrue(any("steps/s" in f for f in running), running)
        # -q silences it, even on a terminal.
        rc, out, tty = self.run_under_pty(["wait", "-q", jid])
        self.assertEqual(rc, 0)
        self.assertEqual(tty.strip(), "")
        # stdout on a terminal but stderr a pipe: the bar goes nowhere.
        master, slave = pty.openpty()
        try:
            proc = subprocess.run([CLIENT, "wait", jid], env=self.env,
                                  stdout=slave, stderr=subprocess.PIPE,
                                  timeout=60)
        finally:
            os.close(slave)
        os.set_blocking(master, False)
        try:
            shown = os.read(master, 65536).decode()
        except BlockingIOError:
            shown = ""
        os.close(master)
        self.assertEqual(proc.returncode, 0)
        self.assertEqual(proc.stderr, b"")
        self.assertEqual(shown.strip(), "%s succeeded" % jid)

    def test_redraws_are_rate_limited(self):
        r = self.ok("submit", "--n", "38", "--t-end", "150000", "--dt", "0.01",
                    "--record-every", "10")
        jid = r.out.strip()
        t0 = time.time()
        rc, _, tty = self.run_under_pty(["wait", jid])
        elapsed = time.time() - t0
        self.assertEqual(rc, 0)
        redraws = tty.count("\r")
        # At most ~10 per second (plus the final frame).
        self.assertLessEqual(redraws, 10 * elapsed + 2, (redraws, elapsed))


def main():
    global CLIENT, DAEMON
    p = argparse.ArgumentParser()
    p.add_argument("--client", required=True)
    p.add_argument("--daemon")
    p.add_argument("--group", choices=["offline", "server"], required=True)
    args, rest = p.parse_known_args()
    CLIENT = os.path.abspath(args.client)
    DAEMON = os.path.abspath(args.daemon) if args.daemon else None
    cls = OfflineTest if args.group == "offline" else ServerTest
    suite = unittest.defaultTestLoader.loadTestsFromTestCase(cls)
    if rest:
        suite = unittest.TestSuite(
            t for t in suite if any(r in t.id() for r in rest))
    result = unittest.TextTestRunner(verbosity=2, stream=sys.stdout).run(suite)
    sys.exit(0 if result.wasSuccessful() else 1)


if __name__ == "__main__":
    main()
