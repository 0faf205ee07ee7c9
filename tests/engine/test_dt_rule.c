/* The tolerance -> dt rule (README, "Speed against accuracy"):
 *     dt = 0.4 * sqrt(tolerance) * t_c_min
 * holds the achieved maximum relative energy error within the tolerance for
 * the scenes the issue names: homogeneous diamond, stainless steel and
 * silicone-rubber chains, and steel grains with D_w = 75 walls. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "hc_test_util.h"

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(diamond_chain_meets_its_tolerance),
        cmocka_unit_test(steel_chain_meets_its_tolerance),
        cmocka_unit_test(silicone_rubber_chain_meets_its_tolerance),
        cmocka_unit_test(steel_with_dw_75_walls_meets_its_tolerance),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
