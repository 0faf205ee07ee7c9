/* hertzchain — symplectic integration of a Hertzian chain.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * State at step s (t = s*dt) is (u_s, F_s, w): displacements u_s, contact
 * forces F_s = F(u_s) and w = v_s - b0 dt/m F_s.  One step of velocity
 * Verlet (b0 = 1/2) is
 *     w  += dt/m * (F_left - F_right)     -> v_{s+1/2}
 *     u  += dt * w                        -> u_{s+1}
 *     F   = F(u)                          -> F_{s+1}
 * with its two half kicks fused; the Blanes–Moan scheme is six such
 * kick-drift-force stages with other coefficients (set_scheme).  The
 * synchronised velocity is v_s = w + b0 dt/m * (F_left - F_right),
 * computed into a scratch buffer whenever a sample needs it and never fed
 * back, so what is recorded cannot change the trajectory.  The trajectory
 * is therefore a pure function of (system, integrator, precision, dt), and
 * a checkpoint is just (s, u, w [and their low parts], the impulse sums,
 * the running error maximum).
 *
 * Displacements, not absolute positions, are integrated: overlaps are
 * differences of numbers of the size of the overlaps themselves, so they
 * keep their digits in long chains and at tiny speeds.
 *
 * Overlaps below an absolute floor (1e-30 of the largest collision
 * overlap at the kick speed) count as no contact.  The solitary wave's
 * precursor decays faster than exponentially ahead of the wave; without the
 * floor its overlaps, forces and speeds sink into the subnormal range, where
 * arithmetic is many times slower.  The force neglected is below 1e-45 of
 * the peak force, far below the last bit of any recorded number.
 */
#include "common/clock.h"
#include "hertzchain/sim.h"
#include "engine/engine_internal.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* dt = HC_DT_RULE_C * sqrt(tolerance) * t_c_min: calibrated on the scenes
 * of tests/engine/test_dt_rule.c (diamond, steel, silicone rubber, steel
 * with D_w = 75, toy model) so that the achieved maximum relative energy
 * error stays below the tolerance with a margin. */
#define HC_DT_RULE_C 0.40
/* dt = HC_DT_RULE_BM4_C * tol^(1/q) * t_c_min for the Blanes–Moan scheme,
 * q = min(HC_DT_RULE_BM4_Q, p) (see rule_order): measured on the same
 * scenes (test_dt_rule). */
#define HC_DT_RULE_BM4_C 0.80
#define HC_DT_RULE_BM4_Q 4.0
/* Cost of one step against a Verlet step in double precision, and of
 * compensated updates against plain ones (provisional: 6 force
 * evaluations; to be replaced by the Pareto benchmark's figures). */
#define HC_STEP_COST_BM4 6.0
#define HC_STEP_COST_COMPENSATED 1.5
/* Round-off random walk of the energy with plain updates, in units of
 * eps * sqrt(steps) (provisional, from the README's floor: Verlet at
 * 1e9 steps shows at most 2e-12 above its truncation error). */
#define HC_ROUNDOFF_C 0.3

/* Lanes the hot arrays are padded to (one AVX-512 vector of doubles). */
#define HC_PAD 8
/* Stages of the longest composition scheme. */
#define HC_MAX_STAGES 8

/* Overlap floor relative to the largest collision overlap. */
#define OVERLAP_FLOOR_REL 1e-30

/* Guard when dt is given by the user: a run whose relative energy error
 * reaches 1 % is not a simulation of the spec any more. */
#define GUARD_GIVEN_DT 1e-2
/* Guard with a tolerance: this many times the tolerance (capped at 1 %). */
#define GUARD_TOLERANCE_FACTOR 1e3

/* Compensated running sum: the wall impulses add one force per step over
 * up to ~1e10 steps.  c accumulates the exact rounding error of every
 * addition, computed by Knuth's branch-free two-sum; this is the very
 * number Neumaier's branching form computes (both are exact), so the bits
 * are those of earlier versions, without a branch in the hot loop. */
typedef struct ksum {
    double s, c;
} ksum;

static inline void ksum_add(ksum *k, double x)
{
    double t = k->s + x;
    double bp = t - k->s;
    k->c += (k->s - (t - bp)) + (x - bp);
    k->s = t;
}

static inline double ksum_value(const ksum *k)
{
    return k->s + k->c;
}

/* stride: steps between samples (0 = off); first: the first step that may
 * be sampled. */
typedef hc__clock stream_clock;

struct hc_sim {
    hc_system *sys;
    hc_record_plan plan;
    hc_run_summary sum;

    int n;
    double dt;
    double p;                /* contact exponent */
    bool fast_p52;           /* p == 5/2: F = k delta sqrt(delta) */
    double overlap_floor_mm;
    int64_t steps;
    int64_t step;            /* current step s */

    /* The hot arrays are padded to np = n + 1 rounded up to a multiple of
     * HC_PAD lanes, so that every pass over them is whole vectors with no
     * remainder loop.  Invariant: every padded entry of dtm and kc is 0,
     * hence the padded w, u (u[n] = ue[n+1] is the right wall) and f stay
     * exactly 0 and never act on a real grain. */
    int np;
    double *ue;              /* [np+2]: ue[0] = ue[n+1] = 0 (walls), u = ue+1 */
    double *w;               /* [np] v_s - b_0 dt/m F_s (Verlet: v_{s-1/2}) */
    double *f;               /* [np+1] contact forces F_s (compressive >= 0) */
    double *kc;              /* [np] p * a_j: F = kc * delta^(p-1) */
    double *dtm;             /* [np] dt / m_i */
    /* Compensated precision: the low parts of u and w (NULL otherwise);
     * the state is u + ul, w + wl, each pair kept by two-sum so that
     * |ul| <= ulp(u)/2 and the updates lose nothing to rounding. */
    double *ul;              /* [np+2], like ue */
    double *wl;              /* [np] */
    int integrator, precision;
    bool chosen;             /* integrator/precision/dt from the rule */
    int stages;              /* force evaluations per step */
    double kick[HC_MAX_STAGES];  /* stage k: w += kick[k] * dt/m * F */
    double drift[HC_MAX_STAGES]; /* then u += drift[k] * dt * w */
    double sync;             /* v_s = w + sync * dt/m * F_s */
    double *mass;            /* [n] (alias of sys->mass_mg) */
    double *vs;              /* [n] scratch: synchronised velocities */
    double *scratch;         /* [n] scratch for vector streams */
    double *listed;          /* [HC_MAX_LISTED_GRAINS] listed velocities */

    ksum imp_left, imp_right; /* sum_{k=1..s} F_k of each wall */
    double max_rel_error;
    double last_rel_error;
    double energy0;

    int64_t emitted_through; /* last step whose samples went out; -1 none */
    /* series/grains: the stored streams' clocks; *_an: the analyses'. */
    stream_clock series, series_an, ke_density, grains, grains_an, late,
        energies, check;
    uint64_t run_hash;       /* identifies (system, dt, plan) in checkpoints */
};

/* ------------------------------------------------------------------ */

static double max_kick_speed(const hc_spec *spec)
{
    double v = 0;
    for (int k = 0; k < spec->n_kicks; k++)
        v = fmax(v, fabs(spec->kicks[k].velocity_mm_us));
    return v;
}

/* The relative speed used for contact j's natural time: the speed the pair
 * would have if the whole energy were in its relative motion (an upper
 * bound, so the time is a lower bound), but never below the largest kick.
 * t_c depends on it only as v^(2/p - 1) (v^-1/5 for spheres). */
static double contact_speed(const hc_system *sys, int j, double vkick)
{
    double v = sqrt(2.0 * sys->total_energy_j / hc_system_contact_mass_mg(sys, j));
    return fmax(v, vkick);
}

static double stiffest_contact(const hc_system *sys, const hc_spec *spec,
                               int *which)
{
    double vk = max_kick_speed(spec);
    double tmin = INFINITY;
    int jmin = -1;
    for (int j = 0; j <= sys->n; j++) {
        double t = hc_system_contact_time_us(sys, j, contact_speed(sys, j, vk));
        if (t < tmin) {
            tmin = t;
            jmin = j;
        }
    }
    if (which)
        *which = jmin;
    return tmin;
}

/* The step rule of each integrator: its relative energy error on a chain
 * whose stiffest contact has natural time t_c behaves as
 *     err ~ (dt / (c * t_c))^q,   so   dt = c * tol^(1/q) * t_c.
 * Verlet: q = 2, c = 0.4, calibrated on the scenes of
 * tests/engine/test_dt_rule.c.  Blanes–Moan: q and c measured on the same
 * scenes, q = min(4, p) (the order it shows on Hertz contacts, not its
 * design order; see rule_order and the README, "Speed against accuracy").  step_cost: the cost of one step
 * against a Verlet step in double precision (HC_STEP_COST_BM4). */
static const struct step_rule {
    double c, q, step_cost;
} step_rules[HC_INTEGRATOR_COUNT] = {
    [HC_INTEGRATOR_VERLET] = {HC_DT_RULE_C, 2.0, 1.0},
    [HC_INTEGRATOR_BLANES_MOAN4] = {HC_DT_RULE_BM4_C, HC_DT_RULE_BM4_Q,
                                    HC_STEP_COST_BM4},
};

/* The order a scheme shows on contacts V = a delta^p: F ~ delta^(p-1) has
 * p - 1 continuous derivatives at contact onset, and the error a step
 * across the onset makes limits the global order to p (measured: 2.5 at
 * p = 5/2, 2 at p = 2, the full 4 at p = 5; test_integrators,
 * test_dt_rule).  Verlet's 2 is never above p in the allowed range that
 * matters (p >= 2). */
static double rule_order(const struct step_rule *r, const hc_system *sys)
{
    return fmin(r->q, sys->exponent);
}

/* dt for integrator at tolerance, then shortened so that the analyses'
 * series rate is a whole number of steps. */
static double rule_dt(const hc_system *sys, const hc_spec *spec, int integrator,
                      double tolerance, double *t_c_min_us, int *stiffest)
{
    if (t_c_min_us)
        *t_c_min_us = NAN;
    if (stiffest)
        *stiffest = -1;
    /* max_kick_speed reads kicks[] up to n_kicks; the system must be this
     * spec's chain (same n) for the contacts to be the spec's. */
    if (!sys || !spec || !(tolerance > 0) || !isfinite(tolerance) ||
        sys->n != spec->n || spec->n_kicks < 0 ||
        spec->n_kicks > HC_MAX_KICKS || integrator < 0 ||
        integrator >= HC_INTEGRATOR_COUNT)
        return NAN;
    int j;
    double tc = stiffest_contact(sys, spec, &j);
    if (t_c_min_us)
        *t_c_min_us = tc;
    if (stiffest)
        *stiffest = j;
    if (!isfinite(tc)) /* a single free grain: no contact at all */
        tc = spec->t_end_us;
    const struct step_rule *r = &step_rules[integrator];
    /* Verlet keeps its historical expression (bit for bit the same dt). */
    double dt = integrator == HC_INTEGRATOR_VERLET
                    ? HC_DT_RULE_C * sqrt(tolerance) * tc
                    : r->c * pow(tolerance, 1.0 / rule_order(r, sys)) * tc;
    /* The analyses' series rate (or the stored series when finer) is a
     * whole number of steps; a coarser stored interval is rounded to whole
     * steps like every other one. */
    double rate = spec->analysis_options.sample_every_us > 0
                      ? spec->analysis_options.sample_every_us
                      : HC_ANALYSIS_RATE_US;
    double every = spec->record.every_us > 0
                       ? fmin(spec->record.every_us, rate)
                       : 0;
    if (every > 0 && dt < every)
        dt = every / ceil(every / dt);
    if (dt > spec->t_end_us)
        dt = spec->t_end_us;
    return dt;
}

double hc_dt_for_tolerance(const hc_system *sys, const hc_spec *spec,
                           double tolerance, double *t_c_min_us, int *stiffest)
{
    return rule_dt(sys, spec, HC_INTEGRATOR_VERLET, tolerance, t_c_min_us,
                   stiffest);
}

double hc_dt_for_tolerance_with(const hc_system *sys, const hc_spec *spec,
                                int integrator, double tolerance,
                                double *t_c_min_us, int *stiffest)
{
    return rule_dt(sys, spec, integrator, tolerance, t_c_min_us, stiffest);
}

/* Round-off of the plain double updates: the relative energy error they
 * add grows as a random walk, HC_ROUNDOFF_C * eps * sqrt(steps) (measured:
 * the README's floor).  Compensated updates remove it; what is left is the
 * rounding of the energy sum itself, about eps * n. */
static double roundoff_error(int precision, int64_t steps, int n)
{
    if (precision == HC_PRECISION_COMPENSATED)
        return DBL_EPSILON * (double)n;
    return HC_ROUNDOFF_C * DBL_EPSILON * sqrt((double)steps) +
           DBL_EPSILON * (double)n;
}

int hc_choose_settings(const hc_system *sys, const hc_spec *spec,
                       hc_settings *out)
{
    memset(out, 0, sizeof *out);
    out->integrator = spec ? spec->integrator : HC_INTEGRATOR_VERLET;
    out->precision = spec ? spec->precision : HC_PRECISION_DOUBLE;
    if (!sys || !spec)
        return HC_EINVAL;
    if (spec->dt_us > 0) {
        /* A fixed step: nothing to choose (auto is refused with a dt). */
        out->dt_us = spec->dt_us;
        out->steps = (int64_t)ceil(spec->t_end_us / spec->dt_us *
                                   (1.0 - 1e-12));
        out->t_contact_min_us = stiffest_contact(sys, spec, &out->stiffest);
        return HC_OK;
    }
    double tol = spec->tolerance;
    int i0 = spec->integrator, p0 = spec->precision;
    bool auto_i = i0 == HC_CHOICE_AUTO, auto_p = p0 == HC_CHOICE_AUTO;
    out->chosen = auto_i || auto_p;
    double best = INFINITY;
    bool found = false;
    for (int i = 0; i < HC_INTEGRATOR_COUNT; i++) {
        if (!auto_i && i != i0)
            continue;
        int stiff;
        double tc;
        double dt = rule_dt(sys, spec, i, tol, &tc, &stiff);
        if (!(dt > 0))
            return HC_EINVAL;
        int64_t steps = (int64_t)ceil(spec->t_end_us / dt * (1.0 - 1e-12));
        if (steps < 1)
            steps = 1;
        for (int p = 0; p < HC_PRECISION_COUNT; p++) {
            if (!auto_p && p != p0)
                continue;
            /* The step rule spends the whole tolerance on truncation with
             * its margin; round-off must stay below a tenth of it for the
             * rule's promise to hold.  A precision fixed by the spec is
             * taken as given (its round-off is reported, not judged). */
            double ro = roundoff_error(p, steps, spec->n);
            bool ok = ro <= 0.1 * tol;
            double cost = (double)steps * step_rules[i].step_cost *
                          (p == HC_PRECISION_COMPENSATED
                               ? HC_STEP_COST_COMPENSATED
                               : 1.0);
            /* Feasible beats infeasible; then the cheaper. */
            double key = ok ? cost : cost * 1e30;
            if (!found || key < best) {
                found = true;
                best = key;
                out->integrator = i;
                out->precision = p;
                out->dt_us = dt;
                out->steps = steps;
                out->t_contact_min_us = tc;
                out->stiffest = stiff;
                out->predicted_roundoff = ro;
                out->relative_cost = cost;
                out->meets_tolerance = ok || !auto_p;
            }
        }
    }
    return found ? HC_OK : HC_EINVAL;
}

/* The largest collision overlap over all contacts at their contact speed:
 * the scale of the overlap floor. */
static double overlap_scale(const hc_system *sys, const hc_spec *spec)
{
    double vk = max_kick_speed(spec);
    double dmax = 0;
    for (int j = 0; j <= sys->n; j++) {
        if (!(sys->a[j] > 0))
            continue;
        double mu = hc_system_contact_mass_mg(sys, j);
        double v = contact_speed(sys, j, vk);
        dmax = fmax(dmax, pow(mu * v * v / (2.0 * sys->a[j]), 1.0 / sys->exponent));
    }
    return dmax;
}

static stream_clock clock_for(double every_us, double dt, int64_t first,
                              double *actual_us)
{
    stream_clock c = {0, first};
    if (every_us > 0) {
        double k = nearbyint(every_us / dt);
        c.stride = k < 1 ? 1 : (int64_t)k;
    }
    if (actual_us)
        *actual_us = (double)c.stride * dt;
    return c;
}

/* FNV-1a over the bytes of the numbers that define a trajectory and its
 * sampling; a checkpoint carries it so that it is never loaded into a
 * different run. */
static uint64_t fnv1a(uint64_t h, const void *data, size_t len)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < len; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

static uint64_t run_hash(const hc_sim *s)
{
    uint64_t h = 1469598103934665603ull;
    h = fnv1a(h, HC_ENGINE_VERSION, sizeof HC_ENGINE_VERSION);
    h = fnv1a(h, &s->n, sizeof s->n);
    h = fnv1a(h, &s->dt, sizeof s->dt);
    h = fnv1a(h, &s->p, sizeof s->p);
    h = fnv1a(h, &s->steps, sizeof s->steps);
    h = fnv1a(h, &s->overlap_floor_mm, sizeof s->overlap_floor_mm);
    h = fnv1a(h, s->kc, sizeof(double) * ((size_t)s->n + 1));
    h = fnv1a(h, s->dtm, sizeof(double) * (size_t)s->n);
    const stream_clock *c[] = {&s->series,   &s->series_an, &s->ke_density,
                               &s->grains,   &s->grains_an, &s->late,
                               &s->energies, &s->check};
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++)
        h = fnv1a(h, c[i], sizeof *c[i]);
    h = fnv1a(h, s->plan.grains, sizeof(int) * (size_t)s->plan.n_grains);
    h = fnv1a(h, &s->plan.late_stored, sizeof s->plan.late_stored);
    /* Only hashed when not the historical Verlet in double precision, so
     * that checkpoints written before these existed still load. */
    if (s->integrator != HC_INTEGRATOR_VERLET ||
        s->precision != HC_PRECISION_DOUBLE) {
        h = fnv1a(h, &s->integrator, sizeof s->integrator);
        h = fnv1a(h, &s->precision, sizeof s->precision);
    }
    return h;
}

/* ------------------------------------------------------------------ */

/* The hot loop is compiled for several instruction sets and the best one
 * the processor has is picked at load time.  Every operation in it is an
 * IEEE add, multiply or sqrt on independent elements (no reductions, no
 * FMA: -ffp-contract=off), so every variant gives the same bits. */
/* Not under ThreadSanitizer: gcc's clone resolver is an ifunc, run by the
 * dynamic loader while it relocates the program, before libtsan has set up
 * its state, and TSan instruments it (__tsan_func_entry), so every TSan
 * binary died with SIGSEGV in advance[resolver] at start-up.  TSan's
 * build then runs the default (SSE2) variant, which gives the same bits. */
#if defined(__GNUC__) && defined(__x86_64__) && defined(__ELF__) &&           \
    !defined(HC_NO_TARGET_CLONES) && !defined(__SANITIZE_THREAD__)
#define HC_HOT_CLONES __attribute__((target_clones("avx512f", "avx", "default")))
#else
#define HC_HOT_CLONES
#endif
#if defined(__GNUC__)
#define HC_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define HC_ALWAYS_INLINE inline
#endif

/* Forces F_j = kc_j * delta_j^(p-1) for every contact (and padded lane)
 * from the current displacements.  Invariant: f[j] >= 0 (contacts push,
 * never pull) and f[j] == 0 whenever delta_j <= overlap floor or j is a
 * padded lane (kc = 0 there).  With compensated precision the overlap is
 * taken from the pairs, (u_j - u_j+1) + (ul_j - ul_j+1). */
static HC_ALWAYS_INLINE void forces_impl(hc_sim *s, bool p52, bool comp)
{
    const double *restrict ue = s->ue;
    const double *restrict ul = s->ul;
    const double *restrict kc = s->kc;
    double *restrict f = s->f;
    const double floor_mm = s->overlap_floor_mm;
    const int np = s->np & ~(HC_PAD - 1);
    if (p52) {
        for (int j = 0; j < np; j++) {
            double d = ue[j] - ue[j + 1];
            if (comp)
                d += ul[j] - ul[j + 1];
            d = d > floor_mm ? d : 0.0;
            f[j] = kc[j] * d * sqrt(d);
        }
    } else {
        const double q = s->p - 1.0;
        for (int j = 0; j < np; j++) {
            double d = ue[j] - ue[j + 1];
            if (comp)
                d += ul[j] - ul[j + 1];
            f[j] = d > floor_mm ? kc[j] * pow(d, q) : 0.0;
        }
    }
}

static void compute_forces(hc_sim *s)
{
    bool comp = s->precision == HC_PRECISION_COMPENSATED;
    if (s->fast_p52)
        forces_impl(s, true, comp);
    else
        forces_impl(s, false, comp);
}

/* One kick-drift stage: w += c * dt/m * (F_left - F_right), then
 * u += adt * w.  Verlet calls it with the constants c = 1, adt = dt, which
 * are exact, so its operations are the historical ones bit for bit.  With
 * compensated precision both updates are two-sums: the rounding error of
 * each addition is carried in ul/wl and added back to the next increment,
 * so the pairs (u, ul), (w, wl) accumulate the increments exactly. */
static HC_ALWAYS_INLINE void stage_impl(hc_sim *s, double c, double adt,
                                        bool comp)
{
    double *restrict u = s->ue + 1;
    double *restrict w = s->w;
    const double *restrict dtm = s->dtm;
    const double *restrict f = s->f;
    const int np = s->np & ~(HC_PAD - 1);
    if (!comp) {
        for (int i = 0; i < np; i++) {
            w[i] += c * (dtm[i] * (f[i] - f[i + 1]));
            u[i] += adt * w[i];
        }
        return;
    }
    double *restrict ul = s->ul + 1;
    double *restrict wl = s->wl;
    for (int i = 0; i < np; i++) {
        double x = c * (dtm[i] * (f[i] - f[i + 1])) + wl[i];
        double t = w[i] + x;
        double bp = t - w[i];
        wl[i] = (w[i] - (t - bp)) + (x - bp);
        w[i] = t;
        double y = adt * w[i] + ul[i];
        double tu = u[i] + y;
        double bu = tu - u[i];
        ul[i] = (u[i] - (tu - bu)) + (y - bu);
        u[i] = tu;
    }
}

/* k full steps of the run's scheme.  Each stage is two passes over the
 * padded grains, both whole vectors with no branch but the overlap clamp;
 * the wall forces of the step's end go into the impulse sums. */
static HC_ALWAYS_INLINE void advance_impl(hc_sim *s, int64_t k, bool p52,
                                          bool comp, bool verlet)
{
    const int n = s->n;
    const double dt = s->dt;
    for (int64_t it = 0; it < k; it++) {
        if (verlet) {
            stage_impl(s, 1.0, dt, comp);
            forces_impl(s, p52, comp);
        } else {
            for (int st = 0; st < s->stages; st++) {
                stage_impl(s, s->kick[st], s->drift[st] * dt, comp);
                forces_impl(s, p52, comp);
            }
        }
        ksum_add(&s->imp_left, s->f[0]);
        ksum_add(&s->imp_right, s->f[n]);
    }
    s->step += k;
}

/* The hot loop of the whole project, one specialised copy per (exponent
 * path, precision, scheme), each compiled for every instruction set. */
HC_HOT_CLONES static void advance(hc_sim *s, int64_t k)
{
    bool comp = s->precision == HC_PRECISION_COMPENSATED;
    bool verlet = s->integrator == HC_INTEGRATOR_VERLET;
    if (s->fast_p52) {
        if (verlet)
            comp ? advance_impl(s, k, true, true, true)
                 : advance_impl(s, k, true, false, true);
        else
            comp ? advance_impl(s, k, true, true, false)
                 : advance_impl(s, k, true, false, false);
    } else {
        if (verlet)
            comp ? advance_impl(s, k, false, true, true)
                 : advance_impl(s, k, false, false, true);
        else
            comp ? advance_impl(s, k, false, true, false)
                 : advance_impl(s, k, false, false, false);
    }
}

/* Synchronised velocities v_s into s->vs. */
static void sync_velocities(hc_sim *s)
{
    const int n = s->n;
    const double b0 = s->sync;
    if (s->wl)
        for (int i = 0; i < n; i++)
            s->vs[i] = (s->w[i] + s->wl[i]) +
                       b0 * s->dtm[i] * (s->f[i] - s->f[i + 1]);
    else
        for (int i = 0; i < n; i++)
            s->vs[i] = s->w[i] + b0 * s->dtm[i] * (s->f[i] - s->f[i + 1]);
}

/* The overlap the forces saw (see forces_impl). */
static double overlap(const hc_sim *s, int j)
{
    double d = s->ue[j] - s->ue[j + 1];
    if (s->ul)
        d += s->ul[j] - s->ul[j + 1];
    return d > s->overlap_floor_mm ? d : 0.0;
}

/* Potential energy of contact j: a delta^p = F delta / p. */
static double contact_energy(const hc_sim *s, int j)
{
    return s->f[j] * overlap(s, j) / s->p;
}

static void energies(const hc_sim *s, double *ke, double *pe)
{
    double k = 0, v = 0;
    for (int i = 0; i < s->n; i++)
        k += 0.5 * s->mass[i] * s->vs[i] * s->vs[i];
    for (int j = 0; j <= s->n; j++)
        v += contact_energy(s, j);
    *ke = k;
    *pe = v;
}

static double impulse(const hc_sim *s, const ksum *sum, double f_now)
{
    /* Trapezoid rule over every step; F_0 = 0 since all overlaps start at
     * zero: I_s = dt * (sum_{k=1..s} F_k - F_s / 2). */
    return s->dt * (ksum_value(sum) - 0.5 * f_now);
}

static void fill_sample(const hc_sim *s, hc_sample *out, double ke, double pe)
{
    int n = s->n;
    out->step = s->step;
    out->t_us = (double)s->step * s->dt;
    out->kinetic_j = ke;
    out->potential_j = pe;
    out->total_j = ke + pe;
    double vmax = -1;
    int gmax = 1;
    for (int i = 0; i < n; i++) {
        double a = fabs(s->vs[i]);
        if (a > vmax) {
            vmax = a;
            gmax = i + 1;
        }
    }
    out->vmax_mm_us = vmax;
    out->vmax_grain = gmax;
    int gg = 0, gw = 0;
    for (int j = 1; j < n; j++)
        gg += overlap(s, j) > 0;
    gw += s->kc[0] > 0 && overlap(s, 0) > 0;
    gw += s->kc[n] > 0 && overlap(s, n) > 0;
    out->contacts_grain_grain = gg;
    out->contacts_grain_wall = gw;
    out->force_left = s->f[0];
    out->force_right = s->f[n];
    out->impulse_left = impulse(s, &s->imp_left, s->f[0]);
    out->impulse_right = impulse(s, &s->imp_right, s->f[n]);
}

static bool due(const stream_clock *c, int64_t step)
{
    return c->stride > 0 && step >= c->first && step % c->stride == 0;
}

/* The next step > step at which clock c fires, or INT64_MAX. */
static int64_t next_due(const stream_clock *c, int64_t step)
{
    if (c->stride <= 0)
        return INT64_MAX;
    int64_t from = step + 1 > c->first ? step + 1 : c->first;
    int64_t q = (from + c->stride - 1) / c->stride;
    return q * c->stride;
}

/* See engine_internal.h. */
void hc__sim_timing(const hc_system *sys, const hc_spec *spec,
                    const hc_record_plan *plan, hc__timing *t)
{
    memset(t, 0, sizeof *t);
    if (hc_choose_settings(sys, spec, &t->settings) != HC_OK)
        t->settings.dt_us = NAN;
    double tc = t->settings.t_contact_min_us;
    int stiff = t->settings.stiffest;
    t->dt = t->settings.dt_us;
    double dt = t->dt;
    t->t_contact_min_us = tc;
    t->stiffest = stiff;
    t->steps = (int64_t)ceil(spec->t_end_us / dt * (1.0 - 1e-12));
    if (t->steps < 1)
        t->steps = 1;
    double late_start_us = (1.0 - plan->late_fraction) * (double)t->steps * dt;
    int64_t late_first = (int64_t)ceil(late_start_us / dt - 1e-9);
    bool listed = plan->n_grains > 0;
    t->series = clock_for(plan->series_every_us, dt, 0, NULL);
    t->series_an = clock_for(plan->series_analysis_every_us, dt, 0, NULL);
    t->ke_density = clock_for(plan->ke_density_every_us, dt, 0, NULL);
    t->grains = clock_for(listed ? plan->grains_every_us : 0, dt, 0, NULL);
    t->grains_an = clock_for(listed ? plan->grains_analysis_every_us : 0, dt,
                             0, NULL);
    t->late = clock_for(plan->late_every_us, dt, late_first, NULL);
    t->energies = clock_for(plan->energies_every_us, dt, 0, NULL);
    /* Energy checks about 20 times per natural contact time, so that the
     * maximum error within a collision is seen. */
    double check_us = isfinite(tc) ? tc / 20.0 : spec->t_end_us;
    t->check = clock_for(fmax(check_us, dt), dt, 0, NULL);
}

int64_t hc__clock_count(const hc__clock *c, int64_t steps)
{
    if (c->stride <= 0 || c->first > steps)
        return 0;
    int64_t from = (c->first + c->stride - 1) / c->stride;
    return steps / c->stride - from + 1;
}

/* The plan's ranges, checked before anything is read through them: the
 * listed-grain count first (it bounds grains[]), then each listed grain
 * against the chain (spec->n is checked here too, since the spec itself
 * is checked only afterwards by hc_system_new), every interval (finite,
 * >= 0) and the late fraction ([0, 1]).  HC_OK or HC_EINVAL naming the
 * field. */
static int check_plan(const hc_spec *spec, const hc_record_plan *plan,
                      hc_error *err)
{
    const char *gv = "/record/grain_velocities";
    if (plan->n_grains < 0 || plan->n_grains > HC_MAX_LISTED_GRAINS)
        return hc_error_set(err, HC_EINVAL, gv,
                            "%s: %d grains listed, the limit is 0 … %d", gv,
                            plan->n_grains, HC_MAX_LISTED_GRAINS);
    if (spec->n < 1 || spec->n > HC_MAX_GRAINS)
        return hc_error_set(err, HC_EINVAL, "/chain/n",
                            "/chain/n: %d is outside 1 … %d", spec->n,
                            HC_MAX_GRAINS);
    for (int i = 0; i < plan->n_grains; i++)
        if (plan->grains[i] < 1 || plan->grains[i] > spec->n)
            return hc_error_set(err, HC_EINVAL, gv,
                                "%s/%d: grain %d does not exist (1 … %d)", gv,
                                i, plan->grains[i], spec->n);
    const struct {
        const char *field;
        double value;
    } intervals[] = {
        {"/record/every_us", plan->series_every_us},
        {"/record/ke_density_every_us", plan->ke_density_every_us},
        {"/record/grain_velocities_every_us", plan->grains_every_us},
        {"record plan: late_every_us", plan->late_every_us},
        {"record plan: energies_every_us", plan->energies_every_us},
    };
    for (size_t k = 0; k < sizeof intervals / sizeof intervals[0]; k++)
        if (!(intervals[k].value >= 0) || !isfinite(intervals[k].value))
            return hc_error_set(err, HC_EINVAL, intervals[k].field,
                                "%s: %g is not an interval >= 0 µs",
                                intervals[k].field, intervals[k].value);
    if (!(plan->late_fraction >= 0 && plan->late_fraction <= 1))
        return hc_error_set(err, HC_EINVAL, "/record/late_fraction",
                            "/record/late_fraction: %g is outside [0, 1]",
                            plan->late_fraction);
    return HC_OK;
}

/* The stages of the run's integrator.  A symmetric BAB composition
 *     e^{b0 h B} e^{a0 h A} e^{b1 h B} ... e^{a_{S-1} h A} e^{b_S h B}
 * (B: kick by the forces, A: drift) with b_S = b0 is run "first same as
 * last": the closing kick of a step and the opening kick of the next are
 * one kick of 2 b0, so a step is S kick-drift stages, S force evaluations,
 * and the state between steps is w = v - b0 dt/m F.  Verlet is S = 1,
 * b0 = 1/2, a0 = 1.  Blanes & Moan's SRKN6b (J. Comput. Appl. Math. 142
 * (2002) 313, table 3) is S = 6, order 4, with an error constant about
 * 1/40 of the triple-jump's (Yoshida / Forest–Ruth) for 2x its force
 * evaluations: its effective error E_f is about two orders of magnitude
 * below the triple jump's, so at equal cost it is the more accurate of
 * the two, and its stages never step backwards by more than 0.35 dt
 * (the triple jump by 1.70 dt, which lets contacts overshoot). */
static void set_scheme(hc_sim *s)
{
    if (s->integrator == HC_INTEGRATOR_BLANES_MOAN4) {
        const double a1 = 0.245298957184271, a2 = 0.604872665711080,
                     a3 = 0.5 - (a1 + a2);
        const double b1 = 0.0829844064174052, b2 = 0.396309801498368,
                     b3 = -0.0390563049223486,
                     b4 = 1.0 - 2.0 * (b1 + b2 + b3);
        const double kick[6] = {2.0 * b1, b2, b3, b4, b3, b2};
        const double drift[6] = {a1, a2, a3, a3, a2, a1};
        s->stages = 6;
        memcpy(s->kick, kick, sizeof kick);
        memcpy(s->drift, drift, sizeof drift);
        s->sync = b1;
    } else {
        s->stages = 1;
        s->kick[0] = 1.0;
        s->drift[0] = 1.0;
        s->sync = 0.5;
    }
}

/* ------------------------------------------------------------------ */

hc_sim *hc_sim_new(const hc_spec *spec, const hc_record_plan *plan,
                   hc_error *err)
{
    if (!spec || !plan) {
        hc_error_set(err, HC_EINVAL, NULL, "hc_sim_new: %s is NULL",
                     spec ? "plan" : "spec");
        return NULL;
    }
    if (check_plan(spec, plan, err) != HC_OK)
        return NULL;
    hc_system *sys = hc_system_new(spec, err);
    if (!sys)
        return NULL;

    hc_sim *s = calloc(1, sizeof *s);
    if (!s)
        goto fail_nomem;
    int n = spec->n;
    s->sys = sys;
    s->plan = *plan;
    s->n = n;
    s->p = spec->contact_exponent;
    s->fast_p52 = spec->contact_exponent == 2.5;
    hc__timing tm;
    hc__sim_timing(sys, spec, plan, &tm);
    s->integrator = tm.settings.integrator;
    s->precision = tm.settings.precision;
    s->chosen = tm.settings.chosen;
    bool comp = s->precision == HC_PRECISION_COMPENSATED;
    /* n + 1 contacts, rounded up to whole vectors (see struct hc_sim). */
    s->np = (n + 1 + HC_PAD - 1) / HC_PAD * HC_PAD;
    size_t np = (size_t)s->np;
    s->ue = calloc(np + 2, sizeof(double));
    s->w = calloc(np, sizeof(double));
    s->f = calloc(np + 1, sizeof(double));
    s->kc = calloc(np, sizeof(double));
    s->dtm = calloc(np, sizeof(double));
    s->vs = calloc((size_t)n, sizeof(double));
    s->scratch = calloc((size_t)n, sizeof(double));
    s->listed = calloc(HC_MAX_LISTED_GRAINS, sizeof(double));
    if (!s->ue || !s->w || !s->f || !s->kc || !s->dtm || !s->vs ||
        !s->scratch || !s->listed)
        goto fail_sim;
    if (comp) {
        s->ul = calloc(np + 2, sizeof(double));
        s->wl = calloc(np, sizeof(double));
        if (!s->ul || !s->wl)
            goto fail_sim;
    }
    s->mass = sys->mass_mg;
    set_scheme(s);

    hc_run_summary *sum = &s->sum;
    double tc = tm.t_contact_min_us;
    int stiff = tm.stiffest;
    s->dt = tm.dt;
    sum->integrator = s->integrator;
    sum->precision = s->precision;
    sum->settings_chosen = s->chosen;
    sum->predicted_roundoff = tm.settings.predicted_roundoff;
    if (spec->dt_us > 0) {
        sum->tolerance = 0;
        sum->energy_guard = GUARD_GIVEN_DT;
    } else {
        sum->tolerance = spec->tolerance;
        sum->energy_guard = fmin(GUARD_GIVEN_DT,
                                 GUARD_TOLERANCE_FACTOR * spec->tolerance);
    }
    s->steps = tm.steps;
    for (int j = 0; j <= n; j++)
        s->kc[j] = s->p * sys->a[j];
    for (int i = 0; i < n; i++)
        s->dtm[i] = s->dt / sys->mass_mg[i];
    s->overlap_floor_mm = OVERLAP_FLOOR_REL * overlap_scale(sys, spec);

    /* Initial state: grains barely touching (u = 0, so every overlap and
     * force is 0) and at rest but for the kicks; w = v_0 because
     * F_0 = 0 makes the first (partial) kick vanish. */
    for (int k = 0; k < spec->n_kicks; k++)
        s->w[spec->kicks[k].grain - 1] = spec->kicks[k].velocity_mm_us;
    s->energy0 = sys->total_energy_j;
    s->emitted_through = -1;

    s->series = tm.series;
    s->series_an = tm.series_an;
    s->ke_density = tm.ke_density;
    s->grains = tm.grains;
    s->grains_an = tm.grains_an;
    s->late = tm.late;
    s->energies = tm.energies;
    s->check = tm.check;
    sum->series_every_us = (double)s->series.stride * s->dt;
    sum->series_analysis_every_us = (double)s->series_an.stride * s->dt;
    sum->ke_density_every_us = (double)s->ke_density.stride * s->dt;
    sum->grains_every_us = (double)s->grains.stride * s->dt;
    sum->grains_analysis_every_us = (double)s->grains_an.stride * s->dt;
    sum->late_every_us = (double)s->late.stride * s->dt;
    sum->energies_every_us = (double)s->energies.stride * s->dt;
    sum->late_start_us = (double)s->late.first * s->dt;

    sum->dt_us = s->dt;
    sum->steps = s->steps;
    sum->t_end_us = (double)s->steps * s->dt;
    sum->initial_energy_j = s->energy0;
    sum->t_contact_min_us = tc;
    sum->stiffest_contact = stiff;
    if (stiff >= 0)
        hc_system_contact_name(sys, stiff, sum->stiffest_contact_name,
                               sizeof sum->stiffest_contact_name);
    s->run_hash = run_hash(s);
    return s;

fail_sim:
    hc_error_set(err, HC_ENOMEM, NULL, "out of memory for a chain of %d grains",
                 spec->n);
    hc_sim_free(s); /* frees sys too */
    return NULL;
fail_nomem:
    hc_error_set(err, HC_ENOMEM, NULL, "out of memory for a chain of %d grains",
                 spec->n);
    hc_system_free(sys);
    return NULL;
}

void hc_sim_free(hc_sim *s)
{
    if (!s)
        return;
    free(s->wl);
    free(s->ul);
    free(s->listed);
    free(s->scratch);
    free(s->vs);
    free(s->dtm);
    free(s->kc);
    free(s->f);
    free(s->w);
    free(s->ue);
    hc_system_free(s->sys);
    free(s);
}

int hc_sim_set_overlap_floor(hc_sim *s, double relative)
{
    if (!s || s->emitted_through >= 0 || !(relative >= 0) || relative > 1e-6)
        return HC_EINVAL;
    s->overlap_floor_mm = s->overlap_floor_mm / OVERLAP_FLOOR_REL * relative;
    s->run_hash = run_hash(s);
    return HC_OK;
}

unsigned hc_sim_sample_purpose(const hc_sim *s, int stream, int64_t step)
{
    switch (stream) {
    case HC_STREAM_SERIES:
        return (due(&s->series, step) ? HC_PURPOSE_STORE : 0u) |
               (due(&s->series_an, step) ? HC_PURPOSE_ANALYSE : 0u);
    case HC_STREAM_GRAIN_VELOCITIES:
        return (due(&s->grains, step) ? HC_PURPOSE_STORE : 0u) |
               (due(&s->grains_an, step) ? HC_PURPOSE_ANALYSE : 0u);
    case HC_STREAM_KE_DENSITY:
        return due(&s->ke_density, step) ? HC_PURPOSE_STORE : 0u;
    case HC_STREAM_LATE_VELOCITIES:
        return due(&s->late, step)
                   ? HC_PURPOSE_ANALYSE |
                         (s->plan.late_stored ? HC_PURPOSE_STORE : 0u)
                   : 0u;
    case HC_STREAM_GRAIN_ENERGIES:
        return due(&s->energies, step) ? HC_PURPOSE_ANALYSE : 0u;
    default:
        return 0u;
    }
}

void hc_series_envelope_init(hc_series_envelope *e)
{
    e->vmax_mm_us = -1.0;
    e->vmax_grain = 0;
}

bool hc_series_envelope_push(hc_series_envelope *e, const hc_sample *s,
                             bool stored, hc_sample *out)
{
    /* Strictly larger: on a tie the earlier sample (and its grain) stays. */
    if (s->vmax_mm_us > e->vmax_mm_us) {
        e->vmax_mm_us = s->vmax_mm_us;
        e->vmax_grain = s->vmax_grain;
    }
    if (!stored)
        return false;
    *out = *s;
    out->vmax_mm_us = e->vmax_mm_us;
    out->vmax_grain = e->vmax_grain;
    hc_series_envelope_init(e);
    return true;
}

const hc_system *hc_sim_system(const hc_sim *s) { return s->sys; }
const hc_run_summary *hc_sim_summary(const hc_sim *s) { return &s->sum; }
const hc_record_plan *hc_sim_plan(const hc_sim *s) { return &s->plan; }

int hc_sim_state(const hc_sim *s, double *u_mm, double *v_mm_us)
{
    if (!s)
        return HC_EINVAL;
    for (int i = 0; i < s->n; i++) {
        if (u_mm)
            u_mm[i] = s->ue[i + 1] + (s->ul ? s->ul[i + 1] : 0.0);
        if (v_mm_us)
            v_mm_us[i] = (s->w[i] + (s->wl ? s->wl[i] : 0.0)) +
                         s->sync * s->dtm[i] * (s->f[i] - s->f[i + 1]);
    }
    return HC_OK;
}

/* The failure of an unstable run: names the stiffest contact and a step
 * that would keep the error near 1e-6. */
static int unstable(hc_sim *s, hc_error *err, double rel)
{
    const hc_run_summary *sum = &s->sum;
    double dt_ok = HC_DT_RULE_C * sqrt(1e-6) * sum->t_contact_min_us;
    return hc_error_set(
        err, HC_EUNSTABLE, sum->tolerance > 0 ? "/tolerance" : "/dt_us",
        "the run became unstable at t = %.6g us: relative energy error %.3g "
        "%s the guard %.3g; the stiffest contact is %s (natural time %.4g "
        "us), and dt_us <= %.3g would keep the error near 1e-6 (dt was %.4g us)",
        (double)s->step * s->dt, rel, isfinite(rel) ? "exceeds" : "is not finite, past",
        sum->energy_guard, sum->stiffest_contact_name, sum->t_contact_min_us,
        dt_ok, s->dt);
}

/* Everything due at the current step: energy check, samples, streams. */
static int emit(hc_sim *s, const hc_sink *sink, hc_error *err)
{
    int64_t st = s->step;
    bool need_series = due(&s->series, st) || due(&s->series_an, st);
    bool need_check = due(&s->check, st) || st == s->steps;
    bool need_ked = due(&s->ke_density, st);
    bool need_grains = due(&s->grains, st) || due(&s->grains_an, st);
    bool need_late = due(&s->late, st);
    bool need_en = due(&s->energies, st);
    if (!(need_series || need_check || need_ked || need_grains || need_late ||
          need_en))
        return HC_OK;
    double t = (double)st * s->dt;
    sync_velocities(s);
    double ke, pe;
    energies(s, &ke, &pe);
    double rel = fabs(ke + pe - s->energy0) / s->energy0;
    if (!isfinite(rel) || rel > s->sum.energy_guard)
        return unstable(s, err, rel);
    s->last_rel_error = rel;
    if (rel > s->max_rel_error)
        s->max_rel_error = rel;

    if (need_series && sink && sink->series) {
        hc_sample smp;
        fill_sample(s, &smp, ke, pe);
        if (sink->series(sink->ctx, &smp))
            return hc_error_set(err, HC_ESINK, NULL,
                                "the sample sink failed at t = %g us", t);
    }
    if (!sink || !sink->vector)
        return HC_OK;
    const int n = s->n;
    if (need_ked) {
        for (int i = 0; i < n; i++)
            s->scratch[i] = 0.5 * s->mass[i] * s->vs[i] * s->vs[i] / s->energy0;
        if (sink->vector(sink->ctx, HC_STREAM_KE_DENSITY, st, t, s->scratch,
                         (size_t)n))
            goto sink_failed;
    }
    if (need_grains) {
        for (int i = 0; i < s->plan.n_grains; i++)
            s->listed[i] = s->vs[s->plan.grains[i] - 1];
        if (sink->vector(sink->ctx, HC_STREAM_GRAIN_VELOCITIES, st, t,
                         s->listed, (size_t)s->plan.n_grains))
            goto sink_failed;
    }
    if (need_late &&
        sink->vector(sink->ctx, HC_STREAM_LATE_VELOCITIES, st, t, s->vs,
                     (size_t)n))
        goto sink_failed;
    if (need_en) {
        /* Grain energy: KE plus half of each grain-grain contact's PE; a
         * wall contact's PE goes wholly to its grain, so that the grain
         * energies sum to the total energy. */
        for (int i = 0; i < n; i++) {
            double el = contact_energy(s, i), er = contact_energy(s, i + 1);
            s->scratch[i] = 0.5 * s->mass[i] * s->vs[i] * s->vs[i] +
                            (i == 0 ? el : 0.5 * el) +
                            (i == n - 1 ? er : 0.5 * er);
        }
        if (sink->vector(sink->ctx, HC_STREAM_GRAIN_ENERGIES, st, t,
                         s->scratch, (size_t)n))
            goto sink_failed;
    }
    return HC_OK;
sink_failed:
    return hc_error_set(err, HC_ESINK, NULL,
                        "the sample sink failed at t = %g us", t);
}

static void fill_progress(const hc_sim *s, hc_progress *p, double elapsed,
                          int64_t done_here)
{
    p->step = s->step;
    p->steps_total = s->steps;
    p->t_us = (double)s->step * s->dt;
    p->fraction = (double)s->step / (double)s->steps;
    p->steps_per_second = elapsed > 0 ? (double)done_here / elapsed : 0;
    p->eta_seconds = p->steps_per_second > 0
                         ? (double)(s->steps - s->step) / p->steps_per_second
                         : 0;
    p->energy_rel_error = s->last_rel_error;
    p->max_rel_error = s->max_rel_error;
}

int hc_sim_run(hc_sim *s, const hc_sink *sink, hc_error *err)
{
    if (!s)
        return hc_error_set(err, HC_EINVAL, NULL, "hc_sim_run: sim is NULL");
    int rc;
    int64_t prog_every = sink && sink->progress_every_steps > 0
                             ? sink->progress_every_steps
                             : (int64_t)fmax(1.0, 1e6 / s->n);
    double t0 = hc__now_monotonic();
    int64_t start_step = s->step;

    if (s->emitted_through < 0) {
        compute_forces(s);
        if ((rc = emit(s, sink, err)))
            goto out;
        s->emitted_through = 0;
    }
    stream_clock prog = {prog_every, 0};
    while (s->step < s->steps) {
        int64_t next = s->steps;
        const stream_clock *clocks[] = {
            &s->series, &s->series_an, &s->ke_density, &s->grains,
            &s->grains_an, &s->late, &s->energies, &s->check, &prog};
        for (size_t i = 0; i < sizeof clocks / sizeof clocks[0]; i++) {
            int64_t d = next_due(clocks[i], s->step);
            if (d < next)
                next = d;
        }
        advance(s, next - s->step);
        if ((rc = emit(s, sink, err)))
            goto out;
        s->emitted_through = s->step;
        if (sink && sink->progress && (due(&prog, s->step) || s->step == s->steps)) {
            hc_progress p;
            double el = hc__now_monotonic() - t0;
            fill_progress(s, &p, el, s->step - start_step);
            if (sink->progress(sink->ctx, s, &p)) {
                rc = hc_error_set(err, HC_ECANCELLED, NULL,
                                  "cancelled at t = %g us",
                                  (double)s->step * s->dt);
                goto out;
            }
        }
    }
    rc = HC_OK;
out:;
    double el = hc__now_monotonic() - t0;
    hc_run_summary *sum = &s->sum;
    sum->wall_seconds += el;
    int64_t done = s->step - start_step;
    sum->steps_done = s->step;
    if (done > 0)
        sum->ns_per_grain_step = el * 1e9 / ((double)done * s->n);
    sum->max_rel_error = s->max_rel_error;
    sum->final_rel_error = s->last_rel_error;
    return rc;
}

/* ------------------------------------------------------------------ */
/* Checkpoints: a fixed header, then u, w, and the scalar state.  Doubles
 * are stored as their bytes: a checkpoint is read back by the same build
 * on the same machine (the engine version and run hash guard that). */

#define CK_MAGIC 0x4b434348u /* "HCCK" */
#define CK_VERSION 1u

typedef struct ck_header {
    uint32_t magic, version;
    uint64_t run_hash;
    int64_t n, step;
    double imp_left_s, imp_left_c, imp_right_s, imp_right_c;
    double max_rel_error, last_rel_error;
} ck_header;

/* Compensated runs append ul and wl after u and w. */
size_t hc_sim_checkpoint_size(const hc_sim *s)
{
    size_t arrays = s->ul ? 4 : 2;
    return sizeof(ck_header) + arrays * sizeof(double) * (size_t)s->n;
}

int hc_sim_checkpoint_save(const hc_sim *s, void *buf, size_t size)
{
    if (!s || !buf || size < hc_sim_checkpoint_size(s))
        return HC_EINVAL;
    ck_header h;
    memset(&h, 0, sizeof h);
    h.magic = CK_MAGIC;
    h.version = CK_VERSION;
    h.run_hash = s->run_hash;
    h.n = s->n;
    h.step = s->step;
    h.imp_left_s = s->imp_left.s;
    h.imp_left_c = s->imp_left.c;
    h.imp_right_s = s->imp_right.s;
    h.imp_right_c = s->imp_right.c;
    h.max_rel_error = s->max_rel_error;
    h.last_rel_error = s->last_rel_error;
    unsigned char *p = buf;
    memcpy(p, &h, sizeof h);
    p += sizeof h;
    memcpy(p, s->ue + 1, sizeof(double) * (size_t)s->n);
    p += sizeof(double) * (size_t)s->n;
    memcpy(p, s->w, sizeof(double) * (size_t)s->n);
    if (s->ul) {
        p += sizeof(double) * (size_t)s->n;
        memcpy(p, s->ul + 1, sizeof(double) * (size_t)s->n);
        p += sizeof(double) * (size_t)s->n;
        memcpy(p, s->wl, sizeof(double) * (size_t)s->n);
    }
    return HC_OK;
}

int hc_sim_checkpoint_load(hc_sim *s, const void *buf, size_t size,
                           hc_error *err)
{
    ck_header h;
    if (!s || !buf)
        return hc_error_set(err, HC_EINVAL, NULL,
                            "hc_sim_checkpoint_load: %s is NULL",
                            s ? "the buffer" : "the sim");
    if (size != hc_sim_checkpoint_size(s))
        return hc_error_set(err, HC_ECHECKPOINT, NULL,
                            "checkpoint has %zu bytes, this run needs %zu",
                            size, hc_sim_checkpoint_size(s));
    memcpy(&h, buf, sizeof h);
    if (h.magic != CK_MAGIC || h.version != CK_VERSION)
        return hc_error_set(err, HC_ECHECKPOINT, NULL,
                            "not a hertzchain checkpoint of version %u",
                            CK_VERSION);
    if (h.run_hash != s->run_hash || h.n != s->n)
        return hc_error_set(err, HC_ECHECKPOINT, NULL,
                            "the checkpoint belongs to another run (spec, "
                            "record plan or engine version differ)");
    if (h.step < 0 || h.step > s->steps)
        return hc_error_set(err, HC_ECHECKPOINT, NULL,
                            "checkpoint step %lld is outside the run",
                            (long long)h.step);
    const unsigned char *p = (const unsigned char *)buf + sizeof h;
    memcpy(s->ue + 1, p, sizeof(double) * (size_t)s->n);
    p += sizeof(double) * (size_t)s->n;
    memcpy(s->w, p, sizeof(double) * (size_t)s->n);
    if (s->ul) {
        p += sizeof(double) * (size_t)s->n;
        memcpy(s->ul + 1, p, sizeof(double) * (size_t)s->n);
        p += sizeof(double) * (size_t)s->n;
        memcpy(s->wl, p, sizeof(double) * (size_t)s->n);
        s->ul[0] = 0;
        s->ul[s->n + 1] = 0;
    }
    s->ue[0] = 0;
    s->ue[s->n + 1] = 0;
    s->step = h.step;
    s->imp_left.s = h.imp_left_s;
    s->imp_left.c = h.imp_left_c;
    s->imp_right.s = h.imp_right_s;
    s->imp_right.c = h.imp_right_c;
    s->max_rel_error = h.max_rel_error;
    s->last_rel_error = h.last_rel_error;
    s->emitted_through = h.step;
    /* F_s is a pure function of u_s: recomputing it gives the very bits the
     * interrupted run had. */
    compute_forces(s);
    s->sum.resumed = true;
    return HC_OK;
}
