/* libFuzzer target: the sweep-request parser (server/sweep/sweep_request.c)
 * and, for small accepted requests, the expansion and the CSV table.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Checks beyond the sanitizers: a refusal names a reason; an accepted
 * request of at most 64 runs expands (or is refused with a reason), its
 * stored form reads back with the same runs, and its CSV is well formed:
 * every line has as many cells as the header, and no text cell starts with
 * a character a spreadsheet evaluates (=, +, -, @, TAB, CR) unless it is a
 * number or led by "'".
 */
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "common/text_safe.h"
#include "sweep/sweep.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Check one unquoted-or-unquoted cell [c, e) of the CSV. */
static void check_cell(const char *c, const char *e, bool quoted)
{
    if (c == e)
        return;
    char first = quoted ? c[1] : c[0];
    if (quoted && e - c < 2)
        return;
    if (first == '=' || first == '@' || first == '\t' || first == '\r' ||
        first == '+' || first == '-') {
        char tmp[128];
        size_t n = (size_t)(e - c);
        if (n >= sizeof tmp)
            abort();            /* numbers are short; a long one is text */
        memcpy(tmp, c, n);
        tmp[n] = '\0';
        if (!hc_text_is_number(tmp))
            abort();
    }
}

/* Count cells per CRLF-terminated line and check each cell. */
static void check_csv(const char *csv)
{
    size_t header = 0, cells = 0;
    bool quoted = false, first_line = true;
    const char *cell = csv;
    bool cell_quoted = false;
    for (const char *p = csv; *p; p++) {
        if (quoted) {
            if (*p == '"' && p[1] == '"')
                p++;
            else if (*p == '"')
                quoted = false;
            continue;
        }
        if (*p == '"') {
            if (p != cell)
                abort();        /* a quote inside an unquoted cell */
            quoted = cell_quoted = true;
        } else if (*p == ',' || (*p == '\r' && p[1] == '\n')) {
            check_cell(cell, p, cell_quoted);
            cells++;
            if (*p == '\r') {
                if (first_line)
                    header = cells;
                else if (cells != header)
                    abort();
                first_line = false;
                cells = 0;
                p++;
            }
            cell = p + 1;
            cell_quoted = false;
        } else if (*p == '\n' || *p == '\r') {
            abort();            /* a bare line break outside quotes */
        }
    }
    if (quoted || cells != 0 || header == 0)
        abort();                /* every line ends with CRLF */
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    json_t *root = json_loadb((const char *)data, size, 0, NULL);
    if (!root)
        return 0;
    hc_sweep_request *req = NULL;
    hc_error err;
    int rc = hc_sweep_request_from_json(root, &req, &err);
    if (rc != HC_OK) {
        if (req || err.message[0] == '\0')
            abort();
        json_decref(root);
        return 0;
    }
    size_t points = hc_sweep_point_count(req);
    if (points == 0)
        abort();
    if (points * (size_t)req->replicas <= 64) {
        hc_sweep_expansion *ex = NULL;
        rc = hc_sweep_expand(req, &ex, &err);
        if (rc != HC_OK) {
            if (ex || err.message[0] == '\0')
                abort();
        } else {
            if (ex->n_runs != ex->n_points * (size_t)ex->replicas)
                abort();
            json_t *stored = hc_sweep_expansion_to_json(ex);
            hc_sweep_expansion *back = NULL;
            if (!stored || hc_sweep_expansion_from_json(stored, &back, &err) != HC_OK
                || back->n_runs != ex->n_runs || back->n_points != ex->n_points)
                abort();
            char *csv = hc_sweep_table_csv(ex, NULL);
            if (!csv)
                abort();
            check_csv(csv);
            free(csv);
            hc_sweep_expansion_free(back);
            json_decref(stored);
            hc_sweep_expansion_free(ex);
        }
    }
    hc_sweep_request_free(req);
    json_decref(root);
    return 0;
}
