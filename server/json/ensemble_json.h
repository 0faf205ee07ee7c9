/* hertzchain — the "ensemble" section of an ensemble job's results.json:
 * every scalar of every analysis over the replicas.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_ENSEMBLE_JSON_H
#define HC_ENSEMBLE_JSON_H

#include <stddef.h>

#include <jansson.h>

#include "hertzchain/spec.h"

/* The results.json of an ensemble job from its K = spec->ensemble.replicas
 * replicas' results (replicas[r], NULL for a replica without results):
 * replica 0's document (its curves and streams are the job's) with
 *   "ensemble": {"replicas", "perturbation", "mode", "with_results",
 *                "counting",
 *                "analyses": {section: {key: STAT, …}, …}}
 * where every number of every analysis section (recursively through its
 * objects; an array of objects, the dct's per-grain entries, element by
 * element; arrays nested deeper, such as the dct's bands, are left out)
 * becomes STAT = {"mean", "stderr", "std", "median", "n", "values"} (a
 * section a replica did not compute, "computed": false, gives none):
 * values[r] the replica's number or null; n the count of finite values
 * (a fit that did not converge gives none, so n counts only the replicas
 * that gave a number); mean and median over them; std the sample
 * standard deviation (n - 1) and stderr = std/sqrt(n), both null for
 * n < 2.  A boolean becomes {"true", "n", "values"}.  New reference; NULL
 * when out of memory or replica 0 has no results. */
json_t *hc_ensemble_results_json(const hc_spec *spec,
                                 json_t *const *replicas, size_t k);

#endif
