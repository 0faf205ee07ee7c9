/* Numerical stability at the extremes: every material, very hard and very
 * soft walls, tiny and huge kicks, one grain, two grains and 100000 grains.
 * Every case states its outcome and fails otherwise: a tolerance-chosen dt
 * MEETS its tolerance (max relative energy error <= tolerance, never NaN);
 * a given dt far beyond a collision FAILS clearly (HC_EUNSTABLE on
 * /dt_us, the message naming the stiffest contact and a dt that works,
 * nothing non-finite recorded). */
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

/* Every recorded number is finite. */
static void assert_all_finite(const hct_recorder *rec)
{
    for (size_t i = 0; i < rec->n_samples; i++) {
        const hc_sample *x = &rec->samples[i];
        double v[] = {x->t_us, x->kinetic_j, x->potential_j, x->total_j,
                      x->vmax_mm_us, x->force_left, x->force_right,
                      x->impulse_left, x->impulse_right};
        for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
            assert_true(isfinite(v[k]));
    }
}

/* Run s for about contact_times natural contact times (when the spec has a
 * contact); it must meet its tolerance. */
static void expect_meets_tolerance(hc_spec *s, double contact_times,
                                   const char *what)
{
    hc_system *sys = hc_system_new(s, NULL);
    assert_non_null(sys);
    double tc;
    assert_true(hc_dt_for_tolerance(sys, s, s->tolerance, &tc, NULL) > 0);
    hc_system_free(sys);
    if (isfinite(tc))
        s->t_end_us = contact_times * tc;
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_run_summary sum;
    hc_error err;
    int rc = hct_run(s, NULL, &rec, &sum, &err);
    assert_all_finite(&rec);
    if (rc != HC_OK)
        fail_msg("%s: expected to meet tolerance %.3g, failed with %s: %s",
                 what, s->tolerance, hc_status_name(rc), err.message);
    if (!(sum.max_rel_error <= s->tolerance))
        fail_msg("%s: max error %.3g above tolerance %.3g", what,
                 sum.max_rel_error, s->tolerance);
    printf("# %s: met, max error %.3g (%.3f of tol)\n", what,
           sum.max_rel_error, sum.max_rel_error / s->tolerance);
    hct_recorder_finish(&rec);
}

/* Run s, whose given dt_us is far beyond a collision: it must fail as
 * unstable on /dt_us, the message naming contact (the stiffest) and a
 * usable dt_us, with nothing non-finite sent to the sink. */
static void expect_fails_clearly(hc_spec *s, const char *contact,
                                 const char *what)
{
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_error err;
    int rc = hct_run(s, NULL, &rec, NULL, &err);
    assert_all_finite(&rec);
    if (rc != HC_EUNSTABLE)
        fail_msg("%s: expected HC_EUNSTABLE, got %s", what,
                 hc_status_name(rc));
    assert_string_equal(err.field, "/dt_us");
    if (!strstr(err.message, contact) || !strstr(err.message, "dt_us <="))
        fail_msg("%s: the message should name %s and a dt_us <= …: %s",
                 what, contact, err.message);
    printf("# %s: failed clearly: %s\n", what, err.message);
    hct_recorder_finish(&rec);
}

static void every_material_meets_its_tolerance(void **state)
{
    (void)state;
    size_t count;
    const hc_material *t = hc_material_table(&count);
    for (size_t i = 0; i < count; i++) {
        hc_spec *s = hct_spec(38, t[i].name, 1, 0, 1e-6);
        expect_meets_tolerance(s, 300, t[i].name);
        free(s);
    }
}

static void very_hard_and_very_soft_walls_meet_their_tolerance(void **state)
{
    (void)state;
    const double dw[] = {0.0041, 75, 1000};
    for (size_t i = 0; i < 3; i++) {
        char what[64];
        snprintf(what, sizeof what, "steel, D_w = %g", dw[i]);
        hc_spec *s = hct_spec(38, "stainless_steel", 1, 0, 1e-6);
        hct_walls_prefactor(s, dw[i]);
        expect_meets_tolerance(s, 600, what);
        free(s);
    }
}

static void tiny_and_huge_kicks_meet_their_tolerance(void **state)
{
    (void)state;
    const double v[] = {1e-9, 1e-1};
    for (size_t i = 0; i < 2; i++) {
        char what[64];
        snprintf(what, sizeof what, "steel, v0 = %g mm/us", v[i]);
        hc_spec *s = hct_spec(38, "stainless_steel", 1, 0, 1e-6);
        s->kicks[0].velocity_mm_us = v[i];
        expect_meets_tolerance(s, 300, what);
        free(s);
    }
}

static void one_two_and_a_hundred_thousand_grains(void **state)
{
    (void)state;
    const int n[] = {1, 2, 100000};
    const double times[] = {300, 300, 5};
    for (size_t i = 0; i < 3; i++) {
        char what[64];
        snprintf(what, sizeof what, "steel, N = %d", n[i]);
        hc_spec *s = hct_spec(n[i], "stainless_steel", 1, 0, 1e-6);
        s->record.every_us = 10.0;
        expect_meets_tolerance(s, times[i], what);
        free(s);
    }
}

/* A single free grain (no walls, N = 1) has no contact at all: it flies at
 * v0 and the energy is exactly conserved. */
static void a_free_grain_flies_straight(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(1, "stainless_steel", 1000, 0, 1e-8);
    hct_walls_absent(s);
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_run_summary sum;
    hc_error err;
    assert_int_equal(hct_run(s, NULL, &rec, &sum, &err), HC_OK);
    assert_true(sum.max_rel_error == 0);
    assert_true(rec.samples[rec.n_samples - 1].vmax_mm_us == HC_PAPER_V0_MM_US);
    hct_recorder_finish(&rec);
    free(s);
}

/* A dt far beyond the contact time is refused at run time with the clear
 * error, before any non-finite number reaches the sink: in a steel chain
 * between steel walls, where the grain pair is the stiffest contact (half
 * the mass of a grain against a wall of the same material), and between
 * very hard walls (D_w = 0.0041, below steel's D = 0.0071 and with the
 * wall's infinite radius), where the wall contact is. */
static void a_step_longer_than_a_collision_fails_with_a_usable_dt(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(38, "stainless_steel", 5000, 40.0, 0);
    s->record.every_us = 40.0;
    expect_fails_clearly(s, "grain 1–grain 2", "steel, dt_us = 40");
    free(s);
    s = hct_spec(38, "stainless_steel", 5000, 40.0, 0);
    s->record.every_us = 40.0;
    hct_walls_prefactor(s, 0.0041);
    expect_fails_clearly(s, "left wall–grain 1",
                         "steel, D_w = 0.0041, dt_us = 40");
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_material_meets_its_tolerance),
        cmocka_unit_test(very_hard_and_very_soft_walls_meet_their_tolerance),
        cmocka_unit_test(tiny_and_huge_kicks_meet_their_tolerance),
        cmocka_unit_test(one_two_and_a_hundred_thousand_grains),
        cmocka_unit_test(a_free_grain_flies_straight),
        cmocka_unit_test(a_step_longer_than_a_collision_fails_with_a_usable_dt),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
