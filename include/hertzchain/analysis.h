/* hertzchain — the paper's measurements, computed from a run.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Pure library code: arrays in, numbers and curves out; no HTTP, JSON or SQL.
 *
 * Flow:  hc_analysis_extend_plan() widens a record plan by exactly what the
 * selected analyses need; an hc_collector receives the same samples as the
 * run's sink (the daemon replays stored samples into it after a resume) and
 * keeps only what the analyses need, at the resolution they need;
 * hc_analysis_run() computes every selected section.
 */
#ifndef HERTZCHAIN_ANALYSIS_H
#define HERTZCHAIN_ANALYSIS_H

#include <stddef.h>
#include <stdint.h>

#include "hertzchain/error.h"
#include "hertzchain/sim.h"
#include "hertzchain/spec.h"
#include "hertzchain/system.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The analyses that apply to a spec when it names none (all that can be
 * computed for it: e.g. wall_impulse needs a wall, dct needs listed grains). */
unsigned hc_analysis_default_set(const hc_spec *spec);

/* The analyses a spec selects (its list, or the default set). */
unsigned hc_analysis_selected(const hc_spec *spec);

/* Widen plan by what the selected analyses need (e.g. the late window for
 * maxwell_boltzmann, listed-grain velocities at <= 50 µs for dct). */
void hc_analysis_extend_plan(const hc_spec *spec, hc_record_plan *plan);

/* A curve for plotting: row-major nrows x ncols doubles. */
typedef struct hc_curve {
    const char *name;               /* "ke_fluctuation", "dct_grain_19", … */
    size_t ncols;
    const char *const *columns;     /* column names with units */
    size_t nrows;
    const double *data;
} hc_curve;

typedef struct hc_collector hc_collector;

/* A collector for a run of spec whose (extended) plan is plan, with sys
 * the run's system.  It copies what it needs; spec, sys and plan need not
 * outlive it.  NULL with err filled on failure. */
hc_collector *hc_collector_new(const hc_spec *spec, const hc_system *sys,
                               const hc_record_plan *plan, hc_error *err);
void hc_collector_free(hc_collector *c);   /* accepts NULL */

/* Feed the collector; same meaning as the hc_sink callbacks.  Return 0, or
 * HC_ENOMEM. */
int hc_collector_series(hc_collector *c, const hc_sample *s);
int hc_collector_vector(hc_collector *c, hc_stream stream, int64_t step,
                        double t_us, const double *values, size_t count);

typedef struct hc_analysis_results hc_analysis_results;

/* Compute every selected analysis.  A section that cannot be computed
 * (a fit that did not converge, too little data) is reported as such in its
 * section, not as an error of the whole call; the call fails only on
 * HC_ENOMEM or misuse. */
int hc_analysis_run(const hc_collector *c, const hc_run_summary *summary,
                    hc_analysis_results **out, hc_error *err);
void hc_analysis_results_free(hc_analysis_results *r);   /* accepts NULL */

/* The curves of a result set, for storage and plotting. */
size_t hc_analysis_curve_count(const hc_analysis_results *r);
const hc_curve *hc_analysis_curve(const hc_analysis_results *r, size_t i);

#ifdef __cplusplus
}
#endif
#endif
