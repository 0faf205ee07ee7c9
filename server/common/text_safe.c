/* hertzchain — text made safe for terminals and spreadsheets.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Why: a job name (or any string a user stored) holding ESC, BEL or CR,
 * printed raw by the CLI, drives an admin's terminal (cursor moves, title
 * changes, forged lines); a CSV cell starting with '=' runs a formula in
 * a spreadsheet.  Both are closed where the text leaves the program.
 */
#include "common/text_safe.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Length (1..4) of the well-formed UTF-8 sequence at p (RFC 3629: no
 * overlong forms, no surrogates, nothing above U+10FFFF), its code point in
 * *cp; 0 when p does not start one. */
static size_t utf8_seq(const unsigned char *p, unsigned long *cp)
{
    unsigned char c = p[0];
    if (c < 0x80) {
        *cp = c;
        return 1;
    }
    size_t n;
    unsigned char lo = 0x80, hi = 0xBF;     /* range of the 2nd byte */
    if (c >= 0xC2 && c <= 0xDF)
        n = 2;
    else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        if (c == 0xE0)
            lo = 0xA0;
        else if (c == 0xED)
            hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        if (c == 0xF0)
            lo = 0x90;
        else if (c == 0xF4)
            hi = 0x8F;
    } else {
        return 0;
    }
    if (p[1] < lo || p[1] > hi)
        return 0;
    for (size_t i = 2; i < n; i++)
        if ((p[i] & 0xC0) != 0x80)
            return 0;                /* also stops at the NUL */
    unsigned long v = c & (0xFFu >> (n + 1));
    for (size_t i = 1; i < n; i++)
        v = (v << 6) | (p[i] & 0x3Fu);
    *cp = v;
    return n;
}

/* Whether code point cp must be shown escaped. */
static bool cp_is_unsafe(unsigned long cp)
{
    return cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp <= 0x9F)
           || (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069);
}

/* The escape of one unit into esc (at least 8 bytes); its length. */
static size_t escape_unit(char *esc, unsigned long cp, bool raw_byte)
{
    if (raw_byte)
        return (size_t)snprintf(esc, 8, "\\x%02lx", cp);
    switch (cp) {
    case '\n': memcpy(esc, "\\n", 3); return 2;
    case '\r': memcpy(esc, "\\r", 3); return 2;
    case '\t': memcpy(esc, "\\t", 3); return 2;
    default: break;
    }
    if (cp < 0x80)
        return (size_t)snprintf(esc, 8, "\\x%02lx", cp);
    return (size_t)snprintf(esc, 8, "\\u%04lx", cp);
}

size_t hc_text_escape(char *out, size_t cap, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    size_t need = 0;            /* length of the whole escaped text */
    size_t written = 0;         /* length of the prefix that fitted */
    bool fits = cap > 0;        /* false from the first unit that did not */
    while (*p) {
        unsigned long cp;
        size_t n = utf8_seq(p, &cp);
        char esc[8];
        const char *unit = esc;
        size_t ulen;
        if (n == 0) {
            ulen = escape_unit(esc, *p, true);
            n = 1;
        } else if (cp_is_unsafe(cp)) {
            ulen = escape_unit(esc, cp, false);
        } else {
            unit = (const char *)p;
            ulen = n;
        }
        if (fits && written + ulen < cap) {
            memcpy(out + written, unit, ulen);
            written += ulen;
        } else {
            fits = false;
        }
        need += ulen;
        p += n;
    }
    if (cap > 0)
        out[written] = '\0';
    return need;
}

char *hc_text_escape_dup(const char *s)
{
    if (!s)
        return NULL;
    size_t n = hc_text_escape(NULL, 0, s);
    char *out = malloc(n + 1);
    if (out)
        hc_text_escape(out, n + 1, s);
    return out;
}

bool hc_text_needs_escape(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    while (*p) {
        unsigned long cp;
        size_t n = utf8_seq(p, &cp);
        if (n == 0 || cp_is_unsafe(cp))
            return true;
        p += n;
    }
    return false;
}

/* Advance over decimal digits; how many there were. */
static size_t digits(const char **p)
{
    size_t n = 0;
    while (**p >= '0' && **p <= '9') {
        (*p)++;
        n++;
    }
    return n;
}

bool hc_text_is_number(const char *s)
{
    const char *p = s;
    if (*p == '+' || *p == '-')
        p++;
    size_t before = digits(&p), after = 0;
    if (*p == '.') {
        p++;
        after = digits(&p);
    }
    if (before == 0 && after == 0)
        return false;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (digits(&p) == 0)
            return false;
    }
    return *p == '\0';
}

bool hc_csv_cell_needs_guard(const char *s)
{
    switch (s[0]) {
    case '=': case '@': case '\t': case '\r':
        return true;
    case '+': case '-':
        return !hc_text_is_number(s);
    default:
        return false;
    }
}
