#include "hc_test_util.h"

#include <stdlib.h>
#include <string.h>

hc_spec *hct_spec(int n, const char *material, double t_end_us, double dt_us,
                  double tolerance)
{
    hc_spec *s = malloc(sizeof *s);
    if (!s)
        abort();
    hc_spec_init(s);
    s->n = n;
    s->material = *hc_material_find(material);
    s->left.kind = s->right.kind = HC_WALL_MATERIAL;
    s->left.material = s->right.material = s->material;
    s->t_end_us = t_end_us;
    s->dt_us = dt_us;
    if (tolerance > 0)
        s->tolerance = tolerance;
    return s;
}

void hct_walls_prefactor(hc_spec *s, double d_w)
{
    s->left.kind = s->right.kind = HC_WALL_PREFACTOR;
    s->left.d_prefactor = s->right.d_prefactor = d_w;
}

void hct_walls_absent(hc_spec *s)
{
    s->left.kind = s->right.kind = HC_WALL_ABSENT;
}

void hct_recorder_init(hct_recorder *r)
{
    memset(r, 0, sizeof *r);
}

void hct_recorder_finish(hct_recorder *r)
{
    free(r->samples);
    for (int k = 0; k < 5; k++) {
        for (size_t i = 0; i < r->n_rows[k]; i++)
            free(r->rows[k][i].values);
        free(r->rows[k]);
    }
    memset(r, 0, sizeof *r);
}

static int on_series(void *ctx, const hc_sample *s)
{
    hct_recorder *r = ctx;
    if (r->n_samples == r->cap_samples) {
        size_t cap = r->cap_samples ? 2 * r->cap_samples : 1024;
        hc_sample *p = realloc(r->samples, cap * sizeof *p);
        if (!p)
            return 1;
        r->samples = p;
        r->cap_samples = cap;
    }
    r->samples[r->n_samples++] = *s;
    return 0;
}

static int on_vector(void *ctx, hc_stream stream, int64_t step, double t_us,
                     const double *values, size_t count)
{
    hct_recorder *r = ctx;
    int k = (int)stream;
    if (k < 0 || k >= 5)
        return 1;
    if (r->n_rows[k] == r->cap_rows[k]) {
        size_t cap = r->cap_rows[k] ? 2 * r->cap_rows[k] : 256;
        hct_vec_row *p = realloc(r->rows[k], cap * sizeof *p);
        if (!p)
            return 1;
        r->rows[k] = p;
        r->cap_rows[k] = cap;
    }
    hct_vec_row *row = &r->rows[k][r->n_rows[k]++];
    row->step = step;
    row->t_us = t_us;
    row->count = count;
    row->values = malloc(count * sizeof(double));
    if (!row->values)
        return 1;
    memcpy(row->values, values, count * sizeof(double));
    return 0;
}

static int on_progress(void *ctx, hc_sim *sim, const hc_progress *p)
{
    (void)sim;
    (void)p;
    hct_recorder *r = ctx;
    r->progress_calls++;
    return r->cancel_after > 0 && r->progress_calls >= r->cancel_after;
}

hc_sink hct_recorder_sink(hct_recorder *r)
{
    hc_sink k = {r, on_series, on_vector, on_progress, 0};
    return k;
}

int hct_run(const hc_spec *spec, const hc_record_plan *plan,
            hct_recorder *rec, hc_run_summary *sum, hc_error *err)
{
    hc_record_plan own;
    if (!plan) {
        int rc = hc_record_plan_from_spec(spec, &own, err);
        if (rc != HC_OK)
            return rc;
        plan = &own;
    }
    hc_sim *sim = hc_sim_new(spec, plan, err);
    if (!sim)
        return err->code ? err->code : HC_EINTERNAL;
    hc_sink sink = hct_recorder_sink(rec);
    int rc = hc_sim_run(sim, &sink, err);
    if (sum)
        *sum = *hc_sim_summary(sim);
    hc_sim_free(sim);
    return rc;
}
