/* The canonical (dimensionless) form of a spec and derived results
 * (include/hertzchain/canonical.h, server/json/derive_json.h), against
 * physics:
 *  - a job derived from a run of the same system in other units (another
 *    material; another kick speed, with soft D_w walls) agrees with a
 *    direct run of its own spec in K(t) over the first 3000 µs within 2×
 *    the direct run's own discretisation error there (measured against
 *    the direct spec at dt/4) — issue 15's requirement;
 *  - the 18 homogeneous materials of the paper (times in each material's
 *    own unit) share one form, and its time unit goes as (ρD)^(2/5) and as
 *    v₀^(−1/5) (the paper's Figs. 4c–d), exponents to 10⁻⁹;
 *  - two ensembles of one form are K pairs of one system: replica r of
 *    each shares a form and the ensembles' factors, and derives within
 *    the same 2× bound (nudge and scale modes, with and without walls);
 *  - what must split a system does: another n, a mass ratio off by 10⁻⁶,
 *    a run length not scaled, a listed grain, the DCT at another time
 *    scale;
 *  - every number of a real results.json and of every curve has a unit
 *    the rescaling knows, and rescaling multiplies each by its unit's
 *    factor (τ* by the time factor, kT by the energy factor, …).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <jansson.h>

#include "hc_test_util.h"
#include "hertzchain/analysis.h"
#include "hertzchain/canonical.h"
#include "hertzchain/material.h"
#include "json/derive_json.h"
#include "json/spec_json.h"

/* The canonical form of s (asserted defined). */
static hc_canonical canon(const hc_spec *s)
{
    hc_canonical c;
    hc_error err;
    assert_int_equal(hc_canonical_of(s, &c, &err), HC_OK);
    assert_true(c.defined);
    return c;
}

/* Every time of s set for a run of t_end in units where the time scale
 * is r times the base's: t_end, the series interval, the analyses'
 * sampling and kappa's tau. */
static void set_times(hc_spec *s, double t_end, double every, double r)
{
    s->t_end_us = t_end * r;
    s->record.every_us = every * r;
    s->analysis_options.sample_every_us = 1.0 * r;
    s->analysis_options.ke_interval_us = 100.0 * r;
}

/* max |K_a(i) - K_b(i)| / E0 over the common samples with t <= t_max. */
static double k_dev(const hct_recorder *a, double fa, const hct_recorder *b,
                    double t_max, double e0)
{
    double worst = 0;
    size_t n = a->n_samples < b->n_samples ? a->n_samples : b->n_samples;
    for (size_t i = 0; i < n && b->samples[i].t_us <= t_max; i++) {
        double d = fabs(a->samples[i].kinetic_j * fa - b->samples[i].kinetic_j);
        if (d > worst)
            worst = d;
    }
    return worst / e0;
}

/* src's run rescaled against a direct run of dst (both already carrying
 * times in their own units, same canonical form), over t <= 3000 µs of
 * dst, and dst against itself at dt/4. */
static void check_derived(const hc_spec *src, const hc_spec *dst, const char *what)
{
    hc_canonical cs = canon(src), cd = canon(dst);
    assert_string_equal(cs.key, cd.key);
    hc_canonical_factors f;
    hc_canonical_factors_between(&cs.scales, &cd.scales, &f);

    hct_recorder rs, rd, rf;
    hct_recorder_init(&rs);
    hct_recorder_init(&rd);
    hct_recorder_init(&rf);
    hc_run_summary ss, sd, sf;
    hc_error err;
    assert_int_equal(hct_run(src, NULL, &rs, &ss, &err), HC_OK);
    assert_int_equal(hct_run(dst, NULL, &rd, &sd, &err), HC_OK);
    hc_spec *fine = malloc(sizeof *fine);
    *fine = *dst;
    fine->dt_us = sd.dt_us / 4.0;
    assert_int_equal(hct_run(fine, NULL, &rf, &sf, &err), HC_OK);

    /* One discretisation: the same steps, the same sample steps, dt and
     * every time the source's × the time factor. */
    assert_int_equal(ss.steps, sd.steps);
    assert_int_equal(rs.n_samples, rd.n_samples);
    assert_true(fabs(ss.dt_us * f.time - sd.dt_us) <= 1e-12 * sd.dt_us);
    for (size_t i = 0; i < rs.n_samples; i++) {
        assert_int_equal(rs.samples[i].step, rd.samples[i].step);
        assert_true(fabs(rs.samples[i].t_us * f.time - rd.samples[i].t_us) <=
                    1e-9 * (1.0 + rd.samples[i].t_us));
    }
    assert_true(fabs(ss.initial_energy_j * f.energy - sd.initial_energy_j) <=
                1e-13 * sd.initial_energy_j);
    double e0 = sd.initial_energy_j;
    double disc = k_dev(&rd, 1.0, &rf, 3000.0, e0);
    double derived = k_dev(&rs, f.energy, &rd, 3000.0, e0);
    printf("# %s: max |K_derived - K_direct|/E0 = %.3g, direct's own "
           "discretisation error max |K(dt) - K(dt/4)|/E0 = %.3g (ratio %.3g), "
           "time factor %.6g, energy factor %.6g\n",
           what, derived, disc, derived / disc, f.time, f.energy);
    assert_true(disc > 0);
    assert_true(derived <= 2.0 * disc);
    free(fine);
    hct_recorder_finish(&rs);
    hct_recorder_finish(&rd);
    hct_recorder_finish(&rf);
}

/* Diamond → steel, homogeneous N = 38: the materials sweep, checked on
 * steel's first 3000 µs (its pre-chaos window; diamond's 3000 µs would be
 * 2.8 steel contact-time units further, past it). */
static void test_derived_material(void **state)
{
    (void)state;
    hc_spec *a = hct_spec(38, "diamond", 1000, 0, 1e-6);
    hc_spec *b = hct_spec(38, "stainless_steel", 1000, 0, 1e-6);
    double r = canon(a).scales.time_us / canon(b).scales.time_us;
    set_times(b, 3000.0, 1.0, 1.0);
    set_times(a, 3000.0, 1.0, r);
    check_derived(a, b, "diamond -> steel, N = 38");
    free(a);
    free(b);
}

/* 100 v0 → v0, steel N = 38 between D_w = 19 walls: a kick-speed sweep of
 * the reference (inhomogeneous) scene, checked on the reference's own
 * first 3000 µs. */
static void test_derived_kick_speed(void **state)
{
    (void)state;
    hc_spec *b = hct_spec(38, "stainless_steel", 1000, 0, 1e-6);
    hct_walls_prefactor(b, 19.0);
    hc_spec *a = malloc(sizeof *a);
    *a = *b;
    a->kicks[0].velocity_mm_us = 100.0 * HC_PAPER_V0_MM_US;
    double r = canon(a).scales.time_us / canon(b).scales.time_us;
    assert_true(fabs(r - pow(100.0, -0.2)) < 1e-12 * r);
    set_times(b, 3000.0, 1.0, 1.0);
    set_times(a, 3000.0, 1.0, r);
    check_derived(a, b, "100 v0 -> v0, steel N = 38, D_w = 19");
    free(a);
    free(b);
}

/* The 18 materials in their own time units: one form; T ∝ (ρD)^(2/5). */
static void test_homogeneous_one_system(void **state)
{
    (void)state;
    size_t nm = 0;
    const hc_material *table = hc_material_table(&nm);
    assert_true(nm >= 18);
    hc_spec *steel = hct_spec(38, "stainless_steel", 1000, 0, 1e-6);
    double t_steel = canon(steel).scales.time_us;
    char key0[65] = "";
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t m = 0; m < nm; m++) {
        hc_spec *s = hct_spec(38, table[m].name, 1000, 0, 1e-6);
        double r = canon(s).scales.time_us / t_steel;
        set_times(s, 300000.0, 150.0, r);
        hc_canonical c = canon(s);
        if (m == 0)
            memcpy(key0, c.key, sizeof key0);
        assert_string_equal(c.key, key0);
        double x = log(table[m].density_mg_mm3 *
                       hc_contact_d(&table[m], &table[m]));
        double y = log(c.scales.time_us);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        free(s);
    }
    double n = (double)nm;
    double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    printf("# %zu materials, one canonical form; T ~ (rho D)^%.12f\n", nm, slope);
    assert_true(fabs(slope - 0.4) < 1e-9);
    /* v0^(-1/5) */
    hc_spec *v = hct_spec(38, "stainless_steel", 1000, 0, 1e-6);
    v->kicks[0].velocity_mm_us *= 1e4;
    double e = log(canon(v).scales.time_us / t_steel) / log(1e4);
    assert_true(fabs(e + 0.2) < 1e-9);
    free(v);
    free(steel);
}

/* What is another system gets another form. */
static void test_what_splits(void **state)
{
    (void)state;
    hc_spec *a = hct_spec(38, "stainless_steel", 3000, 0, 1e-6);
    hc_spec *b = malloc(sizeof *b);
    const char *base = canon(a).key;
    char k0[65];
    snprintf(k0, sizeof k0, "%s", base);

    *b = *a;
    b->n = 39;
    assert_string_not_equal(canon(b).key, k0);

    /* grain 20 heavier by 1e-6 */
    *b = *a;
    b->n_segments = 1;
    b->segments[0] = (hc_segment){.first = 20, .last = 20, .has_material = true,
                                  .material = a->material};
    b->segments[0].material.density_mg_mm3 *= 1.0 + 1e-6;
    snprintf(b->segments[0].material.name, sizeof b->segments[0].material.name,
             "%s", "custom");
    assert_string_not_equal(canon(b).key, k0);

    /* diamond with steel's run length (not in its own time unit) */
    hc_spec *d = hct_spec(38, "diamond", 3000, 0, 1e-6);
    assert_string_not_equal(canon(d).key, k0);
    free(d);

    /* a listed grain */
    *b = *a;
    b->record.n_grain_velocities = 1;
    b->record.grain_velocities[0] = 19;
    assert_string_not_equal(canon(b).key, k0);

    /* another integrator or precision: another discretisation */
    *b = *a;
    b->integrator = HC_INTEGRATOR_BLANES_MOAN4;
    assert_string_not_equal(canon(b).key, k0);
    *b = *a;
    b->precision = HC_PRECISION_COMPENSATED;
    assert_string_not_equal(canon(b).key, k0);

    /* the same spec, and the same spec with another name: one form */
    *b = *a;
    snprintf(b->name, sizeof b->name, "another name");
    assert_string_equal(canon(b).key, k0);

    /* with the DCT selected (fixed smoothing in Hz) a change of time
     * unit splits even with every time scaled */
    hc_spec *s1 = hct_spec(38, "stainless_steel", 1000, 0, 1e-6);
    hc_spec *s2 = hct_spec(38, "diamond", 1000, 0, 1e-6);
    s1->record.n_grain_velocities = s2->record.n_grain_velocities = 1;
    s1->record.grain_velocities[0] = s2->record.grain_velocities[0] = 19;
    double r = canon(s1).scales.time_us / canon(s2).scales.time_us;
    set_times(s2, 3000.0, 1.0, 1.0);
    set_times(s1, 3000.0, 1.0, r);
    s1->analysis_options.dct_window_us = 3000.0 * r;
    s2->analysis_options.dct_window_us = 3000.0;
    s1->analysis_options.dct_cut_hz = 200.0 / r;
    s2->analysis_options.dct_cut_hz = 200.0;
    assert_string_not_equal(canon(s1).key, canon(s2).key);
    s1->analyses_given = s2->analyses_given = true;
    s1->analyses = s2->analyses = HC_ANALYSIS_BIT(HC_ANALYSIS_ERFC_FIT);
    assert_string_equal(canon(s1).key, canon(s2).key);

    /* no kick speed: no form */
    *b = *a;
    b->kicks[0].velocity_mm_us = 0.0;
    b->n_kicks = 2;
    b->kicks[1] = (hc_kick){.grain = 38, .velocity_mm_us = -1e-4};
    hc_canonical c;
    hc_error err;
    assert_int_equal(hc_canonical_of(b, &c, &err), HC_OK);
    assert_false(c.defined);
    free(s1);
    free(s2);
    free(a);
    free(b);
}

typedef struct feed {
    hc_collector *c;
} feed;
static int feed_series(void *ctx, const hc_sample *s)
{
    return hc_collector_series(((feed *)ctx)->c, s);
}
static int feed_vector(void *ctx, hc_stream stream, int64_t step, double t_us,
                       const double *values, size_t count)
{
    return hc_collector_vector(((feed *)ctx)->c, stream, step, t_us, values,
                               count);
}

/* Number of members of a rescaled document that are numbers. */
static double number_at(const json_t *doc, const char *a, const char *b)
{
    const json_t *x = json_object_get(doc, a);
    if (b)
        x = json_object_get(x, b);
    return json_number_value(x);
}

/* Every number of a real results.json (all nine analyses, walls, a listed
 * grain) and of every curve has a known unit; each is multiplied by its
 * unit's factor. */
static void test_results_units(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(10, "stainless_steel", 3000, 0, 1e-6);
    hct_walls_prefactor(s, 19.0);
    s->record.n_grain_velocities = 1;
    s->record.grain_velocities[0] = 5;
    hc_record_plan plan;
    hc_error err;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, &err), HC_OK);
    hc_analysis_extend_plan(s, &plan);
    hc_sim *sim = hc_sim_new(s, &plan, &err);
    assert_non_null(sim);
    hc_collector *col = hc_collector_new(s, hc_sim_system(sim), hc_sim_plan(sim), &err);
    assert_non_null(col);
    feed fd = {col};
    hc_sink sink = {.ctx = &fd, .series = feed_series, .vector = feed_vector};
    assert_int_equal(hc_sim_run(sim, &sink, &err), HC_OK);
    hc_analysis_results *an = NULL;
    assert_int_equal(hc_analysis_run(col, hc_sim_summary(sim), &an, &err), HC_OK);
    json_t *res = hc_results_to_json(s, hc_sim_system(sim), hc_sim_summary(sim), an);
    assert_non_null(res);

    hc_canonical_factors f = {.time = 3.0, .velocity = 5.0, .mass = 7.0};
    f.length = f.time * f.velocity;
    f.energy = f.mass * f.velocity * f.velocity;
    f.force = f.mass * f.velocity / f.time;
    f.impulse = f.mass * f.velocity;
    f.frequency = 1.0 / f.time;
    size_t unknown = 99;
    json_t *out = hc_results_rescale(res, &f, s, hc_sim_system(sim), &unknown);
    assert_non_null(out);
    if (unknown)
        printf("# %zu numbers of results.json without a known unit\n", unknown);
    assert_int_equal(unknown, 0);
    assert_true(fabs(number_at(out, "dt_us", NULL) - 3.0 * number_at(res, "dt_us", NULL)) <
                1e-15);
    assert_true(number_at(out, "steps", NULL) == number_at(res, "steps", NULL));
    assert_true(fabs(number_at(out, "energy", "initial_j") /
                     number_at(res, "energy", "initial_j") - f.energy) < 1e-12);
    assert_true(number_at(out, "energy", "max_rel_error") ==
                number_at(res, "energy", "max_rel_error"));
    assert_true(fabs(number_at(out, "maxwell_boltzmann", "kt_j") /
                     number_at(res, "maxwell_boltzmann", "kt_j") - f.energy) < 1e-12);
    assert_true(fabs(number_at(out, "wall_rebound", "dwell_us") /
                     number_at(res, "wall_rebound", "dwell_us") - f.time) < 1e-12);
    assert_true(number_at(out, "ke_fluctuation", "kappa_final") ==
                number_at(res, "ke_fluctuation", "kappa_final"));
    const json_t *wl = json_object_get(json_object_get(out, "wall_impulse"), "left");
    const json_t *wl0 = json_object_get(json_object_get(res, "wall_impulse"), "left");
    assert_true(fabs(json_number_value(json_object_get(wl, "slope")) /
                     json_number_value(json_object_get(wl0, "slope")) - f.force) < 1e-12);
    /* d_w and R are the derived job's own (here the same spec): overlap_32
     * = D_w F / √R goes with the force */
    assert_true(fabs(json_number_value(json_object_get(wl, "overlap_32")) /
                     json_number_value(json_object_get(wl0, "overlap_32")) - f.force) <
                1e-12);
    assert_non_null(json_object_get(out, "derived"));

    size_t nc = hc_analysis_curve_count(an);
    assert_true(nc >= 6);
    for (size_t i = 0; i < nc; i++) {
        json_t *cj = hc_curve_to_json(hc_analysis_curve(an, i));
        json_t *co = hc_curve_rescale(cj, &f, &unknown);
        assert_non_null(co);
        if (unknown)
            printf("# curve %s: %zu columns without a known unit\n",
                   hc_analysis_curve(an, i)->name, unknown);
        assert_int_equal(unknown, 0);
        json_decref(co);
        json_decref(cj);
    }
    /* Every stream column too. */
    size_t ncols;
    const char *const *cols = hc_sample_columns(&ncols);
    for (size_t c = 0; c < ncols; c++) {
        bool known;
        hc_canonical_factor_of(cols[c], &f, &known);
        assert_true(known);
    }
    bool known;
    assert_true(hc_canonical_factor_of("g17_ke_fraction", &f, &known) == 1.0 && known);
    assert_true(hc_canonical_factor_of("v19_mm_us", &f, &known) == f.velocity && known);
    hc_canonical_factor_of("no_unit_here", &f, &known);
    assert_false(known);

    json_decref(out);
    json_decref(res);
    hc_analysis_results_free(an);
    hc_collector_free(col);
    hc_sim_free(sim);
    free(s);
}

/* Ensembles (issue 14's "ensemble": {replicas K, perturbation eps}):
 * eps is relative, so two ensembles of one canonical form are K pairs of
 * one system: replica r of each (hc_spec_replica, the runner's own rule)
 * has one form, its factors are the ensembles' (the base specs'), and the
 * derived replica agrees with a direct run of it in K(t) over the first
 * 3000 µs within 2× the direct run's own discretisation error.  Both
 * replica modes; K, eps or the mode changed split the form, and an
 * ensemble never shares a single run's. */
static void check_ensemble(hc_replica_mode mode, double d_w)
{
    const int k = 3;
    const double eps = 1e-6;
    hc_spec *a = hct_spec(38, "diamond", 1000, 0, 1e-6);
    hc_spec *b = hct_spec(38, "stainless_steel", 1000, 0, 1e-6);
    if (d_w > 0) {
        /* walls of one D_w in each chain's own units: the ratio a_wall /
         * a_contact must be the same, i.e. D_w/D_grain */
        hct_walls_prefactor(b, d_w);
        double db = hc_contact_d(&b->material, &b->material);
        double da = hc_contact_d(&a->material, &a->material);
        hct_walls_prefactor(a, d_w * da / db);
    }
    double r = canon(a).scales.time_us / canon(b).scales.time_us;
    set_times(b, 3000.0, 1.0, 1.0);
    set_times(a, 3000.0, 1.0, r);
    char single[65];
    snprintf(single, sizeof single, "%s", canon(b).key);
    a->ensemble = b->ensemble =
        (hc_ensemble){.replicas = k, .perturbation = eps, .mode = mode};
    hc_canonical ca = canon(a), cb = canon(b);
    assert_string_equal(ca.key, cb.key);
    assert_string_not_equal(cb.key, single);
    hc_canonical_factors fe;
    hc_canonical_factors_between(&ca.scales, &cb.scales, &fe);

    hc_spec *x = malloc(sizeof *x);
    *x = *b;
    x->ensemble.replicas = k + 1;
    assert_string_not_equal(canon(x).key, cb.key);
    *x = *b;
    x->ensemble.perturbation = 2 * eps;
    assert_string_not_equal(canon(x).key, cb.key);
    *x = *b;
    x->ensemble.mode = mode == HC_REPLICA_NUDGE ? HC_REPLICA_SCALE
                                                : HC_REPLICA_NUDGE;
    assert_string_not_equal(canon(x).key, cb.key);
    free(x);

    hc_spec *ra = malloc(sizeof *ra), *rb = malloc(sizeof *rb);
    hc_error err;
    for (int rep = 0; rep < k; rep++) {
        assert_int_equal(hc_spec_replica(a, mode, rep, eps, ra, &err), HC_OK);
        assert_int_equal(hc_spec_replica(b, mode, rep, eps, rb, &err), HC_OK);
        hc_canonical cra = canon(ra), crb = canon(rb);
        assert_string_equal(cra.key, crb.key);
        if (rep > 0)   /* the nudge is another system: its own key */
            assert_string_not_equal(crb.key, single);
        hc_canonical_factors fr;
        hc_canonical_factors_between(&cra.scales, &crb.scales, &fr);
        assert_true(fabs(fr.time - fe.time) <= 1e-13 * fe.time);
        assert_true(fabs(fr.energy - fe.energy) <= 1e-13 * fe.energy);
        assert_true(fabs(fr.force - fe.force) <= 1e-13 * fe.force);
        char what[96];
        snprintf(what, sizeof what, "ensemble (%s, D_w %g) replica %d",
                 mode == HC_REPLICA_NUDGE ? "nudge" : "scale", d_w, rep);
        check_derived(ra, rb, what);
    }
    free(ra);
    free(rb);
    free(a);
    free(b);
}

static void test_derived_ensemble(void **state)
{
    (void)state;
    check_ensemble(HC_REPLICA_NUDGE, 0);
    check_ensemble(HC_REPLICA_NUDGE, 19.0);
    check_ensemble(HC_REPLICA_SCALE, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_homogeneous_one_system),
        cmocka_unit_test(test_what_splits),
        cmocka_unit_test(test_results_units),
        cmocka_unit_test(test_derived_material),
        cmocka_unit_test(test_derived_kick_speed),
        cmocka_unit_test(test_derived_ensemble),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
