/* The engine's public entry points are safe to call directly (spec.h):
 * every count is checked before the array it counts is read, every index
 * against what it indexes, and a bad one comes back as HC_EINVAL whose
 * field and message name it — never a read past an array (the ASan build
 * runs this too) and never a run that silently records something else.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hc_test_util.h"

/* rc is HC_EINVAL, err names field in err.field and in its message. */
static void assert_einval_naming(int rc, const hc_error *err,
                                 const char *field)
{
    if (rc != HC_EINVAL)
        fail_msg("expected HC_EINVAL naming %s, got %s: %s", field,
                 hc_status_name(rc), err->message);
    assert_string_equal(err->field, field);
    if (!strstr(err->message, field))
        fail_msg("the message does not name %s: %s", field, err->message);
}

/* A checked spec of 10 grains and its valid plan. */
static hc_spec *small_spec(hc_record_plan *plan)
{
    hc_spec *s = hct_spec(10, "stainless_steel", 50, 0, 1e-6);
    assert_non_null(s);
    assert_int_equal(hc_record_plan_from_spec(s, plan, NULL), HC_OK);
    return s;
}

static void record_plan_checks_the_listed_grain_count_and_indices(void **st)
{
    (void)st;
    hc_record_plan plan;
    hc_spec *s = small_spec(&plan);
    hc_error err;
    const int counts[] = {-1, HC_MAX_LISTED_GRAINS + 1, 1 << 30};
    for (size_t i = 0; i < sizeof counts / sizeof counts[0]; i++) {
        s->record.n_grain_velocities = counts[i];
        assert_einval_naming(hc_record_plan_from_spec(s, &plan, &err), &err,
                             "/record/grain_velocities");
        assert_int_equal(plan.n_grains, 0);
    }
    const int grains[] = {0, -3, 11, 1 << 30};
    for (size_t i = 0; i < sizeof grains / sizeof grains[0]; i++) {
        s->record.n_grain_velocities = 2;
        s->record.grain_velocities[0] = 5;
        s->record.grain_velocities[1] = grains[i];
        assert_einval_naming(hc_record_plan_from_spec(s, &plan, &err), &err,
                             "/record/grain_velocities");
    }
    /* The edges themselves are fine: grains 1 and n, 64 of them. */
    s->record.n_grain_velocities = HC_MAX_LISTED_GRAINS;
    for (int i = 0; i < HC_MAX_LISTED_GRAINS; i++)
        s->record.grain_velocities[i] = i % 2 ? 1 : 10;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, &err), HC_OK);
    assert_int_equal(plan.n_grains, HC_MAX_LISTED_GRAINS);
    assert_int_equal(hc_record_plan_from_spec(NULL, &plan, &err), HC_EINVAL);
    assert_int_equal(hc_record_plan_from_spec(s, NULL, &err), HC_EINVAL);
    free(s);
}

/* The count is checked before grains[] is read: n_grains far past the
 * array must fail cleanly, not read 10^6 ints (ASan would see it). */
static void sim_new_checks_the_plan_before_reading_it(void **st)
{
    (void)st;
    hc_record_plan good;
    hc_spec *s = small_spec(&good);
    hc_error err;
    hc_record_plan p = good;

    p.n_grains = 1000000;
    assert_null(hc_sim_new(s, &p, &err));
    assert_einval_naming(err.code, &err, "/record/grain_velocities");
    p.n_grains = -1;
    assert_null(hc_sim_new(s, &p, &err));
    assert_einval_naming(err.code, &err, "/record/grain_velocities");

    p = good;
    p.n_grains = 1;
    p.grains[0] = 11;           /* the chain has 10 grains */
    p.grains_every_us = 1.0;
    assert_null(hc_sim_new(s, &p, &err));
    assert_einval_naming(err.code, &err, "/record/grain_velocities");

    p = good;
    p.series_every_us = NAN;
    assert_null(hc_sim_new(s, &p, &err));
    assert_einval_naming(err.code, &err, "/record/every_us");
    p = good;
    p.ke_density_every_us = -1.0;
    assert_null(hc_sim_new(s, &p, &err));
    assert_einval_naming(err.code, &err, "/record/ke_density_every_us");
    p = good;
    p.late_fraction = 1.5;
    assert_null(hc_sim_new(s, &p, &err));
    assert_einval_naming(err.code, &err, "/record/late_fraction");

    assert_null(hc_sim_new(NULL, &good, &err));
    assert_int_equal(err.code, HC_EINVAL);
    assert_null(hc_sim_new(s, NULL, &err));
    assert_int_equal(err.code, HC_EINVAL);

    /* And the valid plan still makes a sim. */
    hc_sim *sim = hc_sim_new(s, &good, &err);
    assert_non_null(sim);
    hc_sim_free(sim);
    free(s);
}

/* The spec's own counts (chain length, segments, kicks) and indices
 * (segment ranges, kicked grains) are checked by hc_sim_new through
 * hc_spec_check before anything is read through them. */
static void sim_new_checks_the_spec_counts_and_indices(void **st)
{
    (void)st;
    hc_record_plan plan;
    hc_spec *s = small_spec(&plan);
    hc_error err;
    hc_spec bad;

    bad = *s;
    bad.n = 0;
    assert_null(hc_sim_new(&bad, &plan, &err));
    assert_einval_naming(err.code, &err, "/chain/n");
    bad.n = HC_MAX_GRAINS + 1;
    assert_null(hc_sim_new(&bad, &plan, &err));
    assert_einval_naming(err.code, &err, "/chain/n");

    bad = *s;
    bad.n_kicks = HC_MAX_KICKS + 1;
    assert_null(hc_sim_new(&bad, &plan, &err));
    assert_int_equal(err.code, HC_EINVAL);
    assert_non_null(strstr(err.field, "/kicks"));
    bad.n_kicks = 1;
    bad.kicks[0].grain = 11;
    assert_null(hc_sim_new(&bad, &plan, &err));
    assert_int_equal(err.code, HC_EINVAL);
    assert_non_null(strstr(err.field, "/kicks"));

    bad = *s;
    bad.n_segments = HC_MAX_SEGMENTS + 1;
    assert_null(hc_sim_new(&bad, &plan, &err));
    assert_einval_naming(err.code, &err, "/chain/segments");
    bad.n_segments = 1;
    bad.segments[0] = (hc_segment){.first = 3, .last = 12, .has_radius = true,
                                   .radius_mm = 2.0};
    assert_null(hc_sim_new(&bad, &plan, &err));
    assert_int_equal(err.code, HC_EINVAL);
    assert_non_null(strstr(err.field, "/chain/segments"));
    free(s);
}

/* The accessors that return a value, not a status, still never read past
 * their arrays: an unchecked segment count is clamped, and the dt rule
 * answers NaN (no contact named) for what it cannot use. */
static void value_accessors_stay_inside_their_arrays(void **st)
{
    (void)st;
    hc_record_plan plan;
    hc_spec *s = small_spec(&plan);
    hc_spec bad = *s;
    bad.n_segments = 1 << 30;   /* the segments are all zero: none covers */
    assert_true(hc_spec_grain_radius(&bad, 3) == s->radius_mm);
    assert_ptr_equal(hc_spec_grain_material(&bad, 3), &bad.material);
    bad.n_segments = -5;
    assert_true(hc_spec_grain_radius(&bad, 3) == s->radius_mm);

    hc_system *sys = hc_system_new(s, NULL);
    assert_non_null(sys);
    int stiff = 7;
    double tc = 1.0;
    assert_true(isnan(hc_dt_for_tolerance(sys, s, -1e-6, &tc, &stiff)));
    assert_true(isnan(tc));
    assert_int_equal(stiff, -1);
    assert_true(isnan(hc_dt_for_tolerance(sys, s, NAN, NULL, NULL)));
    assert_true(isnan(hc_dt_for_tolerance(NULL, s, 1e-6, NULL, NULL)));
    bad = *s;
    bad.n_kicks = 1 << 30;
    assert_true(isnan(hc_dt_for_tolerance(sys, &bad, 1e-6, NULL, NULL)));
    bad = *s;
    bad.n = 9;                  /* not this system's chain */
    assert_true(isnan(hc_dt_for_tolerance(sys, &bad, 1e-6, NULL, NULL)));
    assert_true(hc_dt_for_tolerance(sys, s, 1e-6, &tc, &stiff) > 0);
    assert_true(stiff >= 0 && stiff <= s->n);
    hc_system_free(sys);
    free(s);
}

/* Checkpoints: a short or missing buffer is refused with a status. */
static void checkpoints_and_runs_refuse_bad_buffers(void **st)
{
    (void)st;
    hc_record_plan plan;
    hc_spec *s = small_spec(&plan);
    hc_error err;
    hc_sim *sim = hc_sim_new(s, &plan, &err);
    assert_non_null(sim);
    size_t size = hc_sim_checkpoint_size(sim);
    unsigned char *buf = calloc(1, size);
    assert_non_null(buf);
    assert_int_equal(hc_sim_checkpoint_save(sim, buf, size - 1), HC_EINVAL);
    assert_int_equal(hc_sim_checkpoint_save(sim, NULL, size), HC_EINVAL);
    assert_int_equal(hc_sim_checkpoint_save(NULL, buf, size), HC_EINVAL);
    assert_int_equal(hc_sim_checkpoint_load(sim, buf, size - 1, &err),
                     HC_ECHECKPOINT);
    assert_int_equal(hc_sim_checkpoint_load(sim, NULL, size, &err), HC_EINVAL);
    assert_int_equal(hc_sim_checkpoint_load(sim, buf, size, &err),
                     HC_ECHECKPOINT);   /* all zero: not a checkpoint */
    assert_int_equal(hc_sim_run(NULL, NULL, &err), HC_EINVAL);
    assert_int_equal(hc_sim_state(NULL, NULL, NULL), HC_EINVAL);
    assert_int_equal(hc_sim_set_overlap_floor(NULL, 0.0), HC_EINVAL);
    free(buf);
    hc_sim_free(sim);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(record_plan_checks_the_listed_grain_count_and_indices),
        cmocka_unit_test(sim_new_checks_the_plan_before_reading_it),
        cmocka_unit_test(sim_new_checks_the_spec_counts_and_indices),
        cmocka_unit_test(value_accessors_stay_inside_their_arrays),
        cmocka_unit_test(checkpoints_and_runs_refuse_bad_buffers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
