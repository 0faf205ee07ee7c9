#!/usr/bin/env python3
# `hertzchaind run` end to end: a small valid spec writes its streams and a
# results.json with the contract's keys (exit 0); invalid specs exit 2 with
# a message naming the field and write nothing; a run that blows up exits 1
# and leaves no results.json (not even a stale one); I/O errors exit 3 (the
# codes of the client, common/exit_codes.h).
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# usage: test_cli_run.py PATH/TO/hertzchaind   (prints TAP)
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

HERTZCHAIND = sys.argv[1]
results = []


def check(ok, what):
    results.append((bool(ok), what))
    return ok


def run(args, stdin=None):
    p = subprocess.run([HERTZCHAIND] + args, input=stdin, capture_output=True,
                       text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


# The series columns of the issue, in order: the contract of series.csv.
SERIES_COLUMNS = ["t_us", "kinetic_j", "potential_j", "total_j", "vmax_mm_us",
                  "vmax_grain", "contacts_grain_grain", "contacts_grain_wall",
                  "force_left", "force_right", "impulse_left", "impulse_right"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def test_valid(tmp):
    n, t_end, every = 10, 2000.0, 1.0
    spec = {"name": "cli small", "chain": {"n": n}, "t_end_us": t_end,
            "record": {"every_us": every, "ke_density_every_us": 10.0,
                       "grain_velocities": [5, 10]}}
    path = os.path.join(tmp, "small.json")
    with open(path, "w") as f:
        json.dump(spec, f)
    out = os.path.join(tmp, "out", "nested")  # parents are created
    rc, so, se = run(["run", path, "--out", out])
    if not check(rc == 0, "valid spec exits 0 (stderr: %s)" % se.strip()[-300:]):
        return
    for name in ("results.json", "series.csv", "ke_density.csv",
                 "grain_velocities.csv", "spec.json"):
        check(os.path.isfile(os.path.join(out, name)), "%s written" % name)
    check("hertzchaind:" in se and "100.0%" in se,
          "progress on stderr ends at 100%")
    check(len(se.splitlines()) <= 10, "progress is a few lines, got %d"
          % len(se.splitlines()))

    header, rows = read_csv(os.path.join(out, "series.csv"))
    check(header == SERIES_COLUMNS, "series.csv header is %s" % header)
    check(len(rows) == int(t_end / every) + 1,
          "one series row per µs from 0 to t_end: %d" % len(rows))
    check(rows[0][0] == 0.0 and abs(rows[-1][0] - t_end) < 1e-6 * t_end,
          "series spans 0 … t_end")
    # Physics: E0 = ½ m v0² of the kicked steel grain (R = 6 mm,
    # ρ = 7.82 mg/mm³, v0 = 9.899e-5 mm/µs) and it is conserved.
    m = 4.0 / 3.0 * math.pi * 6.0 ** 3 * 7.82
    e0 = 0.5 * m * 9.899e-5 ** 2
    check(abs(rows[0][3] - e0) < 1e-12 * e0, "total_j(0) = ½ m v0²")
    drift = max(abs(r[3] - e0) / e0 for r in rows)
    with open(os.path.join(out, "results.json")) as f:
        res = json.load(f)
    check(drift <= 1e-8 * 1.0001 + 1e-15,
          "energy error of the series %.3g is within the default tolerance"
          % drift)
    check(abs(drift - res["energy"]["max_rel_error"]) <=
          0.01 * res["energy"]["max_rel_error"] + 1e-16
          or drift <= res["energy"]["max_rel_error"],
          "results.json max_rel_error covers the series' error")
    check(all(r[2] >= 0 and r[1] >= 0 for r in rows), "energies are >= 0")
    check(all(abs(r[1] + r[2] - r[3]) <= 1e-12 * e0 for r in rows),
          "total_j = kinetic_j + potential_j")

    kh, kr = read_csv(os.path.join(out, "ke_density.csv"))
    check(kh == ["t_us"] + ["g%d_ke_fraction" % i for i in range(1, n + 1)],
          "ke_density.csv header t_us,g1_ke_fraction..g%d_ke_fraction" % n)
    check(kr[0][1] == 1.0 and all(x == 0.0 for x in kr[0][2:]),
          "ke_density at t=0: all the energy on grain 1")
    check(all(-1e-12 <= sum(r[1:]) <= 1 + 1e-9 for r in kr),
          "kinetic-energy fractions sum to at most 1")
    gh, gr = read_csv(os.path.join(out, "grain_velocities.csv"))
    check(gh == ["t_us", "v5_mm_us", "v10_mm_us"],
          "grain_velocities.csv header %s" % gh)
    check(max(abs(r[1]) for r in gr) <= 9.899e-5 * (1 + 1e-6),
          "listed grains never outrun the kick")

    for key in ("engine", "name", "n", "dt_us", "steps", "t_end_us", "energy",
                "wall_seconds", "ns_per_grain_step", "tolerance",
                "t_contact_min_us", "stiffest_contact", "intervals_us"):
        check(key in res, "results.json has %s" % key)
    for key in ("initial_j", "max_rel_error", "final_rel_error"):
        check(key in res.get("energy", {}), "results.json has energy.%s" % key)
    check(res["name"] == "cli small" and res["n"] == n, "name and n")
    check(abs(res["energy"]["initial_j"] - e0) < 1e-12 * e0,
          "energy.initial_j = ½ m v0²")
    check(abs(res["steps"] * res["dt_us"] - t_end) < 1e-9 * t_end,
          "steps × dt_us = t_end_us")
    check(res["tolerance"] == 1e-8, "default tolerance 1e-8 reported")
    check(res["intervals_us"]["series"] == 1.0, "series interval 1 µs")

    with open(os.path.join(out, "spec.json")) as f:
        canon = json.load(f)
    check(canon["chain"]["material"] == "stainless_steel"
          and canon["walls"]["left"] == {"material": "stainless_steel"}
          and canon["kicks"] == [{"grain": 1, "velocity_mm_us": 9.899e-5}],
          "spec.json has the defaults filled in")
    leftovers = [f for f in os.listdir(out) if ".tmp" in f]
    check(not leftovers, "no temporary files left: %s" % leftovers)

    # The same spec from stdin, quiet: no progress at all.
    out2 = os.path.join(tmp, "stdin")
    rc, so, se = run(["run", "-", "--out", out2, "--quiet"],
                     stdin=json.dumps(spec))
    check(rc == 0 and se == "" and so == "", "stdin spec with --quiet: "
          "exit 0 and silent (rc %d, stderr %r)" % (rc, se[:200]))
    with open(os.path.join(out2, "series.csv")) as a, \
            open(os.path.join(out, "series.csv")) as b:
        check(a.read() == b.read(), "a run is deterministic: same series")


INVALID = [
    ('{"chain": {"n": 38, "colour": "red"}, "t_end_us": 10}',
     "/chain/colour", "unknown field"),
    ('{"chain": {"n": 38}, "t_end_us": "10"}',
     "/t_end_us", "expected a number, got string"),
    ('{"chain": {"n": 38, "segments": [{"first": 19, "last": 45}]},'
     ' "t_end_us": 10}',
     "/chain/segments/0/last", "45 is beyond n = 38"),
    ('{"chain": {"n": 0}, "t_end_us": 10}', "/chain/n", None),
    ('{"chain": {"n": 100001}, "t_end_us": 10}', "/chain/n", None),
    ('{"chain": {"n": 38}, "t_end_us": 10, "kicks": [{"grain": 0,'
     ' "velocity_mm_us": 1e-4}]}', "/kicks/0/grain", None),
    ('{"chain": {"n": 38}, "t_end_us": 10, "kicks": [{"grain": 39,'
     ' "velocity_mm_us": 1e-4}]}', "/kicks/0/grain", None),
    ('{"chain": {"n": 38}, "t_end_us": 10, "kicks": [{"grain": 2,'
     ' "velocity_mm_us": 1e-4}, {"grain": 2, "velocity_mm_us": 1e-4}]}',
     "/kicks/1/grain", "already kicked"),
    ('{"chain": {"n": 38}, "t_end_us": 10, "dt_us": 0.01, "tolerance": 1e-8}',
     "/tolerance", "not both"),
    ('{"chain": {"n": 38, "material": "steel"}, "t_end_us": 10}',
     "/chain/material", "stainless_steel"),
    ('{"chain": {"n": 38, "material": {"youngs_modulus_gpa": 1,'
     ' "poisson_ratio": 0.7, "density_mg_mm3": 1}}, "t_end_us": 10}',
     "/chain/material/poisson_ratio", None),
    ('{"chain": {"n": 38}, "t_end_us": 10, "walls": {"left":'
     ' {"material": "rubber_hard", "d_prefactor": 19}}}',
     "/walls/left", "exactly one"),
    ('{"chain": {"n": 38}, "t_end_us": 10, "analyses": ["fourier"]}',
     "/analyses/0", "unknown analysis"),
    ('{"chain": {"n": 38}}', "/t_end_us", "is required"),
    ('[1, 2, 3]', "(root)", "expected an object"),
    ('{"chain": {"n": 38}, "t_end_us": ', "(root)", "not valid JSON"),
]


def test_invalid(tmp):
    for i, (text, field, what) in enumerate(INVALID):
        out = os.path.join(tmp, "invalid%d" % i)
        rc, so, se = run(["run", "-", "--out", out], stdin=text)
        check(rc == 2, "invalid spec %d (%s) exits 2, got %d" % (i, field, rc))
        check(("hertzchaind: invalid spec: %s: " % field) in se,
              "stderr names %s: %r" % (field, se.strip()))
        if what:
            check(what in se, "stderr says %r: %r" % (what, se.strip()))
        check(not os.path.exists(out),
              "invalid spec %d creates nothing in --out" % i)


def test_failed_run(tmp):
    # dt = 10 µs against a 55 µs contact time: the energy guard stops it.
    out = os.path.join(tmp, "blowup")
    os.makedirs(out)
    with open(os.path.join(out, "results.json"), "w") as f:
        f.write('{"stale": true}')
    with open(os.path.join(out, "ke_density.csv"), "w") as f:
        f.write("t_us,g1\n0,1\n")
    os.makedirs(os.path.join(out, "curves"))
    with open(os.path.join(out, "curves", "old.csv"), "w") as f:
        f.write("t_us\n0\n")
    with open(os.path.join(out, "notes.txt"), "w") as f:
        f.write("mine")
    rc, so, se = run(["run", "-", "--out", out, "--quiet"],
                     stdin='{"chain": {"n": 10}, "t_end_us": 2000,'
                           ' "dt_us": 10, "record": {"ke_density_every_us": 0}}')
    check(rc == 1, "an unstable run exits 1 (as a failed job in the client), "
          "got %d" % rc)
    check("run failed:" in se and "dt_us" in se,
          "the failure message suggests a dt: %r" % se.strip())
    check(not os.path.exists(os.path.join(out, "results.json")),
          "a failed run leaves no results.json, not even a stale one")
    check(not os.path.exists(os.path.join(out, "ke_density.csv")) and
          not os.path.exists(os.path.join(out, "curves", "old.csv")),
          "streams and curves of an earlier run are removed")
    check(os.path.exists(os.path.join(out, "notes.txt")),
          "files run does not write are left alone")


def test_usage(tmp):
    spec = os.path.join(tmp, "u.json")
    with open(spec, "w") as f:
        f.write('{"chain": {"n": 2}, "t_end_us": 1}')
    for args, what in ((["run", spec], "--out"),
                       (["run", "--out", tmp], "no spec"),
                       (["run", spec, "--out", tmp, "--fast"], "--fast"),
                       (["run", os.path.join(tmp, "missing.json"), "--out",
                         tmp], "missing.json"),
                       (["frobnicate"], "frobnicate")):
        rc, so, se = run(args)
        check(rc == 2 and what in se, "%s: exit 2 naming %s (rc %d, %r)"
              % (" ".join(args[:2]), what, rc, se.strip()[:200]))
    rc, so, se = run(["version"])
    check(rc == 0 and "hertzchain-engine" in so, "version prints the engine")
    rc, so, se = run(["help"])
    check(rc == 0 and "run" in so, "help lists run")
    # --out under a regular file cannot be created: an I/O error, exit 3.
    rc, so, se = run(["run", spec, "--out", os.path.join(spec, "sub")])
    check(rc == 3 and "cannot write" in se,
          "unwritable --out exits 3 (rc %d, %r)" % (rc, se.strip()))


ANALYSES = ["erfc_fit", "ke_fluctuation", "energy_partition",
            "maxwell_boltzmann", "contacts", "wall_impulse", "wall_rebound",
            "dct", "ergodicity"]


def test_analyses(tmp):
    # The listed analyses, and only those, become sections of results.json;
    # their curves go to curves/<name>.csv with a header row.
    base = {"chain": {"n": 8}, "t_end_us": 3000, "dt_us": 0.01}
    out = os.path.join(tmp, "an")
    rc, so, se = run(["run", "-", "--out", out, "--quiet"],
                     stdin=json.dumps(dict(base, analyses=["ke_fluctuation",
                                                           "contacts"])))
    if not check(rc == 0, "run with analyses exits 0 (%r)" % se.strip()):
        return
    with open(os.path.join(out, "results.json")) as f:
        res = json.load(f)
    check("ke_fluctuation" in res and "contacts" in res,
          "the listed analyses are sections of results.json")
    check(not any(a in res for a in ANALYSES
                  if a not in ("ke_fluctuation", "contacts")),
          "analyses not listed are not computed")
    curves = os.path.join(out, "curves")
    files = sorted(os.listdir(curves)) if os.path.isdir(curves) else []
    check(any(f.startswith("ke_fluctuation") for f in files),
          "the ke_fluctuation curve is written: %s" % files)
    for name in files:
        with open(os.path.join(curves, name), newline="") as f:
            rows = list(csv.reader(f))
        check(rows and all(c for c in rows[0]) and
              all(len(r) == len(rows[0]) for r in rows[1:]),
              "curves/%s has a header and rectangular rows" % name)

    out = os.path.join(tmp, "an-none")
    rc, so, se = run(["run", "-", "--out", out, "--quiet"],
                     stdin=json.dumps(dict(base, analyses=[])))
    with open(os.path.join(out, "results.json")) as f:
        res = json.load(f)
    check(rc == 0 and not any(a in res for a in ANALYSES)
          and not os.path.exists(os.path.join(out, "curves")),
          "an empty analyses list computes none")


def test_tty_progress(tmp):
    # On a terminal the progress is one line rewritten in place.
    import pty
    master, slave = pty.openpty()
    spec = os.path.join(tmp, "tty.json")
    with open(spec, "w") as f:
        json.dump({"chain": {"n": 10}, "t_end_us": 3000}, f)
    p = subprocess.Popen([HERTZCHAIND, "run", spec, "--out",
                          os.path.join(tmp, "tty")],
                         stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO once the child has closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    rc = p.wait(timeout=120)
    os.close(master)
    text = b"".join(chunks).decode("utf-8", "replace")
    # (The terminal turns "\n" into "\r\n", so look for "\r" + the line.)
    check(rc == 0 and "\rhertzchaind:" in text and "\033[K" in text
          and "100.0%" in text,
          "tty progress is rewritten in place and reaches 100%%: %r"
          % text[-200:])
    check(text.count("\n") <= 1, "tty progress is a single line (%d newlines)"
          % text.count("\n"))


def test_results_path_has_one_slash(tmp):
    # issue 16: `--out DIR/` said "results in DIR//results.json".
    spec = {"chain": {"n": 2}, "t_end_us": 50.0, "dt_us": 0.01}
    path = os.path.join(tmp, "slash.json")
    with open(path, "w") as f:
        json.dump(spec, f)
    for given, shown in ((os.path.join(tmp, "slash") + "/",
                          os.path.join(tmp, "slash", "results.json")),
                         (os.path.join(tmp, "slash2") + "///",
                          os.path.join(tmp, "slash2", "results.json"))):
        rc, so, se = run(["run", path, "--out", given])
        check(rc == 0 and so.rstrip().endswith("results in " + shown),
              "run --out %s names %s: %r" % (given, shown, so[-200:]))
        check(os.path.isfile(shown), "and writes it there")


def significant_digits(text):
    """Significant digits of a JSON number's mantissa ("1.50e-3" -> 2)."""
    mant = text.lower().split("e")[0].lstrip("-").replace(".", "")
    return len(mant.strip("0")) or 1


def test_shortest_reals(tmp):
    # issue 16: reals are the shortest text that reads back as the same
    # double.  Python's repr() is an independent shortest round-trip
    # formatter: every real token must parse to the double it names and
    # have no more significant digits than repr() needs for it.
    spec = {"name": "shortest", "chain": {"n": 3}, "t_end_us": 100.0,
            "tolerance": 1e-6,
            "record": {"every_us": 0.1}}
    path = os.path.join(tmp, "shortest.json")
    with open(path, "w") as f:
        json.dump(spec, f)
    out = os.path.join(tmp, "shortest")
    rc, so, se = run(["run", path, "--out", out])
    if not check(rc == 0, "shortest-reals run exits 0: %s" % se[-300:]):
        return
    for name in ("results.json", "spec.json"):
        with open(os.path.join(out, name)) as f:
            text = f.read()
        tokens = []
        json.loads(text, parse_float=lambda t: tokens.append(t) or float(t))
        check(tokens, "%s has reals" % name)
        longer = [t for t in tokens
                  if significant_digits(t) > significant_digits(repr(float(t)))]
        check(not longer, "%s: every real is the shortest round-trip text "
              "(longer: %s)" % (name, longer[:5]))
        check(all("." in t or "e" in t.lower() for t in tokens),
              "%s: reals stay reals (a '.' or an exponent)" % name)
    with open(os.path.join(out, "spec.json")) as f:
        stext = f.read()
    check('"tolerance": 1e-6' in stext and "9.9999999999999995e-7" not in stext,
          "spec.json says tolerance 1e-6: %r" % stext[:300])
    with open(os.path.join(out, "results.json")) as f:
        rtext = f.read()
    check('"tolerance": 1e-6' in rtext, "results.json says tolerance 1e-6")


def main():
    with tempfile.TemporaryDirectory(prefix="hc-cli-") as tmp:
        for t in (test_valid, test_invalid, test_failed_run, test_usage,
                      test_analyses, test_tty_progress,
                      test_results_path_has_one_slash, test_shortest_reals):
            try:
                t(tmp)
            except Exception as e:  # a crash is a failure, with its reason
                check(False, "%s raised %r" % (t.__name__, e))
    print("1..%d" % len(results))
    for i, (ok, what) in enumerate(results, 1):
        print("%s %d - %s" % ("ok" if ok else "not ok", i,
                              what.replace("\n", " ")))
    return 0 if all(ok for ok, _ in results) else 1


if __name__ == "__main__":
    sys.exit(main())
