/* hertzchain — the static routing table and its matcher.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Taler's pattern: one table {method, path pattern, handler}; a path no row
 * matches is 404, a path some row matches with another method is 405 with
 * an Allow header.  Placeholders are checked here ({id} is a positive
 * decimal, {name} a user name), so a malformed id is simply "not found".
 */
#include <stdio.h>
#include <string.h>

#include "http/handlers.h"

static const hc__route routes[] = {
    {"GET", "/v1/health", hc__handle_health, false, false, "health"},
    {"GET", "/v1/me", hc__handle_me, true, false, "me"},
    {"GET", "/v1/materials", hc__handle_materials, true, false, "materials"},
    {"GET", "/v1/jobs", hc__handle_job_list, true, false, "job_list"},
    {"POST", "/v1/jobs", hc__handle_job_submit, true, true, "job_submit"},
    {"GET", "/v1/jobs/{id}", hc__handle_job_get, true, false, "job_get"},
    {"DELETE", "/v1/jobs/{id}", hc__handle_job_delete, true, false,
     "job_delete"},
    {"POST", "/v1/jobs/{id}/cancel", hc__handle_job_cancel, true, false,
     "job_cancel"},
    {"GET", "/v1/jobs/{id}/events", hc__handle_job_events, true, false,
     "job_events"},
    {"GET", "/v1/jobs/{id}/results", hc__handle_job_results, true, false,
     "job_results"},
    {"GET", "/v1/jobs/{id}/series", hc__handle_job_series, true, false,
     "job_series"},
    {"GET", "/v1/jobs/{id}/ke_density", hc__handle_job_ke_density, true,
     false, "job_ke_density"},
    {"GET", "/v1/jobs/{id}/grain_velocities",
     hc__handle_job_grain_velocities, true, false, "job_grain_velocities"},
    {"GET", "/v1/jobs/{id}/curves", hc__handle_job_curves, true, false,
     "job_curves"},
    {"GET", "/v1/jobs/{id}/curves/{name}", hc__handle_job_curve, true, false,
     "job_curve"},
    {"GET", "/v1/sweeps", hc__handle_sweep_list, true, false, "sweep_list"},
    {"POST", "/v1/sweeps", hc__handle_sweep_submit, true, true, "sweep_submit"},
    {"GET", "/v1/sweeps/{id}", hc__handle_sweep_get, true, false, "sweep_get"},
    {"DELETE", "/v1/sweeps/{id}", hc__handle_sweep_delete, true, false,
     "sweep_delete"},
    {"POST", "/v1/sweeps/{id}/cancel", hc__handle_sweep_cancel, true, false,
     "sweep_cancel"},
    {"GET", "/v1/scenes", hc__handle_scene_list, true, false, "scene_list"},
    {"GET", "/v1/scenes/{name}", hc__handle_scene_get, true, false, "scene_get"},
    {"GET", "/v1/users", hc__handle_user_list, true, false, "user_list"},
    {"POST", "/v1/users", hc__handle_user_add, true, true, "user_add"},
    {"POST", "/v1/users/{name}/revoke", hc__handle_user_revoke, true, false,
     "user_revoke"},
    {"POST", "/v1/users/{name}/tokens", hc__handle_user_token, true, false,
     "user_token"},
    {"POST", "/v1/users/{name}/quota", hc__handle_user_quota, true, true,
     "user_quota"},
    {"GET", "/metrics", hc__handle_metrics, false, false, "metrics"},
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
