/* The tolerance -> dt rule (README, "Speed against accuracy"):
 *     dt = 0.4 * sqrt(tolerance) * t_c_min
 * holds the achieved maximum relative energy error within the tolerance.
 * The constant 0.4 was calibrated on homogeneous N = 38, p = 5/2 chains of
 * diamond, stainless steel and silicone rubber, and steel with D_w = 75
 * walls (the first four tests, kept as the calibration record).  The last
 * test checks the rule where it was NOT calibrated: other materials, mixed
 * chains, other N, p != 5/2, soft walls; there the achieved error must be
 * at most UNSEEN_MAX_FRACTION of the tolerance.
 *
 * Measured (gcc -O3, x86-64): the calibration scenes reach 0.16 … 0.21 of
 * the tolerance, the unseen ones 0.07 … 0.46 (p = 2 the highest). */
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

/* The rule promises an error within the tolerance; on scenes it was not
 * calibrated on it must keep at least 40 % of the margin it has on the
 * calibration scenes, i.e. stay below 0.6 of the tolerance. */
#define UNSEEN_MAX_FRACTION 0.6

/* Run s (its tolerance set) for contact_times natural contact times and
 * return the achieved max error as a fraction of the tolerance; what
 * names the scene in messages. */
static double achieved_fraction(hc_spec *s, double contact_times,
                                const char *what)
{
    double tol = s->tolerance;
    hc_system *sys = hc_system_new(s, NULL);
    assert_non_null(sys);
    double tc;
    double dt = hc_dt_for_tolerance_with(sys, s, s->integrator, tol, &tc, NULL);
    hc_system_free(sys);
    assert_true(dt > 0 && isfinite(tc));
    if (s->integrator == HC_INTEGRATOR_VERLET)
        assert_true(dt <= 0.4 * sqrt(tol) * tc * (1 + 1e-12));
    s->t_end_us = contact_times * tc;
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_run_summary sum;
    hc_error err;
    int rc = hct_run(s, NULL, &rec, &sum, &err);
    hct_recorder_finish(&rec);
    if (rc)
        fail_msg("%s tol=%g: %s", what, tol, err.message);
    double f = sum.max_rel_error / tol;
    assert_int_equal(sum.integrator, s->integrator);
    printf("# %-40s %-12s tol=%-6g dt=%.4g us t_c=%.4g us max error %.3g "
           "(%.3f of tol)\n", what, hc_integrator_name(s->integrator), tol,
           sum.dt_us, tc, sum.max_rel_error, f);
    return f;
}

static void check_scene(const char *material, double d_w, double tol,
                        double contact_times)
{
    hc_spec *s = hct_spec(38, material, 1.0, 0, tol);
    if (d_w > 0)
        hct_walls_prefactor(s, d_w);
    hc_system *sys = hc_system_new(s, NULL);
    double tc;
    double dt = hc_dt_for_tolerance(sys, s, tol, &tc, NULL);
    hc_system_free(sys);
    /* The rule before the series interval is fitted in: dt <= 0.4 sqrt(tol)
     * t_c, and the series interval is a whole number of steps. */
    assert_true(dt <= 0.4 * sqrt(tol) * tc * (1 + 1e-12));
    double k = s->record.every_us / dt;
    assert_true(fabs(k - nearbyint(k)) < 1e-9 || dt > s->record.every_us);
    s->t_end_us = contact_times * tc;
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_run_summary sum;
    hc_error err;
    int rc = hct_run(s, NULL, &rec, &sum, &err);
    if (rc)
        fail_msg("%s D_w=%g tol=%g: %s", material, d_w, tol, err.message);
    printf("# %-16s D_w=%-6g tol=%-6g dt=%.4g us t_c=%.4g us max error %.3g "
           "(%.2f of tol)\n",
           material, d_w, tol, sum.dt_us, tc, sum.max_rel_error,
           sum.max_rel_error / tol);
    if (!(sum.max_rel_error <= tol))
        fail_msg("%s D_w=%g: max error %.3g exceeds the tolerance %.3g",
                 material, d_w, sum.max_rel_error, tol);
    hct_recorder_finish(&rec);
    free(s);
}

static void diamond_chain_meets_its_tolerance(void **state)
{
    (void)state;
    check_scene("diamond", 0, 1e-4, 600);
    check_scene("diamond", 0, 1e-6, 600);
}

static void steel_chain_meets_its_tolerance(void **state)
{
    (void)state;
    check_scene("stainless_steel", 0, 1e-4, 600);
    check_scene("stainless_steel", 0, 1e-6, 600);
    check_scene("stainless_steel", 0, 1e-8, 60);
}

static void silicone_rubber_chain_meets_its_tolerance(void **state)
{
    (void)state;
    check_scene("silicone_rubber", 0, 1e-4, 600);
    check_scene("silicone_rubber", 0, 1e-6, 600);
}

static void steel_with_dw_75_walls_meets_its_tolerance(void **state)
{
    (void)state;
    check_scene("stainless_steel", 75, 1e-4, 600);
    check_scene("stainless_steel", 75, 1e-6, 600);
}

/* Grains first..last of s made of material. */
static void set_segment(hc_spec *s, int first, int last, const char *material)
{
    const hc_material *m = hc_material_find(material);
    assert_non_null(m);
    assert_true(s->n_segments < HC_MAX_SEGMENTS);
    s->segments[s->n_segments++] = (hc_segment){
        .first = first, .last = last, .has_material = true, .material = *m};
}

static void unseen_scenes(int integrator)
{
    const double tols[] = {1e-4, 1e-6};
    for (size_t t = 0; t < 2; t++) {
        double tol = tols[t];
        struct {
            char what[64];
            hc_spec *s;
        } scenes[9];
        size_t n = 0;
        /* Other materials of the appendix, homogeneous. */
        const char *mats[] = {"teflon", "polyolefin_elastomer", "rubber_hard"};
        for (size_t i = 0; i < 3; i++) {
            snprintf(scenes[n].what, sizeof scenes[n].what, "%s, N = 38",
                     mats[i]);
            scenes[n++].s = hct_spec(38, mats[i], 1.0, 0, tol);
        }
        /* Mixed chains: steel | rubber halves, and alternating
         * steel/teflon (every contact is between unlike grains). */
        hc_spec *s = hct_spec(38, "stainless_steel", 1.0, 0, tol);
        set_segment(s, 20, 38, "rubber_hard");
        snprintf(scenes[n].what, sizeof scenes[n].what,
                 "steel 1-19 | hard rubber 20-38");
        scenes[n++].s = s;
        s = hct_spec(38, "stainless_steel", 1.0, 0, tol);
        for (int g = 2; g <= 38; g += 2)
            set_segment(s, g, g, "teflon");
        snprintf(scenes[n].what, sizeof scenes[n].what,
                 "steel/teflon alternating");
        scenes[n++].s = s;
        /* Other N. */
        snprintf(scenes[n].what, sizeof scenes[n].what, "steel, N = 5");
        scenes[n++].s = hct_spec(5, "stainless_steel", 1.0, 0, tol);
        snprintf(scenes[n].what, sizeof scenes[n].what, "steel, N = 150");
        scenes[n++].s = hct_spec(150, "stainless_steel", 1.0, 0, tol);
        /* p != 5/2 (a linear-force and a stiffer law). */
        s = hct_spec(38, "stainless_steel", 1.0, 0, tol);
        s->contact_exponent = 2.0;
        snprintf(scenes[n].what, sizeof scenes[n].what, "steel, p = 2");
        scenes[n++].s = s;
        /* Soft walls (D_w = 1000: far softer than the grains). */
        s = hct_spec(38, "stainless_steel", 1.0, 0, tol);
        hct_walls_prefactor(s, 1000.0);
        snprintf(scenes[n].what, sizeof scenes[n].what,
                 "steel, soft walls D_w = 1000");
        scenes[n++].s = s;
        for (size_t i = 0; i < n; i++) {
            assert_non_null(scenes[i].s);
            scenes[i].s->integrator = integrator;
            double f = achieved_fraction(scenes[i].s, 300, scenes[i].what);
            if (!(f <= UNSEEN_MAX_FRACTION))
                fail_msg("%s: the achieved error is %.3f of the tolerance "
                         "%g (required: at most %.2f)",
                         scenes[i].what, f, tol, UNSEEN_MAX_FRACTION);
            free(scenes[i].s);
        }
    }
}

static void rule_holds_on_scenes_it_was_not_calibrated_on(void **state)
{
    (void)state;
    unseen_scenes(HC_INTEGRATOR_VERLET);
}

/* Blanes–Moan's rule, dt = 0.8 tol^(1/q) t_c with q = min(4, p): the order
 * the scheme shows on contacts (2.5 on Hertz chains, test_integrators).
 * Calibrated on the same four scenes and the reference chain (measured
 * 0.01 … 0.17 of the tolerance at 1e-4 … 1e-8), then held to the same
 * bound as Verlet on the unseen ones (measured 0.004 … 0.50: N = 5 the
 * highest, p = 2 0.34 / 0.18). */
static void blanes_moan_rule_meets_its_tolerance(void **state)
{
    (void)state;
    const struct {
        const char *material;
        double d_w;
    } cal[] = {{"diamond", 0}, {"stainless_steel", 0},
               {"silicone_rubber", 0}, {"stainless_steel", 75},
               {"stainless_steel", 19}};
    const double tols[] = {1e-4, 1e-6, 1e-8};
    for (size_t i = 0; i < sizeof cal / sizeof cal[0]; i++)
        for (size_t t = 0; t < 3; t++) {
            hc_spec *s = hct_spec(38, cal[i].material, 1.0, 0, tols[t]);
            if (cal[i].d_w > 0)
                hct_walls_prefactor(s, cal[i].d_w);
            s->integrator = HC_INTEGRATOR_BLANES_MOAN4;
            char what[64];
            snprintf(what, sizeof what, "%s D_w=%g", cal[i].material,
                     cal[i].d_w);
            double f = achieved_fraction(s, t < 2 ? 600 : 60, what);
            if (!(f <= 1.0))
                fail_msg("%s: the achieved error is %.3f of the tolerance %g",
                         what, f, tols[t]);
            free(s);
        }
    unseen_scenes(HC_INTEGRATOR_BLANES_MOAN4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(diamond_chain_meets_its_tolerance),
        cmocka_unit_test(steel_chain_meets_its_tolerance),
        cmocka_unit_test(silicone_rubber_chain_meets_its_tolerance),
        cmocka_unit_test(steel_with_dw_75_walls_meets_its_tolerance),
        cmocka_unit_test(rule_holds_on_scenes_it_was_not_calibrated_on),
        cmocka_unit_test(blanes_moan_rule_meets_its_tolerance),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
