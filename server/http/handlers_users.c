/* hertzchain — /v1/me and the admin-only user management of the API.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Tokens are shown exactly once, in the reply that created them; the store
 * keeps only their hash.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http/handlers.h"

/* The user object {"name","admin","created_at","revoked"}. */
static json_t *user_to_json(const hc_user *u)
{
    char t[HC_STORE_TIME_ISO_LEN];
    return json_pack("{s:s, s:b, s:s, s:b}", "name", u->name, "admin",
                     u->admin, "created_at",
                     hc_store_time_iso(u->created_us, t), "revoked",
                     u->revoked);
}

/* Admins only: reply 403 to anyone else and return false. */
static bool require_admin(hc__request *rq, enum MHD_Result *ret)
{
    if (rq->user.admin)
        return true;
    *ret = hc__reply_error(rq, 403, "forbidden", NULL,
                           "only administrators may manage users");
    return false;
}

enum MHD_Result hc__handle_me(hc__request *rq)
{
    return hc__reply_json(rq, 200,
                          json_pack("{s:s, s:b}", "name", rq->user.name,
                                    "admin", rq->user.admin));
}

enum MHD_Result hc__handle_user_list(hc__request *rq)
{
    enum MHD_Result ret;
    if (!require_admin(rq, &ret))
        return ret;
    hc_user *users = NULL;
    size_t count = 0;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_user_list(rq->db, &users, &count, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    json_t *arr = json_array();
    for (size_t i = 0; i < count; i++)
        json_array_append_new(arr, user_to_json(&users[i]));
    free(users);
    return hc__reply_json(rq, 200, json_pack("{s:o}", "users", arr));
}

enum MHD_Result hc__handle_user_add(hc__request *rq)
{
    enum MHD_Result ret;
    if (!require_admin(rq, &ret))
        return ret;
    /* The route's row declares the body: {"name": string, "admin"?: bool},
     * nothing else (checked by hc__route_run). */
    const json_t *body = rq->json;
    json_t *jname = json_object_get(body, "name");
    json_t *jadmin = json_object_get(body, "admin");
    if (!json_is_string(jname))
        return hc__reply_error(rq, 400, "bad_request", "/name",
                               "/name: required, a string");
    if (jadmin && !json_is_boolean(jadmin))
        return hc__reply_error(rq, 400, "bad_request", "/admin",
                               "/admin: must be true or false");
    char token[HC_TOKEN_HEX_LEN + 1];
    hc_user u;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_user_add(rq->db, json_string_value(jname),
                               jadmin && json_is_true(jadmin), token, &u,
                               &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    json_t *doc = json_pack("{s:s, s:b, s:s}", "name", u.name, "admin",
                            u.admin, "token", token);
    memset(token, 0, sizeof token);
    return hc__reply_json(rq, 201, doc);
}

enum MHD_Result hc__handle_user_revoke(hc__request *rq)
{
    enum MHD_Result ret;
    if (!require_admin(rq, &ret))
        return ret;
    hc_user u;
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_user_revoke(rq->db, rq->name, &u, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    /* A revoked user's work stops with their access: their queued jobs
     * are cancelled and their running ones stop at the next progress
     * call (keeping the rows so far), as a cancel by themselves would. */
    int64_t cancelled = 0;
    for (int pass = 0; pass < 2 && rc == HC_OK; pass++) {
        hc_job_filter f = {.owner_id = u.id,
                           .state = pass == 0 ? HC_JOB_QUEUED : HC_JOB_RUNNING,
                           .limit = 200};
        do {
            hc_job *jobs = NULL;
            size_t count = 0;
            int64_t next = 0;
            rc = hc_store_job_list(rq->db, &f, &jobs, &count, &next, &err);
            for (size_t i = 0; rc == HC_OK && i < count; i++) {
                rc = hc_pool_cancel(rq->srv->pool, rq->db, jobs[i].id, &err);
                if (rc == HC_STORE_ENOTFOUND)
                    rc = HC_OK;   /* deleted meanwhile */
                else if (rc == HC_OK)
                    cancelled++;
            }
            hc_job_list_free(jobs, count);
            f.cursor = next;
        } while (rc == HC_OK && f.cursor);
    }
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    json_t *doc = user_to_json(&u);
    json_object_set_new(doc, "jobs_cancelled", json_integer(cancelled));
    return hc__reply_json(rq, 200, doc);
}

enum MHD_Result hc__handle_user_token(hc__request *rq)
{
    enum MHD_Result ret;
    if (!require_admin(rq, &ret))
        return ret;
    char token[HC_TOKEN_HEX_LEN + 1];
    hc_error err;
    hc_error_clear(&err);
    int rc = hc_store_token_new(rq->db, rq->name, token, &err);
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    json_t *doc =
        json_pack("{s:s, s:s}", "name", rq->name, "token", token);
    memset(token, 0, sizeof token);
    return hc__reply_json(rq, 201, doc);
}
