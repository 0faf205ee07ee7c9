/* The collector's checkpoint: a run interrupted at any progress call,
 * whose integrator and collector are saved, freed and loaded into fresh
 * ones, gives results bit-identical to the run never interrupted (the
 * daemon's crash-resume relies on it now that the stored streams are
 * decimated and cannot be replayed into a collector).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include <jansson.h>

#include "analysis_run.h"
#include "hertzchain/analysis.h"
#include "json/spec_json.h"

/* The feed first: the sink's ctx is the runner, read as its feed by the
 * shared callbacks (analysis_run.h). */
typedef struct runner {
    hcta_feed feed;           /* the collector and the sim */
    const hc_spec *spec;
    hc_record_plan plan;
    int calls, stop_at;       /* stop at this progress call (0: never) */
} runner;

static int on_progress(void *ctx, struct hc_sim *sim, const hc_progress *p)
{
    (void)sim;
    (void)p;
    runner *r = ctx;
    return ++r->calls == r->stop_at;
}

static void open_run(runner *r, const hc_spec *spec)
{
    hc_error err;
    r->spec = spec;
    assert_int_equal(hc_record_plan_from_spec(spec, &r->plan, NULL), HC_OK);
    hc_analysis_extend_plan(spec, &r->plan);
    r->feed.sim = hc_sim_new(spec, &r->plan, &err);
    assert_non_null(r->feed.sim);
    r->feed.c = hc_collector_new(spec, hc_sim_system(r->feed.sim), hc_sim_plan(r->feed.sim),
                              &err);
    assert_non_null(r->feed.c);
}

static void close_run(runner *r)
{
    hc_collector_free(r->feed.c);
    hc_sim_free(r->feed.sim);
    r->feed.c = NULL;
    r->feed.sim = NULL;
}

/* results.json of a finished run, without the timings (wall seconds). */
static char *results_text(runner *r)
{
    hc_error err;
    hc_analysis_results *res = NULL;
    assert_int_equal(hc_analysis_run(r->feed.c, hc_sim_summary(r->feed.sim), &res,
                                     &err), HC_OK);
    json_t *j = hc_results_to_json(r->spec, hc_sim_system(r->feed.sim),
                                   hc_sim_summary(r->feed.sim), res);
    assert_non_null(j);
    json_object_del(j, "wall_seconds");
    json_object_del(j, "ns_per_grain_step");
    json_object_del(j, "analysis_seconds");
    json_object_del(j, "resumed");
    char *t = json_dumps(j, JSON_SORT_KEYS | JSON_COMPACT |
                                JSON_REAL_PRECISION(17));
    json_decref(j);
    hc_analysis_results_free(res);
    return t;
}

/* Drop the keys whose values are timings wherever they are. */
static void strip_timings(json_t *j)
{
    const char *key;
    json_t *v;
    void *tmp;
    json_object_foreach_safe(j, tmp, key, v) {
        if (strstr(key, "seconds"))
            json_object_del(j, key);
        else if (json_is_object(v))
            strip_timings(v);
    }
}

static char *clean(char *text)
{
    json_t *j = json_loads(text, 0, NULL);
    free(text);
    assert_non_null(j);
    strip_timings(j);
    char *t = json_dumps(j, JSON_SORT_KEYS | JSON_COMPACT |
                                JSON_REAL_PRECISION(17));
    json_decref(j);
    return t;
}

static void resumed_collector_gives_identical_results(void **state)
{
    (void)state;
    const char *text =
        "{\"chain\": {\"n\": 12, \"radius_mm\": 6.0}, \"t_end_us\": 6000,"
        " \"tolerance\": 1e-6,"
        " \"walls\": {\"left\": {\"d_prefactor\": 19}, \"right\": {\"d_prefactor\": 19}},"
        " \"record\": {\"grain_velocities\": [6], \"every_us\": 50},"
        " \"analysis_options\": {\"dct_window_us\": 4000}}";
    hc_spec *spec = malloc(sizeof *spec);
    hc_error err;
    assert_int_equal(hc_spec_from_text(text, strlen(text), spec, &err), HC_OK);
    hc_sink sink = {NULL, hcta_on_series, hcta_on_vector, on_progress, 2000};

    runner whole = {0};
    open_run(&whole, spec);
    sink.ctx = &whole;
    assert_int_equal(hc_sim_run(whole.feed.sim, &sink, &err), HC_OK);
    char *want = clean(results_text(&whole));
    int total_calls = whole.calls;
    close_run(&whole);
    assert_true(total_calls > 10);

    /* Interrupt at three points (early, middle, inside the late window). */
    int stops[] = {1, total_calls / 2, total_calls - 2};
    for (size_t k = 0; k < sizeof stops / sizeof stops[0]; k++) {
        runner a = {0};
        open_run(&a, spec);
        a.stop_at = stops[k];
        sink.ctx = &a;
        assert_int_equal(hc_sim_run(a.feed.sim, &sink, &err), HC_ECANCELLED);
        size_t ss = hc_sim_checkpoint_size(a.feed.sim);
        size_t cs = hc_collector_state_size(a.feed.c);
        unsigned char *sb = malloc(ss), *cb = malloc(cs);
        assert_int_equal(hc_sim_checkpoint_save(a.feed.sim, sb, ss), HC_OK);
        assert_int_equal(hc_collector_state_save(a.feed.c, cb, cs), HC_OK);
        /* Too small a buffer is refused, not overrun. */
        assert_int_equal(hc_collector_state_save(a.feed.c, cb, cs - 1), HC_EINVAL);
        close_run(&a);

        runner b = {0};
        open_run(&b, spec);
        assert_int_equal(hc_sim_checkpoint_load(b.feed.sim, sb, ss, &err), HC_OK);
        /* Truncated or altered bytes are refused. */
        runner bad = {0};
        open_run(&bad, spec);
        assert_int_equal(hc_collector_state_load(bad.feed.c, cb, cs - 8, &err),
                         HC_ECHECKPOINT);
        close_run(&bad);
        assert_int_equal(hc_collector_state_load(b.feed.c, cb, cs, &err), HC_OK);
        sink.ctx = &b;
        assert_int_equal(hc_sim_run(b.feed.sim, &sink, &err), HC_OK);
        char *got = clean(results_text(&b));
        assert_string_equal(got, want);
        free(got);
        close_run(&b);
        free(sb);
        free(cb);
    }

    /* A collector of another configuration refuses the state. */
    runner a = {0};
    open_run(&a, spec);
    size_t cs = hc_collector_state_size(a.feed.c);
    unsigned char *cb = malloc(cs);
    assert_int_equal(hc_collector_state_save(a.feed.c, cb, cs), HC_OK);
    close_run(&a);
    spec->n = 13;
    runner other = {0};
    open_run(&other, spec);
    assert_int_equal(hc_collector_state_load(other.feed.c, cb, cs, &err),
                     HC_ECHECKPOINT);
    close_run(&other);
    free(cb);
    free(want);
    free(spec);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(resumed_collector_gives_identical_results),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
