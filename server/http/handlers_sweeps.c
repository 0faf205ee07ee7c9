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
#include "http/sweep_json.h"
#include "jobs/sweeps.h"
#include "json/spec_json.h"
#include "store/sweeps.h"
#include "sweep/scenes.h"
#include "sweep/sweep.h"

/* For handlers that act on sweep rq->id: true when it exists and the
 * caller may see it (owner or admin); else false with the reply in *ret:
 * 404 (another user's sweep answers like a missing one) or the store's
 * error. */
static bool require_visible(hc__request *rq, enum MHD_Result *ret)
{
    hc_sweep_row row;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_sweep_get(rq->db, rq->id, false, &row, &err);
    bool visible = rc == HC_OK && hc__caller_may_see(rq, row.owner_id);
    hc_sweep_row_clear(&row);
    if (visible)
        return true;
    if (rc == HC_OK || rc == HC_STORE_ENOTFOUND)
        *ret = hc__reply_error(rq, 404, "not_found", NULL, "no sweep %lld",
                               (long long)rq->id);
    else
        *ret = hc__reply_store_error(rq, rc, &err);
    return false;
}

/* Reply with the full sweep object of id (status 200 or 201), streamed.
 * ex, when not NULL, is its expansion as just stored (taken over). */
static enum MHD_Result reply_sweep(hc__request *rq, unsigned status, int64_t id,
                                   bool location, hc_sweep_expansion *ex)
{
    hc_sweep_view v;
    hc_error err;
    hc_error_clear(&err);
    char path[64];
    snprintf(path, sizeof path, "/v1/sweeps/%lld", (long long)id);
    int rc = hc_sweep_view_load(rq->srv->pool, rq->db, id, true, ex, &v, &err);
    struct MHD_Response *resp = NULL;
    if (rc == HC_OK) {
        resp = hc__sweep_doc_response(&v);
        if (!resp)
            return MHD_NO;
    } else {
        hc_sweep_view_clear(&v);
        /* Created already (committed): the reply must still say so, not
         * suggest that nothing was stored, when only reading it back
         * failed. */
        if (!location)
            return hc__reply_store_error(rq, rc, &err);
        resp = hc__json_response(json_pack(
            "{s:I, s:s, s:{s:s}}", "id", (json_int_t)id, "warning",
            "the sweep is stored; reading it back for this reply failed: "
            "GET its link", "links", "self", path));
        if (!resp)
            return MHD_NO;
    }
    if (location)
        MHD_add_response_header(resp, MHD_HTTP_HEADER_LOCATION, path);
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
    if (!require_visible(rq, &ret))
        return ret;
    if (format == 0)
        return reply_sweep(rq, 200, rq->id, false, NULL);
    hc_sweep_view v;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_sweep_view_load(rq->srv->pool, rq->db, rq->id, true, NULL, &v,
                                &err);
    if (rc != HC_OK) {
        hc_sweep_view_clear(&v);
        return hc__reply_store_error(rq, rc, &err);
    }
    struct MHD_Response *resp = hc__sweep_csv_response(&v);
    return resp ? hc__reply(rq, 200, resp) : MHD_NO;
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
        hc_sweep_run_row *runs = NULL;
        size_t n = 0;
        rc = hc_sweep_runs_live(rq->srv->pool, rq->db, rows[i].id, &runs, &n,
                                &err);
        if (rc != HC_OK) {
            hc_sweep_list_free(rows, count);
            json_decref(arr);
            return hc__reply_store_error(rq, rc, &err);
        }
        hc_sweep_counts c = hc_sweep_count_runs(runs, n);
        hc_sweep_runs_free(runs, n);
        json_array_append_new(arr, hc__sweep_summary_json(&rows[i], &c));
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
    if (!require_visible(rq, &ret))
        return ret;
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
    if (!require_visible(rq, &ret))
        return ret;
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
        /* One job per point (its replicas an ensemble inside it). */
        json_object_set_new(o, "runs",
                            json_integer((json_int_t)hc_sweep_point_count(req)));
        json_object_set_new(o, "replicas", json_integer(req->replicas));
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
