/* The analyses on real engine runs, against the paper's figures.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * dt comes from a tolerance of 1e-6 on the relative energy error: coarse
 * enough for a run of 100000 µs to take a fraction of a second, far finer
 * than the effects measured here (K/E to 0.01, kT to 5 %, bands of
 * 1000 Hz, dwells of 100s of µs). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "analysis_run.h"
#include "hc_test_util.h"

#define TOL 1e-6

/* Homogeneous steel, N = 38, 100000 µs: the late window sits at the
 * virial share and the Maxwell–Boltzmann KE matches the measured one. */
static void steel_chain_in_quasi_equilibrium(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(38, "stainless_steel", 100000.0, 0.0, TOL);
    hc_run_summary sum;
    hc_analysis_results *r = hcta_run(s, &sum);
    assert_non_null(r);
    const hc_energy_partition_result *ep = &r->energy_partition;
    const hc_maxwell_boltzmann_result *mb = &r->maxwell_boltzmann;
    printf("# K/E %.4f (virial %.4f); kT %.4g J, N kT/2 %.4g J, <K> %.4g J, "
           "ratio %.4f, KS %.4f\n", ep->ke_fraction, ep->virial, mb->kt_j,
           mb->ke_from_kt_j, mb->ke_mean_j, mb->ke_ratio, mb->ks_statistic);
    assert_int_equal(ep->status.code, HC_OK);
    assert_true(fabs(ep->ke_fraction - 5.0 / 9.0) < 0.01);
    assert_int_equal(mb->status.code, HC_OK);
    assert_true(fabs(mb->ke_ratio - 1.0) < 0.05);
    /* Every default analysis of this spec was computed except dct (no
     * listed grains, so not in the default set). */
    unsigned want = hc_analysis_default_set(s);
    assert_false(want & HC_ANALYSIS_BIT(HC_ANALYSIS_DCT));
    printf("# erfc: converged %d tau* %.1f sigma %.1f r2 %.3f; kappa %.4f; "
           "contacts gg %.2f gw %.2f; impulse slope %.4g mean F %.4g; "
           "Omega exponent %.3f\n", r->erfc_fit.converged, r->erfc_fit.tau_star_us,
           r->erfc_fit.sigma_us, r->erfc_fit.r2, r->ke_fluctuation.kappa_final,
           r->contacts.grain_grain_mean, r->contacts.grain_wall_mean,
           r->wall_impulse.right.slope, r->wall_impulse.right.mean_force,
           r->ergodicity.exponent);
    assert_int_equal(r->computed, want);
    /* The impulse is linear: slope and direct mean force agree. */
    for (int w = 0; w < 2; w++) {
        const hc_wall_impulse_side *side = w ? &r->wall_impulse.right : &r->wall_impulse.left;
        assert_true(side->r2 > 0.99);
        assert_true(fabs(side->slope / side->mean_force - 1.0) < 0.05);
    }
    hc_analysis_results_free(r);
    free(s);
}

/* The paper's toy model (Fig. 9a/10): the squared speed of soft grain 19
 * has its strongest band between 4000 and 5000 Hz. */
static void toy_model_band_of_grain_19(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(39, "stainless_steel", 100000.0, 0.0, TOL);
    s->left.kind = s->right.kind = HC_WALL_MATERIAL;
    s->left.material = s->right.material = *hc_material_find("rubber_hard");
    s->n_segments = 1;
    s->segments[0].first = 19;
    s->segments[0].last = 21;
    s->segments[0].has_radius = true;
    s->segments[0].radius_mm = 3.0;
    s->segments[0].has_material = true;
    s->segments[0].material = *hc_material_find("rubber_hard");
    s->n_kicks = 2;
    s->kicks[0].grain = 1;
    s->kicks[0].velocity_mm_us = HC_PAPER_V0_MM_US;
    s->kicks[1].grain = 39;
    s->kicks[1].velocity_mm_us = -HC_PAPER_V0_MM_US;
    s->record.n_grain_velocities = 1;
    s->record.grain_velocities[0] = 19;
    s->analyses_given = true;
    s->analyses = HC_ANALYSIS_BIT(HC_ANALYSIS_DCT);
    hc_run_summary sum;
    hc_analysis_results *r = hcta_run(s, &sum);
    assert_non_null(r);
    assert_int_equal(r->n_dct, 1);
    const hc_dct_result *d = &r->dct[0];
    printf("# grain %d: %zu samples every %.1f us, peak %.0f Hz;", d->grain,
           d->samples, d->dt_us, d->peak_hz);
    for (int b = 0; b < d->n_bands; b++)
        printf(" [%.0f-%.0f centre %.0f, %.2f]", d->bands[b].lo_hz, d->bands[b].hi_hz,
               d->bands[b].centre_hz, d->bands[b].fraction);
    printf("\n");
    assert_int_equal(d->status.code, HC_OK);
    assert_int_equal(d->grain, 19);
    assert_true(d->dt_us <= 50.0 + 1e-9);
    assert_true(d->peak_hz >= 4000.0 && d->peak_hz <= 5000.0);
    assert_non_null(hc_analysis_curve_find(r, "dct_grain_19"));
    /* Only what was asked for was computed. */
    assert_int_equal(r->selected, HC_ANALYSIS_BIT(HC_ANALYSIS_DCT));
    hc_analysis_results_free(r);
    free(s);
}

static double rebound_dwell(double d_w)
{
    hc_spec *s = hct_spec(38, "stainless_steel", 8000.0, 0.0, TOL);
    hct_walls_prefactor(s, d_w);
    s->analyses_given = true;
    s->analyses = HC_ANALYSIS_BIT(HC_ANALYSIS_WALL_REBOUND);
    hc_run_summary sum;
    hc_analysis_results *r = hcta_run(s, &sum);
    assert_non_null(r);
    const hc_wall_rebound_result *w = &r->wall_rebound;
    printf("# D_w %g: wall %d contact %.1f arrival %.1f peak %.1f (F %.4g) "
           "release %.1f dwell %.1f us [%s]\n", d_w, w->wall, w->contact_us,
           w->arrival_us, w->peak_us, w->peak_force, w->release_us, w->dwell_us,
           w->status.message);
    assert_int_equal(w->status.code, HC_OK);
    assert_int_equal(w->wall, 1);
    double dwell = w->dwell_us;
    hc_analysis_results_free(r);
    free(s);
    return dwell;
}

/* Steel grains on D_w = 19 (rubber-like) walls hold the wave ~1600 µs;
 * softer walls hold it longer. */
static void rebound_dwell_grows_with_wall_softness(void **state)
{
    (void)state;
    double d19 = rebound_dwell(19.0), d5 = rebound_dwell(5.0);
    assert_true(d19 >= 1000.0 && d19 <= 2500.0);
    assert_true(d19 > d5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(steel_chain_in_quasi_equilibrium),
        cmocka_unit_test(toy_model_band_of_grain_19),
        cmocka_unit_test(rebound_dwell_grows_with_wall_softness),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
