/* hertzchain — building JSON output without losing members (see
 * json_build.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "json/json_build.h"

#include <stdint.h>

#include "common/textbuf.h"
#include "common/unconst.h"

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
    /* Whole numbers below 10^15 (chain.n as a real, 100.0 µs): %.15g
     * prints their digits and reads back exactly; written here without
     * printf, the common case of a spec's reals. */
    if (cap >= 24 && fabs(x) < 1e15 && x == floor(x)) {
        char tmp[20];
        size_t n = 0, o = 0;
        uint64_t u = (uint64_t)fabs(x);
        do {
            tmp[n++] = (char)('0' + u % 10);
            u /= 10;
        } while (u);
        if (signbit(x))
            buf[o++] = '-';
        while (n)
            buf[o++] = tmp[--n];
        memcpy(buf + o, ".0", 3);
        return o + 2;
    }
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

/* The direct writer: jansson's compact spelling of every value (its own
 * escaping for any string that is not plain printable ASCII, so the bytes
 * are jansson's), reals by hc__json_real_text.  Members in the object's
 * order, which is jansson's insertion order, as json_dumps writes them
 * without JSON_SORT_KEYS. */
static bool put_string(hc__textbuf *b, const char *s, size_t len,
                       size_t flags)
{
    size_t i = 0;
    for (; i < len; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c < 0x20 || c >= 0x7f || c == '"' || c == '\\')
            break;
    }
    if (i == len)
        return hc__textbuf_append(b, "\"", 1) &&
               hc__textbuf_append(b, s, len) &&
               hc__textbuf_append(b, "\"", 1);
    json_t *j = json_stringn(s, len);
    char *text = j ? json_dumps(j, flags | JSON_ENCODE_ANY) : NULL;
    json_decref(j);
    bool ok = text && hc__textbuf_puts(b, text);
    free(text);
    if (!ok)
        b->failed = true;
    return ok;
}

/* A real as hc__json_dumps_rewritten spells it: the shortest spelling,
 * unless jansson's %.17g is shorter still -- only from 10^15 to 10^17,
 * where %.15g and %.16g turn to an exponent and %.17g does not
 * (61756234181353832.0, not 6.175623418135383e16).  buf: 40 bytes. */
static size_t real_as_rewritten(double x, char *buf)
{
    size_t m = hc__json_real_text(x, buf, 40);
    double a = fabs(x);
    if (a < 1e15 || a >= 1e17)
        return m;
    char g17[40];
    int n = snprintf(g17, sizeof g17, "%.17g", x);
    if (n < 0 || (size_t)n + 3 > sizeof g17)
        return m;
    if (!strpbrk(g17, ".e"))
    {
        memcpy(g17 + n, ".0", 3);
        n += 2;
    }
    if ((size_t)n < m) {
        memcpy(buf, g17, (size_t)n + 1);
        return (size_t)n;
    }
    return m;
}

static bool put_tree(hc__textbuf *b, const json_t *v, size_t flags)
{
    char num[40];
    switch (json_typeof(v)) {
    case JSON_OBJECT: {
        const char *key;
        size_t key_len;
        json_t *m;
        bool first = true;
        hc__textbuf_append(b, "{", 1);
        json_t *o = hc__unconst(v);     /* iteration only reads */
        json_object_keylen_foreach(o, key, key_len, m) {
            if (!first)
                hc__textbuf_append(b, ",", 1);
            first = false;
            put_string(b, key, key_len, flags);
            hc__textbuf_append(b, ":", 1);
            if (!put_tree(b, m, flags))
                return false;
        }
        return hc__textbuf_append(b, "}", 1);
    }
    case JSON_ARRAY:
        hc__textbuf_append(b, "[", 1);
        for (size_t i = 0; i < json_array_size(v); i++) {
            if (i)
                hc__textbuf_append(b, ",", 1);
            if (!put_tree(b, json_array_get(v, i), flags))
                return false;
        }
        return hc__textbuf_append(b, "]", 1);
    case JSON_STRING:
        return put_string(b, json_string_value(v), json_string_length(v),
                          flags);
    case JSON_INTEGER: {
        int n = snprintf(num, sizeof num, "%" JSON_INTEGER_FORMAT,
                         json_integer_value(v));
        return hc__textbuf_append(b, num, (size_t)n);
    }
    case JSON_REAL:
        return hc__textbuf_append(b, num,
                                  real_as_rewritten(json_real_value(v), num));
    case JSON_TRUE:
        return hc__textbuf_append(b, "true", 4);
    case JSON_FALSE:
        return hc__textbuf_append(b, "false", 5);
    case JSON_NULL:
        return hc__textbuf_append(b, "null", 4);
    }
    b->failed = true;
    return false;
}

/* The flags the direct writer serves: compact, with or without
 * JSON_ENSURE_ASCII and JSON_ENCODE_ANY.  Indentation, sorted keys and the
 * rest take jansson's printing (hc__json_dumps_rewritten). */
#define DIRECT_FLAGS (JSON_COMPACT | JSON_ENSURE_ASCII | JSON_ENCODE_ANY)

char *hc__json_dumps_shortest(const json_t *doc, size_t flags)
{
    if (!(flags & JSON_COMPACT) || (flags & ~(size_t)DIRECT_FLAGS))
        return hc__json_dumps_rewritten(doc, flags);
    if (!doc || (!(flags & JSON_ENCODE_ANY) && !json_is_object(doc) &&
                 !json_is_array(doc)))
        return NULL;        /* as json_dumps */
    hc__textbuf b;
    hc__textbuf_init(&b, SIZE_MAX);
    if (!put_tree(&b, doc, flags & (JSON_ENSURE_ASCII | JSON_COMPACT)) ||
        b.failed) {
        hc__textbuf_finish(&b);
        return NULL;
    }
    return hc__textbuf_take(&b, NULL);
}

/* See the header.  jansson writes reals with %.17g (JSON_REAL_PRECISION
 * has no "shortest" mode), so the text is rewritten number by number: a
 * token outside strings that holds '.', 'e' or 'E' is a real (jansson
 * always writes one of them for a real, never for an integer), replaced by
 * its shortest round-trip spelling.  Every real reads back as the same
 * double, so stored results stay bit-identical in value. */
char *hc__json_dumps_rewritten(const json_t *doc, size_t flags)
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
