/* hertzchain — the analysis sections of results.json.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_ANALYSIS_JSON_H
#define HC_ANALYSIS_JSON_H

#include <jansson.h>

#include "hertzchain/analysis.h"

/* Add one member per selected analysis to the results object (keys are the
 * analysis names: "erfc_fit", …, "dct" an array with one object per listed
 * grain) and "analysis_seconds".  A section that could not be computed is
 * {"computed": false, "error": "HC_ENODATA", "message": "…"} (erfc_fit
 * also says "converged": false and gives no numbers).  Non-finite numbers
 * are null.  Returns 0, or -1 when out of memory (results may then hold
 * some of the sections). */
int hc_analysis_results_add_json(const hc_analysis_results *r, json_t *results);

#endif
