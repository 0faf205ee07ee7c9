#!/usr/bin/env python3
"""End-to-end: sweeps and scenes through the real daemon and the real client.

  e2e_sweep.py HERTZCHAIND HERTZCHAIN

A three-point D_w sweep through the API (table, CSV, the power-law fit
recomputed here with numpy), the same sweep through the client (its jobs
come from the cache, so the tables must be equal), cancel, a failing point
that does not sink the others, request errors that store nothing, another
user's sweep invisible, and the scenes (the toy model's DCT band, Fig. 10a).
"""
import json
import re
import math
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "daemon"))
from e2e_util import Daemon, check, error_of, run_tests  # noqa: E402

import numpy as np  # noqa: E402

DW = [0.5, 5.0, 19.0]
BASE = {"name": "e2e steel", "chain": {"n": 38}, "t_end_us": 20000.0,
        "tolerance": 1e-4}
AXIS = {"paths": ["walls.left.d_prefactor", "walls.right.d_prefactor"],
        "values": DW}
LABEL = "walls.left.d_prefactor+walls.right.d_prefactor"
CLIENT = None


def wait_sweep(d, sid, token=None, timeout=120,
               final=("succeeded", "partial", "failed", "cancelled")):
    deadline = time.time() + timeout
    while time.time() < deadline:
        sw = d.api("GET", "/v1/sweeps/%d" % sid, token=token)
        if sw["state"] in final:
            return sw
        time.sleep(0.1)
    raise AssertionError("sweep %d not final in %ds: %s" % (sid, timeout, sw["state"]))


def client(d, *args, token=None, expect=0):
    env = dict(d.env())
    env["HERTZCHAIN_URL"] = "http://127.0.0.1:%d" % d.port
    env["HERTZCHAIN_TOKEN"] = token or d.admin_token
    p = subprocess.run([CLIENT] + list(args), capture_output=True, text=True,
                       env=env, timeout=120)
    check(p.returncode == expect, "hertzchain %s: exit %d, expected %d\n%s%s"
          % (" ".join(args), p.returncode, expect, p.stdout, p.stderr))
    return p.stdout


def test_dw_sweep_api_and_client(exe, tmp):
    d = Daemon(exe, tmp, workers=1).start()
    st, resp, sw = d.request("POST", "/v1/sweeps",
                             {"name": "dw3", "base": BASE, "axes": [AXIS]},
                             token=d.admin_token)
    check(st == 201, "POST /v1/sweeps: %d %s" % (st, sw))
    sid = sw["id"]
    check(resp.getheader("Location") == "/v1/sweeps/%d" % sid, "Location header")
    check(sw["n_points"] == 3 and sw["n_runs"] == 3, "3 points: %s" % sw)
    sw = wait_sweep(d, sid)
    check(sw["state"] == "succeeded", "state %s" % sw["state"])
    check(sw["progress"]["succeeded"] == 3 and sw["progress"]["fraction"] == 1.0,
          "progress %s" % sw["progress"])
    pts = sw["points"]
    check([p["values"][LABEL] for p in pts] == DW, "axis values in order")
    for p, dw in zip(pts, DW):
        # rho D_w: steel's density (7.82 mg/mm^3) times the wall prefactor.
        check(abs(p["derived"]["rho_d_w_left_us2_mm2"] - 7.82 * dw) < 1e-9,
              "rho D_w of %g" % dw)
        job = d.api("GET", "/v1/jobs/%d" % p["runs"][0]["job_id"])
        check(job["state"] == "succeeded", "point job succeeded")
        res = d.api("GET", "/v1/jobs/%d/results" % job["id"])
        # The table carries the job's own numbers.
        check(p["results"]["tau_star_us"]["mean"] == res["erfc_fit"]["tau_star_us"],
              "tau* of the table is the job's")
        check(p["results"]["impulse_slope_right_kn"]["n"] == 1, "one replica")
    # The paper: softer walls hold the end grain longer (the sticky-wall
    # rebound delay) and the long-run impulse slope falls.
    dwell = [p["results"]["dwell_us"]["mean"] for p in pts]
    check(dwell[0] < dwell[1] < dwell[2], "dwell grows with D_w: %s" % dwell)
    slopes = [0.5 * (p["results"]["impulse_slope_left_kn"]["mean"]
                     + p["results"]["impulse_slope_right_kn"]["mean"]) for p in pts]
    check(slopes[0] > slopes[2], "impulse slope falls with D_w: %s" % slopes)
    # The fit, recomputed independently: least squares on the logs, each
    # point weighted by its error (one replica: the run's own stderr of
    # each wall's slope; the mean of two walls has sqrt(eL^2 + eR^2)/2),
    # the exponent's error scaled up by sqrt(chi^2/dof) when above 1.
    fit = [f for f in sw["fits"] if f["name"] == "impulse_slope_vs_d_w"][0]
    check(fit["computed"] and fit["points"] == 3, "impulse fit computed: %s" % fit)
    errs = [0.5 * math.hypot(p["results"]["impulse_slope_left_kn"]["stderr"],
                             p["results"]["impulse_slope_right_kn"]["stderr"])
            for p in pts]
    check(all(p["results"]["impulse_slope_left_kn"]["stderr_from"] == "run"
              for p in pts), "one replica: the run's own error")
    sig_ln = np.array(errs) / np.array(slopes)
    (expo, logpre), cov = np.polyfit(np.log(DW), np.log(slopes), 1,
                                     w=1.0 / sig_ln, cov="unscaled")
    resid = (np.log(slopes) - (logpre + expo * np.log(DW))) / sig_ln
    chi2_dof = float(resid @ resid) / (len(DW) - 2)
    se = math.sqrt(cov[0][0] * max(1.0, chi2_dof))
    check(fit["weighted"] and abs(fit["exponent"] - expo) < 1e-9 and
          abs(math.log(fit["prefactor"]) - logpre) < 1e-9 and
          abs(fit["exponent_stderr"] / se - 1) < 1e-6 and
          abs(fit["chi2_dof"] / chi2_dof - 1) < 1e-6,
          "server exponent %r ± %r vs numpy %r ± %r" % (fit["exponent"],
                                                        fit["exponent_stderr"], expo, se))
    check(expo < 0, "impulse slope exponent negative")
    kappa = [f for f in sw["fits"] if f["name"] == "kappa_final_vs_n"][0]
    check(not kappa["computed"] and "3 or more" in kappa["message"],
          "one N: no kappa(N) fit, and says why")

    # CSV: a header and one row per point, the same numbers.
    st, resp, csv = d.request("GET", "/v1/sweeps/%d?format=csv" % sid,
                              token=d.admin_token)
    check(st == 200 and resp.getheader("Content-Type").startswith("text/csv"),
          "csv reply")
    lines = csv.strip().split("\r\n")
    st, _, csv2 = d.request("GET", "/v1/sweeps/%d" % sid, token=d.admin_token,
                            headers={"Accept": "text/csv"})
    check(st == 200 and csv2 == csv, "Accept: text/csv gives the same table")
    check(pts[0]["runs"][0]["link"] == "/v1/jobs/%d" % pts[0]["runs"][0]["job_id"],
          "each run links its job")
    check(len(lines) == 4, "csv: header + 3 rows, got %d" % len(lines))
    header = lines[0].split(",")
    check(header[:3] == ["point", LABEL, "n"], "csv header %s" % header[:3])
    col = header.index("dwell_us")
    for line, p in zip(lines[1:], pts):
        check(abs(float(line.split(",")[col]) - p["results"]["dwell_us"]["mean"])
              <= 1e-9 * p["results"]["dwell_us"]["mean"], "csv dwell = json dwell")

    # The client: same sweep (jobs served from the cache) and same table.
    base_path = os.path.join(tmp, "base.json")
    with open(base_path, "w") as f:
        json.dump(BASE, f)
    out = client(d, "sweep", base_path, "--axis", LABEL + "=0.5,5,19", "--wait",
                 "--json")
    csw = json.loads(out)
    check(csw["state"] == "succeeded" and csw["id"] != sid, "client sweep ran")
    for a, b in zip(csw["points"], pts):
        check(a["results"] == b["results"], "client sweep table = API sweep table")
    ccsv = client(d, "sweep", "show", str(csw["id"]), "--csv")
    check(ccsv.replace("\r\n", "\n").strip().split("\n")[1:] ==
          [l for l in lines[1:]], "client --csv rows = API csv rows")
    human = client(d, "sweep", "show", str(sid))
    check("impulse_slope_vs_d_w" in human and "succeeded" in human, "human show")
    listing = d.api("GET", "/v1/sweeps")
    check([s["id"] for s in listing["sweeps"]] == [csw["id"], sid], "list newest first")
    d.stop()


def test_cancel(exe, tmp):
    d = Daemon(exe, tmp, workers=1).start()
    long_base = dict(BASE, t_end_us=5e6, tolerance=1e-8)
    sw = d.api("POST", "/v1/sweeps", {"name": "long", "base": long_base,
                                      "axes": [AXIS]}, expect=201)
    sid = sw["id"]
    # Wait until the first run is running, then cancel through the client.
    deadline = time.time() + 30
    while d.api("GET", "/v1/sweeps/%d" % sid)["progress"]["running"] == 0:
        check(time.time() < deadline, "a run started")
        time.sleep(0.05)
    out = client(d, "sweep", "cancel", str(sid))
    check(out.startswith("sweep %d: " % sid), "client cancel: %r" % out)
    sw = wait_sweep(d, sid, timeout=30)
    check(sw["state"] == "cancelled", "state %s" % sw["state"])
    check(sw["cancelled_at"] is not None, "cancelled_at set")
    states = [p["runs"][0]["state"] for p in sw["points"]]
    check(states == ["cancelled"] * 3, "every run cancelled: %s" % states)
    for p in sw["points"]:
        check(d.api("GET", "/v1/jobs/%d" % p["runs"][0]["job_id"])["state"]
              == "cancelled", "job cancelled")
    client(d, "sweep", "wait", str(sid), expect=1)
    d.stop()


def test_failing_point(exe, tmp):
    d = Daemon(exe, tmp, workers=1).start()
    sw = d.api("POST", "/v1/sweeps", {
        "name": "fail", "base": {"chain": {"n": 38}, "t_end_us": 2000.0, "dt_us": 0.02},
        "axes": [{"paths": ["dt_us"], "values": [0.02, 40.0, 0.01]}]}, expect=201)
    sw = wait_sweep(d, sw["id"])
    check(sw["state"] == "partial", "partial, got %s" % sw["state"])
    check([p["state"] for p in sw["points"]] == ["succeeded", "failed", "succeeded"],
          "only point 1 failed: %s" % [p["state"] for p in sw["points"]])
    check(len(sw["failed"]) == 1 and sw["failed"][0]["point"] == 1, "failed list")
    check("unstable" in sw["failed"][0]["error"], "error says why: %s"
          % sw["failed"][0]["error"])
    check(sw["points"][0]["results"]["energy_max_rel_error"]["n"] == 1,
          "the good points have results")
    check(sw["points"][1]["results"]["energy_max_rel_error"]["n"] == 0,
          "the failed point has none")
    d.stop()


def test_errors_store_nothing(exe, tmp):
    d = Daemon(exe, tmp, workers=1).start()
    cases = [
        ({"base": BASE, "axes": [{"paths": ["chain.n", "chain.colour"], "values": [1]}]},
         "/axes/0/paths/1", "unknown path chain.colour"),
        ({"base": BASE, "axes": [{"paths": ["chain.n"], "values": [38, "x"]}]},
         "/axes/0/values/1", "integer"),
        ({"base": BASE, "axes": [dict(AXIS, values=[0.5, 5, -1])]},
         "/axes/0/values/2", "point 2"),
        ({"base": BASE, "axes": [{"paths": ["t_end_us"],
                                  "values": list(range(1, 102))},
                                 {"paths": ["chain.n"], "values": list(range(2, 102))}]},
         "/axes", "10000"),
        ({"scene": "no-such-scene"}, "/scene", "no scene"),
    ]
    for body, field, needle in cases:
        st, _, doc = d.request("POST", "/v1/sweeps", body, token=d.admin_token)
        e = error_of(doc)
        check(st == 400 and e["field"] == field and needle in e["message"],
              "%s: %d %s" % (field, st, e))
    check(d.api("GET", "/v1/sweeps")["sweeps"] == [], "no sweep stored")
    check(d.jobs_rows() == 0, "no job stored")
    d.stop()


def test_other_users_and_scenes(exe, tmp):
    d = Daemon(exe, tmp, workers=1).start()
    bob = d.api("POST", "/v1/users", {"name": "bob"}, expect=201)["token"]
    sw = d.api("POST", "/v1/sweeps", {"name": "mine", "base": dict(BASE, t_end_us=500.0),
                                      "axes": [AXIS]}, expect=201)
    st, _, doc = d.request("GET", "/v1/sweeps/%d" % sw["id"], token=bob)
    check(st == 404, "bob cannot see admin's sweep: %d" % st)
    st, _, doc = d.request("POST", "/v1/sweeps/%d/cancel" % sw["id"], token=bob)
    check(st == 404, "nor cancel it")
    check(d.api("GET", "/v1/sweeps", token=bob)["sweeps"] == [], "bob's list is empty")

    scenes = d.api("GET", "/v1/scenes")["scenes"]
    names = [s["name"] for s in scenes]
    for n in ["wall-softness", "homogeneous-materials", "chain-length-dw19",
              "chain-length-homogeneous", "toy-n39", "toy-n40", "reference-dw19"]:
        check(n in names, "scene %s listed" % n)
    ws = d.api("GET", "/v1/scenes/wall-softness")
    # One job per point: its 5 replicas are an ensemble inside it.
    check(ws["kind"] == "sweep" and ws["points"] == 10 and ws["runs"] == 10
          and ws["replicas"] == 5,
          "wall-softness: 10 points (jobs) of 5 replicas: %s" % {k: ws.get(k) for k in ("points", "runs", "replicas")})
    check(ws["body"]["axes"][0]["values"] ==
          [0.0041, 0.0071, 0.05, 0.5, 5, 10, 19, 30, 50, 75], "the paper's ten D_w")
    hm = d.api("GET", "/v1/scenes/homogeneous-materials")
    check(len(hm["body"]["specs"]) == 18, "eighteen materials")
    check(d.request("GET", "/v1/scenes/nope", token=d.admin_token)[0] == 404,
          "unknown scene 404")
    # The toy model of Fig. 10a through the client: one band between 4000
    # and 5000 Hz in the DCT of grain 19.
    # A single-run scene behaves like a spec file (issue 16): --json is the
    # documented {"job", "results"}.
    out = json.loads(client(d, "submit", "--scene", "toy-n39", "--wait", "--json"))
    job = out["job"]
    check(job["state"] == "succeeded", "toy model ran")
    res = d.api("GET", "/v1/jobs/%d/results" % job["id"])
    check(out["results"] == res, "--json carries the job's results")
    peak = res["dct"][0]["peak_hz"]
    check(res["dct"][0]["grain"] == 19 and 4000 <= peak <= 5000,
          "toy N=39: DCT peak of grain 19 at %g Hz" % peak)
    # Without --json: the id line, then the summary with the headline
    # figures (the identical spec comes from the cache at once).
    text = client(d, "submit", "--scene", "toy-n39", "--wait")
    lines = text.splitlines()
    check(re.match(r"^\d+$", lines[0]) is not None, "id line first: %r" % lines[:2])
    check(re.search(r"(?m)^  DCT g19: +[0-9.e+]+ Hz", text) is not None,
          "the DCT peak in the summary:\n" + text)
    check("(every figure: hertzchain results %s)" % lines[0] in text,
          "the results pointer:\n" + text)
    d.stop()


def test_replicas_are_ensemble_jobs(exe, tmp):
    """A sweep's replicas are one ensemble job per point: the point's job
    spec carries "ensemble", its results every replica's numbers, and the
    table's cell is their mean ± std/sqrt(n) with n the replicas that gave
    a number (computed here from the job's values)."""
    d = Daemon(exe, tmp, workers=2).start()
    base = dict(BASE, chain={"n": 10}, t_end_us=3000.0)
    sw = d.api("POST", "/v1/sweeps", {"name": "rep", "base": base,
                                      "axes": [dict(AXIS, values=[5.0, 19.0])],
                                      "replicas": 3, "replica_perturbation": 1e-6},
               expect=201)
    sw = wait_sweep(d, sw["id"])
    check(sw["state"] == "succeeded", "sweep succeeded: %s" % sw["state"])
    check(sw["replicas"] == 3 and sw["n_runs"] == 2, "2 jobs of 3 replicas: %s"
          % {k: sw.get(k) for k in ("replicas", "n_runs", "runs_per_point")})
    for p in sw["points"]:
        check(len(p["runs"]) == 1, "one job per point")
        job = d.api("GET", "/v1/jobs/%d" % p["runs"][0]["job_id"])
        check(job["spec"]["ensemble"] == {"replicas": 3, "perturbation": 1e-6,
                                          "mode": "nudge"},
              "the point's job is an ensemble: %s" % job["spec"].get("ensemble"))
        res = d.api("GET", "/v1/jobs/%d/results" % job["id"])
        vals = [v for v in res["ensemble"]["analyses"]["ke_fluctuation"]
                ["kappa_final"]["values"] if v is not None]
        cell = p["results"]["kappa_final"]
        m = sum(vals) / len(vals)
        sd = math.sqrt(sum((v - m) ** 2 for v in vals) / (len(vals) - 1))
        check(cell["n"] == len(vals) == 3 and abs(cell["mean"] - m) <= 1e-12 * abs(m)
              and abs(cell["stderr"] - sd / math.sqrt(3)) <= 1e-9 * sd
              and cell["stderr_from"] == "replicas",
              "the table's kappa is the replicas' mean ± std/sqrt(3): %s vs %s"
              % (cell, vals))
    d.stop()


if __name__ == "__main__":
    CLIENT = sys.argv[2]
    run_tests([test_dw_sweep_api_and_client, test_cancel, test_failing_point,
               test_errors_store_nothing, test_other_users_and_scenes,
               test_replicas_are_ensemble_jobs], sys.argv[1])
