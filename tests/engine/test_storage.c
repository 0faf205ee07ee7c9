/* The stored streams: the row budget of the spec's defaults, the vmax
 * envelope of a decimated series, and the predicted cost of a run against
 * hand-computed sizes and against the rows a real run emits.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>

#include "hc_test_util.h"

/* The budget's defaults, worked by hand from the rule in sim.h. */
static void budget_defaults_follow_the_rule(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(38, "stainless_steel", 300000.0, 0.0, 1e-8);
    hc_record_budget_apply(s, 0);
    /* 300 000 / 20 000 = 15 -> 20 us: 15 001 rows. */
    assert_true(s->record.every_us == 20.0);
    /* 38 grains: min(4000, 256000/38 = 6736) = 4000 rows; 300 000/4000 =
     * 75 -> 100 us. */
    assert_true(s->record.ke_density_every_us == 100.0);
    assert_true(s->record.grain_velocities_every_us == 20.0);

    s->t_end_us = 20000.0; /* exactly 20 000 intervals of 1 us */
    hc_record_budget_apply(s, 0);
    assert_true(s->record.every_us == 1.0);
    assert_true(s->record.ke_density_every_us == 5.0);

    s->n = 1000; /* 256 rows: 20 000 / 256 = 78.1 -> 100 */
    hc_record_budget_apply(s, 0);
    assert_true(s->record.ke_density_every_us == 100.0);
    s->n = 100000; /* 2 rows < 100: no KE density at all */
    hc_record_budget_apply(s, 0);
    assert_true(s->record.ke_density_every_us == 0.0);

    /* What the spec gives is kept exactly. */
    s->record.every_us = 0.5;
    s->record.ke_density_every_us = 1e-6;
    s->record.grain_velocities_every_us = 3.0;
    hc_record_budget_apply(s, HC_RECORD_GIVEN_EVERY | HC_RECORD_GIVEN_KE_DENSITY |
                                  HC_RECORD_GIVEN_GRAINS_EVERY);
    assert_true(s->record.every_us == 0.5);
    assert_true(s->record.ke_density_every_us == 1e-6);
    assert_true(s->record.grain_velocities_every_us == 3.0);
    free(s);
}

/* The prediction against sizes worked by hand: dt = 0.01 us given, t_end
 * 1000 us -> 100 000 steps; series every 2 us -> 501 rows of 12 values;
 * KE density every 10 us -> 101 rows of 39; grain 19 every 5 us -> 201
 * rows of 2; every row also stores its step (8 bytes). */
static void prediction_matches_hand_computed_sizes(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(38, "stainless_steel", 1000.0, 0.01, 0);
    s->record.every_us = 2.0;
    s->record.ke_density_every_us = 10.0;
    s->record.n_grain_velocities = 1;
    s->record.grain_velocities[0] = 19;
    s->record.grain_velocities_every_us = 5.0;
    hc_record_plan plan;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, NULL), HC_OK);
    hc_record_cost c;
    hc_error err;
    assert_int_equal(hc_record_cost_predict(s, &plan, &c, &err), HC_OK);
    assert_int_equal(c.steps, 100000);
    assert_true(c.grain_steps == 38.0 * 100000.0);
    assert_int_equal(c.streams[HC_STREAM_SERIES].rows, 501);
    assert_true(c.streams[HC_STREAM_SERIES].bytes == 501.0 * 13 * 8);
    assert_int_equal(c.streams[HC_STREAM_KE_DENSITY].rows, 101);
    assert_true(c.streams[HC_STREAM_KE_DENSITY].bytes == 101.0 * 40 * 8);
    assert_int_equal(c.streams[HC_STREAM_GRAIN_VELOCITIES].rows, 201);
    assert_true(c.streams[HC_STREAM_GRAIN_VELOCITIES].bytes == 201.0 * 3 * 8);
    assert_int_equal(c.streams[HC_STREAM_LATE_VELOCITIES].rows, 0);
    assert_int_equal(c.streams[HC_STREAM_GRAIN_ENERGIES].rows, 0);
    assert_true(c.stream_bytes == (501.0 * 13 + 101.0 * 40 + 201.0 * 3) * 8);
    /* The runaway request: 100 000 grains, KE density at every
     * step of dt = 0.001 for 1000 us: 10^6 + 1 rows of 100 001 values. */
    hc_spec *big = hct_spec(100000, "stainless_steel", 1000.0, 0.001, 0);
    big->record.ke_density_every_us = 1e-6;
    assert_int_equal(hc_record_plan_from_spec(big, &plan, NULL), HC_OK);
    assert_int_equal(hc_record_cost_predict(big, &plan, &c, &err), HC_OK);
    assert_int_equal(c.streams[HC_STREAM_KE_DENSITY].rows, 1000001);
    assert_true(c.streams[HC_STREAM_KE_DENSITY].bytes ==
                1000001.0 * 100002 * 8);
    /* A bad spec is named, not predicted. */
    big->t_end_us = -1;
    assert_int_not_equal(hc_record_cost_predict(big, &plan, &c, &err), HC_OK);
    assert_string_equal(err.field, "/t_end_us");
    free(big);
    free(s);
}

/* The rows a run emits for storage are the predicted ones, with the
 * analyses' clock running beside the stored one (tolerance mode, so dt
 * comes from the rule). */
static void prediction_counts_the_rows_a_run_stores(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(12, "stainless_steel", 3000.0, 0.0, 1e-6);
    s->record.every_us = 7.0;
    s->record.ke_density_every_us = 50.0;
    s->record.n_grain_velocities = 1;
    s->record.grain_velocities[0] = 6;
    s->record.grain_velocities_every_us = 13.0;
    hc_record_plan plan;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, NULL), HC_OK);
    plan.series_analysis_every_us = 1.0;
    plan.grains_analysis_every_us = 1.0;
    hc_record_cost c;
    hc_error err;
    assert_int_equal(hc_record_cost_predict(s, &plan, &c, &err), HC_OK);
    hct_recorder rec;
    hct_recorder_init(&rec);
    hc_run_summary sum;
    assert_int_equal(hct_run(s, &plan, &rec, &sum, &err), HC_OK);
    hc_sim *sim = hc_sim_new(s, &plan, &err);
    assert_non_null(sim);
    int64_t stored = 0, analysed = 0;
    for (size_t i = 0; i < rec.n_samples; i++) {
        unsigned why = hc_sim_sample_purpose(sim, HC_STREAM_SERIES,
                                             rec.samples[i].step);
        assert_true(why != 0); /* nothing is emitted for nobody */
        stored += (why & HC_PURPOSE_STORE) != 0;
        analysed += (why & HC_PURPOSE_ANALYSE) != 0;
    }
    assert_int_equal(stored, c.streams[HC_STREAM_SERIES].rows);
    assert_int_equal(analysed, c.streams[HC_STREAM_SERIES].analysed_rows);
    assert_int_equal(rec.n_rows[HC_STREAM_KE_DENSITY],
                     c.streams[HC_STREAM_KE_DENSITY].rows);
    int64_t gstored = 0;
    for (size_t i = 0; i < rec.n_rows[HC_STREAM_GRAIN_VELOCITIES]; i++)
        gstored += (hc_sim_sample_purpose(
                        sim, HC_STREAM_GRAIN_VELOCITIES,
                        rec.rows[HC_STREAM_GRAIN_VELOCITIES][i].step) &
                    HC_PURPOSE_STORE) != 0;
    assert_int_equal(gstored, c.streams[HC_STREAM_GRAIN_VELOCITIES].rows);
    assert_int_equal(c.steps, sum.steps);
    assert_true(c.dt_us == sum.dt_us);
    hc_sim_free(sim);
    hct_recorder_finish(&rec);
    free(s);
}

/* A decimated series keeps every spike: each stored row's vmax_mm_us is
 * the maximum over the full-rate samples since the previous stored row,
 * and every other column is the full-rate row at its step.  The full-rate
 * run is the same trajectory (the dt rule and the clocks do not depend on
 * the stored interval beyond 1 us), recorded every 1 us. */
static void stored_vmax_is_the_envelope_of_the_full_rate(void **state)
{
    (void)state;
    hc_spec *s = hct_spec(20, "stainless_steel", 4000.0, 0.0, 1e-6);
    hct_walls_prefactor(s, 19.0);
    hc_record_plan full;
    assert_int_equal(hc_record_plan_from_spec(s, &full, NULL), HC_OK);
    hct_recorder a;
    hct_recorder_init(&a);
    hc_error err;
    hc_run_summary sa, sb;
    assert_int_equal(hct_run(s, &full, &a, &sa, &err), HC_OK);

    s->record.every_us = 40.0;
    hc_record_plan dec;
    assert_int_equal(hc_record_plan_from_spec(s, &dec, NULL), HC_OK);
    dec.series_analysis_every_us = 1.0;
    hct_recorder b;
    hct_recorder_init(&b);
    assert_int_equal(hct_run(s, &dec, &b, &sb, &err), HC_OK);
    assert_true(sa.dt_us == sb.dt_us);
    hc_sim *sim = hc_sim_new(s, &dec, &err);
    assert_non_null(sim);
    hc_series_envelope env;
    hc_series_envelope_init(&env);
    size_t j = 0, stored = 0, spikes = 0;
    int64_t prev = -1;
    for (size_t i = 0; i < b.n_samples; i++) {
        hc_sample out;
        unsigned why = hc_sim_sample_purpose(sim, HC_STREAM_SERIES,
                                             b.samples[i].step);
        if (!hc_series_envelope_push(&env, &b.samples[i],
                                     (why & HC_PURPOSE_STORE) != 0, &out))
            continue;
        stored++;
        /* The full-rate rows in (prev, step]. */
        double vmax = -1;
        int grain = 0;
        size_t at = a.n_samples;
        for (; j < a.n_samples && a.samples[j].step <= out.step; j++) {
            if (a.samples[j].step <= prev)
                continue;
            if (a.samples[j].vmax_mm_us > vmax) {
                vmax = a.samples[j].vmax_mm_us;
                grain = a.samples[j].vmax_grain;
            }
            at = j;
        }
        assert_true(at < a.n_samples);
        const hc_sample *here = &a.samples[at];
        assert_int_equal(here->step, out.step);
        assert_true(out.vmax_mm_us == vmax);
        assert_int_equal(out.vmax_grain, grain);
        spikes += vmax > here->vmax_mm_us;
        assert_true(out.kinetic_j == here->kinetic_j);
        assert_true(out.total_j == here->total_j);
        assert_true(out.force_right == here->force_right);
        assert_true(out.impulse_left == here->impulse_left);
        prev = out.step;
    }
    /* 4000 / 40 + 1 rows, and the envelope did differ from plain
     * subsampling (the wave's speed changes within 40 us). */
    assert_int_equal(stored, 101);
    assert_true(spikes > 10);
    hc_sim_free(sim);
    hct_recorder_finish(&a);
    hct_recorder_finish(&b);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(budget_defaults_follow_the_rule),
        cmocka_unit_test(prediction_matches_hand_computed_sizes),
        cmocka_unit_test(prediction_counts_the_rows_a_run_stores),
        cmocka_unit_test(stored_vmax_is_the_envelope_of_the_full_rate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
