/* hertzchain — JSON written straight into a text buffer, for documents too
 * large to build as a jansson tree first (a 10 000-run sweep is ~25 MB of
 * text; building and dumping it took most of its POST).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The spelling is the API's, as hc__json_dumps_shortest(doc, JSON_COMPACT
 * | JSON_ENSURE_ASCII) writes it: reals in their shortest round-trip
 * form, integers as they are, strings ASCII-only.  So a document may mix
 * pieces written here with small jansson values (hc__json_put_value) and
 * read exactly as if jansson had dumped the whole.  Each call appends to
 * b and returns false once b has failed (textbuf.h: check once, at the
 * end).
 */
#ifndef HC_JSON_TEXT_H
#define HC_JSON_TEXT_H

#include <stdbool.h>
#include <stdint.h>

#include <jansson.h>

#include "common/textbuf.h"

/* A real in its shortest round-trip spelling, or null when not finite
 * (as hc__json_real_or_null). */
bool hc__json_put_real(hc__textbuf *b, double x);
/* An integer. */
bool hc__json_put_int(hc__textbuf *b, int64_t v);
/* A string literal (NULL writes null), non-ASCII escaped as \uXXXX. */
bool hc__json_put_string(hc__textbuf *b, const char *s);
/* "key": -- a member name and its colon; key is a literal of the caller's
 * (plain ASCII, written as it is). */
bool hc__json_put_key(hc__textbuf *b, const char *key);
/* Any jansson value (NULL writes null). */
bool hc__json_put_value(hc__textbuf *b, const json_t *v);

#endif
