/* hertzchain — results.json and curves of a job derived from a run of the
 * same dimensionless system, by exact rescaling (issue 15;
 * include/hertzchain/canonical.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_JSON_DERIVE_JSON_H
#define HC_JSON_DERIVE_JSON_H

#include <jansson.h>

#include "hertzchain/canonical.h"
#include "hertzchain/spec.h"
#include "hertzchain/system.h"

/* {"time", "velocity", "mass", "length", "energy", "force", "impulse",
 * "frequency"}: value in the derived job = value in the source × factor.
 * New reference, NULL when out of memory. */
json_t *hc_canonical_factors_to_json(const hc_canonical_factors *f);

/* The derived job's results.json from its source's: a deep copy in which
 * every number is multiplied by the factor of its key
 * (hc_canonical_factor_of; "mean", "stderr", "std", "median", "values",
 * "value", "min", "max" and array members take their parent's), "name"
 * is to_spec's, each wall of wall_impulse gets to_sys's d_w and end-grain
 * radius with overlap_32 = D_w·F/√R rescaled accordingly, and a member
 * "derived" holds the factors.  Text (messages, reasons) is copied as is:
 * a number quoted inside a message stays in the source's units.  Numbers
 * whose key has no known unit are copied unscaled and counted in
 * *unknown (may be NULL; tests require 0).  New reference, NULL when out
 * of memory. */
json_t *hc_results_rescale(const json_t *src, const hc_canonical_factors *f,
                           const hc_spec *to_spec, const hc_system *to_sys,
                           size_t *unknown);

/* A curve in column form ({"name", "columns", "data"}) with each column
 * multiplied by the factor of its name; *unknown as above. */
json_t *hc_curve_rescale(const json_t *curve, const hc_canonical_factors *f,
                         size_t *unknown);

#endif
