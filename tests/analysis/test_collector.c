/* The collector and driver on a synthetic run with known answers, the
 * record plan they ask for, the bounds of what they keep, and the
 * results.json mapping.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <jansson.h>

#include "analysis/analysis_internal.h"
#include "hertzchain/analysis.h"
#include "json/analysis_json.h"

#define N_GRAINS 40
#define T_END 50000.0

/* 40 steel grains, 30–40 of radius 3 mm (1/8 of the mass), kick at 1,
 * grain 2 listed for velocities. */
static hc_spec *make_spec(void)
{
    hc_spec *s = malloc(sizeof *s);
    hc_spec_init(s);
    s->n = N_GRAINS;
    s->t_end_us = T_END;
    s->n_segments = 1;
    s->segments[0].first = 30;
    s->segments[0].last = 40;
    s->segments[0].has_radius = true;
    s->segments[0].radius_mm = 3.0;
    s->record.n_grain_velocities = 1;
    s->record.grain_velocities[0] = 2;
    return s;
}

/* Only the needs of the selected analyses are added to the plan. */
static void plan_is_extended_by_needs_only(void **state)
{
    (void)state;
    hc_spec *s = make_spec();
    hc_record_plan p;
    s->analyses_given = true;
    s->analyses = HC_ANALYSIS_BIT(HC_ANALYSIS_ERFC_FIT);
    assert_int_equal(hc_record_plan_from_spec(s, &p, NULL), HC_OK);
    hc_record_plan before = p;
    hc_analysis_extend_plan(s, &p);
    /* erfc needs the series only, at the analyses' rate; what is stored
     * is not touched. */
    assert_true(p.series_analysis_every_us ==
                fmin(HC_ANALYSIS_RATE_US, s->record.every_us));
    before.series_analysis_every_us = p.series_analysis_every_us;
    assert_memory_equal(&p, &before, sizeof p);

    s->record.grain_velocities_every_us = 200.0;
    s->analyses = HC_ANALYSIS_BIT(HC_ANALYSIS_DCT) |
                  HC_ANALYSIS_BIT(HC_ANALYSIS_MAXWELL_BOLTZMANN) |
                  HC_ANALYSIS_BIT(HC_ANALYSIS_ERGODICITY);
    assert_int_equal(hc_record_plan_from_spec(s, &p, NULL), HC_OK);
    hc_analysis_extend_plan(s, &p);
    assert_true(p.grains_analysis_every_us <= 50.0); /* Nyquist 10 kHz */
    assert_true(p.grains_every_us == 200.0);         /* stored as asked */
    assert_true(p.late_every_us > 0.0 && p.late_fraction > 0.0);
    assert_true(fabs(p.energies_every_us - T_END / 10000.0) < 1e-12);
    assert_true(p.ke_density_every_us == 0.0);      /* nobody needs it */

    s->analyses_given = false;                      /* default set */
    s->record.grain_velocities_every_us = 1.0;
    assert_int_equal(hc_record_plan_from_spec(s, &p, NULL), HC_OK);
    hc_analysis_extend_plan(s, &p);
    assert_true(p.grains_analysis_every_us == 1.0); /* finer stays */
    assert_true(p.series_analysis_every_us <= 10.0); /* tau/10 */
    unsigned def = hc_analysis_default_set(s);
    assert_true(def & HC_ANALYSIS_BIT(HC_ANALYSIS_DCT));
    s->record.n_grain_velocities = 0;
    s->left.kind = s->right.kind = HC_WALL_ABSENT;
    def = hc_analysis_default_set(s);
    assert_false(def & HC_ANALYSIS_BIT(HC_ANALYSIS_DCT));
    assert_false(def & HC_ANALYSIS_BIT(HC_ANALYSIS_WALL_IMPULSE));
    assert_false(def & HC_ANALYSIS_BIT(HC_ANALYSIS_WALL_REBOUND));
    free(s);
}

/* The decimating buffer never exceeds its bound, always covers every row
 * seen, and its bin means are exact means of consecutive inputs. */
static void buffers_are_bounded(void **state)
{
    (void)state;
    hc__dbuf a, b;
    assert_int_equal(hc__dbuf_init(&a, 1, 1000, HC__DBUF_AVERAGE), 0);
    assert_int_equal(hc__dbuf_init(&b, 1, 1000, HC__DBUF_SUBSAMPLE), 0);
    const size_t total = 1000003;
    for (size_t i = 0; i < total; i++) {
        double x = (double)i;
        assert_int_equal(hc__dbuf_push(&a, &x), 0);
        assert_int_equal(hc__dbuf_push(&b, &x), 0);
        assert_true(a.rows <= 1000 && b.rows <= 1000);
    }
    /* stride 1024 once past 1000*512 inputs: bins of 1024 consecutive i */
    assert_int_equal(a.stride, 1024);
    assert_true(a.rows * a.stride + a.pending == total);
    for (size_t r = 0; r < a.rows; r++)
        assert_true(fabs(a.data[r] - ((double)(r * a.stride) + (double)(a.stride - 1) / 2.0)) < 1e-9);
    for (size_t r = 0; r < b.rows; r++)
        assert_true(b.data[r] == (double)(r * b.stride));
    assert_true((b.rows - 1) * b.stride < total && b.rows * b.stride >= total);
    hc__dbuf_free(&a);
    hc__dbuf_free(&b);
}

typedef struct synth {
    hc_spec *spec;
    hc_system *sys;
    hc_record_plan plan;
    hc_collector *c;
    double kt, f_left, f_right;
    double *energies, *energy_t;    /* every energies row fed */
    size_t energy_rows;
} synth;

/* Feed a collector a synthetic run whose answers are known. */
static void feed(synth *z, unsigned long seed, bool big)
{
    hc_error err;
    z->spec = make_spec();
    z->sys = hc_system_new(z->spec, &err);
    assert_non_null(z->sys);
    assert_int_equal(hc_record_plan_from_spec(z->spec, &z->plan, NULL), HC_OK);
    hc_analysis_extend_plan(z->spec, &z->plan);
    z->c = hc_collector_new(z->spec, z->sys, &z->plan, &err);
    assert_non_null(z->c);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, seed);
    const double E = z->sys->total_energy_j, kv = 5.0 / 9.0 * E;
    z->kt = 2.0 * kv / N_GRAINS;
    z->f_left = 3e-4;
    z->f_right = 5e-4;
    double il = 0.0, ir = 0.0;
    const double dt = big ? 0.25 : 1.0;
    double *v = malloc(N_GRAINS * sizeof *v);
    int64_t steps = (int64_t)(T_END / dt);
    size_t max_rows = (size_t)(T_END / z->plan.energies_every_us) + 2;
    z->energies = malloc(max_rows * N_GRAINS * sizeof *z->energies);
    z->energy_t = malloc(max_rows * sizeof *z->energy_t);
    z->energy_rows = 0;
    for (int64_t k = 0; k <= steps; k++) {
        double t = (double)k * dt;
        hc_sample s = {0};
        s.step = k;
        s.t_us = t;
        s.kinetic_j = kv * (1.0 + 0.2 * sin(2.0 * M_PI * t / 20.0));
        s.total_j = E;
        s.potential_j = E - s.kinetic_j;
        s.vmax_mm_us = hc_erfc_model(t, 2e-5, 15000.0, 5000.0, 1e-5) +
                       gsl_ran_gaussian(rng, 2e-6);
        s.contacts_grain_grain = 30 + (int)(k % 3);
        s.contacts_grain_wall = 1;
        s.force_left = z->f_left * (1.0 + 0.3 * sin(2.0 * M_PI * t / 10.0));
        double x = (t - 1000.0) / 1600.0;
        s.force_right = x > 0.0 && x < 1.0 ? 2e-3 * sin(M_PI * x)
                        : t >= 10000.0 ? z->f_right : 0.0;
        il += s.force_left * dt;
        ir += s.force_right * dt;
        s.impulse_left = il;
        s.impulse_right = ir;
        assert_int_equal(hc_collector_series(z->c, &s), 0);
        if (fmod(t, z->plan.grains_every_us) == 0.0) {
            double g = 0.01 * cos(2.0 * M_PI * 1500e-6 * t);
            assert_int_equal(hc_collector_vector(z->c, HC_STREAM_GRAIN_VELOCITIES, k,
                                                 t, &g, 1), 0);
        }
        if (t >= 45000.0 && fmod(t, 5.0) == 0.0) {   /* 1001 snapshots */
            for (int i = 0; i < N_GRAINS; i++)
                v[i] = gsl_ran_gaussian(rng, sqrt(z->kt)) / sqrt(z->sys->mass_mg[i]);
            assert_int_equal(hc_collector_vector(z->c, HC_STREAM_LATE_VELOCITIES, k, t,
                                                 v, N_GRAINS), 0);
        }
        if (fmod(t, z->plan.energies_every_us) == 0.0) {
            for (int i = 0; i < N_GRAINS; i++)
                v[i] = gsl_ran_exponential(rng, E / N_GRAINS);
            memcpy(z->energies + z->energy_rows * N_GRAINS, v, N_GRAINS * sizeof *v);
            z->energy_t[z->energy_rows++] = t;
            assert_int_equal(hc_collector_vector(z->c, HC_STREAM_GRAIN_ENERGIES, k, t,
                                                 v, N_GRAINS), 0);
        }
    }
    free(v);
    gsl_rng_free(rng);
}

static void unfeed(synth *z)
{
    hc_collector_free(z->c);
    hc_system_free(z->sys);
    free(z->spec);
    free(z->energies);
    free(z->energy_t);
}

/* Every section of the default set comes out with the answer put in. */
static void collector_recovers_a_synthetic_run(void **state)
{
    (void)state;
    synth z;
    feed(&z, 8, false);
    hc_analysis_results *r = NULL;
    hc_error err;
    hc_run_summary sum = {0};
    assert_int_equal(hc_analysis_run(z.c, &sum, &r, &err), HC_OK);
    assert_int_equal(r->computed, hc_analysis_default_set(z.spec));

    const hc_erfc_fit_result *e = &r->erfc_fit;
    assert_true(e->converged);
    assert_true(fabs(e->tau_star_us - 15000.0) < 3.0 * e->stderr_tau_star_us);
    assert_true(fabs(e->sigma_us - 5000.0) < 3.0 * e->stderr_sigma_us);

    assert_true(fabs(r->ke_fluctuation.kappa_final - 0.2 / sqrt(2.0)) < 1e-9);
    assert_int_equal(r->ke_fluctuation.intervals, 500);
    assert_true(fabs(r->energy_partition.ke_fraction - 5.0 / 9.0) < 1e-3);
    assert_true(fabs(r->contacts.grain_grain_mean - 31.0) < 1e-3);
    assert_true(fabs(r->contacts.grain_wall_mean - 1.0) < 1e-12);

    const hc_maxwell_boltzmann_result *mb = &r->maxwell_boltzmann;
    /* Mixed masses: one temperature in sqrt(m) v. */
    assert_true(fabs(mb->kt_j / z.kt - 1.0) < 0.03);
    assert_true(fabs(mb->ke_ratio - 1.0) < 0.05);
    assert_int_equal(mb->snapshots, 1001);

    const hc_wall_impulse_side *L = &r->wall_impulse.left, *R = &r->wall_impulse.right;
    assert_true(fabs(L->slope / z.f_left - 1.0) < 1e-3);
    assert_true(fabs(L->mean_force / z.f_left - 1.0) < 1e-3);
    assert_true(fabs(R->slope / z.f_right - 1.0) < 1e-9);
    assert_true(fabs(R->overlap_32 - z.sys->d[N_GRAINS] * R->slope /
                                       sqrt(z.sys->radius_mm[N_GRAINS - 1])) < 1e-15);

    const hc_wall_rebound_result *w = &r->wall_rebound;
    assert_int_equal(w->wall, 1);
    assert_true(fabs(w->dwell_us - 1600.0 * (1.0 - 2.0 * asin(0.1) / M_PI)) < 1.0);

    assert_int_equal(r->n_dct, 1);
    assert_int_equal(r->dct[0].grain, 2);
    assert_true(fabs(r->dct[0].peak_hz - 3000.0) < 5.0);   /* v^2: twice 1500 Hz */

    /* The streamed Omega is the array function's on every row fed (its
     * 1/t decay is tested with many grains in test_measures.c). */
    double *om = malloc(z.energy_rows * sizeof *om);
    assert_int_equal(hc_ergodicity_omega(z.energies, z.energy_rows, N_GRAINS, om), HC_OK);
    hc_ergodicity_result er = {.grains = N_GRAINS};
    assert_int_equal(hc_ergodicity_exponent(z.energy_t, om, z.energy_rows, &er), HC_OK);
    assert_int_equal(r->ergodicity.points, z.energy_rows);
    assert_true(fabs(r->ergodicity.exponent - er.exponent) < 1e-9);
    assert_true(fabs(r->ergodicity.omega_final / om[z.energy_rows - 1] - 1.0) < 1e-12);
    free(om);

    const char *names[] = {"erfc_fit", "ke_fluctuation", "maxwell_boltzmann",
                           "wall_impulse_left", "wall_impulse_right", "wall_rebound",
                           "dct_grain_2", "ergodicity"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        const hc_curve *c = hc_analysis_curve_find(r, names[i]);
        if (!c)
            fail_msg("curve %s missing", names[i]);
        assert_true(c->nrows > 0 && c->ncols >= 2);
        assert_true(strstr(c->columns[0], "_") != NULL);   /* carries a unit */
    }
    assert_int_equal(hc_analysis_curve_count(r), 8);
    assert_null(hc_analysis_curve(r, 8));
    hc_analysis_results_free(r);
    unfeed(&z);
}

/* A 4x finer series of the same run: the collector keeps at most its
 * bound and the answers do not change. */
static void collector_is_bounded_on_long_runs(void **state)
{
    (void)state;
    synth z;
    feed(&z, 8, true);
    assert_true(z.c->vmax.rows <= HC__VMAX_CAP);
    assert_true(z.c->impulse.rows <= HC__IMPULSE_CAP);
    hc_analysis_results *r = NULL;
    hc_error err;
    assert_int_equal(hc_analysis_run(z.c, NULL, &r, &err), HC_OK);
    assert_true(r->erfc_fit.converged);
    assert_true(fabs(r->erfc_fit.tau_star_us - 15000.0) < 3.0 * r->erfc_fit.stderr_tau_star_us);
    assert_true(fabs(r->ke_fluctuation.kappa_final - 0.2 / sqrt(2.0)) < 1e-9);
    hc_analysis_results_free(r);
    unfeed(&z);
}

/* The results.json sections: fixed keys, numbers equal to the structs,
 * a failed section says so and gives no numbers, non-finite is null. */
static void results_json_sections(void **state)
{
    (void)state;
    synth z;
    feed(&z, 9, false);
    hc_analysis_results *r = NULL;
    hc_error err;
    assert_int_equal(hc_analysis_run(z.c, NULL, &r, &err), HC_OK);
    json_t *o = json_object();
    assert_int_equal(hc_analysis_results_add_json(r, o), 0);
    const char *paths[][3] = {
        {"erfc_fit", "v_a_mm_us", NULL}, {"erfc_fit", "tau_star_us", NULL},
        {"erfc_fit", "sigma_us", NULL}, {"erfc_fit", "v_b_mm_us", NULL},
        {"erfc_fit", "r2", NULL}, {"erfc_fit", "converged", NULL},
        {"erfc_fit", "stderr", "sigma_us"}, {"erfc_fit", "points", NULL},
        {"ke_fluctuation", "interval_us", NULL}, {"ke_fluctuation", "kappa_final", NULL},
        {"energy_partition", "ke_fraction", NULL}, {"energy_partition", "virial", NULL},
        {"maxwell_boltzmann", "kt_j", NULL}, {"maxwell_boltzmann", "ke_from_kt_j", NULL},
        {"maxwell_boltzmann", "ke_mean_j", NULL}, {"maxwell_boltzmann", "ks_statistic", NULL},
        {"contacts", "grain_grain_mean", NULL}, {"contacts", "grain_wall_std", NULL},
        {"wall_impulse", "left", "slope"}, {"wall_impulse", "right", "mean_force"},
        {"wall_impulse", "right", "overlap_32"}, {"wall_rebound", "arrival_us", NULL},
        {"wall_rebound", "dwell_us", NULL}, {"ergodicity", "exponent", NULL},
    };
    for (size_t i = 0; i < sizeof paths / sizeof paths[0]; i++) {
        json_t *v = json_object_get(o, paths[i][0]);
        for (int k = 1; k < 3 && paths[i][k] && v; k++)
            v = json_object_get(v, paths[i][k]);
        if (!v || json_is_null(v))
            fail_msg("results.json lacks %s.%s%s%s", paths[i][0], paths[i][1],
                     paths[i][2] ? "." : "", paths[i][2] ? paths[i][2] : "");
    }
    assert_true(json_real_value(json_object_get(json_object_get(o, "erfc_fit"),
                                                "tau_star_us")) == r->erfc_fit.tau_star_us);
    json_t *dct = json_object_get(o, "dct");
    assert_true(json_is_array(dct) && json_array_size(dct) == 1);
    json_t *d0 = json_array_get(dct, 0);
    assert_int_equal(json_integer_value(json_object_get(d0, "grain")), 2);
    assert_true(json_is_real(json_object_get(d0, "peak_hz")));
    assert_true(json_array_size(json_object_get(d0, "bands")) >= 1);
    json_decref(o);

    /* A fit that did not converge: converged false, no numbers. */
    hc__status_set(&r->erfc_fit.status, HC_ENOCONVERGE, "erfc_fit: test");
    r->erfc_fit.converged = false;
    r->energy_partition.ke_fraction = NAN;
    o = json_object();
    assert_int_equal(hc_analysis_results_add_json(r, o), 0);
    json_t *ef = json_object_get(o, "erfc_fit");
    assert_true(json_is_false(json_object_get(ef, "converged")));
    assert_true(json_is_false(json_object_get(ef, "computed")));
    assert_string_equal(json_string_value(json_object_get(ef, "error")), "HC_ENOCONVERGE");
    assert_null(json_object_get(ef, "tau_star_us"));
    assert_true(json_is_null(json_object_get(json_object_get(o, "energy_partition"),
                                             "ke_fraction")));
    json_decref(o);
    hc_analysis_results_free(r);
    unfeed(&z);
}

/* Misuse is an error naming what is wrong, never a crash. */
static void bad_input_is_reported(void **state)
{
    (void)state;
    hc_error err;
    hc_spec *s = make_spec();
    hc_system *sys = hc_system_new(s, &err);
    assert_non_null(sys);
    hc_record_plan p;
    assert_int_equal(hc_record_plan_from_spec(s, &p, NULL), HC_OK);
    assert_null(hc_collector_new(NULL, sys, &p, &err));
    assert_int_equal(err.code, HC_EINVAL);
    assert_non_null(strstr(err.message, "NULL"));
    s->n = 12;      /* not the system's 40 grains */
    assert_null(hc_collector_new(s, sys, &p, &err));
    assert_int_equal(err.code, HC_EINVAL);
    assert_string_equal(err.field, "/chain/n");
    hc_analysis_results *r = (hc_analysis_results *)&err;
    assert_int_equal(hc_analysis_run(NULL, NULL, &r, &err), HC_EINVAL);
    hc_analysis_results_free(NULL);
    hc_collector_free(NULL);
    assert_int_equal(hc_analysis_curve_count(NULL), 0);
    hc_system_free(sys);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(plan_is_extended_by_needs_only),
        cmocka_unit_test(buffers_are_bounded),
        cmocka_unit_test(collector_recovers_a_synthetic_run),
        cmocka_unit_test(collector_is_bounded_on_long_runs),
        cmocka_unit_test(results_json_sections),
        cmocka_unit_test(bad_input_is_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
