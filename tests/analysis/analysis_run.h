/* A real engine run feeding a collector, for the analysis tests.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#ifndef HC_TEST_ANALYSIS_RUN_H
#define HC_TEST_ANALYSIS_RUN_H

#include "hertzchain/analysis.h"

/* A collector's feed from a run: the analyses' samples only, as in the
 * daemon.  A sink's ctx is a hcta_feed (or a struct that starts with
 * one), with hcta_on_series / hcta_on_vector as its callbacks. */
typedef struct hcta_feed {
    hc_collector *c;
    hc_sim *sim;
} hcta_feed;
int hcta_on_series(void *ctx, const hc_sample *s);
int hcta_on_vector(void *ctx, hc_stream stream, int64_t step, double t_us,
                   const double *values, size_t count);

/* Run spec with its record plan widened by its analyses, feeding a
 * collector, and compute the analyses.  Returns the results (caller frees)
 * or NULL after printing why; *sum receives the run's summary. */
hc_analysis_results *hcta_run(const hc_spec *spec, hc_run_summary *sum);

#endif
