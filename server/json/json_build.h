/* hertzchain — building JSON output without losing members: every set and
 * append of spec_json.c, results_json.c and analysis_json.c goes through
 * these, so an allocation failure is remembered instead of leaving an
 * object with keys silently missing (it would be stored as a job's spec or
 * results).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_JSON_BUILD_H
#define HC_JSON_BUILD_H

#include <stddef.h>

#include <jansson.h>

/* obj[key] = v, stealing v.  A NULL obj or v, or a failed insert, sets
 * *ok = 0; v is released in every case of failure. */
void hc__json_set(int *ok, json_t *obj, const char *key, json_t *v);

/* Append v to arr, stealing v; failures as for hc__json_set. */
void hc__json_append(int *ok, json_t *arr, json_t *v);

/* o when ok, else NULL with o released: the end of a builder function. */
json_t *hc__json_built(json_t *o, int ok);

/* A JSON real, or null for NaN and infinities (json_real refuses them).
 * New reference, NULL when out of memory. */
json_t *hc__json_real_or_null(double x);

/* json_dumps(doc, flags) with every real written as the shortest of
 * %.15g/%.16g/%.17g that parses back to the same double ("1e-6", not
 * "9.9999999999999995e-7"); integers and strings as jansson writes them.
 * Newly allocated (free), NULL when out of memory. */
char *hc__json_dumps_shortest(const json_t *doc, size_t flags);

/* The same text the long way: jansson's json_dumps with %.17g reals, each
 * real then rewritten in its shortest spelling.  hc__json_dumps_shortest
 * uses it for the flags its direct writer does not serve (indentation,
 * sorted keys); the tests hold the direct writer to it byte for byte. */
char *hc__json_dumps_rewritten(const json_t *doc, size_t flags);

/* The shortest of %.15g, %.16g, %.17g that reads back as the finite x, in
 * jansson's spelling (no '+' or leading zeros in the exponent, ".0" when
 * it would otherwise read back as an integer) into buf (at least 32
 * bytes); its length. */
size_t hc__json_real_text(double x, char *buf, size_t cap);

#endif
