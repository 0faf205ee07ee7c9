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
# - a job of another system (steel N = 39) is not derived;
# - ensembles (test_derived_ensembles): a steel ensemble of K = 3 nudged
#   replicas runs; the diamond ensemble of the same K and eps in diamond's
#   units is derived from it replica by replica: every replica's results
#   are the source replica's x the factors, the aggregates of pure numbers
#   are the source's, bit for bit, those of times x the time factor, and
#   replica 0's series the source's x the factors.  Against a direct run
#   of the same ensemble ("cache": false) and one at dt/4, over the
#   pre-chaos window (3000 us in steel's units): K(t) of replica 0 and
#   every scale-free aggregate differ from the direct run's by at most 2x
#   the direct run's own discretisation error.  Deleting the source keeps
#   the derived ensemble whole; a derived ensemble is no source itself;
# - an ensemble parked behind its running source, cancelled, stays
#   cancelled; one parked when the daemon is killed (kill -9) is derived
#   after the restart, once its resumed source has finished.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
import sys
import time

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


def ens(spec, k=3, eps=1e-6):
    s = dict(spec)
    s["ensemble"] = {"replicas": k, "perturbation": eps}
    return s


def pure_numbers(doc, path=""):
    """{path: value} of every aggregate (mean, values) of the ensemble
    section whose key is a pure number (no unit suffix), to compare."""
    out = {}
    units = ("_us", "_hz", "_mm", "_j", "_j2", "_kn", "_mm_us", "_mm1_5",
             "_mm2_us2", "_mm4_us4", "_sqrt_j", "_per_sqrt_j", "_mg_mm_us")
    for key, v in doc.items():
        p = path + "/" + key
        if isinstance(v, dict) and "mean" in v and "values" in v:
            if not key.endswith(units) and key not in (
                    "slope", "intercept", "power", "peak_force", "d_w",
                    "overlap_32", "overlap_32_direct",
                    "wall_seconds", "analysis_seconds", "ns_per_grain_step") \
                    and not key.startswith(("slope", "mean_force", "force_",
                                            "impulse_")):
                out[p] = v
        elif isinstance(v, dict):
            out.update(pure_numbers(v, p))
    return out


def test_derived_ensembles(exe, tmp):
    d = Daemon(exe, tmp, workers=2).start()
    r = contact_time_ratio(d, "stainless_steel", "diamond")
    t_pre = 3000.0

    def short(material, ratio, **extra):
        s = spec_for(material, ratio, **extra)
        s["t_end_us"] = t_pre * ratio
        s["record"] = {"every_us": 1.0 * ratio,
                       "ke_density_every_us": 100.0 * ratio}
        return s

    a = d.api("POST", "/v1/jobs", ens(short("stainless_steel", 1.0)),
              expect=201)
    a = d.wait_state(a["id"], ("succeeded", "failed"), timeout=120)
    check(a["state"] == "succeeded" and a["derived"] is False, a)
    b = d.api("POST", "/v1/jobs", ens(short("diamond", r)), expect=201)
    b = d.wait_state(b["id"], ("succeeded", "failed"), timeout=120)
    check(b["state"] == "succeeded" and b["derived"] is True
          and b.get("derived_from") == a["id"], b)
    f = b["scales"]
    check(rel(f["time"], r) < 1e-12, "time factor %s against %s" % (f, r))

    # Every replica: the source replica's results x the factors.
    ra = d.api("GET", "/v1/jobs/%d/replicas" % a["id"])["replicas"]
    rb = d.api("GET", "/v1/jobs/%d/replicas" % b["id"])["replicas"]
    check(len(ra) == len(rb) == 3 and
          all(x["state"] == "succeeded" for x in ra + rb), (ra, rb))
    for x, y in zip(ra, rb):
        xr, yr = x["results"], y["results"]
        check(x["replica"] == y["replica"] and xr["steps"] == yr["steps"],
              "replica %d steps" % x["replica"])
        check(rel(yr["dt_us"], xr["dt_us"] * f["time"]) < 1e-15, "dt_us")
        check(rel(yr["energy"]["initial_j"], xr["energy"]["initial_j"] * f["energy"])
              < 1e-15, "initial energy of replica %d" % x["replica"])
        check(yr["ke_fluctuation"]["kappa_final"]
              == xr["ke_fluctuation"]["kappa_final"], "kappa, a pure number")
    # The replicas are different trajectories (the nudge acts).
    check(len({x["results"]["ke_fluctuation"]["kappa_final"] for x in ra}) == 3,
          "the nudged replicas differ")

    # Aggregates: pure numbers the source's, bit for bit.
    ea = d.api("GET", "/v1/jobs/%d/results" % a["id"])["ensemble"]
    eb = d.api("GET", "/v1/jobs/%d/results" % b["id"])["ensemble"]
    check(eb["replicas"] == 3 and eb["perturbation"] == 1e-6, eb)
    pa, pb = pure_numbers(ea["analyses"]), pure_numbers(eb["analyses"])
    check(len(pa) >= 5 and sorted(pa) == sorted(pb), (sorted(pa), sorted(pb)))
    for k in pa:
        check(pa[k]["values"] == pb[k]["values"] and pa[k]["mean"] == pb[k]["mean"],
              "aggregate %s: %s / %s" % (k, pa[k], pb[k]))
    ka = ea["analyses"]["ke_fluctuation"]["kappa_final"]
    check(ka["n"] == 3 and ka["stderr"] > 0, ka)

    # Replica 0's series: the source's x the factors.
    sa, sb = series(d, a["id"], None), series(d, b["id"], None)
    check(len(sa["t_us"]) == len(sb["t_us"]) >= 3000, len(sb["t_us"]))
    check(all(rel(y, x * f["energy"]) < 1e-15
              for x, y in zip(sa["kinetic_j"], sb["kinetic_j"])), "kinetic_j")

    # Against a direct run of the same ensemble and one at dt/4.
    c = d.api("POST", "/v1/jobs", dict(ens(short("diamond", r)), cache=False),
              expect=201)
    c = d.wait_state(c["id"], ("succeeded", "failed"), timeout=120)
    rc = d.api("GET", "/v1/jobs/%d/results" % c["id"])
    fine = dict(ens(short("diamond", r)), cache=False, dt_us=rc["dt_us"] / 4)
    fine.pop("tolerance")
    e = d.api("POST", "/v1/jobs", fine, expect=201)
    e = d.wait_state(e["id"], ("succeeded", "failed"), timeout=300)
    check(c["state"] == e["state"] == "succeeded" and c["derived"] is False
          and e["derived"] is False, (c, e))
    sc, se = series(d, c["id"], None), series(d, e["id"], None)
    e0 = rc["energy"]["initial_j"]
    n = min(len(sb["t_us"]), len(sc["t_us"]), len(se["t_us"]))
    dev = max(abs(sb["kinetic_j"][i] - sc["kinetic_j"][i]) for i in range(n)) / e0
    disc = max(abs(sc["kinetic_j"][i] - se["kinetic_j"][i]) for i in range(n)) / e0
    print("# ensemble replica 0: max |K_derived - K_direct|/E0 = %.3g, direct's "
          "discretisation max |K(dt) - K(dt/4)|/E0 = %.3g over %d samples"
          % (dev, disc, n))
    check(disc > 0 and dev <= 2 * disc, "K(t): %g against 2 x %g" % (dev, disc))
    pc = pure_numbers(d.api("GET", "/v1/jobs/%d/results" % c["id"])
                      ["ensemble"]["analyses"])
    pe = pure_numbers(d.api("GET", "/v1/jobs/%d/results" % e["id"])
                      ["ensemble"]["analyses"])
    worst = 0.0
    for k in pb:
        for x, y, z in zip(pb[k]["values"], pc[k]["values"], pe[k]["values"]):
            if x is None or y is None or z is None:
                check(x is None and y is None, "%s: %s / %s" % (k, x, y))
                continue
            dxy, dyz = abs(x - y), abs(y - z)
            check(dxy <= 2 * dyz + 1e-12 * abs(y),
                  "%s: derived %r, direct %r, dt/4 %r" % (k, x, y, z))
            worst = max(worst, dxy / max(abs(y), 1e-300))
    print("# %d scale-free aggregates x 3 replicas: derived within 2x the "
          "direct run's dt error of it (largest relative difference %.3g)"
          % (len(pb), worst))

    # A derived ensemble is no source: the next is derived from a.
    q = d.api("POST", "/v1/jobs", ens(short("quartz", contact_time_ratio(
        d, "stainless_steel", "quartz"))), expect=201)
    q = d.wait_state(q["id"], ("succeeded",), timeout=120)
    check(q["derived_from"] == a["id"], q)
    # Other K, other eps: other systems, run.
    for other in (ens(short("diamond", r), k=2), ens(short("diamond", r),
                                                     eps=2e-6)):
        o = d.api("POST", "/v1/jobs", other, expect=201)
        o = d.wait_state(o["id"], ("succeeded",), timeout=120)
        check(o["derived"] is False, o)

    # Deleting the source keeps the derived ensemble whole.
    before = d.api("GET", "/v1/jobs/%d/results" % b["id"])
    d.api("DELETE", "/v1/jobs/%d" % a["id"])
    check(d.api("GET", "/v1/jobs/%d/results" % b["id"]) == before,
          "results after the source went")
    check(d.api("GET", "/v1/jobs/%d/replicas" % b["id"])["replicas"] == rb,
          "replicas after the source went")
    check(series(d, b["id"], None)["kinetic_j"] == sb["kinetic_j"], "rows")

    # Parked behind a running source: cancelled stays cancelled; across a
    # kill -9, derived after the restart.
    long_a = dict(ens(spec_for("stainless_steel", 1.0), k=4), t_end_us=400000.0)
    long_b = dict(ens(spec_for("diamond", r), k=4), t_end_us=400000.0 * r)
    long_b["record"] = {"every_us": 10.0 * r, "ke_density_every_us": 100.0 * r}
    la = d.api("POST", "/v1/jobs", long_a, expect=201)
    d.wait_state(la["id"], ("running",), timeout=60)
    lb = d.api("POST", "/v1/jobs", long_b, expect=201)
    lc = d.api("POST", "/v1/jobs", dict(long_b, name="to cancel"), expect=201)
    time.sleep(0.5)
    check(d.api("GET", "/v1/jobs/%d" % lb["id"])["state"] == "queued",
          "parked behind its source")
    d.api("POST", "/v1/jobs/%d/cancel" % lc["id"])
    d.wait_state(lc["id"], ("cancelled",), timeout=30)
    d.kill9()
    d.start()
    la = d.wait_state(la["id"], ("succeeded", "failed"), timeout=600)
    lb = d.wait_state(lb["id"], ("succeeded", "failed"), timeout=120)
    check(la["state"] == "succeeded" and lb["state"] == "succeeded"
          and lb["derived"] is True and lb["derived_from"] == la["id"], lb)
    check(d.api("GET", "/v1/jobs/%d" % lc["id"])["state"] == "cancelled", lc)
    xa = d.api("GET", "/v1/jobs/%d/replicas" % la["id"])["replicas"]
    xb = d.api("GET", "/v1/jobs/%d/replicas" % lb["id"])["replicas"]
    for x, y in zip(xa, xb):
        check(rel(y["results"]["energy"]["initial_j"],
                  x["results"]["energy"]["initial_j"] * lb["scales"]["energy"])
              < 1e-15 and y["results"]["ke_fluctuation"]["kappa_final"]
              == x["results"]["ke_fluctuation"]["kappa_final"],
              "replica %d after the restart" % x["replica"])
    d.stop()


if __name__ == "__main__":
    run_tests([test_derived_jobs, test_derived_ensembles], sys.argv[1])
