/* The integrators against physics (issue 15, item 2): the Blanes–Moan
 * scheme is 4th order where the force is smooth, both schemes are
 * time-reversible and give the elastic exchange of a two-body Hertz
 * collision, and on a Hertz chain -- where the force delta^(3/2) is not
 * smooth at contact onset -- the order it shows is measured, not assumed.
 *
 * Measured (gcc -O3, x86-64): on a two-body collision with p = 5 (force
 * C^3 at onset) the energy error falls as dt^4.0 (Blanes–Moan) and dt^2.0
 * (Verlet); on the reference chain (steel, N = 38, D_w = 19, 300 contact
 * times) Blanes–Moan's falls as dt^2.5 over dt = t_c/20 … t_c/320. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hc_test_util.h"

#define V0 HC_PAPER_V0_MM_US

/* Two equal steel grains, no walls, grain 1 kicked: one collision. */
static hc_spec *two_body(double p, double v0)
{
    hc_spec *s = hct_spec(2, "stainless_steel", 1.0, 0, 1e-6);
    hct_walls_absent(s);
    s->contact_exponent = p;
    s->kicks[0].velocity_mm_us = v0;
    return s;
}

static double collision_time(const hc_spec *s, double v0)
{
    hc_system *sys = hc_system_new(s, NULL);
    assert_non_null(sys);
    double tc = hc_system_contact_time_us(sys, 1, v0);
    hc_system_free(sys);
    assert_true(tc > 0 && isfinite(tc));
    return tc;
}

/* Run s at dt with integrator; the max relative energy error, the final
 * velocities into v (may be NULL). */
static double run_at(hc_spec *s, double dt, int integrator, double *v)
{
    s->dt_us = dt;
    s->tolerance = 0;
    s->integrator = integrator;
    s->record.every_us = fmax(1.0, dt);
    hc_record_plan plan;
    hc_error err;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, &err), HC_OK);
    hc_sim *sim = hc_sim_new(s, &plan, &err);
    if (!sim)
        fail_msg("%s", err.message);
    if (hc_sim_run(sim, NULL, &err) != HC_OK)
        fail_msg("%s", err.message);
    if (v)
        assert_int_equal(hc_sim_state(sim, NULL, v), HC_OK);
    double e = hc_sim_summary(sim)->max_rel_error;
    hc_sim_free(sim);
    return e;
}

/* The slope of log(error) against log(dt) over dt = tc/f0 … tc/(f0 2^k). */
static double observed_order(hc_spec *s, double tc, double f0, int k,
                             int integrator, const char *what)
{
    double e0 = run_at(s, tc / f0, integrator, NULL), e = e0;
    for (int i = 1; i <= k; i++) {
        e = run_at(s, tc / (f0 * ldexp(1.0, i)), integrator, NULL);
        assert_true(e > 0);
    }
    double q = log(e0 / e) / (k * log(2.0));
    printf("# %s, %s: energy error %.3g at dt = t_c/%g, %.3g at t_c/%g: "
           "order %.2f\n", what, hc_integrator_name(integrator), e0, f0, e,
           f0 * ldexp(1.0, k), q);
    return q;
}

static void blanes_moan_is_fourth_order_where_the_force_is_smooth(void **state)
{
    (void)state;
    /* p = 5: F ~ delta^4 is C^3 at contact onset, smooth enough for the
     * 4th-order error expansion; a faster kick keeps the collision short. */
    const double v0 = 0.01;
    hc_spec *s = two_body(5.0, v0);
    double tc = collision_time(s, v0);
    s->t_end_us = 1.5 * tc;
    double q4 = observed_order(s, tc, 20, 3, HC_INTEGRATOR_BLANES_MOAN4,
                               "two-body collision, p = 5");
    double q2 = observed_order(s, tc, 20, 3, HC_INTEGRATOR_VERLET,
                               "two-body collision, p = 5");
    assert_true(q4 > 3.7 && q4 < 4.5);
    assert_true(q2 > 1.8 && q2 < 2.2);
    free(s);
}

static void a_hertz_collision_exchanges_the_velocities(void **state)
{
    (void)state;
    /* Equal masses, elastic contact: grain 1 stops, grain 2 leaves at v0
     * (restitution 1, momentum and energy conserved).  Both schemes are
     * symmetric, so the exchange is exact up to their error at the end of
     * contact; at dt = t_c/100 that is below 1e-6 of v0 (measured: Verlet
     * 1.5e-7, Blanes–Moan below 1e-9). */
    hc_spec *s = two_body(2.5, V0);
    double tc = collision_time(s, V0);
    s->t_end_us = 2.0 * tc;
    for (int i = 0; i < HC_INTEGRATOR_COUNT; i++) {
        double v[2];
        double e = run_at(s, tc / 100, i, v);
        printf("# collision, %s: v1/v0 = %.3g, v2/v0 - 1 = %.3g, energy "
               "error %.3g\n", hc_integrator_name(i), v[0] / V0,
               v[1] / V0 - 1, e);
        assert_true(fabs(v[0]) < 1e-6 * V0);
        assert_true(fabs(v[1] - V0) < 1e-6 * V0);
    }
    free(s);
}

/* Reverse the velocities of a sim whose contacts are all open (F = 0, so
 * w = v exactly): the checkpoint is the header, u, then w. */
static int reverse_at(void *ctx, hc_sim *sim, const hc_progress *p)
{
    (void)p;
    int *reversed = ctx;
    if (*reversed)
        return 0;
    size_t size = hc_sim_checkpoint_size(sim);
    unsigned char *ck = malloc(size);
    assert_non_null(ck);
    assert_int_equal(hc_sim_checkpoint_save(sim, ck, size), HC_OK);
    size_t n = (size_t)hc_sim_system(sim)->n;
    double *w = (double *)(void *)(ck + size - n * sizeof(double));
    for (size_t i = 0; i < n; i++)
        w[i] = -w[i];
    hc_error err;
    assert_int_equal(hc_sim_checkpoint_load(sim, ck, size, &err), HC_OK);
    free(ck);
    *reversed = 1;
    return 0;
}

static void both_schemes_are_time_reversible(void **state)
{
    (void)state;
    /* Through a whole collision and back: run K steps (the grains collide
     * and separate), reverse every velocity, run K more.  A symmetric
     * scheme retraces its steps, so the grains are back where they started
     * (u = 0) with the kick reversed, up to round-off -- however coarse
     * the step. */
    hc_spec *s = two_body(2.5, V0);
    double tc = collision_time(s, V0);
    for (int i = 0; i < HC_INTEGRATOR_COUNT; i++) {
        double dt = tc / 20;
        int64_t k = (int64_t)ceil(2.0 * tc / dt);
        s->dt_us = dt;
        s->tolerance = 0;
        s->integrator = i;
        s->t_end_us = 2.0 * (double)k * dt;
        s->record.every_us = dt;
        hc_record_plan plan;
        hc_error err;
        assert_int_equal(hc_record_plan_from_spec(s, &plan, &err), HC_OK);
        hc_sim *sim = hc_sim_new(s, &plan, &err);
        assert_non_null(sim);
        assert_int_equal(hc_sim_summary(sim)->steps, 2 * k);
        int reversed = 0;
        hc_sink sink = {&reversed, NULL, NULL, reverse_at, k};
        assert_int_equal(hc_sim_run(sim, &sink, &err), HC_OK);
        assert_true(reversed);
        double u[2], v[2];
        assert_int_equal(hc_sim_state(sim, u, v), HC_OK);
        /* the largest overlap, for scale */
        double dmax = pow(0.25 * hc_sim_system(sim)->mass_mg[0] * V0 * V0 /
                              hc_sim_system(sim)->a[1],
                          0.4);
        printf("# reversed, %s: |u|/delta_max = %.3g, %.3g; v/v0 = %.17g, "
               "%.3g\n", hc_integrator_name(i), fabs(u[0]) / dmax,
               fabs(u[1]) / dmax, v[0] / V0, v[1] / V0);
        assert_true(fabs(u[0]) < 1e-9 * dmax && fabs(u[1]) < 1e-9 * dmax);
        assert_true(fabs(v[0] + V0) < 1e-12 * V0 && fabs(v[1]) < 1e-12 * V0);
        hc_sim_free(sim);
    }
    free(s);
}

static void the_order_on_a_hertz_chain_is_measured(void **state)
{
    (void)state;
    /* The reference chain: contacts open and close all the time, and the
     * third derivative of delta^(3/2) is infinite at onset, so the
     * 4th-order expansion does not hold there.  What the rule may rely on:
     * the error still falls faster than Verlet's (order > 2), and at equal
     * force evaluations (dt 6x Verlet's) it is the smaller. */
    hc_spec *s = hct_spec(38, "stainless_steel", 1.0, 0, 1e-6);
    hct_walls_prefactor(s, 19.0);
    hc_system *sys = hc_system_new(s, NULL);
    double tc;
    hc_dt_for_tolerance(sys, s, 1e-6, &tc, NULL);
    hc_system_free(sys);
    s->t_end_us = 300 * tc;
    double q = observed_order(s, tc, 20, 4, HC_INTEGRATOR_BLANES_MOAN4,
                              "steel N = 38, D_w = 19");
    assert_true(q > 2.2 && q < 4.5);
    double e_bm = run_at(s, tc / 80, HC_INTEGRATOR_BLANES_MOAN4, NULL);
    double e_vv = run_at(s, tc / 480, HC_INTEGRATOR_VERLET, NULL);
    printf("# equal force evaluations (480 per t_c): blanes_moan4 %.3g, "
           "verlet %.3g\n", e_bm, e_vv);
    assert_true(e_bm < e_vv);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(blanes_moan_is_fourth_order_where_the_force_is_smooth),
        cmocka_unit_test(a_hertz_collision_exchanges_the_velocities),
        cmocka_unit_test(both_schemes_are_time_reversible),
        cmocka_unit_test(the_order_on_a_hertz_chain_is_measured),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
