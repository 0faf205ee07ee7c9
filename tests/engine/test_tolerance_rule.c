/* The tolerance rule (issue 15): with "integrator": "auto" and
 * "precision": "auto" the engine picks integrator, precision and dt for a
 * requested tolerance, and the run it picked must meet that tolerance on
 * the reference chain and every extreme of the Pareto benchmark (diamond,
 * silicone rubber, D_w = 0.0041 and 75, v0 = 1e-9 and 1e-1 mm/us,
 * N = 1e5).  The runs are shortened (60 natural contact times, 20 and 10
 * at 1e-10 and 1e-12; N = 1e5: one, at 1e-4 … 1e-8) so that the suite
 * stays fast; they still
 * hold several collisions per contact, which is where the energy error
 * peaks.  The summary must say the rule chose, and name what it chose. */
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

typedef struct scene {
    const char *name, *material;
    double d_w, v0;
    int n;
} scene;

static const scene scenes[] = {
    {"reference", "stainless_steel", 19, HC_PAPER_V0_MM_US, 38},
    {"diamond", "diamond", 19, HC_PAPER_V0_MM_US, 38},
    {"silicone rubber", "silicone_rubber", 19, HC_PAPER_V0_MM_US, 38},
    {"D_w = 0.0041", "stainless_steel", 0.0041, HC_PAPER_V0_MM_US, 38},
    {"D_w = 75", "stainless_steel", 75, HC_PAPER_V0_MM_US, 38},
    {"v0 = 1e-9", "stainless_steel", 19, 1e-9, 38},
    {"v0 = 1e-1", "stainless_steel", 19, 1e-1, 38},
    {"N = 1e5", "stainless_steel", 19, HC_PAPER_V0_MM_US, 100000},
};

static hc_spec *spec_of(const scene *sc, double tol)
{
    hc_spec *s = hct_spec(sc->n, sc->material, 1.0, 0, tol);
    hct_walls_prefactor(s, sc->d_w);
    s->kicks[0].velocity_mm_us = sc->v0;
    s->integrator = HC_CHOICE_AUTO;
    s->precision = HC_CHOICE_AUTO;
    return s;
}

static void check(const scene *sc, double tol, double contact_times)
{
    hc_spec *s = spec_of(sc, tol);
    hc_system *sys = hc_system_new(s, NULL);
    assert_non_null(sys);
    double tc;
    hc_dt_for_tolerance(sys, s, tol, &tc, NULL);
    s->t_end_us = contact_times * tc;
    hc_settings set;
    assert_int_equal(hc_choose_settings(sys, s, &set), HC_OK);
    hc_system_free(sys);
    assert_true(set.chosen && set.meets_tolerance);
    /* the series every t_c/20 at most: a long series costs more than the
     * integration in the soft scenes */
    s->record.every_us = fmax(1.0, floor(set.t_contact_min_us / 20));
    hc_record_plan plan;
    hc_error err;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, &err), HC_OK);
    hc_sim *sim = hc_sim_new(s, &plan, &err);
    if (!sim)
        fail_msg("%s tol %g: %s", sc->name, tol, err.message);
    int rc = hc_sim_run(sim, NULL, &err);
    if (rc)
        fail_msg("%s tol %g: %s", sc->name, tol, err.message);
    const hc_run_summary *sum = hc_sim_summary(sim);
    printf("# %-16s tol %-6g -> %-12s %-11s dt %.4g us (t_c %.4g us): "
           "max error %.3g (%.3f of tol)\n",
           sc->name, tol, hc_integrator_name(sum->integrator),
           hc_precision_name(sum->precision), sum->dt_us,
           sum->t_contact_min_us, sum->max_rel_error,
           sum->max_rel_error / tol);
    assert_true(sum->settings_chosen);
    assert_int_equal(sum->integrator, set.integrator);
    assert_int_equal(sum->precision, set.precision);
    if (!(sum->max_rel_error <= tol))
        fail_msg("%s: the rule chose %s/%s dt = %g us for tolerance %g and "
                 "the run reached %.3g",
                 sc->name, hc_integrator_name(sum->integrator),
                 hc_precision_name(sum->precision), sum->dt_us, tol,
                 sum->max_rel_error);
    hc_sim_free(sim);
    free(s);
}

static void the_rule_meets_its_tolerance_on_every_pareto_scene(void **state)
{
    (void)state;
    const double tols[] = {1e-4, 1e-6, 1e-8, 1e-10, 1e-12};
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
        bool big = scenes[i].n > 1000;
        /* the tightest tolerances over fewer contact times: their steps
         * are 30 and 200 times finer */
        const double times[] = {60, 60, 60, 20, 10};
        for (size_t t = 0; t < (big ? 3u : 5u); t++)
            check(&scenes[i], tols[t], big ? 1.0 : times[t]);
    }
}

static void compensated_precision_is_chosen_when_round_off_would_not_fit(void **state)
{
    (void)state;
    /* A tolerance of 1e-12 over a long run: plain updates would add a
     * round-off random walk of about eps sqrt(stages x steps), which the
     * rule predicts to pass a tenth of the tolerance, so it must pay for
     * the compensated updates -- and a short run at the same tolerance
     * must not. */
    hc_spec *s = spec_of(&scenes[0], 1e-12);
    s->t_end_us = 100000;
    hc_system *sys = hc_system_new(s, NULL);
    hc_settings set;
    assert_int_equal(hc_choose_settings(sys, s, &set), HC_OK);
    printf("# 1e-12 over 100000 us: %s %s dt %.4g us, %lld steps, predicted "
           "round-off %.3g\n", hc_integrator_name(set.integrator),
           hc_precision_name(set.precision), set.dt_us,
           (long long)set.steps, set.predicted_roundoff);
    assert_int_equal(set.precision, HC_PRECISION_COMPENSATED);
    assert_true(set.predicted_roundoff <= 1e-13);
    s->t_end_us = 1;
    assert_int_equal(hc_choose_settings(sys, s, &set), HC_OK);
    assert_int_equal(set.precision, HC_PRECISION_DOUBLE);
    hc_system_free(sys);
    free(s);
}

static void a_named_integrator_is_kept(void **state)
{
    (void)state;
    /* Only what the spec leaves to the rule is chosen. */
    hc_spec *s = spec_of(&scenes[0], 1e-10);
    s->integrator = HC_INTEGRATOR_VERLET;
    hc_system *sys = hc_system_new(s, NULL);
    hc_settings set;
    assert_int_equal(hc_choose_settings(sys, s, &set), HC_OK);
    assert_int_equal(set.integrator, HC_INTEGRATOR_VERLET);
    assert_true(set.chosen);
    double tc;
    assert_true(set.dt_us == hc_dt_for_tolerance(sys, s, 1e-10, &tc, NULL));
    s->precision = HC_PRECISION_DOUBLE;
    assert_int_equal(hc_choose_settings(sys, s, &set), HC_OK);
    assert_false(set.chosen);
    hc_system_free(sys);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(the_rule_meets_its_tolerance_on_every_pareto_scene),
        cmocka_unit_test(compensated_precision_is_chosen_when_round_off_would_not_fit),
        cmocka_unit_test(a_named_integrator_is_kept),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
