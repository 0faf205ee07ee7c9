#!/usr/bin/env python3
# End-to-end: jobs served from a run of the same dimensionless system
# (issue 15; include/hertzchain/canonical.h), through the real daemon.
#
# - steel N = 38 runs; diamond N = 38 with every time in diamond's own unit
#   (x (rho D_diamond / rho D_steel)^(2/5)) is derived from it: "derived":
#   true, "derived_from" the steel job, "scales.time" the ratio of the
#   contact times; its series is the steel series with t_us x time factor
#   and kinetic_j x energy factor, its results' tau_star_us and dwell_us x
#   the time factor, kt_j x the energy factor, its curves alike;
# - another user's job of that system (quartz) is derived too but never
#   names the source ("derived": true, no "derived_from");
# - "cache": false runs directly; deleting the source leaves the derived
#   job's rows, curves and results in place;
# - a job of another system (steel N = 39) is not derived.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
import sys

from e2e_util import Daemon, check, run_tests

T_END = 20000.0


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def spec_for(material, ratio, n=38, **extra):
    s = {"name": "%s N=%d" % (material, n),
         "chain": {"n": n, "radius_mm": 6.0, "material": material},
         "t_end_us": T_END * ratio, "tolerance": 1e-6,
         "record": {"every_us": 10.0 * ratio, "ke_density_every_us": 100.0 * ratio},
         "analysis_options": {"ke_interval_us": 100.0 * ratio,
                              "sample_every_us": 1.0 * ratio}}
    s.update(extra)
    return s


def add_user(d, name):
    return d.api("POST", "/v1/users", {"name": name}, expect=201)["token"]


def contact_time_ratio(d, a, b):
    mats = {m["name"]: m for m in d.api("GET", "/v1/materials")["materials"]}
    return (mats[b]["rho_d_us2_mm2"] / mats[a]["rho_d_us2_mm2"]) ** 0.4


def series(d, job_id, token):
    doc = d.api("GET", "/v1/jobs/%d/series?max_points=0" % job_id, token=token)
    cols = doc["columns"]
    return {c: doc["data"][i] for i, c in enumerate(cols)} if isinstance(
        doc["data"][0], list) and len(doc["data"]) == len(cols) else doc


def test_derived_jobs(exe, tmp):
    d = Daemon(exe, tmp, workers=2).start()
    alice, bob = add_user(d, "alice"), add_user(d, "bob")
    r = contact_time_ratio(d, "stainless_steel", "diamond")
    steel = d.api("POST", "/v1/jobs", spec_for("stainless_steel", 1.0),
                  token=alice, expect=201)
    steel = d.wait_state(steel["id"], ("succeeded",), token=alice, timeout=120)
    check(steel["derived"] is False and "derived_from" not in steel, steel)

    dia = d.api("POST", "/v1/jobs", spec_for("diamond", r), token=alice,
                expect=201)
    dia = d.wait_state(dia["id"], ("succeeded", "failed"), token=alice,
                       timeout=120)
    check(dia["state"] == "succeeded" and dia["derived"] is True
          and dia.get("derived_from") == steel["id"], dia)
    f = dia["scales"]
    check(rel(f["time"], r) < 1e-12, "time factor %s against %s" % (f, r))
    check(rel(f["energy"], f["mass"] * f["velocity"] ** 2) < 1e-14, f)

    # Streams: the source's rows times the factors, row for row.
    ss = series(d, steel["id"], alice)
    sd = series(d, dia["id"], alice)
    check(len(ss["t_us"]) == len(sd["t_us"]) > 1000,
          "rows: %d / %d" % (len(ss["t_us"]), len(sd["t_us"])))
    for i in range(len(ss["t_us"])):
        check(rel(sd["t_us"][i], ss["t_us"][i] * f["time"]) < 1e-15
              or ss["t_us"][i] == 0, "t_us row %d" % i)
        check(rel(sd["kinetic_j"][i], ss["kinetic_j"][i] * f["energy"]) < 1e-15,
              "kinetic_j row %d" % i)
        check(rel(sd["vmax_mm_us"][i], ss["vmax_mm_us"][i] * f["velocity"])
              < 1e-15, "vmax row %d" % i)
        check(sd["contacts_grain_grain"][i] == ss["contacts_grain_grain"][i],
              "contacts row %d" % i)
    ke_s = d.api("GET", "/v1/jobs/%d/ke_density?max_points=0" % steel["id"],
                 token=alice)
    ke_d = d.api("GET", "/v1/jobs/%d/ke_density?max_points=0" % dia["id"],
                 token=alice)
    check(ke_s["data"][1:] == ke_d["data"][1:], "KE fractions are pure numbers")

    # Results and curves.
    rs = d.api("GET", "/v1/jobs/%d/results" % steel["id"], token=alice)
    rd = d.api("GET", "/v1/jobs/%d/results" % dia["id"], token=alice)
    check(rd["name"] == "diamond N=38" and "derived" in rd, rd.get("name"))
    check(rel(rd["dt_us"], rs["dt_us"] * f["time"]) < 1e-15, "dt_us")
    check(rd["steps"] == rs["steps"], "steps")
    check(rel(rd["wall_rebound"]["dwell_us"],
              rs["wall_rebound"]["dwell_us"] * f["time"]) < 1e-15, "dwell")
    check(rel(rd["maxwell_boltzmann"]["kt_j"],
              rs["maxwell_boltzmann"]["kt_j"] * f["energy"]) < 1e-15, "kT")
    check(rd["ke_fluctuation"]["kappa_final"]
          == rs["ke_fluctuation"]["kappa_final"], "kappa is a pure number")
    cs = d.api("GET", "/v1/jobs/%d/curves/ke_fluctuation" % steel["id"],
               token=alice)
    cd = d.api("GET", "/v1/jobs/%d/curves/ke_fluctuation" % dia["id"],
               token=alice)
    check(cs["columns"][0] == "t_us" and
          all(rel(a * f["time"], b) < 1e-15 or a == 0
              for a, b in zip(cs["data"][0], cd["data"][0])), "curve times")

    # Another user: derived, the source not named.
    rq = contact_time_ratio(d, "stainless_steel", "quartz")
    b = d.api("POST", "/v1/jobs", spec_for("quartz", rq), token=bob, expect=201)
    b = d.wait_state(b["id"], ("succeeded",), token=bob, timeout=120)
    for doc in (b, d.api("GET", "/v1/jobs", token=bob)["jobs"][0]):
        check(doc["derived"] is True and "derived_from" not in doc, doc)
        check("alice" not in str(doc), doc)

    # "cache": false runs it.
    c = d.api("POST", "/v1/jobs", dict(spec_for("diamond", r), cache=False),
              token=alice, expect=201)
    c = d.wait_state(c["id"], ("succeeded",), token=alice, timeout=120)
    check(c["derived"] is False and c["cached"] is False, c)
    # ... and agrees with the derived job: the same steps, dt to 1e-12.
    rc = d.api("GET", "/v1/jobs/%d/results" % c["id"], token=alice)
    check(rc["steps"] == rd["steps"] and rel(rc["dt_us"], rd["dt_us"]) < 1e-12,
          "direct %s / derived %s" % (rc["dt_us"], rd["dt_us"]))

    # Another system is not derived.
    o = d.api("POST", "/v1/jobs", spec_for("diamond", r, n=39), token=alice,
              expect=201)
    o = d.wait_state(o["id"], ("succeeded",), token=alice, timeout=120)
    check(o["derived"] is False, o)

    # Deleting the source keeps the derived job whole.
    d.api("DELETE", "/v1/jobs/%d" % steel["id"], token=alice)
    sd2 = series(d, dia["id"], alice)
    check(sd2["kinetic_j"] == sd["kinetic_j"], "rows after the source went")
    rd2 = d.api("GET", "/v1/jobs/%d/results" % dia["id"], token=alice)
    check(rd2 == rd, "results after the source went")
    j = d.api("GET", "/v1/jobs/%d" % dia["id"], token=alice)
    check(j["derived"] is True and "derived_from" not in j,
          "a deleted source is not named: %s" % j)
    d.stop()


if __name__ == "__main__":
    run_tests([test_derived_jobs], sys.argv[1])
