/* hertzchain — the static routing table and its matcher.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Taler's pattern: one table {method, path pattern, handler}; a path no row
 * matches is 404, a path some row matches with another method is 405 with
 * an Allow header.  Placeholders are checked here ({id} is a positive
 * decimal, {name} a user name), so a malformed id is simply "not found".
 *
 * Each row also declares the query parameters the route takes and how its
 * body is unpacked; hc__route_run enforces both before the handler runs,
 * so no handler can forget to: an unknown parameter is a 400 naming it,
 * an unknown field of a strict body a 400 naming its JSON pointer.
 */
#include <stdio.h>
#include <string.h>

#include "common/unconst.h"
#include "http/handlers.h"

/* Query parameters of the routes that take any (NULL-terminated lists);
 * a route whose list is NULL takes none. */
static const char *const q_job_list[] = {"state", "limit", "cursor", NULL};
static const char *const q_stream[] = {"from_us", "to_us", "max_points",
                                       "format", NULL};
static const char *const q_sweep_get[] = {"format", NULL};
static const char *const q_page[] = {"limit", "cursor", NULL};

/* Body fields of the strict object bodies. */
static const char *const b_user[] = {"name", "admin", NULL};
static const char *const b_quota[] = {"storage_gb", NULL};
/* A sweep given by scene: {"scene", and these replacing the scene's}. */
static const char *const b_scene[] = {"scene", "name", "replicas",
                                      "replica_perturbation", "replica_mode",
                                      NULL};

/* method, pattern, handler, auth, json_body, metrics label, query
 * parameters, body rule, body fields. */
static const hc__route routes[] = {
    {"GET", "/v1/health", hc__handle_health, false, false, "health", NULL,
     HC_BODY_NONE, NULL},
    {"GET", "/v1/me", hc__handle_me, true, false, "me", NULL, HC_BODY_NONE,
     NULL},
    {"GET", "/v1/materials", hc__handle_materials, true, false, "materials",
     NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/spec/defaults", hc__handle_spec_defaults, true, false,
     "spec_defaults", NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/analyses", hc__handle_analyses, true, false, "analyses",
     NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/jobs", hc__handle_job_list, true, false, "job_list",
     q_job_list, HC_BODY_NONE, NULL},
    {"POST", "/v1/jobs", hc__handle_job_submit, true, true, "job_submit", NULL,
     HC_BODY_SPEC, NULL},
    {"GET", "/v1/jobs/{id}", hc__handle_job_get, true, false, "job_get", NULL,
     HC_BODY_NONE, NULL},
    {"DELETE", "/v1/jobs/{id}", hc__handle_job_delete, true, false,
     "job_delete", NULL, HC_BODY_NONE, NULL},
    {"POST", "/v1/jobs/{id}/cancel", hc__handle_job_cancel, true, false,
     "job_cancel", NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/jobs/{id}/events", hc__handle_job_events, true, false,
     "job_events", NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/jobs/{id}/results", hc__handle_job_results, true, false,
     "job_results", NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/jobs/{id}/replicas", hc__handle_job_replicas, true, false,
     "job_replicas", NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/jobs/{id}/series", hc__handle_job_series, true, false,
     "job_series", q_stream, HC_BODY_NONE, NULL},
    {"GET", "/v1/jobs/{id}/ke_density", hc__handle_job_ke_density, true,
     false, "job_ke_density", q_stream, HC_BODY_NONE, NULL},
    {"GET", "/v1/jobs/{id}/grain_velocities",
     hc__handle_job_grain_velocities, true, false, "job_grain_velocities",
     q_stream, HC_BODY_NONE, NULL},
    {"GET", "/v1/jobs/{id}/curves", hc__handle_job_curves, true, false,
     "job_curves", NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/jobs/{id}/curves/{name}", hc__handle_job_curve, true, false,
     "job_curve", NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/sweeps", hc__handle_sweep_list, true, false, "sweep_list",
     q_page, HC_BODY_NONE, NULL},
    {"POST", "/v1/sweeps", hc__handle_sweep_submit, true, true, "sweep_submit",
     NULL, HC_BODY_SWEEP, b_scene},
    {"GET", "/v1/sweeps/{id}", hc__handle_sweep_get, true, false, "sweep_get",
     q_sweep_get, HC_BODY_NONE, NULL},
    {"DELETE", "/v1/sweeps/{id}", hc__handle_sweep_delete, true, false,
     "sweep_delete", NULL, HC_BODY_NONE, NULL},
    {"POST", "/v1/sweeps/{id}/cancel", hc__handle_sweep_cancel, true, false,
     "sweep_cancel", NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/scenes", hc__handle_scene_list, true, false, "scene_list",
     NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/scenes/{name}", hc__handle_scene_get, true, false,
     "scene_get", NULL, HC_BODY_NONE, NULL},
    {"GET", "/v1/users", hc__handle_user_list, true, false, "user_list", NULL,
     HC_BODY_NONE, NULL},
    {"POST", "/v1/users", hc__handle_user_add, true, true, "user_add", NULL,
     HC_BODY_FIELDS, b_user},
    {"POST", "/v1/users/{name}/revoke", hc__handle_user_revoke, true, false,
     "user_revoke", NULL, HC_BODY_NONE, NULL},
    {"POST", "/v1/users/{name}/tokens", hc__handle_user_token, true, false,
     "user_token", NULL, HC_BODY_NONE, NULL},
    {"POST", "/v1/users/{name}/quota", hc__handle_user_quota, true, true,
     "user_quota", NULL, HC_BODY_FIELDS, b_quota},
    {"GET", "/metrics", hc__handle_metrics, false, false, "metrics", NULL,
     HC_BODY_NONE, NULL},
};

/* The table; static storage, never freed. */
const hc__route *hc__routes(size_t *count)
{
    *count = sizeof routes / sizeof routes[0];
    return routes;
}

/* Whether seg (of length len) is a job id: 1–18 decimal digits without a
 * leading zero, so it fits int64_t. */
static bool parse_id(const char *seg, size_t len, int64_t *id)
{
    if (len == 0 || len > 18 || seg[0] == '0')
        return false;
    int64_t v = 0;
    for (size_t i = 0; i < len; i++) {
        if (seg[i] < '0' || seg[i] > '9')
            return false;
        v = v * 10 + (seg[i] - '0');
    }
    *id = v;
    return true;
}

/* Whether seg is a user name: 1–63 of [A-Za-z0-9_.-], not starting with a
 * dot. */
static bool parse_name(const char *seg, size_t len, char name[HC_HTTP_NAME_MAX])
{
    if (len == 0 || len >= HC_HTTP_NAME_MAX || seg[0] == '.')
        return false;
    for (size_t i = 0; i < len; i++) {
        char c = seg[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
              (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-'))
            return false;
    }
    memcpy(name, seg, len);
    name[len] = '\0';
    return true;
}

/* Whether path matches pattern segment by segment; fills the placeholders. */
static bool match_pattern(const char *pattern, const char *path, int64_t *id,
                          char name[HC_HTTP_NAME_MAX])
{
    const char *p = pattern, *s = path;
    for (;;) {
        if (*p != '/' || *s != '/')
            return *p == '\0' && *s == '\0';
        p++;
        s++;
        size_t plen = strcspn(p, "/"), slen = strcspn(s, "/");
        if (plen == 4 && memcmp(p, "{id}", 4) == 0) {
            if (!parse_id(s, slen, id))
                return false;
        } else if (plen == 6 && memcmp(p, "{name}", 6) == 0) {
            if (!parse_name(s, slen, name))
                return false;
        } else if (plen != slen || memcmp(p, s, plen) != 0) {
            return false;
        }
        p += plen;
        s += slen;
    }
}

hc__route_match hc__route_find(const char *method, const char *path,
                               const hc__route **route, int64_t *id,
                               char name[HC_HTTP_NAME_MAX], char *allow,
                               size_t allow_len)
{
    /* HEAD is GET without a body; libmicrohttpd drops the body itself. */
    const char *want = strcmp(method, "HEAD") == 0 ? "GET" : method;
    bool path_known = false;
    size_t used = 0;
    if (allow_len)
        allow[0] = '\0';
    for (size_t i = 0; i < sizeof routes / sizeof routes[0]; i++) {
        int64_t rid = 0;
        char rname[HC_HTTP_NAME_MAX] = "";
        if (!match_pattern(routes[i].pattern, path, &rid, rname))
            continue;
        if (strcmp(routes[i].method, want) == 0) {
            *route = &routes[i];
            *id = rid;
            memcpy(name, rname, sizeof rname);
            return HC_ROUTE_FOUND;
        }
        path_known = true;
        if (allow_len > used) {
            int k = snprintf(allow + used, allow_len - used, "%s%s",
                             used ? ", " : "", routes[i].method);
            if (k > 0)
                used += (size_t)k < allow_len - used ? (size_t)k
                                                     : allow_len - used - 1;
        }
    }
    return path_known ? HC_ROUTE_WRONG_METHOD : HC_ROUTE_NOT_FOUND;
}

/* The first key of obj not in allowed, or NULL. */
static const char *unknown_key(const json_t *obj, const char *const *allowed)
{
    const char *key;
    json_t *value;
    json_object_foreach((json_t *)hc__unconst(obj), key, value)
    {
        bool known = false;
        for (const char *const *a = allowed; *a && !known; a++)
            known = strcmp(*a, key) == 0;
        if (!known)
            return key;
    }
    return NULL;
}

bool hc__body_only(hc__request *rq, const json_t *body,
                   const char *const *allowed, enum MHD_Result *ret)
{
    const char *key = unknown_key(body, allowed);
    if (!key)
        return true;
    char field[80], list[256] = "";
    snprintf(field, sizeof field, "/%.60s", key);
    for (const char *const *a = allowed; *a; a++) {
        if (a != allowed)
            strncat(list, ", ", sizeof list - strlen(list) - 1);
        strncat(list, *a, sizeof list - strlen(list) - 1);
    }
    *ret = hc__reply_error(rq, 400, "bad_request", field,
                           "%s: unknown field (known fields here: %s)", field,
                           list);
    return false;
}

enum MHD_Result hc__route_run(hc__request *rq)
{
    static const char *const none[] = {NULL};
    const hc__route *route = rq->route;
    enum MHD_Result ret;
    if (!hc__query_only(rq, route->query ? route->query : none, &ret))
        return ret;
    if (route->body == HC_BODY_FIELDS || route->body == HC_BODY_SWEEP) {
        if (!(rq->json = hc__body_object(rq, &ret)))
            return ret;
        /* A sweep request welcomes extra fields (schema/api-v1.md); a sweep
         * by scene replaces only the fields it names. */
        bool strict = route->body == HC_BODY_FIELDS ||
                      json_object_get(rq->json, "scene") != NULL;
        if (strict &&
            !hc__body_only(rq, rq->json, route->body_fields, &ret)) {
            json_decref(rq->json);
            rq->json = NULL;
            return ret;
        }
    }
    ret = route->handler(rq);
    json_decref(rq->json);
    rq->json = NULL;
    return ret;
}
