/* hertzchain — velocity-Verlet integration of a Hertzian chain.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * State at step s (t = s*dt) is (u_s, F_s, w): displacements u_s, contact
 * forces F_s = F(u_s) and the half-step velocities w = v_{s-1/2}.  One step
 *     w  += dt/m * (F_left - F_right)     -> v_{s+1/2}
 *     u  += dt * w                        -> u_{s+1}
 *     F   = F(u)                          -> F_{s+1}
 * is velocity Verlet with its two half kicks fused; the synchronised
 * velocity is v_s = w + dt/(2m) * (F_left - F_right), computed into a
 * scratch buffer whenever a sample needs it and never fed back, so what is
 * recorded cannot change the trajectory.  The trajectory is therefore a
 * pure function of (system, dt), and a checkpoint is just (s, u, w, the
 * impulse sums, the running error maximum).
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

/* Overlap floor relative to the largest collision overlap. */
#define OVERLAP_FLOOR_REL 1e-30

/* Guard when dt is given by the user: a run whose relative energy error
 * reaches 1 % is not a simulation of the spec any more. */
#define GUARD_GIVEN_DT 1e-2
/* Guard with a tolerance: this many times the tolerance (capped at 1 %). */
#define GUARD_TOLERANCE_FACTOR 1e3

/* Neumaier-compensated running sum: the wall impulses add one force per
 * step over up to ~1e10 steps. */
typedef struct ksum {
    double s, c;
} ksum;

static inline void ksum_add(ksum *k, double x)
{
    double t = k->s + x;
    if (fabs(k->s) >= fabs(x))
        k->c += (k->s - t) + x;
    else
        k->c += (x - t) + k->s;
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

    double *ue;              /* [n+2]: ue[0] = ue[n+1] = 0 (walls), u = ue+1 */
    double *w;               /* [n] half-step velocities v_{s-1/2} */
    double *f;               /* [n+1] contact forces F_s (compressive >= 0) */
    double *kc;              /* [n+1] p * a_j: F = kc * delta^(p-1) */
    double *dtm;             /* [n] dt / m_i */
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

double hc_dt_for_tolerance(const hc_system *sys, const hc_spec *spec,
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
        spec->n_kicks > HC_MAX_KICKS)
        return NAN;
    int j;
    double tc = stiffest_contact(sys, spec, &j);
    if (t_c_min_us)
        *t_c_min_us = tc;
    if (stiffest)
        *stiffest = j;
    if (!isfinite(tc)) /* a single free grain: no contact at all */
        tc = spec->t_end_us;
    double dt = HC_DT_RULE_C * sqrt(tolerance) * tc;
    /* The analyses' series rate (or the stored series when finer) is a
     * whole number of steps; a coarser stored interval is rounded to whole
     * steps like every other one. */
    double every = spec->record.every_us > 0
                       ? fmin(spec->record.every_us, HC_ANALYSIS_RATE_US)
                       : 0;
    if (every > 0 && dt < every)
        dt = every / ceil(every / dt);
    if (dt > spec->t_end_us)
        dt = spec->t_end_us;
    return dt;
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

/* Forces F_j = kc_j * delta_j^(p-1) for every contact from the current
 * displacements.  Invariant: f[j] >= 0 (contacts push, never pull) and
 * f[j] == 0 whenever delta_j <= overlap floor. */
static HC_ALWAYS_INLINE void compute_forces(hc_sim *s)
{
    const double *restrict ue = s->ue;
    const double *restrict kc = s->kc;
    double *restrict f = s->f;
    const double floor_mm = s->overlap_floor_mm;
    const int n = s->n;
    if (s->fast_p52) {
        for (int j = 0; j <= n; j++) {
            double d = ue[j] - ue[j + 1];
            d = d > floor_mm ? d : 0.0;
            f[j] = kc[j] * d * sqrt(d);
        }
    } else {
        const double q = s->p - 1.0;
        for (int j = 0; j <= n; j++) {
            double d = ue[j] - ue[j + 1];
            f[j] = d > floor_mm ? kc[j] * pow(d, q) : 0.0;
        }
    }
}

/* k full steps.  The hot loop of the whole project: two passes over the
 * grains per step, both vectorisable, no branches but the overlap clamp. */
HC_HOT_CLONES static void advance(hc_sim *s, int64_t k)
{
    const int n = s->n;
    const double dt = s->dt;
    double *restrict u = s->ue + 1;
    double *restrict w = s->w;
    const double *restrict dtm = s->dtm;
    const double *restrict f = s->f;
    for (int64_t it = 0; it < k; it++) {
        for (int i = 0; i < n; i++) {
            w[i] += dtm[i] * (f[i] - f[i + 1]);
            u[i] += dt * w[i];
        }
        compute_forces(s);
        ksum_add(&s->imp_left, s->f[0]);
        ksum_add(&s->imp_right, s->f[n]);
    }
    s->step += k;
}

/* Synchronised velocities v_s into s->vs. */
static void sync_velocities(hc_sim *s)
{
    const int n = s->n;
    for (int i = 0; i < n; i++)
        s->vs[i] = s->w[i] + 0.5 * s->dtm[i] * (s->f[i] - s->f[i + 1]);
}

static double overlap(const hc_sim *s, int j)
{
    double d = s->ue[j] - s->ue[j + 1];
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
    double tc = 0;
    int stiff = -1;
    if (spec->dt_us > 0) {
        t->dt = spec->dt_us;
        tc = stiffest_contact(sys, spec, &stiff);
    } else {
        t->dt = hc_dt_for_tolerance(sys, spec, spec->tolerance, &tc, &stiff);
    }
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
    s->ue = calloc((size_t)n + 2, sizeof(double));
    s->w = calloc((size_t)n, sizeof(double));
    s->f = calloc((size_t)n + 1, sizeof(double));
    s->kc = calloc((size_t)n + 1, sizeof(double));
    s->dtm = calloc((size_t)n, sizeof(double));
    s->vs = calloc((size_t)n, sizeof(double));
    s->scratch = calloc((size_t)n, sizeof(double));
    s->listed = calloc(HC_MAX_LISTED_GRAINS, sizeof(double));
    if (!s->ue || !s->w || !s->f || !s->kc || !s->dtm || !s->vs ||
        !s->scratch || !s->listed)
        goto fail_sim;
    s->mass = sys->mass_mg;

    hc_run_summary *sum = &s->sum;
    hc__timing tm;
    hc__sim_timing(sys, spec, plan, &tm);
    double tc = tm.t_contact_min_us;
    int stiff = tm.stiffest;
    s->dt = tm.dt;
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
     * F_0 = 0 makes the first half kick vanish. */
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
            u_mm[i] = s->ue[i + 1];
        if (v_mm_us)
            v_mm_us[i] = s->w[i] + 0.5 * s->dtm[i] * (s->f[i] - s->f[i + 1]);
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

size_t hc_sim_checkpoint_size(const hc_sim *s)
{
    return sizeof(ck_header) + 2 * sizeof(double) * (size_t)s->n;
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
