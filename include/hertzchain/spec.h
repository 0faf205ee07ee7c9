/* hertzchain — the v1 job spec as a plain C struct.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * This is the engine-side form of schema/job-spec-v1.schema.json.  The JSON
 * module (server/json/spec_json.c) fills it and validates every field with
 * its JSON-pointer path; the engine re-checks the physical ranges it relies
 * on (hc_spec_check) so that it is safe to call from C directly.
 *
 * Fixed-size arrays keep the struct free of ownership questions: a spec can
 * be copied with `=` and stored on a job.  It is large (tens of KiB):
 * allocate it, do not put many on a stack.
 *
 * Grains are numbered from 1 as in the paper and in the JSON spec.
 */
#ifndef HERTZCHAIN_SPEC_H
#define HERTZCHAIN_SPEC_H

#include <stdbool.h>
#include <stddef.h>

#include "hertzchain/error.h"
#include "hertzchain/material.h"

#ifdef __cplusplus
extern "C" {
#endif

#define HC_SPEC_VERSION 1
#define HC_MAX_GRAINS 100000
#define HC_MAX_SEGMENTS 256
#define HC_MAX_KICKS 256
#define HC_MAX_LISTED_GRAINS 64
#define HC_SPEC_NAME_MAX 128

/* The paper's kick speed, mm/µs. */
#define HC_PAPER_V0_MM_US 9.899e-5
/* Default tolerance on the relative energy error when neither dt_us nor
 * tolerance is given. */
#define HC_DEFAULT_TOLERANCE 1e-8

typedef struct hc_segment {
    int first, last;            /* grain range, 1 <= first <= last <= n */
    bool has_radius;
    double radius_mm;
    bool has_material;
    hc_material material;
} hc_segment;

typedef enum hc_wall_kind {
    HC_WALL_MATERIAL = 0,       /* D from Eq. (2) with the end grain */
    HC_WALL_PREFACTOR = 1,      /* D_w given directly (paper's 0.0041 … 75) */
    HC_WALL_ABSENT = 2          /* the end grain is free */
} hc_wall_kind;

typedef struct hc_wall {
    hc_wall_kind kind;
    hc_material material;       /* HC_WALL_MATERIAL */
    double d_prefactor;         /* HC_WALL_PREFACTOR, mm·µs²/mg */
} hc_wall;

typedef struct hc_kick {
    int grain;                  /* 1..n */
    double velocity_mm_us;      /* signed: + points to the right wall */
} hc_kick;

/* The analyses of the paper, selected by name in the spec's "analyses"
 * list.  One table gives the bit, the JSON key and results section, a
 * one-line description with the paper's figure (served by GET
 * /v1/analyses, shown by the web form), and what a spec needs for the
 * analysis to be in its default set (hc_analysis_default_set; "" = every
 * spec). */
#define HC_ANALYSIS_TABLE(X)                                                  \
    X(HC_ANALYSIS_ERFC_FIT, 0, "erfc_fit",                                    \
      "erfc fit of |v_max|(t): τ*, σ (Eq. 3, Figs. 3–4)", "")                 \
    X(HC_ANALYSIS_KE_FLUCTUATION, 1, "ke_fluctuation",                        \
      "kinetic-energy fluctuation κ(t) (Eqs. 4–5, Fig. 5)", "")               \
    X(HC_ANALYSIS_ENERGY_PARTITION, 2, "energy_partition",                    \
      "late-window K/E against the virial share p/(p+2)", "")                 \
    X(HC_ANALYSIS_MAXWELL_BOLTZMANN, 3, "maxwell_boltzmann",                  \
      "late-window velocity histogram, Maxwell–Boltzmann fit (Fig. 6)", "")   \
    X(HC_ANALYSIS_CONTACTS, 4, "contacts",                                    \
      "mean grain–grain / grain–wall contacts (Fig. 7a, c)", "")              \
    X(HC_ANALYSIS_WALL_IMPULSE, 5, "wall_impulse",                            \
      "cumulative wall impulse and its slope (Figs. 7b, d, 8)", "a wall")     \
    X(HC_ANALYSIS_WALL_REBOUND, 6, "wall_rebound",                            \
      "rebound dwell at the far wall (Fig. 1)", "a wall")                     \
    X(HC_ANALYSIS_DCT, 7, "dct",                                              \
      "DCT spectra of the listed grains (Fig. 10)",                           \
      "listed grains (record.grain_velocities)")                              \
    X(HC_ANALYSIS_ERGODICITY, 8, "ergodicity",                                \
      "Thirumalai–Mountain ergodicity metric Ω(t)", "at least 2 grains")

typedef enum hc_analysis_id {
#define HC__AENUM(name, bit, key, description, needs) name = bit,
    HC_ANALYSIS_TABLE(HC__AENUM)
#undef HC__AENUM
    HC_ANALYSIS_COUNT
} hc_analysis_id;

#define HC_ANALYSIS_BIT(id) (1u << (unsigned)(id))

/* JSON key of an analysis ("erfc_fit"), or NULL when out of range. */
const char *hc_analysis_name(int id);
/* Inverse of hc_analysis_name; -1 when unknown. */
int hc_analysis_from_name(const char *name);
/* The table's description of an analysis, and what a spec needs for it
 * to apply by default ("" when every spec); NULL when out of range. */
const char *hc_analysis_description(int id);
const char *hc_analysis_needs(int id);

/* The integrators, selected by name in the spec's "integrator".  One
 * table gives the id, the JSON name, the order of the energy error in dt
 * (as designed: the Hertz force is not smooth at contact onset, so the
 * order a chain shows is measured, see the README), the force evaluations
 * per step, and a one-line description. */
#define HC_INTEGRATOR_TABLE(X)                                                \
    X(HC_INTEGRATOR_VERLET, 0, "verlet", 2, 1,                                \
      "velocity Verlet: 2nd order, 1 force evaluation per step")              \
    X(HC_INTEGRATOR_BLANES_MOAN4, 1, "blanes_moan4", 4, 6,                    \
      "Blanes–Moan SRKN6b: symmetric 4th-order symplectic composition, "      \
      "6 force evaluations per step")

typedef enum hc_integrator {
#define HC__IENUM(name, id, key, order, forces, description) name = id,
    HC_INTEGRATOR_TABLE(HC__IENUM)
#undef HC__IENUM
    HC_INTEGRATOR_COUNT
} hc_integrator;

/* The arithmetic of the state updates, selected by "precision". */
#define HC_PRECISION_TABLE(X)                                                 \
    X(HC_PRECISION_DOUBLE, 0, "double",                                       \
      "plain double-precision updates of positions and velocities")           \
    X(HC_PRECISION_COMPENSATED, 1, "compensated",                             \
      "positions and velocities kept as compensated (two-sum) pairs: "        \
      "no round-off floor from the updates")

typedef enum hc_precision {
#define HC__PENUM(name, id, key, description) name = id,
    HC_PRECISION_TABLE(HC__PENUM)
#undef HC__PENUM
    HC_PRECISION_COUNT
} hc_precision;

/* "auto" for integrator or precision: the tolerance rule chooses it
 * (hc_choose_settings in sim.h); needs a tolerance, not a fixed dt_us. */
#define HC_CHOICE_AUTO (-1)

/* JSON names; NULL out of range (HC_CHOICE_AUTO gives "auto").  The
 * inverses return the id, HC_CHOICE_AUTO for "auto", -2 when unknown. */
const char *hc_integrator_name(int id);
int hc_integrator_from_name(const char *name);
const char *hc_integrator_description(int id);
int hc_integrator_order(int id);          /* 0 out of range */
int hc_integrator_force_evaluations(int id);
const char *hc_precision_name(int id);
int hc_precision_from_name(const char *name);
const char *hc_precision_description(int id);

/* What to record and at which interval.  Intervals are in µs of simulated
 * time and are rounded to whole steps once dt is known (the engine reports
 * the intervals it actually used).  0 switches a stream off. */
typedef struct hc_record {
    double every_us;                 /* the series; default 1.0 */
    double ke_density_every_us;      /* per-grain KE/E matrix; default off */
    int n_grain_velocities;
    int grain_velocities[HC_MAX_LISTED_GRAINS]; /* listed grains, 1-based */
    double grain_velocities_every_us;/* default: every_us */
    double late_fraction;            /* last fraction of the run; default 0.1 */
    bool late_velocities;            /* all grain velocities over the late
                                        window; default off (analyses that
                                        need them switch it on) */
} hc_record;

/* Options of the analyses; every field has a default (hc_spec_init). */
typedef struct hc_analysis_options {
    double ke_interval_us;     /* tau of the KE fluctuation, default 100 */
    double dct_window_us;      /* default 100000 (or the whole run) */
    double dct_cut_hz;         /* components below are removed, default 200 */
    int histogram_bins;        /* Maxwell–Boltzmann histogram, default 60 */
    double rebound_fraction;   /* dwell = time the far-wall force exceeds this
                                  fraction of its peak, default 0.1 */
    double sample_every_us;    /* the analyses read the series and the listed
                                  grains at this interval (a finer stored
                                  interval wins), default HC_ANALYSIS_RATE_US
                                  = 1 µs.  A time like any other, so that a
                                  spec can be written in a chain's own time
                                  unit (issue 15's canonical form) */
} hc_analysis_options;

/* An ensemble: one job that runs `replicas` nudged copies of its spec
 * (replica 0 is the spec itself) and reports every scalar of every
 * analysis over them (mean, stderr = std/sqrt(n), std, n, values).  The
 * dynamics are chaotic: a kick differing by 1e-6 moves tau* by 3-12 %, a
 * spread no single run's error can know. */
#define HC_ENSEMBLE_MAX_REPLICAS 100
#define HC_ENSEMBLE_DEFAULT_PERTURBATION 1e-9
/* eps beyond this is no longer a "tiny" perturbation of the same system. */
#define HC_ENSEMBLE_MAX_PERTURBATION 1e-3

/* How replica r > 0 differs from replica 0 (hc_spec_replica); both are
 * deterministic, so the same spec always gives the same replicas.
 * HC_REPLICA_NUDGE (default, "nudge"): the middle grain, (n + 1) / 2,
 *   gets an extra velocity of r·eps·v_ref toward the right wall, v_ref the
 *   largest kick speed: genuinely different trajectories.
 * HC_REPLICA_SCALE ("scale"): every kick velocity is multiplied by
 *   (1 + r·eps).  With Hertz contacts everywhere (walls included) the
 *   potential is homogeneous and scaling every initial velocity by lambda
 *   only rescales time by lambda^(-1/5): the same trajectory, whose fitted
 *   tau*, sigma differ by numerical noise only (schema/scenes/README.md).
 *   Kept for comparison and for non-Hertz exponents. */
typedef enum hc_replica_mode {
    HC_REPLICA_NUDGE = 0,
    HC_REPLICA_SCALE = 1,
} hc_replica_mode;

typedef struct hc_ensemble {
    int replicas;               /* 1 … HC_ENSEMBLE_MAX_REPLICAS; 1 = a
                                   single run (no "ensemble" in the
                                   canonical form) */
    double perturbation;        /* eps, (0, HC_ENSEMBLE_MAX_PERTURBATION]
                                   when replicas > 1 */
    hc_replica_mode mode;
} hc_ensemble;

typedef struct hc_spec {
    char name[HC_SPEC_NAME_MAX];

    /* chain */
    int n;                              /* 1 <= n <= HC_MAX_GRAINS */
    double radius_mm;                   /* default 6.0 */
    hc_material material;               /* default stainless_steel */
    int n_segments;
    hc_segment segments[HC_MAX_SEGMENTS];

    hc_wall left, right;                /* default: the chain's material */

    int n_kicks;                        /* default: grain 1 at +v0 */
    hc_kick kicks[HC_MAX_KICKS];

    double contact_exponent;            /* default 2.5 */

    double t_end_us;                    /* > 0 */
    double dt_us;                       /* > 0, or 0: chosen from tolerance */
    double tolerance;                   /* > 0 when dt_us == 0 */
    int integrator;                     /* hc_integrator or HC_CHOICE_AUTO;
                                           default verlet */
    int precision;                      /* hc_precision or HC_CHOICE_AUTO;
                                           default double */

    hc_record record;

    bool analyses_given;                /* false: all that apply */
    unsigned analyses;                  /* HC_ANALYSIS_BIT mask */
    hc_analysis_options analysis_options;

    bool cache;                         /* daemon result cache, default true */

    hc_ensemble ensemble;               /* default: 1 replica */
} hc_spec;

/* Fill a spec with every default of the v1 schema: n = 38 steel grains of
 * R = 6 mm, walls of the chain's material, one kick of v0 at grain 1,
 * tolerance 1e-8, velocity Verlet in double precision, series every 1 µs, t_end_us = 0 (which the caller must
 * set).  Does not allocate. */
void hc_spec_init(hc_spec *spec);

/* Check the physical ranges the engine relies on.  Returns HC_OK or
 * HC_EINVAL with err->field naming the JSON path of the first bad value.
 * The JSON module calls this after its own type checks. */
int hc_spec_check(const hc_spec *spec, hc_error *err);

/* Replica r (0 <= r < HC_ENSEMBLE_MAX_REPLICAS) of base under the rule
 * of `mode` with size eps (hc_replica_mode): *out is base with its kicks
 * perturbed and a single replica (out->ensemble.replicas = 1); replica 0
 * is base itself.  This is the one rule for every replica, an ensemble's
 * and a sweep's.  HC_EINVAL naming "/ensemble/replicas" when a nudge needs
 * a kick beyond HC_MAX_KICKS; out may alias base. */
int hc_spec_replica(const hc_spec *base, hc_replica_mode mode, int r,
                    double eps, hc_spec *out, hc_error *err);

/* The radius and material of grain i (1-based), segments applied (a later
 * segment wins where segments overlap); the chain's own for an i that no
 * segment covers.  Never reads past segments[], whatever n_segments. */
double hc_spec_grain_radius(const hc_spec *spec, int i);
const hc_material *hc_spec_grain_material(const hc_spec *spec, int i);

#ifdef __cplusplus
}
#endif
#endif
