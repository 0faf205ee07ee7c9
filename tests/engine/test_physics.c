/* The engine against analytic mechanics: Hertz collisions, conservation
 * laws, the order of velocity Verlet, and the (rho D)^(2/5) time scaling of
 * homogeneous chains. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>

#include "hc_test_util.h"

#define V0 HC_PAPER_V0_MM_US
#define PI 3.14159265358979323846
/* Int_0^1 dx / sqrt(1 - x^(5/2)): the Hertz collision-time integral
 * (Landau & Lifshitz, Theory of Elasticity, §9: t = 2.94 delta_max / v). */
#define HERTZ_I52 1.4716

static hc_sim *new_sim(const hc_spec *spec, hc_record_plan *plan)
{
    hc_record_plan own;
    if (!plan) {
        assert_int_equal(hc_record_plan_from_spec(spec, &own, NULL), HC_OK);
        plan = &own;
    }
    hc_error err;
    hc_sim *sim = hc_sim_new(spec, plan, &err);
    if (!sim)
        fail_msg("hc_sim_new: %s", err.message);
    return sim;
}

static void two_equal_grains_without_walls_exchange_velocities(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(2, "stainless_steel", 400.0, 0.002, 0);
    hct_walls_absent(s);
    hc_sim *sim = new_sim(s, NULL);
    hc_error err;
    assert_int_equal(hc_sim_run(sim, NULL, &err), HC_OK);
    double v[2];
    assert_int_equal(hc_sim_state(sim, NULL, v), HC_OK);
    /* Equal masses, elastic contact: grain 1 stops, grain 2 leaves at v0. */
    assert_true(fabs(v[0]) < 1e-9 * V0);
    assert_true(fabs(v[1] - V0) < 1e-9 * V0);
    hc_sim_free(sim);
    free(s);
}

/* One steel grain between two steel walls, touching both at rest.  Kicked
 * to the right it compresses the right wall for one Hertz collision time,
 * leaves it at -v0, and at once (it touches both walls at u = 0) compresses
 * the left one: the period is twice the collision time. */
static void one_grain_between_walls_bounces_with_the_hertz_period(void **state)
{
    (void)state;
    const hc_material *st = hc_material_find("stainless_steel");
    double r = 6.0, m = 4.0 / 3.0 * PI * r * r * r * st->density_mg_mm3;
    double d = 0.75 * 2.0 * (1 - st->poisson_ratio * st->poisson_ratio) /
               st->youngs_modulus_gpa;
    double a = 2.0 / (5.0 * d) * sqrt(r);
    double dmax = pow(m * V0 * V0 / (2.0 * a), 0.4);
    double tc = 2.0 * HERTZ_I52 * dmax / V0;

    double dt = tc / 20000.0;
    hc_spec *s = hct_spec(1, "stainless_steel", 2.6 * tc, dt, 0);
    s->record.every_us = dt;
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_error err;
    assert_int_equal(hct_run(s, NULL, &rec, NULL, &err), HC_OK);

    /* First right-wall contact: the run of samples with force_right > 0. */
    size_t i = 0, n = rec.n_samples;
    while (i < n && !(rec.samples[i].force_right > 0))
        i++;
    size_t first = i;
    while (i < n && rec.samples[i].force_right > 0)
        i++;
    size_t last = i - 1;
    double dur = rec.samples[last].t_us - rec.samples[first].t_us + dt;
    assert_true(fabs(dur - tc) / tc < 2e-4);
    /* Rebound at -v0 (elastic), and the wall gave the grain 2 m v0. */
    assert_true(fabs(rec.samples[i].vmax_mm_us - V0) / V0 < 1e-8);
    assert_true(fabs(rec.samples[i].impulse_right - 2.0 * m * V0) /
                    (2.0 * m * V0) < 1e-6);
    /* Then the left wall, for as long: the next right contact starts 2 t_c
     * after the first. */
    while (i < n && !(rec.samples[i].force_right > 0))
        i++;
    assert_true(i < n);
    double period = rec.samples[i].t_us - rec.samples[first].t_us;
    assert_true(fabs(period - 2.0 * tc) / (2.0 * tc) < 2e-4);
    assert_true(fabs(rec.samples[i - 1].impulse_left - 2.0 * m * V0) /
                    (2.0 * m * V0) < 1e-6);
    hct_recorder_finish(&rec);
    free(s);
}

/* The generic power-law path: with contact_exponent 2 the wall contact is a
 * linear spring F = 2 a delta, which holds the grain for half a period,
 * pi sqrt(m / 2a). */
static void linear_contact_lasts_half_a_spring_period(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(1, "stainless_steel", 1, 0, 0);
    s->contact_exponent = 2.0;
    hc_system *sys = hc_system_new(s, NULL);
    assert_non_null(sys);
    double m = sys->mass_mg[0], a = sys->a[1];
    double th = PI * sqrt(m / (2.0 * a));
    hc_system_free(sys);
    double dt = th / 20000.0;
    s->t_end_us = 1.5 * th;
    s->dt_us = dt;
    s->record.every_us = dt;
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_error err;
    assert_int_equal(hct_run(s, NULL, &rec, NULL, &err), HC_OK);
    size_t i = 0;
    while (i < rec.n_samples && !(rec.samples[i].force_right > 0))
        i++;
    size_t first = i;
    while (i < rec.n_samples && rec.samples[i].force_right > 0)
        i++;
    double dur = rec.samples[i - 1].t_us - rec.samples[first].t_us + dt;
    assert_true(fabs(dur - th) / th < 2e-4);
    hct_recorder_finish(&rec);
    free(s);
}

static double max_error_for(double dt)
{
    hc_spec *s = hct_spec(38, "stainless_steel", 3000.0, dt, 0);
    hct_walls_prefactor(s, 19.0);
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_run_summary sum;
    hc_error err;
    assert_int_equal(hct_run(s, NULL, &rec, &sum, &err), HC_OK);
    hct_recorder_finish(&rec);
    free(s);
    return sum.max_rel_error;
}

static void energy_error_quarters_when_dt_halves(void **state)
{
    (void)state;
    double e1 = max_error_for(0.08), e2 = max_error_for(0.04),
           e3 = max_error_for(0.02);
    double r1 = e1 / e2, r2 = e2 / e3;
    if (!(r1 > 3.2 && r1 < 4.8 && r2 > 3.2 && r2 < 4.8))
        fail_msg("error ratios %.3f and %.3f are not 4 +- 20%% (errors %.3g "
                 "%.3g %.3g)",
                 r1, r2, e1, e2, e3);
}

typedef struct momentum_probe {
    double p0, worst;
    double *v;
    const double *m;
    int n;
} momentum_probe;

static int probe_momentum(void *ctx, hc_sim *sim, const hc_progress *pr)
{
    (void)pr;
    momentum_probe *mp = ctx;
    assert_int_equal(hc_sim_state(sim, NULL, mp->v), HC_OK);
    double p = 0;
    for (int i = 0; i < mp->n; i++)
        p += mp->m[i] * mp->v[i];
    double rel = fabs(p - mp->p0) / mp->p0;
    if (rel > mp->worst)
        mp->worst = rel;
    return 0;
}

static void momentum_is_conserved_to_round_off_without_walls(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(38, "stainless_steel", 20000.0, 0.02, 0);
    hct_walls_absent(s);
    /* Mixed masses make the test stronger. */
    s->n_segments = 1;
    s->segments[0] = (hc_segment){10, 14, true, 3.0, true,
                                  *hc_material_find("rubber_hard")};
    hc_sim *sim = new_sim(s, NULL);
    const hc_system *sys = hc_sim_system(sim);
    momentum_probe mp = {sys->mass_mg[0] * V0, 0, calloc(38, sizeof(double)),
                         sys->mass_mg, 38};
    hc_sink sink = {&mp, NULL, NULL, probe_momentum, 1000};
    hc_error err;
    assert_int_equal(hc_sim_run(sim, &sink, &err), HC_OK);
    /* Each step adds dt (F_i - F_{i+1}) / m_i * m_i: the sum telescopes to
     * zero, so only rounding is left. */
    assert_true(mp.worst < 1e-12);
    free(mp.v);
    hc_sim_free(sim);
    free(s);
}

/* m x'' = (5/2) a delta^(3/2) with m ~ rho R^3 and a ~ sqrt(R) / D: at fixed
 * R and v0 the only parameter is rho D, and time scales as (rho D)^(2/5).
 * Two homogeneous chains run with dt and t_end so scaled must give the
 * same v_max(t)/v0 on the scaled clock. */
static void homogeneous_chains_scale_with_rho_d_to_the_two_fifths(void **state)
{
    (void)state;
    const char *soft = "silicone_rubber";
    const hc_material *a = hc_material_find("stainless_steel"),
                      *b = hc_material_find(soft);
    double f = pow(b->density_mg_mm3 * hc_contact_d(b, b) /
                       (a->density_mg_mm3 * hc_contact_d(a, a)),
                   0.4);
    hc_spec *sa = hct_spec(38, "stainless_steel", 2500.0, 0.01, 0);
    hc_spec *sb = hct_spec(38, soft, 2500.0 * f, 0.01 * f, 0);
    sa->record.every_us = 1.0;
    sb->record.every_us = f;
    hct_recorder ra, rb;
    hct_recorder_init(&ra);
    hct_recorder_init(&rb);
    hc_error err;
    assert_int_equal(hct_run(sa, NULL, &ra, NULL, &err), HC_OK);
    assert_int_equal(hct_run(sb, NULL, &rb, NULL, &err), HC_OK);
    assert_int_equal(ra.n_samples, rb.n_samples);
    double worst = 0;
    for (size_t i = 0; i < ra.n_samples; i++) {
        assert_int_equal(ra.samples[i].step, rb.samples[i].step);
        double d = fabs(ra.samples[i].vmax_mm_us - rb.samples[i].vmax_mm_us) / V0;
        if (d > worst)
            worst = d;
    }
    if (!(worst < 1e-9))
        fail_msg("v_max/v0 differ by %.3g on the scaled clock (factor %.4f)",
                 worst, f);
    hct_recorder_finish(&ra);
    hct_recorder_finish(&rb);
    free(sa);
    free(sb);
}

/* A sanity check of the energy bookkeeping: kinetic + potential is the
 * kick's energy at every sample, and the series' total agrees. */
static void total_energy_is_the_kick_energy(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(38, "stainless_steel", 5000.0, 0, 1e-8);
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_run_summary sum;
    hc_error err;
    assert_int_equal(hct_run(s, NULL, &rec, &sum, &err), HC_OK);
    double e0 = 0.5 * 4.0 / 3.0 * PI * 216.0 * 7.82 * V0 * V0;
    assert_true(fabs(sum.initial_energy_j - e0) / e0 < 1e-14);
    for (size_t i = 0; i < rec.n_samples; i++) {
        const hc_sample *x = &rec.samples[i];
        assert_true(fabs(x->kinetic_j + x->potential_j - x->total_j) <= 1e-15 * e0);
        assert_true(fabs(x->total_j - e0) / e0 <= sum.max_rel_error * (1 + 1e-12));
    }
    assert_true(sum.max_rel_error < 1e-8);
    hct_recorder_finish(&rec);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(two_equal_grains_without_walls_exchange_velocities),
        cmocka_unit_test(one_grain_between_walls_bounces_with_the_hertz_period),
        cmocka_unit_test(linear_contact_lasts_half_a_spring_period),
        cmocka_unit_test(energy_error_quarters_when_dt_halves),
        cmocka_unit_test(momentum_is_conserved_to_round_off_without_walls),
        cmocka_unit_test(homogeneous_chains_scale_with_rho_d_to_the_two_fifths),
        cmocka_unit_test(total_energy_is_the_kick_energy),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
