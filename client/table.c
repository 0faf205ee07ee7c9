/* hertzchain — human output of the client.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include "table.h"

#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "common/text_safe.h"
#include "common/unconst.h"
#include "json/json_build.h"

struct hc__table {
    size_t ncols;
    size_t nrows, cap;      /* rows, header included as row 0 */
    char **cells;           /* nrows * ncols owned strings */
};

/* Copy s escaped for a terminal, or "-" for NULL.  Escaping is idempotent,
 * so cells already formatted by hc__fmt_scalar come out the same. */
static char *cell_dup(const char *s)
{
    return hc_text_escape_dup(s ? s : "-");
}

const char *hc__safe(char *buf, size_t cap, const char *s,
                     const char *none_text)
{
    if (!s)
        snprintf(buf, cap, "%s", none_text);
    else
        hc_text_escape(buf, cap, s);
    return buf;
}

hc__table *hc__table_new(size_t ncols, const char *const *headers)
{
    hc__table *t = calloc(1, sizeof *t);
    if (!t)
        return NULL;
    t->ncols = ncols;
    if (hc__table_add(t, headers) != 0) {
        hc__table_free(t);
        return NULL;
    }
    return t;
}

void hc__table_free(hc__table *t)
{
    if (!t)
        return;
    for (size_t i = 0; i < t->nrows * t->ncols; i++)
        free(t->cells[i]);
    free(t->cells);
    free(t);
}

int hc__table_add(hc__table *t, const char *const *cells)
{
    if (t->nrows == t->cap) {
        size_t cap = t->cap ? t->cap * 2 : 16;
        char **c = realloc(t->cells, cap * t->ncols * sizeof *c);
        if (!c)
            return -1;
        t->cells = c;
        t->cap = cap;
    }
    char **row = t->cells + t->nrows * t->ncols;
    for (size_t j = 0; j < t->ncols; j++) {
        if (!(row[j] = cell_dup(cells[j]))) {
            while (j--)
                free(row[j]);
            return -1;
        }
    }
    t->nrows++;
    return 0;
}

/* Display width of a UTF-8 string: its code points (the cells here hold
 * names and numbers, no wide characters). */
static size_t utf8_width(const char *s)
{
    size_t w = 0;
    for (; *s; s++)
        if (((unsigned char)*s & 0xC0) != 0x80)
            w++;
    return w;
}

void hc__table_print(const hc__table *t, FILE *f)
{
    size_t *width = calloc(t->ncols, sizeof *width);
    if (!width)
        return;
    for (size_t i = 0; i < t->nrows; i++)
        for (size_t j = 0; j < t->ncols; j++) {
            size_t w = utf8_width(t->cells[i * t->ncols + j]);
            if (w > width[j])
                width[j] = w;
        }
    for (size_t i = 0; i < t->nrows; i++) {
        for (size_t j = 0; j < t->ncols; j++) {
            const char *c = t->cells[i * t->ncols + j];
            bool last = j + 1 == t->ncols;
            fputs(c, f);
            if (!last)
                for (size_t p = utf8_width(c); p < width[j] + 2; p++)
                    fputc(' ', f);
        }
        fputc('\n', f);
        if (i == 0) {
            for (size_t j = 0; j < t->ncols; j++) {
                for (size_t p = 0; p < width[j]; p++)
                    fputc('-', f);
                if (j + 1 < t->ncols)
                    fputs("  ", f);
            }
            fputc('\n', f);
        }
    }
    free(width);
}

void hc__fmt_scalar(const json_t *v, char *buf, size_t cap)
{
    if (!v || json_is_null(v))
        snprintf(buf, cap, "-");
    else if (json_is_string(v) && json_string_length(v) == 0)
        snprintf(buf, cap, "\"\"");
    else if (json_is_string(v))
        hc_text_escape(buf, cap, json_string_value(v));
    else if (json_is_integer(v))
        snprintf(buf, cap, "%" JSON_INTEGER_FORMAT, json_integer_value(v));
    else if (json_is_real(v))
        snprintf(buf, cap, "%g", json_real_value(v));
    else if (json_is_true(v))
        snprintf(buf, cap, "yes");
    else if (json_is_false(v))
        snprintf(buf, cap, "no");
    else if (json_is_array(v))
        snprintf(buf, cap, "[%zu values]", json_array_size(v));
    else
        snprintf(buf, cap, "{…}");
}

/* Whether every element of array a is a scalar. */
static bool all_scalars(const json_t *a)
{
    size_t i;
    json_t *e;
    json_array_foreach(a, i, e) {
        if (json_is_object(e) || json_is_array(e))
            return false;
    }
    return true;
}

/* Print "indent key: " then the rest of a line; the key path is built
 * from the reply's member names, so it is escaped too. */
static void line_start(FILE *f, int indent, const char *key)
{
    char safe[512];
    fprintf(f, "%*s%s: ", indent, "", hc__safe(safe, sizeof safe, key, ""));
}

void hc__print_readable(FILE *f, const json_t *v, const char *prefix,
                        int indent)
{
    char buf[512];
    if (json_is_object(v)) {
        const char *k;
        json_t *e;
        json_object_foreach((json_t *)hc__unconst(v), k, e) {
            char path[256];
            if (prefix && *prefix)
                snprintf(path, sizeof path, "%s.%s", prefix, k);
            else
                snprintf(path, sizeof path, "%s", k);
            hc__print_readable(f, e, path, indent);
        }
        if (json_object_size(v) == 0 && prefix) {
            line_start(f, indent, prefix);
            fputs("{}\n", f);
        }
        return;
    }
    if (json_is_array(v)) {
        size_t n = json_array_size(v);
        if (all_scalars(v)) {
            line_start(f, indent, prefix ? prefix : "");
            if (n <= 8) {
                fputc('[', f);
                for (size_t i = 0; i < n; i++) {
                    hc__fmt_scalar(json_array_get(v, i), buf, sizeof buf);
                    fprintf(f, "%s%s", i ? ", " : "", buf);
                }
                fputs("]\n", f);
            } else {
                char last[128];
                hc__fmt_scalar(json_array_get(v, 0), buf, sizeof buf);
                hc__fmt_scalar(json_array_get(v, n - 1), last, sizeof last);
                fprintf(f, "[%zu values: %s … %s]\n", n, buf, last);
            }
            return;
        }
        /* Arrays of objects (segments, kicks, fitted peaks): one block per
         * element, numbered like the JSON pointer would be. */
        for (size_t i = 0; i < n && i < 32; i++) {
            char path[256];
            snprintf(path, sizeof path, "%s[%zu]", prefix ? prefix : "", i);
            hc__print_readable(f, json_array_get(v, i), path, indent);
        }
        if (n > 32) {
            line_start(f, indent, prefix ? prefix : "");
            fprintf(f, "… %zu more\n", n - 32);
        }
        return;
    }
    hc__fmt_scalar(v, buf, sizeof buf);
    line_start(f, indent, prefix ? prefix : "");
    fprintf(f, "%s\n", buf);
}

int hc__print_json(const json_t *root)
{
    /* Reals as the shortest text that reads back as the same double, like
     * the daemon's results.json (server/json/json_build.h). */
    char *text = hc__json_dumps_shortest(root, JSON_INDENT(2));
    int rc = text && fputs(text, stdout) != EOF ? 0 : -1;
    free(text);
    if (rc != 0)
        return -1;
    if (fputc('\n', stdout) == EOF || fflush(stdout) != 0)
        return -1;
    return 0;
}
