/* hertzchain — building JSON output without losing members (see
 * json_build.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "json/json_build.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* See the header.  jansson releases v itself when it refuses an insert;
 * only a NULL container (the call is skipped) leaves v to release here. */
void hc__json_set(int *ok, json_t *obj, const char *key, json_t *v)
{
    if (!obj || !v || json_object_set_new(obj, key, v) != 0) {
        *ok = 0;
        if (!obj)
            json_decref(v);
    }
}

/* See the header. */
void hc__json_append(int *ok, json_t *arr, json_t *v)
{
    if (!arr || !v || json_array_append_new(arr, v) != 0) {
        *ok = 0;
        if (!arr)
            json_decref(v);
    }
}

/* See the header. */
json_t *hc__json_built(json_t *o, int ok)
{
    if (ok && o)
        return o;
    json_decref(o);
    return NULL;
}

/* See the header. */
json_t *hc__json_real_or_null(double x)
{
    return isfinite(x) ? json_real(x) : json_null();
}

/* See the header. */
size_t hc__json_real_text(double x, char *buf, size_t cap)
{
    for (int p = 15; p <= 17; p++) {
        snprintf(buf, cap, "%.*g", p, x);
        if (p == 17 || strtod(buf, NULL) == x)
            break;
    }
    /* Exponent: "e+07" -> "e7", "e-07" -> "e-7". */
    char *e = strchr(buf, 'e');
    if (e) {
        char *src = e + 1, *dst = e + 1;
        if (*src == '+')
            src++;
        else if (*src == '-')
            *dst++ = *src++;
        while (*src == '0' && src[1])
            src++;
        memmove(dst, src, strlen(src) + 1);
    } else if (!strchr(buf, '.')) {
        size_t n = strlen(buf);
        if (n + 3 <= cap)
            memcpy(buf + n, ".0", 3);
    }
    return strlen(buf);
}

/* See the header.  jansson writes reals with %.17g (JSON_REAL_PRECISION
 * has no "shortest" mode), so the text is rewritten number by number: a
 * token outside strings that holds '.', 'e' or 'E' is a real (jansson
 * always writes one of them for a real, never for an integer), replaced by
 * its shortest round-trip spelling.  Every real reads back as the same
 * double, so stored results stay bit-identical in value. */
char *hc__json_dumps_shortest(const json_t *doc, size_t flags)
{
    char *text = json_dumps(doc, flags | JSON_REAL_PRECISION(17));
    if (!text)
        return NULL;
    size_t len = strlen(text);
    /* A rewritten real is never longer than jansson's %.17g spelling: %.15g
     * and %.16g are at most as long, and both add ".0" alike. */
    char *out = malloc(len + 1);
    if (!out) {
        free(text);
        return NULL;
    }
    size_t o = 0;
    bool in_string = false;
    for (size_t i = 0; i < len;) {
        char ch = text[i];
        if (in_string) {
            out[o++] = ch;
            i++;
            if (ch == '\\' && i < len)
                out[o++] = text[i++];
            else if (ch == '"')
                in_string = false;
            continue;
        }
        if (ch == '"') {
            in_string = true;
            out[o++] = text[i++];
            continue;
        }
        if (ch == '-' || (ch >= '0' && ch <= '9')) {
            size_t j = i;
            bool real = false;
            while (j < len && strchr("+-.0123456789eE", text[j])) {
                real = real || text[j] == '.' || text[j] == 'e' ||
                       text[j] == 'E';
                j++;
            }
            char tok[64], best[64];
            size_t n = j - i;
            if (real && n < sizeof tok) {
                memcpy(tok, text + i, n);
                tok[n] = '\0';
                size_t m = hc__json_real_text(strtod(tok, NULL), best, sizeof best);
                if (m <= n) {
                    memcpy(out + o, best, m);
                    o += m;
                    i = j;
                    continue;
                }
            }
            memcpy(out + o, text + i, n);
            o += n;
            i = j;
            continue;
        }
        out[o++] = text[i++];
    }
    out[o] = '\0';
    free(text);
    return out;
}
