/* A real engine run feeding a collector, for the analysis tests.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#ifndef HC_TEST_ANALYSIS_RUN_H
#define HC_TEST_ANALYSIS_RUN_H

#include "hertzchain/analysis.h"

/* Run spec with its record plan widened by its analyses, feeding a
 * collector, and compute the analyses.  Returns the results (caller frees)
 * or NULL after printing why; *sum receives the run's summary. */
hc_analysis_results *hcta_run(const hc_spec *spec, hc_run_summary *sum);

#endif
