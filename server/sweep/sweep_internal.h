/* hertzchain — internals shared by the sweep module's files and its tests. */
#ifndef HC_SWEEP_INTERNAL_H
#define HC_SWEEP_INTERNAL_H

#include <stddef.h>

#include <jansson.h>

#include "sweep/sweep.h"

/* The i-th path of the table of variable spec paths, or NULL past the end. */
const char *hc__sweep_path_at(size_t i);

/* A short text of a value (string as is, number by %.10g, an object by its
 * "name" or as compact JSON).  The caller frees it; NULL when out of memory. */
char *hc__sweep_value_text(const json_t *v);

/* The derived quantities as a JSON object (NAN as null).  New reference. */
json_t *hc__sweep_derived_to_json(const hc_sweep_derived *d);

#endif
