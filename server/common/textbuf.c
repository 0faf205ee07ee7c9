/* hertzchain — the growable text buffer with a hard maximum (textbuf.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "common/textbuf.h"
#include "common/text_safe.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void hc__textbuf_init(hc__textbuf *b, size_t max)
{
    b->data = NULL;
    b->len = b->cap = 0;
    b->max = max;
    b->failed = false;
    b->over_max = false;
}

/* Make room for extra more bytes plus a NUL; false past max or on ENOMEM.
 * The first test keeps len + extra + 1 from wrapping. */
static bool reserve(hc__textbuf *b, size_t extra)
{
    if (b->failed)
        return false;
    if (extra >= b->max || b->len + extra + 1 > b->max) {
        b->failed = true;
        b->over_max = true;
        return false;
    }
    size_t need = b->len + extra + 1;
    if (need <= b->cap)
        return true;
    size_t cap = b->cap ? b->cap : 256;
    while (cap < need)
        cap *= 2;           /* cannot wrap: need <= max and cap < 2 * need */
    if (cap > b->max)
        cap = b->max;
    char *d = realloc(b->data, cap);
    if (!d) {
        b->failed = true;
        return false;
    }
    b->data = d;
    b->cap = cap;
    return true;
}

bool hc__textbuf_append(hc__textbuf *b, const char *s, size_t len)
{
    if (!reserve(b, len))
        return false;
    memcpy(b->data + b->len, s, len);
    b->len += len;
    b->data[b->len] = '\0';
    return true;
}

char *hc__textbuf_room(hc__textbuf *b, size_t n)
{
    if (!reserve(b, n))
        return NULL;
    return b->data + b->len;
}

void hc__textbuf_commit(hc__textbuf *b, size_t k)
{
    /* reserve() kept a byte past the n of hc__textbuf_room for the NUL. */
    b->len += k;
    b->data[b->len] = '\0';
}

bool hc__textbuf_puts(hc__textbuf *b, const char *s)
{
    return hc__textbuf_append(b, s, strlen(s));
}

bool hc__textbuf_printf(hc__textbuf *b, const char *fmt, ...)
{
    char small[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(small, sizeof small, fmt, ap);
    va_end(ap);
    if (n < 0) {
        b->failed = true;
        return false;
    }
    if ((size_t)n < sizeof small)
        return hc__textbuf_append(b, small, (size_t)n);
    if (!reserve(b, (size_t)n))
        return false;
    va_start(ap, fmt);
    vsnprintf(b->data + b->len, (size_t)n + 1, fmt, ap);
    va_end(ap);
    b->len += (size_t)n;
    return true;
}

bool hc__textbuf_csv_cell(hc__textbuf *b, const char *s)
{
    /* A text cell a spreadsheet would evaluate (=, +, -, @, TAB, CR first,
     * not a number) is led by "'": sweep axis labels and values come from
     * the request, so "=HYPERLINK(...)" must stay text (issue 12). */
    bool guard = hc_csv_cell_needs_guard(s);
    if (!strpbrk(s, ",\"\r\n")) {
        if (guard)
            hc__textbuf_append(b, "'", 1);
        return hc__textbuf_puts(b, s);
    }
    hc__textbuf_append(b, guard ? "\"'" : "\"", guard ? 2 : 1);
    for (const char *c = s; *c; c++) {
        const char *q = strchr(c, '"');
        size_t run = q ? (size_t)(q - c) : strlen(c);
        hc__textbuf_append(b, c, run);
        if (!q)
            break;
        hc__textbuf_append(b, "\"\"", 2);
        c = q;
    }
    return hc__textbuf_append(b, "\"", 1);
}

bool hc__textbuf_json_string(hc__textbuf *b, const char *s)
{
    hc__textbuf_append(b, "\"", 1);
    for (const char *c = s; *c; c++) {
        unsigned char u = (unsigned char)*c;
        if (u == '"' || u == '\\') {
            char esc[2] = {'\\', *c};
            hc__textbuf_append(b, esc, 2);
        } else if (u < 0x20) {
            hc__textbuf_printf(b, "\\u%04x", (unsigned)u);
        } else {
            hc__textbuf_append(b, c, 1);
        }
    }
    return hc__textbuf_append(b, "\"", 1);
}

char *hc__textbuf_take(hc__textbuf *b, size_t *len)
{
    char *d = b->data;
    if (!d)
        d = calloc(1, 1);
    if (len)
        *len = d ? b->len : 0;
    b->data = NULL;
    b->len = b->cap = 0;
    return d;
}

void hc__textbuf_finish(hc__textbuf *b)
{
    free(b->data);
    b->data = NULL;
    b->len = b->cap = 0;
}

void hc__textbuf_reset(hc__textbuf *b)
{
    b->len = 0;
    if (b->data)
        b->data[0] = '\0';
    b->failed = false;
    b->over_max = false;
}
