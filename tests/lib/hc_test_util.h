/* Helpers shared by the C tests: spec builders and a sink that keeps every
 * sample in memory (tests only; the real sinks stream). */
#ifndef HC_TEST_UTIL_H
#define HC_TEST_UTIL_H

#include <stddef.h>
#include <stdint.h>

#include "hertzchain/sim.h"

/* A fresh heap spec with the v1 defaults, n grains of material (walls of
 * the same material), t_end and dt (0 = tolerance mode with tol).  Free
 * with free(). */
hc_spec *hct_spec(int n, const char *material, double t_end_us, double dt_us,
                  double tolerance);

/* Both walls as a prefactor D_w, or absent when d_w == 0. */
void hct_walls_prefactor(hc_spec *s, double d_w);
void hct_walls_absent(hc_spec *s);

typedef struct hct_vec_row {
    int64_t step;
    double t_us;
    double *values;
    size_t count;
} hct_vec_row;

/* A sink that keeps every series sample and every vector row. */
typedef struct hct_recorder {
    hc_sample *samples;
    size_t n_samples, cap_samples;
    hct_vec_row *rows[5];      /* indexed by hc_stream */
    size_t n_rows[5], cap_rows[5];
    int progress_calls;
    int cancel_after;          /* >0: cancel at that progress call */
} hct_recorder;

void hct_recorder_init(hct_recorder *r);
void hct_recorder_finish(hct_recorder *r);
hc_sink hct_recorder_sink(hct_recorder *r);

/* Run a spec with its own record plan (plus optional extra plan edits done
 * by the caller on *plan before) into rec.  Returns the hc status; *sum
 * receives the summary when not NULL. */
int hct_run(const hc_spec *spec, const hc_record_plan *plan,
            hct_recorder *rec, hc_run_summary *sum, hc_error *err);

#endif
