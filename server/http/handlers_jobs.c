/* hertzchain — /v1/jobs: submit, list, get, cancel, results.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Each handler: parse, authorize (hc__job_load_visible: owners and admins
 * only, 404 otherwise), act through the pool or the store, reply.  Nothing
 * is written to the database before the request has been fully validated
 * (the pool's submit checks spec, size, cache and quota in that order and
 * changes nothing on failure).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http/handlers.h"
#include "http/job_json.h"
#include "json/spec_json.h"
#include "store/replicas.h"

/* Reply with job id read back from the store (status 200 or 201). */
static enum MHD_Result reply_job(hc__request *rq, unsigned status, int64_t id,
                                 bool location)
{
    hc_job job;
    hc_error err;
    hc_error_clear(&err);
    memset(&job, 0, sizeof job);
    int rc = hc_store_job_get(rq->db, id, true, &job, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    hc__job_overlay_live(rq->srv, &job);
    hc__job_hide_foreign_source(rq->db, &job);
    size_t len;
    char *text = hc__job_to_text(&job, true, &len);
    hc_job_clear(&job);
    if (!text)
        return hc__reply_error(rq, 500, "internal", NULL, "out of memory");
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(len, text, MHD_RESPMEM_MUST_FREE);
    if (!resp) {
        free(text);
        return MHD_NO;
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                            "application/json");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    if (location) {
        char path[64];
        snprintf(path, sizeof path, "/v1/jobs/%lld", (long long)id);
        MHD_add_response_header(resp, MHD_HTTP_HEADER_LOCATION, path);
    }
    return hc__reply(rq, status, resp);
}

enum MHD_Result hc__handle_job_submit(hc__request *rq)
{

    /* hc_spec is tens of KiB: on the heap, not the connection's stack. */
    hc_spec *spec = malloc(sizeof *spec);
    if (!spec)
        return hc__reply_error(rq, 500, "internal", NULL, "out of memory");
    hc_error err;
    hc_error_clear(&err);
    const char *text = rq->body.data ? rq->body.data : "";
    int rc = hc_spec_from_text(text, rq->body.len, spec, &err);
    if (rc != HC_OK) {
        free(spec);
        if (rc == HC_EINVAL)
            return hc__reply_error(rq, 400,
                                   err.field[0] ? "invalid_spec"
                                                : "bad_request",
                                   err.field, "%s", err.message);
        return hc__reply_store_error(rq, rc, &err);
    }

    hc_user me;
    hc__caller_as_user(rq, &me);
    int64_t id = 0;
    rc = hc_pool_submit(rq->srv->pool, rq->db, &me, spec, &id, &err);
    free(spec);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    return reply_job(rq, 201, id, true);
}

enum MHD_Result hc__handle_job_list(hc__request *rq)
{
    enum MHD_Result ret;
    static const char *const states[] = {"queued", "running", "succeeded",
                                         "failed", "cancelled", NULL};
    int state;
    int64_t limit, cursor;
    if (!hc__query_choice(rq, "state", states, -1, &state, &ret) ||
        !hc__query_int(rq, "limit", 50, 1, 200, &limit, &ret) ||
        !hc__query_int(rq, "cursor", 0, 1, INT64_MAX, &cursor, &ret))
        return ret;
    /* The state list and the store's enum are the same order (checked by
     * name, so a reordering of either cannot silently mismatch). */
    if (state >= 0)
        state = hc_job_state_from_name(states[state]);

    hc_job_filter filter = {
        .owner_id = rq->user.admin ? 0 : rq->user.id,
        .state = state,
        .limit = (size_t)limit,
        .cursor = cursor,
    };
    hc_job *jobs = NULL;
    size_t count = 0;
    int64_t next = 0;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_job_list(rq->db, &filter, &jobs, &count, &next, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);

    json_t *arr = json_array();
    for (size_t i = 0; i < count; i++) {
        hc__job_overlay_live(rq->srv, &jobs[i]);
        hc__job_hide_foreign_source(rq->db, &jobs[i]);
        json_array_append_new(arr, hc__job_to_json(&jobs[i], false));
    }
    hc_job_list_free(jobs, count);
    json_t *doc = json_object();
    json_object_set_new(doc, "jobs", arr);
    return hc__reply_page(rq, doc, next);
}

enum MHD_Result hc__handle_job_get(hc__request *rq)
{
    enum MHD_Result ret;
    hc_job job;
    if (!hc__job_load_visible(rq, true, &job, &ret))
        return ret;
    hc__job_hide_foreign_source(rq->db, &job);
    size_t len;
    char *text = hc__job_to_text(&job, true, &len);
    hc_job_clear(&job);
    if (!text)
        return hc__reply_error(rq, 500, "internal", NULL, "out of memory");
    return hc__reply_owned(rq, 200, "application/json", text, len);
}

enum MHD_Result hc__handle_job_cancel(hc__request *rq)
{
    enum MHD_Result ret;
    if (!hc__job_require_visible(rq, &ret))
        return ret;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_pool_cancel(rq->srv->pool, rq->db, rq->id, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    return reply_job(rq, 200, rq->id, false);
}

/* DELETE /v1/jobs/{id}: owner or admin; a running job is cancelled
 * first; everything it stored goes and the pages are returned. */
enum MHD_Result hc__handle_job_delete(hc__request *rq)
{
    enum MHD_Result ret;
    if (!hc__job_require_visible(rq, &ret))
        return ret;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_pool_delete(rq->srv->pool, rq->db, rq->id, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    return hc__reply_json(rq, 200, json_pack("{s:I, s:b}", "id",
                                             (json_int_t)rq->id, "deleted", 1));
}

enum MHD_Result hc__handle_job_results(hc__request *rq)
{
    enum MHD_Result ret;
    hc_job job;
    if (!hc__job_load_visible(rq, false, &job, &ret))
        return ret;
    hc_job_state state = job.state;
    hc_job_clear(&job);

    char *text = NULL;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_results_get(rq->db, rq->id, &text, &err);
    if (rc == HC_STORE_ECONFLICT)
        return hc__reply_error(rq, 409, "conflict", NULL,
                               "job %lld has no results: it is %s (results "
                               "exist once it succeeded)",
                               (long long)rq->id, hc_job_state_name(state));
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    return hc__reply_owned(rq, 200, "application/json", text, strlen(text));
}

/* GET /v1/jobs/{id}/replicas: the replicas of an ensemble job, each with
 * its state, stored progress, error and (when it succeeded) results (a
 * cache hit shows its source's); an empty list for a single job. */
enum MHD_Result hc__handle_job_replicas(hc__request *rq)
{
    enum MHD_Result ret;
    if (!hc__job_require_visible(rq, &ret))
        return ret;
    hc_replica_row *rows = NULL;
    size_t n = 0;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_replicas_get(rq->db, rq->id, true, &rows, &n, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    json_t *arr = json_array();
    for (size_t i = 0; i < n; i++) {
        const hc_replica_row *r = &rows[i];
        json_t *res = r->results_json ? json_loads(r->results_json, 0, NULL)
                                      : NULL;
        json_t *o = json_pack("{s:i, s:s, s:o, s:o, s:o}", "replica",
                              r->replica, "state",
                              hc_job_state_name(r->state), "progress",
                              hc__progress_to_json(&r->progress), "error",
                              r->error ? json_string(r->error) : json_null(),
                              "results", res ? res : json_null());
        if (o)
            json_array_append_new(arr, o);
    }
    hc_replica_rows_free(rows, n);
    return hc__reply_json(rq, 200, json_pack("{s:o}", "replicas", arr));
}
