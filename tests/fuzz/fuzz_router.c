/* libFuzzer target: the routing table's matcher (server/http/router.c)
 * with the query-string value checks (server/http/query.c).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Input: "METHOD PATH[?QUERY]" (the first space splits; NULs end it).  The
 * path goes to hc__route_find; the query is split on & and = and each
 * part unescaped by libmicrohttpd's own MHD_http_unescape (what the daemon
 * runs on a request line), then every value goes through the integer and
 * number checks the handlers use.  Checked beyond the sanitizers: a found
 * route's method is the request's (HEAD as GET) and its pattern matches
 * the path's segment count; {id} is a positive 1-18 digit number; {name}
 * is 1-63 characters of [A-Za-z0-9_.-] not starting with '.'; a 405's Allow
 * list is non-empty and NUL-terminated within its buffer; an accepted
 * integer is an optionally signed run of digits, an accepted number is
 * finite.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http/http_internal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Segments of a path ("/v1/jobs/3" has 3). */
static size_t segments(const char *p)
{
    size_t n = 0;
    for (; *p; p++)
        n += *p == '/';
    return n;
}

/* Unescape one query value and run the handlers' checks on it: an
 * accepted integer is blanks, an optional sign and decimal digits only
 * (what strtoll reads whole), an accepted number is finite. */
static void check_value(char *v)
{
    MHD_http_unescape(v);
    long long i;
    if (hc__query_text_int(v, &i)) {
        const char *p = v + strspn(v, " \t\n\v\f\r");
        if (*p == '+' || *p == '-')
            p++;
        size_t digits = strspn(p, "0123456789");
        if (digits == 0 || p[digits] != '\0')
            abort();
    }
    double d;
    if (hc__query_text_double(v, &d) && !isfinite(d))
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 4096)
        return 0;
    char *in = malloc(size + 1);
    if (!in)
        abort();
    memcpy(in, data, size);
    in[size] = '\0';
    char *sp = strchr(in, ' ');
    const char *method = "GET";
    char *path = in;
    if (sp) {
        *sp = '\0';
        method = in;
        path = sp + 1;
    }
    char *query = strchr(path, '?');
    if (query)
        *query++ = '\0';

    const hc__route *route = NULL;
    int64_t id = -1;
    char name[HC_HTTP_NAME_MAX];
    char allow[64];
    memset(allow, 'x', sizeof allow);
    hc__route_match m = hc__route_find(method, path, &route, &id, name,
                                       allow, sizeof allow);
    if (m == HC_ROUTE_FOUND) {
        const char *want = strcmp(method, "HEAD") == 0 ? "GET" : method;
        if (!route || strcmp(route->method, want) != 0 ||
            segments(route->pattern) != segments(path))
            abort();
        if (strstr(route->pattern, "{id}") && (id < 1 || id > 999999999999999999LL))
            abort();
        if (strstr(route->pattern, "{name}")) {
            size_t n = strlen(name);
            if (n == 0 || n >= HC_HTTP_NAME_MAX || name[0] == '.' ||
                strspn(name, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                             "0123456789_.-") != n)
                abort();
        }
    } else if (m == HC_ROUTE_WRONG_METHOD) {
        if (!memchr(allow, '\0', sizeof allow) || allow[0] == '\0')
            abort();
    } else if (m != HC_ROUTE_NOT_FOUND) {
        abort();
    }

    if (query) {
        char *save = NULL;
        for (char *kv = strtok_r(query, "&", &save); kv;
             kv = strtok_r(NULL, "&", &save)) {
            char *eq = strchr(kv, '=');
            if (eq) {
                *eq = '\0';
                check_value(eq + 1);
            }
            MHD_http_unescape(kv);
        }
    }
    free(in);
    return 0;
}
