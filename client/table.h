/* hertzchain — human output of the client: aligned tables, readable JSON
 * (internal to client/).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_CLIENT_TABLE_H
#define HC_CLIENT_TABLE_H

#include <stdio.h>

#include <jansson.h>

typedef struct hc__table hc__table;

/* A table of ncols columns with the given header cells (copied).  Returns
 * NULL on allocation failure; free with hc__table_free. */
hc__table *hc__table_new(size_t ncols, const char *const *headers);

/* Free a table; accepts NULL. */
void hc__table_free(hc__table *t);

/* Append a row of ncols cells (copied with their control characters
 * escaped, see hc__safe; NULL prints as "-").  Returns 0, or
 * -1 on allocation failure. */
int hc__table_add(hc__table *t, const char *const *cells);

/* Print the header, a rule, and the rows, columns padded to their widest
 * cell and separated by two spaces. */
void hc__table_print(const hc__table *t, FILE *f);

/* Text from the server for a human: s with its control characters escaped
 * (hc_text_escape: ESC, BEL, CR, LF, other C0/C1, DEL, bidi controls,
 * bytes that are not UTF-8) into buf, or none_text when s is NULL.
 * Returns buf.  Every string the client prints from a reply goes through
 * here or through hc__fmt_scalar / the table, so that no reply can drive
 * the terminal or forge a line. */
const char *hc__safe(char *buf, size_t cap, const char *s,
                     const char *none_text);

/* Format a JSON scalar for a human into buf: strings escaped (hc__safe; ""
 * when empty),
 * reals with %g (six significant digits), integers exactly, null as "-". */
void hc__fmt_scalar(const json_t *v, char *buf, size_t cap);

/* Print a JSON value in readable form, one "key.path: value" line per
 * scalar, indent spaces in front; arrays of scalars up to eight long print
 * inline, longer ones as "[N values: first … last]". */
void hc__print_readable(FILE *f, const json_t *v, const char *prefix,
                        int indent);

/* Print root as indented JSON on stdout followed by a newline (--json).
 * Returns 0, or -1 when writing failed. */
int hc__print_json(const json_t *root);

#endif
