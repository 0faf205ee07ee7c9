/* hertzchain — the header of a NumPy .npy file (npy.h says the format).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "common/npy.h"

#include <stdio.h>
#include <string.h>

/* NumPy's ARRAY_ALIGN: the data starts at a multiple of it. */
#define NPY_ALIGN 64

/* The dict text before the padding, written into out when out is not NULL;
 * returns its length.  Names are Python str literals in single quotes:
 * quote and backslash escaped, bytes outside printable ASCII as \xNN (the
 * header is read as latin-1, so \xNN is the same character either way). */
static size_t dict_text(char *out, const char *const *names, size_t ncols,
                        uint64_t nrows)
{
    size_t n = 0;
#define PUT(s, len)                                                           \
    do {                                                                      \
        if (out)                                                              \
            memcpy(out + n, (s), (len));                                      \
        n += (len);                                                           \
    } while (0)
#define PUTS(s) PUT((s), strlen(s))
    PUTS("{'descr': [");
    for (size_t c = 0; c < ncols; c++) {
        PUTS(c ? ", ('" : "('");
        for (const unsigned char *p = (const unsigned char *)names[c]; *p;
             p++) {
            char esc[5];
            if (*p == '\'' || *p == '\\') {
                esc[0] = '\\';
                esc[1] = (char)*p;
                PUT(esc, 2);
            } else if (*p < 0x20 || *p > 0x7e) {
                snprintf(esc, sizeof esc, "\\x%02x", *p);
                PUT(esc, 4);
            } else {
                PUT((const char *)p, 1);
            }
        }
        PUTS("', '<f8')");
    }
    char tail[64];
    int k = snprintf(tail, sizeof tail,
                     "], 'fortran_order': False, 'shape': (%llu,), }",
                     (unsigned long long)nrows);
    PUT(tail, (size_t)k);
#undef PUTS
#undef PUT
    return n;
}

/* The prefix (magic, version, length field) of the version the dict needs,
 * and the whole header's size. */
static size_t layout(size_t dict, size_t *prefix)
{
    /* Version 1.0: 6 + 2 + 2 bytes, and the header length must fit 16
     * bits; the header is the dict, the padding and the '\n'. */
    size_t total = (10 + dict + 1 + NPY_ALIGN - 1) / NPY_ALIGN * NPY_ALIGN;
    if (total - 10 <= 0xffff) {
        *prefix = 10;
        return total;
    }
    total = (12 + dict + 1 + NPY_ALIGN - 1) / NPY_ALIGN * NPY_ALIGN;
    *prefix = 12;
    return total - 12 <= 0xffffffffu ? total : 0;
}

size_t hc__npy_header_size(const char *const *names, size_t ncols,
                           uint64_t nrows)
{
    for (size_t c = 0; c < ncols; c++)
        if (!names[c] || !names[c][0])
            return 0;
    size_t prefix;
    return layout(dict_text(NULL, names, ncols, nrows), &prefix);
}

size_t hc__npy_header_write(char *buf, const char *const *names,
                            size_t ncols, uint64_t nrows)
{
    size_t total = hc__npy_header_size(names, ncols, nrows);
    if (!total)
        return 0;
    size_t prefix;
    size_t dict = dict_text(NULL, names, ncols, nrows);
    layout(dict, &prefix);
    size_t hlen = total - prefix;
    memcpy(buf, "\x93NUMPY", 6);
    if (prefix == 10) {
        buf[6] = 1;
        buf[7] = 0;
        buf[8] = (char)(hlen & 0xff);
        buf[9] = (char)(hlen >> 8);
    } else {
        buf[6] = 2;
        buf[7] = 0;
        for (int i = 0; i < 4; i++)
            buf[8 + i] = (char)((hlen >> (8 * i)) & 0xff);
    }
    dict_text(buf + prefix, names, ncols, nrows);
    memset(buf + prefix + dict, ' ', total - prefix - dict - 1);
    buf[total - 1] = '\n';
    return total;
}

void hc__npy_put_f8(unsigned char out[8], double x)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    for (int i = 0; i < 8; i++)
        out[i] = (unsigned char)(bits >> (8 * i));
}
