#!/usr/bin/env python3
"""Write schema/scenes/*.json: the paper's systems as named presets.

Run from anywhere: `python3 schema/scenes/make_scenes.py`.  The JSON files
are committed; this script says where every number in them comes from, so
that changing a choice (t_end, tolerance) is one edit here and a re-run.

Paper parameters (Methods): N = 38 grains of R = 6 mm, kick v0 =
9.899e-5 mm/us on grain 1, ten wall prefactors D_w, eighteen materials
(appendix table), toy models N = 39 / N = 40 with 3 / 4 hard-rubber grains
of half the radius in the middle, rubber_hard walls, kicks +-v0 at both ends.

Our choices (see schema/scenes/README.md for the measured check against a
ten times finer dt):
  * tolerance: each scene's cheapest that reproduces its observables within
    their ensemble error (TOL_* below; dt = 0.4*sqrt(tol)*t_c = 0.0217 us
    for steel at 1e-6, 0.0667 at 1e-5, 0.2 at 1e-4).
  * replicas 5 with replica_perturbation 1e-6 for the sweeps: tau* and
    sigma of one run scatter by ~10 % and ~30 % from trajectory to
    trajectory (chaos), so a figure's fitted values need an ensemble; a
    nudge of 1e-6 v0 on the middle grain decorrelates the replicas by tau*
    (1e-9 does only partly), and its energy change (1e-12 E) is nil.
  * t_end 300000 us for steel (tau* + 3 sigma < 1.2e5 us even for D_w = 75),
    scaled for a homogeneous chain by its contact time, which goes as
    (rho D)^(2/5) at fixed R and v0 (t_c = 2.943 delta_max / v with
    delta_max = (mu v^2 / 2a)^(2/5), mu ~ rho R^3, a ~ 1/D); the series
    interval grows with it (at most 10 us) so that every run keeps about the
    same number of samples.
  * what is STORED is what the figures need, not what the analyses see
    (they read every run at 1 us whatever is stored; README "Storage"):
    a sweep's runs store the series at ~2000 rows (the plots are 2000 px
    wide; vmax_mm_us is an envelope, so Fig. 3 keeps every spike) and the
    KE density at <= 1000 rows and <= 10^5 values (Figs. 1, 2, 9 as an
    image); single-spec scenes keep the budget's defaults (20 000 series
    rows, 4000 KE-density rows).
"""
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
V0 = 9.899e-5
N = 38
R = 6.0
TOL = 1e-6
# Each scene's cheapest tolerance that reproduces its observables within
# their ensemble error (issue 15 item 4; measured against tolerance 1e-6
# with tests/bench/scene_settings_bench.py, schema/scenes/README.md
# "Settings"): kappa(t -> inf) of the wall-softness points shifts at 1e-4
# (4 of 10 points beyond 2 combined errors, 4 %), not at 1e-5; the
# chain-length scenes' observables and kappa ~ N^b fits agree at 1e-4.
# The single runs (reference, toy models) cost < 1 s at 1e-6 and their DCT
# bands (N = 40: two bands of nearly equal power) are dt-sensitive: kept.
TOL_WALLS = 1e-5
TOL_CHAIN = 1e-4
TOL_HOMOGENEOUS = 1e-6
REPLICAS = 5
EPS = 1e-6
T_END_STEEL = 300000.0
DW_VALUES = [0.0041, 0.0071, 0.05, 0.5, 5, 10, 19, 30, 50, 75]

# The appendix table: name, Y (GPa), Poisson ratio, rho (mg/mm^3).
MATERIALS = [
    ("diamond", 1220, 0.2, 3.52),
    ("quartz", 720, 0.17, 2.2),
    ("boron_carbide", 449.65, 0.207, 2.52),
    ("magnesium_oxide", 249, 0.18, 3.58),
    ("pyrex", 67, 0.2, 2.23),
    ("stainless_steel", 193, 0.305, 7.82),
    ("red_oak_wood", 11, 0.35, 0.657),
    ("plutonium", 97, 0.21, 19.816),
    ("polyurethane_ii", 0.19, 0.5, 0.062),
    ("pvc", 4.1, 0.39, 1.45),
    ("polyurethane_iii", 0.1, 0.5, 0.062),
    ("polyurethane_i", 0.069, 0.5, 0.062),
    ("teflon", 1.46, 0.46, 2.17),
    ("parylene_teflon", 0.55, 0.46, 2.16),
    ("cork", 0.032, 0.25, 0.18),
    ("polyolefin_elastomer", 0.04, 0.4334, 0.87),
    ("rubber_hard", 0.03, 0.48, 1.2),
    ("silicone_rubber", 0.05, 0.49, 2.3),
]


def rho_d(y, s, rho):
    """rho * D of a grain-grain contact, Eq. (2): D = 3/4 * 2 (1 - s^2)/Y."""
    return rho * 1.5 * (1 - s * s) / y


def round_up(x, digits=2):
    """x rounded up to `digits` significant figures."""
    e = math.floor(math.log10(x)) - digits + 1
    return math.ceil(x / 10 ** e) * 10 ** e


STEEL_RHO_D = rho_d(193, 0.305, 7.82)


SWEEP_SERIES_ROWS = 2000
SWEEP_KE_ROWS = 1000
SWEEP_KE_VALUES = 100000


def sweep_record(t_end, n):
    """What a sweep run stores: ~2000 series rows, <= 1000 KE-density rows
    and <= 10^5 KE-density values (n grains per row)."""
    ke_rows = min(SWEEP_KE_ROWS, SWEEP_KE_VALUES // n)
    return {"every_us": round_up(t_end / SWEEP_SERIES_ROWS),
            "ke_density_every_us": round_up(t_end / ke_rows),
            "late_fraction": 0.1}


def steel_base(name, t_end=T_END_STEEL, n_max=N, tol=TOL):
    return {
        "name": name,
        "chain": {"n": N, "radius_mm": R, "material": "stainless_steel"},
        "kicks": [{"grain": 1, "velocity_mm_us": V0}],
        "t_end_us": t_end,
        "tolerance": tol,
        "record": sweep_record(t_end, n_max),
    }


def scene(name, title, figure, description, kind, body):
    return {"name": name, "title": title, "figure": figure,
            "description": description, "kind": kind, "body": body}


def dw_sweep():
    base = steel_base("steel N=38, walls D_w", tol=TOL_WALLS)
    base["walls"] = {"left": {"d_prefactor": 19.0},
                     "right": {"d_prefactor": 19.0}}
    return scene(
        "wall-softness", "Stainless steel chains between walls of ten softnesses",
        "Figs. 1, 3a-b, 4a-b, 5a, 6a-b, 7a-b, 8",
        "N = 38 stainless steel grains (R = 6 mm, D_g = 0.0071), one kick of "
        "v0 = 9.899e-5 mm/us on grain 1, symmetric walls of prefactor D_w = "
        "0.0041 (diamond), 0.0071 (steel), 0.05, 0.5, 5, 10, 19 (~rubber), 30, "
        "50, 75 mm us^2/mg.  Gives tau* and sigma against rho D_w (Fig. 4a-b), "
        "kappa (Fig. 5a), kT (Fig. 6b), contacts (Fig. 7a), the impulse slope "
        "(Fig. 7b), <delta^3/2> (Fig. 8) and the rebound delay at the far wall "
        "(the paper's ~1600 us for D_w = 19).",
        "sweep",
        {"name": "wall softness (Fig. 4a-b)", "base": base,
         "axes": [{"paths": ["walls.left.d_prefactor",
                             "walls.right.d_prefactor"],
                   "values": DW_VALUES}],
         "replicas": REPLICAS, "replica_perturbation": EPS})


def homogeneous_sweep():
    """Every time of a material's spec is steel's times that material's
    contact-time ratio (rho D / rho D_steel)^(2/5), exactly (not rounded):
    the run length, the stored intervals, kappa's interval tau and the
    analyses' sampling interval.  A homogeneous chain of fixed radii and
    kicks is one dimensionless system whose time unit goes as (rho D)^(2/5)
    (include/hertzchain/canonical.h), so the 18 specs of one replica then
    have one canonical form: the daemon runs it once and derives the other
    17 by exact rescaling (README "One system, many units").  Steel keeps
    the paper's settings; hard materials (diamond ... plutonium) run
    shorter than 300000 us in their own time, exactly as far in their
    own dynamics."""
    specs = []
    for name, y, s, rho in MATERIALS:
        rd = rho_d(y, s, rho)
        scale = (rd / STEEL_RHO_D) ** 0.4
        t_end = T_END_STEEL * scale
        spec = {
            "name": "homogeneous %s N=38" % name,
            "chain": {"n": N, "radius_mm": R, "material": name},
            "kicks": [{"grain": 1, "velocity_mm_us": V0}],
            "t_end_us": t_end,
            "tolerance": TOL_HOMOGENEOUS,
            "record": {"every_us": t_end / SWEEP_SERIES_ROWS,
                       "ke_density_every_us": t_end / min(
                           SWEEP_KE_ROWS, SWEEP_KE_VALUES // N),
                       "late_fraction": 0.1},
            "analysis_options": {"ke_interval_us": 100.0 * scale,
                                 "sample_every_us": 1.0 * scale},
        }
        specs.append(spec)
    return scene(
        "homogeneous-materials", "Homogeneous chains of the eighteen materials",
        "Figs. 2, 3c-d, 4c-d, 5c, 6c-d, 7c-d, 8",
        "N = 38 grains of R = 6 mm and walls of the same material (D_g = D_w), "
        "for the eighteen materials of the paper's appendix, diamond (rho D = "
        "0.00415) to silicone rubber (52.4).  Every time (t_end = 300000 us "
        "for steel, the stored intervals, kappa's tau = 100 us and the "
        "analyses' 1 us sampling) is steel's scaled by the material's "
        "contact time, (rho D / rho D_steel)^(2/5): the 18 chains are then "
        "one dimensionless system, run once per replica and rescaled.  Gives the power laws of tau* and "
        "sigma against rho D (Fig. 4c-d), kappa (Fig. 5c), kT (Fig. 6d), "
        "contacts (Fig. 7c), the impulse slope (Fig. 7d) and Fig. 8.",
        "sweep",
        {"name": "homogeneous materials (Fig. 4c-d)", "specs": specs,
         "replicas": REPLICAS, "replica_perturbation": EPS})


def chain_length_sweep(walls):
    base = steel_base("steel, chain length", t_end=500000.0, n_max=300,
                      tol=TOL_CHAIN)
    if walls:
        base["walls"] = {"left": {"d_prefactor": 19.0},
                         "right": {"d_prefactor": 19.0}}
    which = "D_w = 19 walls" if walls else "homogeneous (steel walls)"
    return scene(
        "chain-length-dw19" if walls else "chain-length-homogeneous",
        "Stainless steel chains of several lengths, %s" % which,
        "Fig. 5b" if walls else "Fig. 5d",
        "Stainless steel grains (R = 6 mm) with %s, N = 10 to 300, one kick "
        "of v0 on grain 1, t_end = 500000 us.  kappa(t -> infinity) against "
        "N: the paper finds ~N^(-1/2) (fit kappa_final_vs_n)." % which,
        "sweep",
        {"name": "chain length, %s (Fig. %s)" % (which, "5b" if walls else "5d"),
         "base": base,
         "axes": [{"paths": ["chain.n"], "values": [10, 20, 38, 76, 150, 300]}],
         "replicas": REPLICAS, "replica_perturbation": EPS})


def toy(n, soft, grain, figure, bands):
    first = 19
    last = first + soft - 1
    return scene(
        "toy-n%d" % n,
        "Toy model: N = %d steel with %d hard-rubber grains in the middle" % (n, soft),
        figure,
        "N = %d stainless steel grains of R = 6 mm; grains %d-%d hard rubber of "
        "R = 3 mm; hard-rubber walls; kicks of +v0 on grain 1 and -v0 on grain "
        "%d.  DCT of v^2 of grain %d over the first 100000 us (Fig. 10): the "
        "paper reports %s." % (n, first, last, n, grain, bands),
        "spec",
        {"name": "toy model N=%d (%s)" % (n, figure),
         "chain": {"n": n, "radius_mm": R, "material": "stainless_steel",
                   "segments": [{"first": first, "last": last,
                                 "radius_mm": 3.0, "material": "rubber_hard"}]},
         "walls": {"left": {"material": "rubber_hard"},
                   "right": {"material": "rubber_hard"}},
         "kicks": [{"grain": 1, "velocity_mm_us": V0},
                   {"grain": n, "velocity_mm_us": -V0}],
         "t_end_us": 100000.0, "tolerance": TOL,
         # The budget's defaults (5 us series, 25 us KE density for Fig. 9);
         # the DCT reads grain %d at 1 us online whatever is stored.
         "record": {"grain_velocities": [grain]},
         "analysis_options": {"dct_window_us": 100000.0, "dct_cut_hz": 200.0}})


def reference():
    base = steel_base("stainless steel N=38, D_w = 19 walls (reference)")
    # A single run: the budget's defaults (20 000 series rows, 4000 KE rows).
    base["record"] = {"late_fraction": 0.1}
    base["walls"] = {"left": {"d_prefactor": 19.0},
                     "right": {"d_prefactor": 19.0}}
    return scene(
        "reference-dw19", "Stainless steel N = 38 between D_w = 19 walls",
        "Fig. 1 (D_w = 19 panel), Fig. 3a",
        "The paper's reference inhomogeneous system alone: the sticky-wall "
        "rebound delay (~1600 us), the late kinetic share 5/9 and "
        "kappa(t -> infinity) ~ 15 %.",
        "spec", base)


def main():
    scenes = [reference(), dw_sweep(), homogeneous_sweep(),
              chain_length_sweep(True), chain_length_sweep(False),
              toy(39, 3, 19, "Figs. 9a-b, 10a",
                  "a single band centred between 4000 and 5000 Hz"),
              toy(40, 4, 21, "Figs. 9c-d, 10b",
                  "a wide band near 4000 Hz and a narrow one near 1000 Hz")]
    for s in scenes:
        path = os.path.join(HERE, s["name"] + ".json")
        with open(path, "w") as f:
            json.dump(s, f, indent=1)
            f.write("\n")
        print(path)


if __name__ == "__main__":
    main()
