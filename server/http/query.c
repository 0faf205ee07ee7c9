/* hertzchain — query-string parameters, parsed strictly.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * An unknown parameter, a number with trailing junk or a value out of range
 * is a 400 naming the parameter, never silently a default: a typo such as
 * `max_point=0` must not quietly send 2000 points.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "http/http_internal.h"

typedef struct unknown_scan {
    const char *const *allowed;
    char first_unknown[64];
    bool found;
} unknown_scan;

/* MHD iterator: remember the first key not in the allowed list. */
static enum MHD_Result scan_key(void *cls, enum MHD_ValueKind kind,
                                const char *key, const char *value)
{
    (void)kind;
    (void)value;
    unknown_scan *s = cls;
    for (const char *const *a = s->allowed; *a; a++)
        if (strcmp(*a, key) == 0)
            return MHD_YES;
    if (!s->found) {
        s->found = true;
        size_t n = strlen(key);
        if (n >= sizeof s->first_unknown)
            n = sizeof s->first_unknown - 1;
        memcpy(s->first_unknown, key, n);
        s->first_unknown[n] = '\0';
    }
    return MHD_NO;
}

bool hc__query_only(hc__request *rq, const char *const *allowed,
                    enum MHD_Result *ret)
{
    unknown_scan s = {.allowed = allowed, .found = false};
    MHD_get_connection_values(rq->conn, MHD_GET_ARGUMENT_KIND, scan_key, &s);
    if (!s.found)
        return true;
    char list[256] = "";
    for (const char *const *a = allowed; *a; a++) {
        if (a != allowed)
            strncat(list, ", ", sizeof list - strlen(list) - 1);
        strncat(list, *a, sizeof list - strlen(list) - 1);
    }
    *ret = hc__reply_error(rq, 400, "bad_request", s.first_unknown,
                           "unknown query parameter '%s' (this route takes: "
                           "%s)",
                           s.first_unknown, allowed[0] ? list : "none");
    return false;
}

bool hc__query_text_int(const char *v, long long *out)
{
    char *end = NULL;
    errno = 0;
    long long x = strtoll(v, &end, 10);
    if (v[0] == '\0' || *end != '\0' || errno == ERANGE)
        return false;
    *out = x;
    return true;
}

bool hc__query_text_double(const char *v, double *out)
{
    char *end = NULL;
    errno = 0;
    double x = strtod(v, &end);
    if (v[0] == '\0' || *end != '\0' || errno == ERANGE || !isfinite(x))
        return false;
    *out = x;
    return true;
}

bool hc__query_int(hc__request *rq, const char *name, int64_t def,
                   int64_t min, int64_t max, int64_t *out,
                   enum MHD_Result *ret)
{
    const char *v =
        MHD_lookup_connection_value(rq->conn, MHD_GET_ARGUMENT_KIND, name);
    if (!v) {
        *out = def;
        return true;
    }
    long long x;
    if (!hc__query_text_int(v, &x)) {
        *ret = hc__reply_error(rq, 400, "bad_request", name,
                               "query parameter %s: '%s' is not an integer",
                               name, v);
        return false;
    }
    if (x < min || x > max) {
        *ret = hc__reply_error(rq, 400, "bad_request", name,
                               "query parameter %s: %lld is outside "
                               "[%lld, %lld]",
                               name, x, (long long)min, (long long)max);
        return false;
    }
    *out = x;
    return true;
}

bool hc__query_double(hc__request *rq, const char *name, double *out,
                      bool *present, enum MHD_Result *ret)
{
    const char *v =
        MHD_lookup_connection_value(rq->conn, MHD_GET_ARGUMENT_KIND, name);
    *present = v != NULL;
    if (!v)
        return true;
    double x;
    if (!hc__query_text_double(v, &x)) {
        *ret = hc__reply_error(rq, 400, "bad_request", name,
                               "query parameter %s: '%s' is not a finite "
                               "number",
                               name, v);
        return false;
    }
    *out = x;
    return true;
}

bool hc__query_choice(hc__request *rq, const char *name,
                      const char *const *choices, int def, int *index,
                      enum MHD_Result *ret)
{
    const char *v =
        MHD_lookup_connection_value(rq->conn, MHD_GET_ARGUMENT_KIND, name);
    if (!v) {
        *index = def;
        return true;
    }
    char list[256] = "";
    for (int i = 0; choices[i]; i++) {
        if (strcmp(choices[i], v) == 0) {
            *index = i;
            return true;
        }
        if (i)
            strncat(list, ", ", sizeof list - strlen(list) - 1);
        strncat(list, choices[i], sizeof list - strlen(list) - 1);
    }
    *ret = hc__reply_error(rq, 400, "bad_request", name,
                           "query parameter %s: '%.64s' is not one of %s",
                           name, v, list);
    return false;
}

bool hc__accepts_csv(const hc__request *rq)
{
    const char *a = MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND,
                                                MHD_HTTP_HEADER_ACCEPT);
    const char *csv = a ? strstr(a, "text/csv") : NULL;
    const char *json = a ? strstr(a, "application/json") : NULL;
    return csv && (!json || csv < json);
}
