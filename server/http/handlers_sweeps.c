/* hertzchain — /v1/sweeps and /v1/scenes.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A sweep is a batch of ordinary jobs.  Submitting and cancelling one, and
 * what state it is in, belong to the jobs layer (jobs/sweeps.h:
 * hc_sweep_submit stores the sweep and all its jobs in one transaction,
 * each run admitted as the same job alone would be; a run refused by a
 * limit is recorded with its error and counts as failed).  The handlers
 * parse, authorize, make one call and reply; the sweep's state, progress,
 * table and fits are computed from its jobs on every read, so they can
 * never disagree with the jobs.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http/handlers.h"
#include "jobs/sweeps.h"
#include "json/spec_json.h"
#include "store/sweeps.h"
#include "sweep/scenes.h"
#include "sweep/sweep.h"

/* Loads sweep rq->id when the caller may see it (owner or admin); else
 * replies 404 (another user's sweep answers like a missing one). */
static bool load_visible(hc__request *rq, bool with_json, hc_sweep_row *row,
                         enum MHD_Result *ret)
{
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_sweep_get(rq->db, rq->id, with_json, row, &err);
    if (rc == HC_STORE_ENOTFOUND ||
        (rc == HC_OK && !hc__caller_may_see(rq, row->owner_id))) {
        hc_sweep_row_clear(row);
        *ret = hc__reply_error(rq, 404, "not_found", NULL, "no sweep %lld",
                               (long long)rq->id);
        return false;
    }
    if (rc != HC_OK) {
        hc_sweep_row_clear(row);
        *ret = hc__reply_store_error(rq, rc, &err);
        return false;
    }
    return true;
}

/* The "progress" object of a sweep (a new reference). */
static json_t *progress_json(const hc_sweep_counts *c, size_t n_runs)
{
    return json_pack("{s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:f}", "runs",
                     (json_int_t)n_runs, "queued", (json_int_t)c->queued,
                     "running", (json_int_t)c->running, "succeeded",
                     (json_int_t)c->succeeded, "failed",
                     (json_int_t)(c->failed + c->refused), "cancelled",
                     (json_int_t)c->cancelled, "done",
                     (json_int_t)(c->succeeded + c->failed + c->refused +
                                  c->cancelled),
                     "fraction", c->fraction);
}

/* An ISO time string, or null for 0 ("not yet"); a new reference. */
static json_t *iso_or_null(int64_t t_us)
{
    char buf[HC_STORE_TIME_ISO_LEN];
    return t_us ? json_string(hc_store_time_iso(t_us, buf)) : json_null();
}

/* The short form of a sweep (lists): no points. */
static json_t *sweep_summary(const hc_sweep_row *row, const hc_sweep_counts *c)
{
    char self[64], table[80], cancel[80];
    snprintf(self, sizeof self, "/v1/sweeps/%lld", (long long)row->id);
    snprintf(table, sizeof table, "%s?format=csv", self);
    snprintf(cancel, sizeof cancel, "%s/cancel", self);
    return json_pack("{s:I, s:s, s:s, s:s, s:o, s:o, s:I, s:I, s:o, s:{s:s, s:s, s:s}}",
                     "id", (json_int_t)row->id, "name", row->name, "owner",
                     row->owner, "state", hc_sweep_state(c, row->cancelled_us != 0),
                     "created_at", iso_or_null(row->created_us), "cancelled_at",
                     iso_or_null(row->cancelled_us), "n_points",
                     (json_int_t)row->n_points, "n_runs", (json_int_t)row->n_runs,
                     "progress", progress_json(c, (size_t)row->n_runs), "links",
                     "self", self, "table_csv", table, "cancel", cancel);
}

/* Everything a full view needs: the expansion, the runs, their results. */
typedef struct sweep_view {
    hc_sweep_expansion *ex;
    hc_sweep_run_row *runs;
    size_t n_runs;
    json_t **results;            /* [n_runs], NULL where none */
} sweep_view;

/* Frees everything a view loaded. */
static void view_clear(sweep_view *v)
{
    for (size_t i = 0; v->results && i < v->n_runs; i++)
        json_decref(v->results[i]);
    free(v->results);
    hc_sweep_runs_free(v->runs, v->n_runs);
    hc_sweep_expansion_free(v->ex);
    memset(v, 0, sizeof *v);
}

/* Reads the runs (live state overlaid) and, when ex_json is given, the
 * expansion and every succeeded run's results.  HC_OK or a store status. */
static int view_load(hc__request *rq, const hc_sweep_row *row, bool full,
                     hc_sweep_expansion *given, sweep_view *v, hc_error *err)
{
    memset(v, 0, sizeof *v);
    v->ex = given;
    int rc = hc_sweep_runs_live(rq->srv->pool, rq->db, row->id, &v->runs,
                                &v->n_runs, err);
    if (rc != HC_OK)
        return rc;
    if (!full)
        return HC_OK;
    json_error_t jerr;
    json_t *ej = v->ex ? NULL
                       : json_loads(row->expansion_json ? row->expansion_json
                                                        : "",
                                    0, &jerr);
    rc = v->ex ? HC_OK
         : ej  ? hc_sweep_expansion_from_json(ej, &v->ex, err)
               : hc_error_set(err, HC_EINTERNAL, NULL,
                              "sweep %lld: stored expansion unreadable: %s",
                              (long long)row->id, jerr.text);
    json_decref(ej);
    if (rc != HC_OK)
        return rc;
    if (v->ex->n_runs != v->n_runs)
        return hc_error_set(err, HC_EINTERNAL, NULL,
                            "sweep %lld: %zu runs stored, %zu expanded",
                            (long long)row->id, v->n_runs, v->ex->n_runs);
    v->results = calloc(v->n_runs ? v->n_runs : 1, sizeof *v->results);
    if (!v->results)
        return hc_error_set(err, HC_ENOMEM, NULL, "out of memory");
    for (size_t i = 0; i < v->n_runs; i++) {
        if (v->runs[i].job_state != HC_JOB_SUCCEEDED)
            continue;
        char *text = NULL;
        hc_error rerr;
        if (hc_store_results_get(rq->db, v->runs[i].job_id, &text, &rerr) == HC_OK) {
            v->results[i] = json_loads(text, 0, NULL);
            free(text);
        }
    }
    return HC_OK;
}

/* The full sweep document. */
static json_t *sweep_full(const hc_sweep_row *row, const sweep_view *v)
{
    hc_sweep_counts c = hc_sweep_count_runs(v->runs, v->n_runs);
    json_t *doc = sweep_summary(row, &c);
    const hc_sweep_expansion *ex = v->ex;
    json_t *axes = json_array();
    for (size_t a = 0; a < ex->n_axes; a++)
        json_array_append_new(axes, json_string(ex->axis_labels[a]));
    json_object_set_new(doc, "axes", axes);
    json_object_set_new(doc, "replicas", json_integer(ex->replicas));

    json_t *table = hc_sweep_table_json(ex, v->results);
    json_t *failed = json_array();
    for (size_t p = 0; table && p < ex->n_points; p++) {
        json_t *row_j = json_array_get(table, p);
        json_t *runs = json_array();
        hc_sweep_counts pc = hc_sweep_count_runs(
            &v->runs[p * (size_t)ex->replicas], (size_t)ex->replicas);
        for (int k = 0; k < ex->replicas; k++) {
            const hc_sweep_run_row *r = &v->runs[p * (size_t)ex->replicas + (size_t)k];
            const char *state = hc_sweep_run_state(r);
            char link[64];
            snprintf(link, sizeof link, "/v1/jobs/%lld", (long long)r->job_id);
            json_t *rj = json_pack("{s:i, s:o, s:s, s:o, s:o}", "replica", k, "job_id",
                                   r->job_id > 0 ? json_integer(r->job_id)
                                                 : json_null(),
                                   "state", state, "error",
                                   r->error ? json_string(r->error) : json_null(),
                                   "link",
                                   r->job_id > 0 ? json_string(link) : json_null());
            json_array_append_new(runs, rj);
            if (r->job_state == HC_JOB_FAILED || r->job_state < 0)
                json_array_append_new(
                    failed, json_pack("{s:I, s:i, s:o, s:s, s:s}", "point",
                                      (json_int_t)p, "replica", k, "job_id",
                                      r->job_id > 0 ? json_integer(r->job_id)
                                                    : json_null(),
                                      "state", state, "error",
                                      r->error ? r->error : "(no message)"));
        }
        json_object_set_new(row_j, "state", json_string(hc_sweep_state(&pc, false)));
        json_object_set_new(row_j, "runs", runs);
    }
    json_object_set_new(doc, "points", table ? table : json_array());
    json_object_set_new(doc, "failed", failed);
    json_t *fits = hc_sweep_fits_json(ex, v->results);
    json_object_set_new(doc, "fits", fits ? fits : json_array());
    return doc;
}

/* Reply with the sweep id's full view (status 200 or 201).  ex, when not
 * NULL, is the sweep's expansion as just stored (taken over: freed here),
 * which spares reading the stored text back. */
static enum MHD_Result reply_sweep(hc__request *rq, unsigned status, int64_t id,
                                   bool location, hc_sweep_expansion *ex)
{
    hc_sweep_row row;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_sweep_get(rq->db, id, ex == NULL, &row, &err);
    if (rc != HC_OK) {
        hc_sweep_expansion_free(ex);
        return hc__reply_store_error(rq, rc, &err);
    }
    sweep_view v;
    rc = view_load(rq, &row, true, ex, &v, &err);
    if (rc != HC_OK) {
        view_clear(&v);
        hc_sweep_row_clear(&row);
        return hc__reply_store_error(rq, rc, &err);
    }
    struct MHD_Response *resp = hc__json_response(sweep_full(&row, &v));
    view_clear(&v);
    hc_sweep_row_clear(&row);
    if (!resp)
        return MHD_NO;
    if (location) {
        char path[64];
        snprintf(path, sizeof path, "/v1/sweeps/%lld", (long long)id);
        MHD_add_response_header(resp, MHD_HTTP_HEADER_LOCATION, path);
    }
    return hc__reply(rq, status, resp);
}

/* {"scene": NAME, "replicas"?, "replica_perturbation"?, "replica_mode"?,
 * "name"?}: the scene's request with those fields replaced.  NULL after
 * replying when the scene is unknown. */
static json_t *scene_request(hc__request *rq, const json_t *body,
                             enum MHD_Result *ret)
{
    const json_t *sj = json_object_get(body, "scene");
    const hc_scene *scene = json_is_string(sj) ? hc_scene_find(json_string_value(sj))
                                               : NULL;
    if (!scene) {
        *ret = hc__reply_error(rq, 400, "invalid_spec", "/scene",
                               "/scene: no scene called %s (GET /v1/scenes lists them)",
                               json_is_string(sj) ? json_string_value(sj) : "that");
        return NULL;
    }
    hc_error err;
    json_t *parsed = hc_scene_json(scene, &err);
    json_t *req = parsed ? hc_scene_sweep_request(parsed, &err) : NULL;
    json_decref(parsed);
    if (!req) {
        *ret = hc__reply_error(rq, 500, "internal", NULL, "%s", err.message);
        return NULL;
    }
    const char *const overrides[] = {"name", "replicas", "replica_perturbation",
                                     "replica_mode"};
    for (size_t i = 0; i < sizeof overrides / sizeof overrides[0]; i++) {
        json_t *o = json_object_get(body, overrides[i]);
        if (o)
            json_object_set(req, overrides[i], o);
    }
    return req;
}

/* POST /v1/sweeps: the request (or the scene's), one call that stores the
 * sweep and all its jobs, reply 201 with the sweep. */
enum MHD_Result hc__handle_sweep_submit(hc__request *rq)
{
    enum MHD_Result ret = MHD_NO;
    /* rq->json: an object; a sweep by scene has only the fields the route's
     * row allows (hc__route_run). */
    json_t *body = rq->json;
    json_t *req_json = json_object_get(body, "scene")
                           ? scene_request(rq, body, &ret)
                           : json_incref(body);
    if (!req_json)
        return ret;
    hc_user me;
    hc__caller_as_user(rq, &me);
    hc_error err;
    hc_error_clear(&err);
    int64_t id = 0;
    hc_sweep_expansion *ex = NULL;
    int rc = hc_sweep_submit(rq->srv->pool, rq->db, &me, req_json, &id, &ex,
                             &err);
    json_decref(req_json);
    /* A sweep's input error is always about its spec (named or not). */
    if (rc == HC_EINVAL)
        return hc__reply_error(rq, 400, "invalid_spec", err.field, "%s",
                               err.message);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    return reply_sweep(rq, 201, id, true, ex);
}

/* GET /v1/sweeps/{id}: the sweep object, or its table as CSV. */
enum MHD_Result hc__handle_sweep_get(hc__request *rq)
{
    enum MHD_Result ret;
    static const char *const formats[] = {"json", "csv", NULL};
    int format;
    if (!hc__query_choice(rq, "format", formats, hc__accepts_csv(rq) ? 1 : 0,
                          &format, &ret))
        return ret;
    hc_sweep_row row;
    if (!load_visible(rq, true, &row, &ret))
        return ret;
    if (format == 0) {
        hc_sweep_row_clear(&row);
        return reply_sweep(rq, 200, rq->id, false, NULL);
    }
    sweep_view v;
    hc_error err;
    hc_error_clear(&err);
    int rc = view_load(rq, &row, true, NULL, &v, &err);
    hc_sweep_row_clear(&row);
    if (rc != HC_OK) {
        view_clear(&v);
        return hc__reply_store_error(rq, rc, &err);
    }
    char *csv = hc_sweep_table_csv(v.ex, v.results);
    view_clear(&v);
    if (!csv)
        return hc__reply_error(rq, 500, "internal", NULL, "out of memory");
    return hc__reply_owned(rq, 200, "text/csv; charset=utf-8", csv, strlen(csv));
}

/* GET /v1/sweeps: a page of the caller's sweeps (everyone's for admins). */
enum MHD_Result hc__handle_sweep_list(hc__request *rq)
{
    enum MHD_Result ret;
    int64_t limit, cursor;
    if (!hc__query_int(rq, "limit", 50, 1, 200, &limit, &ret) ||
        !hc__query_int(rq, "cursor", 0, 1, INT64_MAX, &cursor, &ret))
        return ret;
    hc_sweep_row *rows = NULL;
    size_t count = 0;
    int64_t next = 0;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_sweep_list(rq->db, rq->user.admin ? 0 : rq->user.id,
                                 (size_t)limit, cursor, &rows, &count, &next, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    json_t *arr = json_array();
    for (size_t i = 0; i < count; i++) {
        sweep_view v;
        rc = view_load(rq, &rows[i], false, NULL, &v, &err);
        if (rc != HC_OK) {
            view_clear(&v);
            hc_sweep_list_free(rows, count);
            json_decref(arr);
            return hc__reply_store_error(rq, rc, &err);
        }
        hc_sweep_counts c = hc_sweep_count_runs(v.runs, v.n_runs);
        json_array_append_new(arr, sweep_summary(&rows[i], &c));
        view_clear(&v);
    }
    hc_sweep_list_free(rows, count);
    json_t *doc = json_pack("{s:o}", "sweeps", arr);
    return hc__reply_page(rq, doc, next);
}

/* POST /v1/sweeps/{id}/cancel: mark the sweep and cancel its unfinished
 * jobs. */
enum MHD_Result hc__handle_sweep_cancel(hc__request *rq)
{
    enum MHD_Result ret;
    hc_sweep_row row;
    if (!load_visible(rq, false, &row, &ret))
        return ret;
    hc_sweep_row_clear(&row);
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_sweep_cancel(rq->srv->pool, rq->db, rq->id, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    return reply_sweep(rq, 200, rq->id, false, NULL);
}

/* DELETE /v1/sweeps/{id}: owner or admin; its runs are cancelled, then
 * the sweep and every job of it deleted. */
enum MHD_Result hc__handle_sweep_delete(hc__request *rq)
{
    enum MHD_Result ret;
    hc_sweep_row row;
    if (!load_visible(rq, false, &row, &ret))
        return ret;
    hc_sweep_row_clear(&row);
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_pool_sweep_delete(rq->srv->pool, rq->db, rq->id, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    return hc__reply_json(rq, 200, json_pack("{s:I, s:b}", "id",
                                             (json_int_t)rq->id, "deleted", 1));
}

/* A scene's listing entry: its envelope without the body, and how many
 * points and runs it makes. */
static json_t *scene_summary(const hc_scene *s, const json_t *scene)
{
    json_t *o = json_pack("{s:s, s:O, s:O, s:O, s:O}", "name", s->name, "title",
                          json_object_get(scene, "title"), "figure",
                          json_object_get(scene, "figure"), "description",
                          json_object_get(scene, "description"), "kind",
                          json_object_get(scene, "kind"));
    hc_error err;
    json_t *req_json = hc_scene_sweep_request(scene, &err);
    hc_sweep_request *req = NULL;
    if (req_json && hc_sweep_request_from_json(req_json, &req, &err) == HC_OK) {
        json_object_set_new(o, "points",
                            json_integer((json_int_t)hc_sweep_point_count(req)));
        json_object_set_new(o, "runs",
                            json_integer((json_int_t)(hc_sweep_point_count(req) *
                                                      (size_t)req->replicas)));
    }
    hc_sweep_request_free(req);
    json_decref(req_json);
    char self[HC_HTTP_NAME_MAX + 16];
    snprintf(self, sizeof self, "/v1/scenes/%s", s->name);
    json_object_set_new(o, "links", json_pack("{s:s}", "self", self));
    return o;
}

/* GET /v1/scenes: every embedded scene without its body. */
enum MHD_Result hc__handle_scene_list(hc__request *rq)
{
    size_t count;
    const hc_scene *scenes = hc_scenes(&count);
    json_t *arr = json_array();
    for (size_t i = 0; i < count; i++) {
        hc_error err;
        json_t *scene = hc_scene_json(&scenes[i], &err);
        if (!scene) {
            json_decref(arr);
            return hc__reply_error(rq, 500, "internal", NULL, "%s", err.message);
        }
        json_array_append_new(arr, scene_summary(&scenes[i], scene));
        json_decref(scene);
    }
    return hc__reply_json(rq, 200, json_pack("{s:o}", "scenes", arr));
}

/* GET /v1/scenes/{name}: one scene with its body. */
enum MHD_Result hc__handle_scene_get(hc__request *rq)
{
    const hc_scene *s = hc_scene_find(rq->name);
    if (!s)
        return hc__reply_error(rq, 404, "not_found", NULL, "no scene %s", rq->name);
    hc_error err;
    json_t *scene = hc_scene_json(s, &err);
    if (!scene)
        return hc__reply_error(rq, 500, "internal", NULL, "%s", err.message);
    json_t *summary = scene_summary(s, scene);
    json_object_set(summary, "body", json_object_get(scene, "body"));
    json_decref(scene);
    return hc__reply_json(rq, 200, summary);
}
