#!/usr/bin/env python3
# Benchmark (issue 15 item 4): does a scene's setting reproduce its
# observables within their ensemble error?  Runs each scene as compiled in
# (the candidate: its current settings) and again with every run's
# tolerance set to --reference (default 1e-6, the scenes' earlier
# setting), both with the scene's replicas, on one daemon with 2 workers;
# then, per point and observable, compares the replica means:
#     z = (mean_candidate − mean_reference) / √(se_c² + se_r²),
#     se = std/√n over the replicas (the chaotic spread included),
# and prints the largest |z| of each observable, how many points have
# |z| > 2, the fits' exponents side by side, and the cost of both
# (wall time, the runs' integration seconds).  Exits 1 when a compared
# observable has |z| > 3 at some point or its fit exponent moves by more
# than 3 combined errors.
#
#   scene_settings_bench.py HERTZCHAIND [--reference TOL] [--candidate TOL]
#                           [--reference-db DB] [SCENE ...]
#
# --candidate: the scene with every tolerance set to TOL instead of as
# compiled in (to try a setting before making it the scene's).
#
# --reference-db: take the reference sweeps from an existing database
# (a copy is opened; sweeps matched by the scene's sweep name) instead of
# running them.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
import copy
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "daemon"))
from e2e_util import Daemon  # noqa: E402

SCENES = ["wall-softness", "homogeneous-materials", "chain-length-dw19",
          "chain-length-homogeneous", "reference-dw19", "toy-n39", "toy-n40"]
# The observables the figures use (sweep table columns).
OBS = ["tau_star_us", "sigma_us", "kappa_final", "ke_fraction", "kt_j",
       "ke_ratio", "contacts_grain_grain_mean", "contacts_grain_wall_mean",
       "impulse_slope_left_kn", "impulse_slope_right_kn", "dwell_us",
       "dct_peak_hz"]
DETERMINISTIC = {"dwell_us"}


def with_tolerance(body, tol):
    b = copy.deepcopy(body)
    specs = [b["base"]] if "base" in b else b.get("specs", [b])
    for s in specs:
        s.pop("dt_us", None)
        s["tolerance"] = tol
    return b


def run(d, body, timeout=7200):
    t0 = time.time()
    sw = d.api("POST", "/v1/sweeps", body, expect=201)
    while sw["state"] in ("queued", "running", "cancelling"):
        if time.time() - t0 > timeout:
            raise RuntimeError("sweep %s not done" % sw["id"])
        time.sleep(0.1)
        sw = d.api("GET", "/v1/sweeps/%d" % sw["id"])
    wall = time.time() - t0
    integ = 0.0
    for p in sw["points"]:
        for r in p["runs"]:
            if r["job_id"]:
                res = d.api("GET", "/v1/jobs/%d/results" % r["job_id"])
                if not d.api("GET", "/v1/jobs/%d" % r["job_id"]).get("derived"):
                    integ += res.get("wall_seconds", 0.0)
    return sw, wall, integ


def stat(point, name):
    c = point.get("results", {}).get(name)
    if not c or c.get("mean") is None or not c.get("n"):
        return None
    n = c["n"]
    se = c["std"] / math.sqrt(n) if c.get("std") is not None else c.get("stderr")
    return c["mean"], se, n


def compare(name, cand, ref):
    print("\n### %s\n" % name)
    worst = {}
    bad = False
    rows = []
    for pc, pr in zip(cand["points"], ref["points"]):
        for o in OBS:
            a, b = stat(pc, o), stat(pr, o)
            if not a or not b or a[1] is None or b[1] is None:
                continue
            den = math.hypot(a[1], b[1])
            if den == 0:
                z = 0.0 if a[0] == b[0] else math.inf
            else:
                z = (a[0] - b[0]) / den
            w = worst.setdefault(o, [0.0, 0, 0, 0.0])
            w[0] = max(w[0], abs(z))
            w[1] += abs(z) > 2
            w[2] += 1
            if b[0] != 0:
                w[3] = max(w[3], abs(a[0] - b[0]) / abs(b[0]))
            rows.append((pc["point"], o, a, b, z))
    print("| observable | points | largest \\|z\\| | points with \\|z\\| > 2 "
          "| largest relative difference |")
    print("|---|---|---|---|---|")
    for o in OBS:
        if o in worst:
            w = worst[o]
            print("| %s | %d | %.2f | %d | %.2g |" % (o, w[2], w[0], w[1], w[3]))
            # The rebound dwell is deterministic (its replicas agree to
            # ~1e-8): no ensemble error to compare with; it must agree to
            # 1e-3, finer than the analyses' 1 us sampling of a dwell of
            # 69 us (D_w = 0.0041) ... 3755 us (75) resolves.
            bad = bad or (w[3] > 1e-3 if o in DETERMINISTIC else w[0] > 3)
    fits_c = {f["name"]: f for f in cand.get("fits", []) if f.get("computed")}
    fits_r = {f["name"]: f for f in ref.get("fits", []) if f.get("computed")}
    for k in sorted(set(fits_c) & set(fits_r)):
        fc, fr = fits_c[k], fits_r[k]
        den = math.hypot(fc["exponent_stderr"], fr["exponent_stderr"])
        z = (fc["exponent"] - fr["exponent"]) / den if den > 0 else 0.0
        print("fit %s: exponent %.4f ± %.4f here, %.4f ± %.4f reference (z = %.2f)"
              % (k, fc["exponent"], fc["exponent_stderr"], fr["exponent"],
                 fr["exponent_stderr"], z))
        bad = bad or abs(z) > 3
    return bad


def main():
    args = sys.argv[1:]
    exe = args.pop(0)
    ref_tol, ref_db, cand_tol, names = 1e-6, None, None, []
    while args:
        a = args.pop(0)
        if a == "--candidate":
            cand_tol = float(args.pop(0))
        elif a == "--reference":
            ref_tol = float(args.pop(0))
        elif a == "--reference-db":
            ref_db = args.pop(0)
        else:
            names.append(a)
    names = names or SCENES
    tmp = tempfile.mkdtemp(prefix="hc-settings-bench-")
    d = Daemon(exe, tmp, workers=2).start()
    r = None
    if ref_db:
        rtmp = tempfile.mkdtemp(prefix="hc-settings-ref-")
        shutil.copy(ref_db, os.path.join(rtmp, "test.db"))
        # A token of our own for the copy (the database's admin's token
        # file is not ours to read).
        tok = subprocess.run([exe, "token", "new", "admin", "--db",
                              os.path.join(rtmp, "test.db")],
                             capture_output=True, text=True, check=True)
        r = Daemon(exe, rtmp, workers=1, extra=["--max-queued", "1"])
        os.makedirs(os.path.join(rtmp, "config", "hertzchain"), exist_ok=True)
        with open(os.path.join(rtmp, "config", "hertzchain", "token"), "w") as f:
            f.write(tok.stdout.split()[0])
        r.start()
    bad = False
    try:
        for name in names:
            body = d.api("GET", "/v1/scenes/%s" % name)["body"]
            kind = d.api("GET", "/v1/scenes/%s" % name)["kind"]
            req = {"scene": name}
            if cand_tol:
                req = with_tolerance(body if kind == "sweep" else
                                     {"name": name, "specs": [body]}, cand_tol)
            cand, wc, ic = run(d, req)
            if r:
                sweeps = r.api("GET", "/v1/sweeps?limit=200")["sweeps"]
                want = body.get("name") if kind == "sweep" else name
                match = [s for s in sweeps if s["name"] == want]
                if not match:
                    print("%s: no reference sweep named %r" % (name, want))
                    continue
                ref = r.api("GET", "/v1/sweeps/%d" % match[0]["id"])
                wr = ir = float("nan")
            else:
                rb = with_tolerance(body if kind == "sweep" else
                                    {"name": name, "specs": [body]}, ref_tol)
                if kind == "spec":
                    rb["replicas"] = cand["replicas"]
                ref, wr, ir = run(d, rb)
            print("\n%s: candidate %.1f s wall (%.1f s integrating), "
                  "reference (tolerance %g) %.1f s wall (%.1f s integrating)"
                  % (name, wc, ic, ref_tol, wr, ir))
            bad = compare(name, cand, ref) or bad
            sys.stdout.flush()
    finally:
        d.stop()
        if r:
            r.stop()
    shutil.rmtree(tmp, ignore_errors=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
