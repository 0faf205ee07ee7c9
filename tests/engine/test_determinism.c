/* Runs are deterministic: what is recorded, where a run was interrupted and
 * resumed, and which thread ran it never change a bit of the results (the
 * daemon's result cache and crash-resume rely on it). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "hc_test_util.h"

static hc_spec *scene(void)
{
    /* Steel grains with soft walls and a soft segment: every code path. */
    hc_spec *s = hct_spec(38, "stainless_steel", 6000.0, 0, 1e-6);
    hct_walls_prefactor(s, 19.0);
    s->n_segments = 1;
    s->segments[0] = (hc_segment){19, 21, true, 3.0, true,
                                  *hc_material_find("rubber_hard")};
    s->record.every_us = 1.0;
    s->record.ke_density_every_us = 10.0;
    s->record.n_grain_velocities = 2;
    s->record.grain_velocities[0] = 19;
    s->record.grain_velocities[1] = 38;
    s->record.late_velocities = true;
    return s;
}

static void assert_same_samples(const hc_sample *a, const hc_sample *b)
{
    /* Field by field, bitwise: hc_sample has padding after vmax_grain. */
    assert_int_equal(a->step, b->step);
    const double *da[] = {&a->t_us, &a->kinetic_j, &a->potential_j,
                          &a->total_j, &a->vmax_mm_us, &a->force_left,
                          &a->force_right, &a->impulse_left, &a->impulse_right};
    const double *db[] = {&b->t_us, &b->kinetic_j, &b->potential_j,
                          &b->total_j, &b->vmax_mm_us, &b->force_left,
                          &b->force_right, &b->impulse_left, &b->impulse_right};
    for (size_t k = 0; k < sizeof da / sizeof da[0]; k++)
        assert_memory_equal(da[k], db[k], sizeof(double));
    assert_int_equal(a->vmax_grain, b->vmax_grain);
    assert_int_equal(a->contacts_grain_grain, b->contacts_grain_grain);
    assert_int_equal(a->contacts_grain_wall, b->contacts_grain_wall);
}

static void assert_same_recording(const hct_recorder *a, const hct_recorder *b)
{
    assert_int_equal(a->n_samples, b->n_samples);
    for (size_t i = 0; i < a->n_samples; i++)
        assert_same_samples(&a->samples[i], &b->samples[i]);
    for (int k = 0; k < 5; k++) {
        assert_int_equal(a->n_rows[k], b->n_rows[k]);
        for (size_t i = 0; i < a->n_rows[k]; i++) {
            assert_int_equal(a->rows[k][i].step, b->rows[k][i].step);
            assert_int_equal(a->rows[k][i].count, b->rows[k][i].count);
            assert_memory_equal(a->rows[k][i].values, b->rows[k][i].values,
                                a->rows[k][i].count * sizeof(double));
        }
    }
}

static void recording_more_does_not_change_the_trajectory(void **state)
{
    (void)state;
    hc_spec *s = scene();
    hct_recorder coarse, fine;
    hct_recorder_init(&coarse);
    hct_recorder_init(&fine);
    hc_error err;
    hc_record_plan plan;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, NULL), HC_OK);
    plan.ke_density_every_us = 0;
    plan.n_grains = 0;
    plan.late_every_us = 0;
    plan.series_every_us = 2.0;
    assert_int_equal(hct_run(s, &plan, &coarse, NULL, &err), HC_OK);
    assert_int_equal(hc_record_plan_from_spec(s, &plan, NULL), HC_OK);
    plan.energies_every_us = 3.0;
    plan.series_every_us = 1.0;
    assert_int_equal(hct_run(s, &plan, &fine, NULL, &err), HC_OK);
    /* Every coarse sample is a fine sample, bit for bit. */
    size_t j = 0;
    for (size_t i = 0; i < coarse.n_samples; i++) {
        while (j < fine.n_samples && fine.samples[j].step < coarse.samples[i].step)
            j++;
        assert_true(j < fine.n_samples);
        assert_same_samples(&coarse.samples[i], &fine.samples[j]);
    }
    assert_true(coarse.n_samples > 2000);
    hct_recorder_finish(&coarse);
    hct_recorder_finish(&fine);
    free(s);
}

typedef struct ck_probe {
    hct_recorder *rec;
    int calls, stop_at;
    void *ck;
    size_t ck_size;
} ck_probe;

static int ck_series(void *ctx, const hc_sample *s)
{
    ck_probe *p = ctx;
    hc_sink k = hct_recorder_sink(p->rec);
    return k.series(k.ctx, s);
}

static int ck_vector(void *ctx, hc_stream st, int64_t step, double t,
                     const double *v, size_t n)
{
    ck_probe *p = ctx;
    hc_sink k = hct_recorder_sink(p->rec);
    return k.vector(k.ctx, st, step, t, v, n);
}

/* Checkpoint and "crash" at the stop_at-th progress call. */
static int ck_progress(void *ctx, hc_sim *sim, const hc_progress *pr)
{
    (void)pr;
    ck_probe *p = ctx;
    if (++p->calls != p->stop_at)
        return 0;
    p->ck_size = hc_sim_checkpoint_size(sim);
    p->ck = malloc(p->ck_size);
    assert_int_equal(hc_sim_checkpoint_save(sim, p->ck, p->ck_size), HC_OK);
    return 1;
}

static void resume_is_bit_identical(int integrator, int precision)
{
    hc_spec *s = scene();
    s->integrator = integrator;
    s->precision = precision;
    hc_record_plan plan;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, NULL), HC_OK);
    plan.energies_every_us = 5.0;
    hc_error err;

    hct_recorder whole;
    hct_recorder_init(&whole);
    hc_run_summary sum_whole;
    assert_int_equal(hct_run(s, &plan, &whole, &sum_whole, &err), HC_OK);

    hct_recorder parts;
    hct_recorder_init(&parts);
    ck_probe probe = {&parts, 0, 7, NULL, 0};
    hc_sim *first = hc_sim_new(s, &plan, &err);
    /* The 7th of 10 progress calls, whatever the scheme's step count. */
    hc_sink sink = {&probe, ck_series, ck_vector, ck_progress,
                    hc_sim_summary(first)->steps / 10 + 1};
    assert_int_equal(hc_sim_run(first, &sink, &err), HC_ECANCELLED);
    hc_sim_free(first); /* the "crash": nothing of it survives but the
                           checkpoint and what the sink stored */

    hc_sim *second = hc_sim_new(s, &plan, &err);
    assert_int_equal(hc_sim_checkpoint_load(second, probe.ck, probe.ck_size, &err),
                     HC_OK);
    probe.stop_at = -1;
    assert_int_equal(hc_sim_run(second, &sink, &err), HC_OK);
    const hc_run_summary *sum = hc_sim_summary(second);
    assert_true(sum->resumed);
    assert_memory_equal(&sum->max_rel_error, &sum_whole.max_rel_error,
                        sizeof(double));
    assert_memory_equal(&sum->final_rel_error, &sum_whole.final_rel_error,
                        sizeof(double));
    assert_same_recording(&whole, &parts);
    hc_sim_free(second);
    free(probe.ck);
    hct_recorder_finish(&whole);
    hct_recorder_finish(&parts);
    free(s);
}

static void resuming_from_a_checkpoint_is_bit_identical(void **state)
{
    (void)state;
    resume_is_bit_identical(HC_INTEGRATOR_VERLET, HC_PRECISION_DOUBLE);
}

/* The other schemes keep the same promise: their checkpoint (with the low
 * parts of compensated pairs) is their whole state. */
static void every_integrator_and_precision_resumes_bit_identically(void **state)
{
    (void)state;
    for (int i = 0; i < HC_INTEGRATOR_COUNT; i++)
        for (int p = 0; p < HC_PRECISION_COUNT; p++)
            if (i || p)
                resume_is_bit_identical(i, p);
}

/* A checkpoint of one scheme never loads into another: the state means
 * something else there (w = v - b0 dt/m F with another b0). */
static void a_checkpoint_of_another_scheme_is_refused(void **state)
{
    (void)state;
    hc_spec *s = scene();
    hc_record_plan plan;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, NULL), HC_OK);
    hc_error err;
    s->dt_us = 0.05; /* the same dt for every scheme */
    hc_sim *a = hc_sim_new(s, &plan, &err);
    assert_non_null(a);
    size_t size = hc_sim_checkpoint_size(a);
    void *ck = malloc(size);
    assert_int_equal(hc_sim_checkpoint_save(a, ck, size), HC_OK);
    s->integrator = HC_INTEGRATOR_BLANES_MOAN4;
    hc_sim *b = hc_sim_new(s, &plan, &err);
    assert_non_null(b);
    assert_int_equal(hc_sim_checkpoint_size(b), size);
    assert_int_equal(hc_sim_checkpoint_load(b, ck, size, &err), HC_ECHECKPOINT);
    hc_sim_free(b);
    hc_sim_free(a);
    free(ck);
    free(s);
}

static void a_cancelled_run_goes_on_where_it_stopped(void **state)
{
    (void)state;
    hc_spec *s = scene();
    hc_error err;
    hct_recorder whole, parts;
    hct_recorder_init(&whole);
    hct_recorder_init(&parts);
    assert_int_equal(hct_run(s, NULL, &whole, NULL, &err), HC_OK);
    hc_record_plan plan;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, NULL), HC_OK);
    hc_sim *sim = hc_sim_new(s, &plan, &err);
    parts.cancel_after = 3;
    hc_sink sink = hct_recorder_sink(&parts);
    sink.progress_every_steps = 5000;
    assert_int_equal(hc_sim_run(sim, &sink, &err), HC_ECANCELLED);
    parts.cancel_after = 0;
    assert_int_equal(hc_sim_run(sim, &sink, &err), HC_OK);
    assert_same_recording(&whole, &parts);
    hc_sim_free(sim);
    hct_recorder_finish(&whole);
    hct_recorder_finish(&parts);
    free(s);
}

static void a_checkpoint_of_another_run_is_refused(void **state)
{
    (void)state;
    hc_spec *s = scene();
    hc_record_plan plan;
    assert_int_equal(hc_record_plan_from_spec(s, &plan, NULL), HC_OK);
    hc_error err;
    hc_sim *a = hc_sim_new(s, &plan, &err);
    size_t size = hc_sim_checkpoint_size(a);
    unsigned char *ck = malloc(size);
    assert_int_equal(hc_sim_checkpoint_save(a, ck, size), HC_OK);

    s->tolerance = 1e-7; /* another dt */
    hc_sim *b = hc_sim_new(s, &plan, &err);
    assert_int_equal(hc_sim_checkpoint_load(b, ck, size, &err), HC_ECHECKPOINT);
    assert_non_null(strstr(err.message, "another run"));
    hc_sim_free(b);

    s->tolerance = 1e-6;
    b = hc_sim_new(s, &plan, &err);
    assert_int_equal(hc_sim_checkpoint_load(b, ck, size - 1, &err), HC_ECHECKPOINT);
    ck[0] ^= 0xff;
    assert_int_equal(hc_sim_checkpoint_load(b, ck, size, &err), HC_ECHECKPOINT);
    hc_sim_free(b);
    hc_sim_free(a);
    free(ck);
    free(s);
}

typedef struct thread_run {
    hc_spec *spec;
    hct_recorder rec;
    int rc;
} thread_run;

static void *run_in_thread(void *arg)
{
    thread_run *t = arg;
    hc_error err;
    t->rc = hct_run(t->spec, NULL, &t->rec, NULL, &err);
    return NULL;
}

static void concurrent_runs_give_the_same_bits(void **state)
{
    (void)state;
    thread_run t[3];
    pthread_t th[3];
    for (int i = 0; i < 3; i++) {
        t[i].spec = scene();
        hct_recorder_init(&t[i].rec);
        assert_int_equal(pthread_create(&th[i], NULL, run_in_thread, &t[i]), 0);
    }
    for (int i = 0; i < 3; i++) {
        assert_int_equal(pthread_join(th[i], NULL), 0);
        assert_int_equal(t[i].rc, HC_OK);
    }
    assert_same_recording(&t[0].rec, &t[1].rec);
    assert_same_recording(&t[0].rec, &t[2].rec);
    for (int i = 0; i < 3; i++) {
        hct_recorder_finish(&t[i].rec);
        free(t[i].spec);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(recording_more_does_not_change_the_trajectory),
        cmocka_unit_test(resuming_from_a_checkpoint_is_bit_identical),
        cmocka_unit_test(every_integrator_and_precision_resumes_bit_identically),
        cmocka_unit_test(a_checkpoint_of_another_scheme_is_refused),
        cmocka_unit_test(a_cancelled_run_goes_on_where_it_stopped),
        cmocka_unit_test(a_checkpoint_of_another_run_is_refused),
        cmocka_unit_test(concurrent_runs_give_the_same_bits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
