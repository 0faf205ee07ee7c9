/* hertzchain — internals shared by the analysis files (not installed).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_ANALYSIS_INTERNAL_H
#define HC_ANALYSIS_INTERNAL_H

#include <stdbool.h>
#include <stddef.h>

#include <gsl/gsl_matrix.h>
#include <gsl/gsl_rstat.h>
#include <gsl/gsl_vector.h>

#include "hertzchain/analysis.h"

/* Fill a section status; returns code so that callers can `return` it. */
int hc__status_set(hc_section_status *st, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void hc__status_ok(hc_section_status *st);

/* Switch GSL's abort-on-error handler off (gsl_set_error_handler_off, a
 * process-wide setting), once per process and race-free; every GSL-using
 * entry point calls this, since the library has no init function. */
void hc__gsl_quiet(void);

/* A bounded, decimating row buffer.  Rows of ncols doubles are appended;
 * when cap rows are held the buffer halves itself (pairs of rows are
 * averaged in HC__DBUF_AVERAGE mode, every other row dropped in
 * HC__DBUF_SUBSAMPLE mode) and from then on takes twice as many input rows
 * per stored row.  So it always covers every input row seen, with at most
 * cap rows, at a resolution that is a power-of-two multiple of the input's.
 * In average mode up to stride-1 trailing input rows (an incomplete bin)
 * are not part of the stored rows. */
typedef enum hc__dbuf_mode { HC__DBUF_AVERAGE = 0, HC__DBUF_SUBSAMPLE = 1 }
    hc__dbuf_mode;

/* Curves are stored for plotting, so their stored bytes do not grow with
 * the run's length: an envelope (|v_max| with its erfc fit, the wall's
 * rebound force) keeps one row per pixel of a 2000-pixel-wide figure, each
 * bin's largest; curves that are smooth at that scale (the cumulative
 * wall impulse, Omega(t), the running kappa) half as many.  The fits and
 * the results themselves use every row. */
#define HC__PLOT_ROWS 2048
#define HC__PLOT_ROWS_SMOOTH 1024

typedef struct hc__dbuf {
    hc__dbuf_mode mode;
    size_t ncols;
    size_t cap;         /* even, >= 2 */
    size_t rows;        /* stored */
    size_t alloc;       /* rows allocated */
    size_t stride;      /* input rows per stored row */
    size_t seen;        /* input rows seen */
    size_t pending;     /* input rows in the current incomplete bin */
    double *data;       /* rows x ncols */
    double *acc;        /* ncols: sum of the pending bin */
} hc__dbuf;

int hc__dbuf_init(hc__dbuf *b, size_t ncols, size_t cap, hc__dbuf_mode mode);
void hc__dbuf_free(hc__dbuf *b);
/* Returns 0 or HC_ENOMEM (the buffer is unchanged on failure). */
int hc__dbuf_push(hc__dbuf *b, const double *row);
/* Column j of the stored rows into out (rows values). */
void hc__dbuf_column(const hc__dbuf *b, size_t j, double *out);

/* A curve owned by a result set. */
struct hc__curve_slot {
    hc_curve curve;
    char name[64];
    const char *columns[8];     /* string literals */
    double *data;
};

/* Append a curve of nrows x ncols (data copied), columns string literals.
 * Returns a pointer to its data (to fill in place when src is NULL) or
 * NULL on allocation failure. */
double *hc__results_add_curve(hc_analysis_results *r, const char *name,
                              size_t ncols, const char *const *columns,
                              size_t nrows, const double *src);

/* Streaming sigma_K / kappa (ke_fluctuation.c): samples are pushed in time
 * order; interval m = floor(t/tau) closes when a later interval's first
 * sample arrives, so only intervals the run reached the end of count.
 * Holds one double per complete interval (t_end/tau of them). */
typedef struct hc__ke_acc {
    double tau_us, kv_j;
    long current;           /* interval being summed, -1 before the first */
    double sumsq;
    size_t count;
    double *sigma;          /* [n] sigma_K of complete intervals */
    long *index;            /* [n] their interval numbers m */
    size_t n, alloc;
} hc__ke_acc;

void hc__ke_acc_init(hc__ke_acc *a, double tau_us, double kv_j);
void hc__ke_acc_free(hc__ke_acc *a);
int hc__ke_acc_push(hc__ke_acc *a, double t_us, double kinetic_j);

/* One gsl_multifit_nlinear trust-region (Levenberg–Marquardt) fit of p <=
 * HC__NLIN_MAX_P parameters to n residuals (nlinear.c).  sol->ok when the
 * driver converged and the position, residual sum of squares and the
 * unscaled covariance (J^T J)^-1 are all finite.  Returns HC_OK or
 * HC_ENOMEM. */
#define HC__NLIN_MAX_P 4
typedef struct hc__nlin_solution {
    bool ok;
    double x[HC__NLIN_MAX_P];
    double cov[HC__NLIN_MAX_P][HC__NLIN_MAX_P];
    double rss;
    size_t iterations;
} hc__nlin_solution;

typedef int (*hc__nlin_f)(const gsl_vector *x, void *params, gsl_vector *f);
typedef int (*hc__nlin_df)(const gsl_vector *x, void *params, gsl_matrix *J);

int hc__nlin_solve(hc__nlin_f f, hc__nlin_df df, void *params, size_t n,
                   size_t p, const double *x0, size_t max_iter,
                   hc__nlin_solution *sol);

/* Integrated autocorrelation time of r (in samples, >= 0.5) with Sokal's
 * self-consistent window (m >= 5 tau); *window receives the last lag
 * summed (uncertainty.c). */
double hc__tau_int(const double *r, size_t n, size_t *window);

/* Newey–West covariance of least-squares parameters whose residuals r are
 * autocorrelated: out = A S A with A = (J^T J)^-1 (unscaled, as
 * hc__nlin_solution.cov) and S the Bartlett-weighted sum of
 * r_i r_{i+l} J_i^T J_{i+l} up to the bandwidth L = 8 tau_int(r).  J is
 * n x p row-major.  Returns L. */
size_t hc__hac_covariance(const double *J, const double *r, size_t n, size_t p,
                          double A[HC__NLIN_MAX_P][HC__NLIN_MAX_P],
                          double out[HC__NLIN_MAX_P][HC__NLIN_MAX_P]);

/* The error of kappa_final from the sigma_K of its n intervals
 * (ke_fluctuation.c). */
double hc__kappa_stderr(const double *sigma_k, size_t n);

/* Bounds of what the collector keeps (rows of the decimating buffers). */
#define HC__VMAX_CAP 16384          /* (t, |v_max|) bin means for erfc_fit */
#define HC__IMPULSE_CAP 262144      /* late-window (t, I_left, I_right) */
#define HC__REBOUND_CAP 262144      /* far-wall (t, F) around the pulse */
#define HC__LATE_VALUES_CAP 1048576 /* late-window sqrt(m) v values */
#define HC__DCT_VALUES_CAP 2097152  /* squared speeds in the DCT window */
#define HC__OMEGA_CAP 65536         /* (t, Omega) */

/* What the collector keeps; read by the driver (analysis.c). */
struct hc_collector {
    unsigned selected;
    hc_analysis_options opt;
    int n;
    double exponent, e_total_j, t_end_us, late_start_us;
    double *mass_mg;                /* [n] */
    double d_wall[2], r_end_mm[2];  /* left, right; d = 0 without a wall */
    int far_wall;                   /* 0 left, 1 right, -1 none */
    int n_listed;
    int listed[HC_MAX_LISTED_GRAINS];
    double dct_window_us;

    /* from the series */
    size_t series_seen;
    hc__dbuf vmax;                  /* (t_us, vmax) bin means */
    hc__ke_acc ke;
    /* late-window averages, with their blocking errors */
    hc_blocking late_ke_frac, late_gg, late_gw, late_f[2];
    hc__dbuf impulse;               /* late (t_us, I_left, I_right) */
    hc__dbuf rebound;               /* (t_us, F_far) */
    bool rebound_started, rebound_released;
    double rebound_peak, rebound_prev[2];
    size_t rebound_rows_to_release, rebound_extra;

    /* from the vector streams */
    hc__dbuf late_w;                /* rows of n sqrt(m) v */
    hc_blocking late_ke;            /* sum m v^2/2 per late snapshot */
    hc__dbuf dct;                   /* (t_us, v_g^2 …) bin means */
    double *e_sum, *e_bar;          /* [n] */
    double *scratch;                /* [n] one late-window row */
    size_t e_rows;
    hc__dbuf omega;                 /* (t_us, Omega) */
};

#endif
