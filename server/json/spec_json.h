/* hertzchain — the v1 job spec and results.json as JSON (jansson).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The only place where JSON meets the engine's structs.  Parsing is strict:
 * unknown fields, wrong types and out-of-range values are errors whose
 * err->field is the JSON pointer of the field ("/chain/segments/0/last")
 * and whose message starts with it.
 */
#ifndef HC_SPEC_JSON_H
#define HC_SPEC_JSON_H

#include <jansson.h>

#include "hertzchain/analysis.h"
#include "hertzchain/error.h"
#include "hertzchain/sim.h"
#include "hertzchain/spec.h"

/* Parse and validate a v1 spec.  Returns HC_OK, or HC_EINVAL with err
 * naming the field.  out is fully initialised either way. */
int hc_spec_from_json(const json_t *root, hc_spec *out, hc_error *err);

/* Same, from text (a file's or a request body's bytes). */
int hc_spec_from_text(const char *text, size_t len, hc_spec *out,
                      hc_error *err);

/* The spec with every default filled in, keys in a fixed order: the form
 * stored on a job and shown back to users.  New reference; NULL when out
 * of memory (never a spec with keys missing). */
json_t *hc_spec_to_json(const hc_spec *spec);

/* Canonical hash of a spec for the result cache: SHA-256 (hex, 64 chars +
 * NUL) over the canonical JSON -- hc_spec_to_json's text (fixed key order,
 * every default written, reals in their shortest round-trip spelling) with
 * "name" and "cache" left out and a material given by the constants of a
 * table entry written as that entry's name -- followed by
 * HC_ENGINE_VERSION.  Out of memory, hex is "" (no 64-character hash: it
 * matches no job and the store refuses it), never the hash of a partial
 * text. */
void hc_spec_canonical_hash(const hc_spec *spec, char hex[65]);

/* The job's stored text and its canonical hash from one printing: *text
 * is byte for byte hc__json_dumps_shortest(hc_spec_to_json(spec),
 * JSON_COMPACT) (newly allocated), hex is hc_spec_canonical_hash(spec).
 * The hashed text is that printing without its "name" and "cache"
 * members, so a sweep of 10 000 runs prints each spec once, not twice.
 * HC_OK, or HC_ENOMEM with *text NULL and hex "". */
int hc_spec_canonical_text(const hc_spec *spec, char **text, char hex[65]);

/* results.json: the run figures of summary and sys, and, when analyses is
 * not NULL, one section per computed analysis.  New reference. */
json_t *hc_results_to_json(const hc_spec *spec, const hc_system *sys,
                           const hc_run_summary *summary,
                           const hc_analysis_results *analyses);

/* A curve as {"name", "columns", "data"} (column-oriented, uPlot's form).
 * New reference. */
json_t *hc_curve_to_json(const hc_curve *curve);

/* {"materials": [...]}: the built-in table with D (Eq. 2, two bodies of
 * the material, "d_mm_us2_mg") and rho*D ("rho_d_us2_mm2", also under its
 * first name "rho_d").  New reference; NULL when out of memory. */
json_t *hc_materials_to_json(void);

/* {"spec": the defaults of every optional member, as hc_spec_to_json
 * writes hc_spec_init's spec, "required": ["/chain/n", "/t_end_us"]}.
 * New reference; NULL when out of memory. */
json_t *hc_spec_defaults_to_json(void);

/* {"analyses": [{"name", "description", "needs", "options": {key:
 * default}}]} in the table's order (HC_ANALYSIS_TABLE).  New reference;
 * NULL when out of memory. */
json_t *hc_analyses_to_json(void);

#endif
