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

/* A user's usage and the limits that apply to them:
 * {"storage": {"stored_bytes", "reserved_bytes", "quota_bytes",
 *  "quota_default"}, "cpu_seconds", "jobs": {"queued", "running", "total"},
 *  "limits": {...}}; NULL on a database error (err filled). */
static json_t *usage_json(hc__request *rq, int64_t user_id, int *rc,
                          hc_error *err)
{
    hc_user_usage u;
    *rc = hc_store_user_usage(rq->db, user_id, &u, err);
    if (*rc != HC_OK)
        return NULL;
    const hc_pool_config *cfg = hc_pool_config_of(rq->srv->pool);
    return json_pack(
        "{s:{s:I, s:I, s:I, s:b}, s:f, s:{s:I, s:I, s:I},"
        " s:{s:I, s:f, s:I, s:I}}",
        "storage", "stored_bytes", (json_int_t)u.stored_bytes,
        "reserved_bytes", (json_int_t)u.reserved_bytes, "quota_bytes",
        (json_int_t)hc_pool_quota_of(rq->srv->pool, &u), "quota_default",
        u.quota_bytes < 0, "cpu_seconds", u.cpu_seconds, "jobs", "queued",
        (json_int_t)u.queued, "running", (json_int_t)u.running, "total",
        (json_int_t)u.jobs, "limits", "max_job_storage_bytes",
        (json_int_t)cfg->max_job_storage_bytes, "max_job_size_grain_steps",
        cfg->max_job_size, "max_queued_jobs",
        (json_int_t)cfg->max_queued_per_user, "min_free_disk_bytes",
        (json_int_t)cfg->min_free_disk_bytes);
}

/* Merge the members of src into dst (both objects); consumes src. */
static json_t *merged(json_t *dst, json_t *src)
{
    if (dst && src)
        json_object_update(dst, src);
    json_decref(src);
    return dst;
}

enum MHD_Result hc__handle_me(hc__request *rq)
{
    hc_error err;
    hc_error_clear(&err);
    int rc;
    json_t *usage = usage_json(rq, rq->user.id, &rc, &err);
    if (!usage)
        return rc != HC_OK ? hc__reply_store_error(rq, rc, &err)
                           : hc__reply_error(rq, 500, "internal", NULL,
                                             "out of memory");
    return hc__reply_json(rq, 200,
                          merged(json_pack("{s:s, s:b}", "name", rq->user.name,
                                           "admin", rq->user.admin),
                                 usage));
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
    for (size_t i = 0; i < count && rc == HC_OK; i++) {
        json_t *usage = usage_json(rq, users[i].id, &rc, &err);
        json_array_append_new(arr, merged(user_to_json(&users[i]), usage));
    }
    free(users);
    if (rc != HC_OK) {
        json_decref(arr);
        return hc__reply_store_error(rq, rc, &err);
    }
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
    int64_t cancelled = 0;
    int rc = hc_pool_user_revoke(rq->srv->pool, rq->db, rq->name, &u,
                                 &cancelled, &err);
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

/* POST /v1/users/{name}/quota {"storage_gb": X} (GiB, X >= 0, or null for
 * the daemon's default): admins only.  The route's row admits only that
 * field (rq->json). */
enum MHD_Result hc__handle_user_quota(hc__request *rq)
{
    enum MHD_Result ret;
    if (!require_admin(rq, &ret))
        return ret;
    json_t *gb = json_object_get(rq->json, "storage_gb");
    double v = json_is_number(gb) ? json_number_value(gb) : -1;
    bool ok = (gb && json_is_null(gb)) || (json_is_number(gb) && v >= 0 &&
                                           v <= 1e9);
    if (!ok)
        return hc__reply_error(rq, 400, "bad_request", "/storage_gb",
                               "/storage_gb: required, a number of GiB in "
                               "0 … 1e9, or null for the daemon's default");
    hc_error err;
    hc_error_clear(&err);
    hc_user u;
    int rc = hc_store_user_get(rq->db, rq->name, &u, &err);
    if (rc == HC_OK)
        rc = hc_store_user_set_quota(rq->db, rq->name,
                                     v < 0 ? -1 : (int64_t)(v * 1073741824.0),
                                     &err);
    json_t *usage = rc == HC_OK ? usage_json(rq, u.id, &rc, &err) : NULL;
    if (rc != HC_OK)
        return hc__reply_store_error(rq, rc, &err);
    return hc__reply_json(rq, 200, merged(user_to_json(&u), usage));
}
