/* hertzchain — JSON written straight into a text buffer (see json_text.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "json/json_text.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json/json_build.h"

/* The API's dump flags (http/reply.c). */
#define API_FLAGS (JSON_COMPACT | JSON_ENSURE_ASCII | JSON_ENCODE_ANY)

bool hc__json_put_real(hc__textbuf *b, double x)
{
    if (!isfinite(x))
        return hc__textbuf_append(b, "null", 4);
    char buf[40];
    size_t n = hc__json_real_text(x, buf, sizeof buf);
    return hc__textbuf_append(b, buf, n);
}

bool hc__json_put_int(hc__textbuf *b, int64_t v)
{
    char buf[24];
    int n = snprintf(buf, sizeof buf, "%" PRId64, v);
    return hc__textbuf_append(b, buf, (size_t)n);
}

/* Whether jansson would write s between quotes unchanged: printable
 * ASCII without a quote or a backslash. */
static bool plain_ascii(const char *s, size_t *len)
{
    size_t i = 0;
    for (; s[i]; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c < 0x20 || c >= 0x7f || c == '"' || c == '\\')
            return false;
    }
    *len = i;
    return true;
}

/* Anything else: jansson's own escaping, which is the API's by definition
 * (invalid UTF-8, which jansson refuses, is written with its bytes
 * escaped by hc__textbuf_json_string rather than lost). */
static bool put_escaped(hc__textbuf *b, const char *s)
{
    json_t *j = json_string(s);
    char *text = j ? json_dumps(j, API_FLAGS) : NULL;
    json_decref(j);
    if (!j)
        return hc__textbuf_json_string(b, s);
    bool ok = text ? hc__textbuf_puts(b, text)
                   : (b->failed = true, false);
    free(text);
    return ok;
}

bool hc__json_put_string(hc__textbuf *b, const char *s)
{
    if (!s)
        return hc__textbuf_append(b, "null", 4);
    size_t n;
    if (!plain_ascii(s, &n))
        return put_escaped(b, s);
    return hc__textbuf_append(b, "\"", 1) && hc__textbuf_append(b, s, n) &&
           hc__textbuf_append(b, "\"", 1);
}

bool hc__json_put_key(hc__textbuf *b, const char *key)
{
    return hc__textbuf_append(b, "\"", 1) && hc__textbuf_puts(b, key) &&
           hc__textbuf_append(b, "\":", 2);
}

bool hc__json_put_value(hc__textbuf *b, const json_t *v)
{
    if (!v || json_is_null(v))
        return hc__textbuf_append(b, "null", 4);
    if (json_is_integer(v))
        return hc__json_put_int(b, (int64_t)json_integer_value(v));
    if (json_is_real(v))
        return hc__json_put_real(b, json_real_value(v));
    if (json_is_string(v))
        return hc__json_put_string(b, json_string_value(v));
    if (json_is_true(v))
        return hc__textbuf_append(b, "true", 4);
    if (json_is_false(v))
        return hc__textbuf_append(b, "false", 5);
    char *text = hc__json_dumps_shortest(v, API_FLAGS);
    bool ok = text ? hc__textbuf_puts(b, text) : (b->failed = true, false);
    free(text);
    return ok;
}
