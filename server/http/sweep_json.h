/* hertzchain — the API's sweep object (schema/api-v1.md, "A sweep
 * object"): the summary of the lists, and the full document, written
 * point by point into a streamed reply.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_HTTP_SWEEP_JSON_H
#define HC_HTTP_SWEEP_JSON_H

#include "http/http_internal.h"
#include "jobs/sweeps.h"
#include "store/sweeps.h"
#include "sweep/sweep.h"

/* The short form of a sweep (the lists' items): no axes, points, failed
 * runs or fits.  New reference, NULL when out of memory. */
json_t *hc__sweep_summary_json(const hc_sweep_row *row,
                               const hc_sweep_counts *c);

/* A response of the full sweep object of v (hc_sweep_view_load with
 * full), streamed: the summary, then one point at a time, the failed runs
 * and the fits, so that a 10 000-point sweep (~25 MB of JSON) is never
 * held whole.  Takes v over (released when the reply is done, or at once
 * when this returns NULL: out of memory). */
struct MHD_Response *hc__sweep_doc_response(hc_sweep_view *v);

/* A response of the sweep table of v (full) as CSV
 * (hc_sweep_table_csv's text), streamed a batch of rows at a time.  Takes
 * v over as hc__sweep_doc_response does. */
struct MHD_Response *hc__sweep_csv_response(hc_sweep_view *v);

#endif
