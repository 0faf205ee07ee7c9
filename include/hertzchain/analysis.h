/* hertzchain — the paper's measurements, computed from a run.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Pure library code: arrays in, numbers and curves out; no HTTP, JSON or SQL.
 *
 * Flow:  hc_analysis_extend_plan() widens a record plan by exactly what the
 * selected analyses need; an hc_collector receives the same samples as the
 * run's sink at the analyses' rate (the daemon checkpoints its state with
 * hc_collector_state_save and loads it on a resume) and
 * keeps only what the analyses need, at the resolution they need;
 * hc_analysis_run() computes every selected section.
 *
 * Every analysis is also callable on plain arrays (hc_erfc_fit,
 * hc_power_law_fit, …) so that tests and the sweep code can use them
 * directly.  Definitions and units: server/analysis/README.md.
 *
 * Thread safety: every function may be called from several threads at once
 * on different data.  GSL's error handler is switched off process-wide,
 * once (pthread_once), and FFTW's planner is made thread-safe once
 * (fftw_make_planner_thread_safe, libfftw3_threads) before the first plan.
 */
#ifndef HERTZCHAIN_ANALYSIS_H
#define HERTZCHAIN_ANALYSIS_H

#include <stdbool.h>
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

/* ------------------------------------------------------------------------
 * Results of the individual analyses.  Every result starts with a status:
 * code HC_OK when the numbers are valid, otherwise HC_ENODATA (too little
 * data), HC_ENOCONVERGE (a fit that did not converge: its numbers are NaN),
 * HC_EINVAL (bad arguments), with a sentence in message.
 * ---------------------------------------------------------------------- */

#define HC_SECTION_MESSAGE_MAX 320

typedef struct hc_section_status {
    int code;                               /* an hc_status */
    char message[HC_SECTION_MESSAGE_MAX];   /* "" when code is HC_OK */
} hc_section_status;

/* ------------------------------------------------------------------------
 * Errors over correlated samples (uncertainty.c).
 *
 * What they include and what they do not: the error of a window average is
 * the spread the average would have over other windows of the same
 * trajectory of the same length (its correlation in time included); the
 * error of a fitted parameter is the spread the fit would have over other
 * realisations of the residuals with the same correlation.  Neither knows
 * how far another trajectory of the same chaotic system (a replica whose
 * kick differs by 1e-6) would land: only an ensemble measures that.
 * ---------------------------------------------------------------------- */

#define HC_BLOCKING_LEVELS 48

typedef struct hc_blocking_level {
    double sum, sumsq;          /* of the block means (shifted) */
    double sumlag;              /* sum of products of consecutive ones */
    double first, last;
    size_t n;                   /* blocks at this level */
    double pending;             /* an unpaired block mean */
    bool has_pending;
} hc_blocking_level;

/* A streaming Flyvbjerg–Petersen blocking accumulator: push samples in
 * time order; memory is fixed (48 levels, 2^48 samples). */
typedef struct hc_blocking {
    size_t n;                   /* finite samples pushed */
    size_t nonfinite;           /* skipped */
    double shift;               /* the first sample, subtracted from all */
    hc_blocking_level level[HC_BLOCKING_LEVELS];
} hc_blocking;

typedef struct hc_blocking_result {
    double mean;
    double sd;                  /* sample standard deviation */
    double stderr;              /* of the mean, at the chosen level */
    double stderr_iid;          /* sd / sqrt(n): as if independent */
    double tau_int;             /* (stderr/stderr_iid)^2 / 2, in samples */
    size_t n;
    int level;                  /* chosen level, -1 when n < 2 */
    size_t blocks;              /* block means at that level */
    bool plateau;               /* Jonsson's test found uncorrelated
                                   blocks; false: the window is too short
                                   for its correlation time and stderr is
                                   the largest level's (a lower bound) */
} hc_blocking_result;

void hc_blocking_init(hc_blocking *b);
void hc_blocking_push(hc_blocking *b, double x);    /* NaN/inf are skipped */
void hc_blocking_get(const hc_blocking *b, hc_blocking_result *out);

/* The same over an array; HC_ENODATA when n < 2. */
int hc_blocking_error(const double *x, size_t n, hc_blocking_result *out);

/* The paper's Eq. (3): |v_max|(t) = v_A erfc((t - tau*)/sigma) + v_B. */
typedef struct hc_erfc_fit_result {
    hc_section_status status;   /* not HC_OK: converged is false, every
                                   number NaN, message the reason */
    bool converged;             /* the model describes the data: see
                                   hc_erfc_fit */
    double v_a_mm_us, tau_star_us, sigma_us, v_b_mm_us;
    /* Standard errors that account for autocorrelated residuals: the
     * Newey–West covariance with the residuals' own correlation length
     * (uncertainty.c).  They do not include the chaotic spread between
     * trajectories (see "Errors over correlated samples" above). */
    double stderr_v_a_mm_us, stderr_tau_star_us, stderr_sigma_us,
        stderr_v_b_mm_us;
    /* The same as if the residuals were independent: (J^T J)^-1 scaled by
     * rss/(points - 4) (scipy's curve_fit default). */
    double stderr_iid_v_a_mm_us, stderr_iid_tau_star_us,
        stderr_iid_sigma_us, stderr_iid_v_b_mm_us;
    double r2;                  /* 1 - rss/tss */
    double rss;                 /* residual sum of squares, (mm/µs)^2 */
    double sample_us;           /* mean spacing of the points fitted */
    double decay_inside;        /* share of the fitted drop 2 v_A that
                                   falls between the first and last point */
    double residual_tau_int;    /* of the residuals, in points */
    size_t hac_bandwidth;       /* Newey–West lags, in points */
    size_t points;
    size_t iterations;          /* of the accepted start */
    double start[4];            /* data-derived starting values used */
} hc_erfc_fit_result;

/* The model of Eq. (3) at t. */
double hc_erfc_model(double t_us, double v_a_mm_us, double tau_star_us,
                     double sigma_us, double v_b_mm_us);

/* Acceptance of a fit of Eq. (3) (each one is a reason a fit is refused):
 * v_A > 0 (|v_max| falls); the midpoint tau* lies inside the run; at least
 * HC_ERFC_MIN_DECAY_INSIDE of the fitted drop 2 v_A happens inside it (the
 * rest is extrapolated before the first or after the last point); sigma
 * is at least HC_ERFC_MIN_SIGMA_SAMPLES sample intervals (shorter is a
 * step in |v_max|, not a relaxation) and at most the run's span; and
 * R^2 >= HC_ERFC_R2_MIN.  The R^2 floor is half of the lower end of the
 * paper's own soft-wall regime (R^2 ~ 0.5-0.6, fits it calls imprecise
 * but right in their trend): the model must explain at least half as much
 * of |v_max|'s variance as in the paper's poorest fits.  Measured over
 * every run of the wall-softness and homogeneous-materials scenes (5
 * replicas each): R^2 0.51-0.68, decay inside 0.72-1.00, sigma >= 90
 * sample intervals; the README's example (R^2 = 0.13) and the toy N = 40
 * chain (a step, sigma ~ 3-8 µs at 8 µs sampling) are refused. */
#define HC_ERFC_MIN_DECAY_INSIDE (2.0 / 3.0)
#define HC_ERFC_MIN_SIGMA_SAMPLES 5.0
#define HC_ERFC_R2_MIN 0.25

/* Fit Eq. (3) to n points (t_us[i], y[i]) with gsl_multifit_nlinear (trust
 * region, Levenberg–Marquardt with geodesic acceleration), from several
 * starting values derived from the data; the best converged fit that
 * passes the acceptance above wins.  Returns out->status.code: HC_OK when
 * converged, HC_ENOCONVERGE with the reason otherwise.  Needs n >= 8. */
int hc_erfc_fit(const double *t_us, const double *y, size_t n,
                hc_erfc_fit_result *out);

/* log y = log(prefactor) + exponent * log x by linear least squares. */
typedef struct hc_power_law_result {
    hc_section_status status;   /* HC_ENOCONVERGE: x spans less than
                                   HC_POWER_LAW_MIN_SPAN (no exponent can
                                   be told), with the reason */
    double exponent, exponent_stderr;
    bool weighted;              /* the points' errors were used */
    double chi2_dof;            /* weighted: chi^2 / (points - 2) of the
                                   line in log-log; NaN unweighted */
    double prefactor;
    double log_prefactor_stderr;    /* of ln(prefactor) */
    double r2;                      /* in log–log space */
    size_t points;
} hc_power_law_result;

#define HC_POWER_LAW_MIN_SPAN 2.0

/* Fit y = prefactor * x^exponent to the n points with x > 0 and y > 0 (all
 * must be; n >= 3).  Standard errors from the scatter about the line. */
int hc_power_law_fit(const double *x, const double *y, size_t n,
                     hc_power_law_result *out);

/* The same weighted by the points' standard errors y_err (> 0; the line
 * in log-log weights point i by (y_i / y_err_i)^2): the exponent's error
 * is the weighted covariance's, scaled up by sqrt(chi2_dof) when the
 * points scatter more than their errors say (never down), so it includes
 * both.  y_err NULL, or any y_err not finite and > 0: unweighted, as
 * hc_power_law_fit. */
int hc_power_law_fit_weighted(const double *x, const double *y,
                              const double *y_err, size_t n,
                              hc_power_law_result *out);

/* y = intercept + slope x (gsl_fit_linear). */
typedef struct hc_linear_fit_result {
    hc_section_status status;
    double slope, intercept, slope_stderr, r2;
    size_t points;
} hc_linear_fit_result;

int hc_linear_fit(const double *x, const double *y, size_t n,
                  hc_linear_fit_result *out);

/* The virial kinetic share n/(n+2) for a contact potential V ~ delta^n
 * (5/9 for Hertz, n = 5/2). */
double hc_virial_ke_fraction(double exponent);

/* sigma_K(t_m) over consecutive intervals of tau and kappa(t_M), Eq. (5). */
typedef struct hc_ke_fluctuation_result {
    hc_section_status status;
    double interval_us;         /* tau */
    double virial_ke_j;         /* <K>_v = n/(n+2) E_total */
    size_t intervals;           /* complete intervals */
    double kappa_final;         /* kappa at the last complete interval */
    double kappa_stderr;        /* blocking error of that mean of sigma_K
                                   over the intervals (set by the driver) */
    double sigma_k_final;       /* sigma_K of the last complete interval */
} hc_ke_fluctuation_result;

/* From n samples (t_us ascending, kinetic_j): interval m holds the samples
 * with m*tau <= t < (m+1)*tau; only complete intervals (the run reaches
 * their end) count.  Writes up to max_intervals values of sigma_K and
 * kappa (either array may be NULL) and the interval starts t_m. */
int hc_ke_fluctuation(const double *t_us, const double *kinetic_j, size_t n,
                      double virial_ke_j, double interval_us,
                      double *t_m_us, double *sigma_k, double *kappa,
                      size_t max_intervals, hc_ke_fluctuation_result *out);

/* Late-window mean of K/E against the virial share. */
typedef struct hc_energy_partition_result {
    hc_section_status status;
    double ke_fraction;         /* mean of K(t)/E(t) over the late window */
    double ke_fraction_std;     /* its standard deviation over the window */
    double ke_fraction_stderr;  /* blocking error of the mean (driver) */
    double virial;              /* n/(n+2) */
    double deviation;           /* ke_fraction - virial */
    double late_start_us;
    size_t points;
} hc_energy_partition_result;

int hc_energy_partition(const double *kinetic_j, const double *total_j,
                        size_t n, double exponent,
                        hc_energy_partition_result *out);

/* 1-D Maxwell–Boltzmann distribution of momentum-scaled velocities
 * w = sqrt(m) v (sqrt(J)); p(w) = exp(-(w-mu)^2/(2 kT))/sqrt(2 pi kT).
 *
 * The temperature is the maximum-likelihood one (the sample variance of w
 * about its mean) with a blocking error over the snapshots; the histogram
 * fit is kept as the figure's curve.  Whether the late window is
 * Maxwell–Boltzmann at all is a test: Kolmogorov–Smirnov against the law
 * with the ML parameters (Lilliefors' case, Stephens' modified statistic)
 * at the effective number of independent samples, and the excess kurtosis
 * (0 for a Gaussian) against its error; both at 5 %. */
#define HC_MB_KS_CRITICAL_5PCT 0.895    /* Stephens (1974), mean and
                                           variance estimated */

typedef struct hc_maxwell_boltzmann_result {
    hc_section_status status;
    /* The temperature: ML, blocking error over the snapshots. */
    double kt_j, kt_stderr_j, kt_stderr_iid_j;
    double mean_sqrt_j;         /* ML centre mu */
    double kt_moment_j;         /* the same as kt_j (its older name) */
    double ke_from_kt_j;        /* grains * kT / 2 */
    double ke_mean_j;           /* <sum m v^2/2> over the snapshots */
    double ke_mean_stderr_j;    /* blocking, set by the driver */
    double ke_ratio;            /* ke_from_kt_j / ke_mean_j */
    double ke_ratio_stderr;
    /* Is it Maxwell–Boltzmann? */
    double n_eff;               /* independent samples the snapshots are
                                   worth (from kT's blocking error) */
    double ks_statistic;        /* sup |F_samples - F_ML| */
    double ks_n_eff;            /* independent samples the empirical CDF
                                   is worth at the largest deviation */
    double ks_modified;         /* D (sqrt(m) - 0.01 + 0.85/sqrt(m)),
                                   m = ks_n_eff */
    bool ks_consistent;         /* ks_modified <= HC_MB_KS_CRITICAL_5PCT */
    double excess_kurtosis, excess_kurtosis_stderr;   /* blocking */
    bool kurtosis_consistent;   /* |excess| <= 2 stderr */
    bool consistent;            /* both */
    /* Whether each blocking error reached its plateau (hc_blocking_result):
     * without, the error is a lower bound and a "not consistent" verdict
     * may only mean that the window is short for its correlation time. */
    bool kt_plateau, kurtosis_plateau, ks_plateau;
    /* The histogram fit (the figure's curve; kT from the shape). */
    bool converged;             /* the histogram fit converged */
    double kt_hist_j, kt_hist_stderr_iid_j;
    double hist_mean_sqrt_j;
    double amplitude;           /* fitted normalisation (1 for a Gaussian) */
    double ke_ratio_hist;       /* grains kT_hist / 2 over ke_mean_j */
    double r2;                  /* of the histogram fit */
    double bin_width_sqrt_j;
    int bins;
    int grains;
    size_t samples;             /* values in the histogram */
    size_t snapshots;           /* rows they came from (driver) */
    double late_start_us;
} hc_maxwell_boltzmann_result;

/* w holds consecutive snapshots of grains values each (grains > 0; a
 * trailing partial snapshot counts in the statistics but not in the
 * errors), in time order: the errors are blocked over the snapshots.  With
 * grains <= 0 every value is its own snapshot.  Histogram the n values
 * into bins bins over [-max|w|, max|w|], fit the density by nonlinear
 * least squares, compute the ML temperature with its error and the test
 * of the law.  centre/density/fit (each of bins values, may be NULL)
 * receive the bin centres (sqrt(J)), the normalised histogram and the
 * fitted density (both 1/sqrt(J)).  grains (> 0) gives ke_from_kt_j;
 * ke_mean_j is left NaN (the driver sets it and the ratios). */
int hc_maxwell_boltzmann_fit(const double *w, size_t n, int bins, int grains,
                             double *centre, double *density, double *fit,
                             hc_maxwell_boltzmann_result *out);

/* Late-window contact counts. */
typedef struct hc_contacts_result {
    hc_section_status status;
    double grain_grain_mean, grain_grain_std, grain_grain_stderr;
    double grain_wall_mean, grain_wall_std, grain_wall_stderr;
    /* stderr: blocking errors of the means (set by the driver) */
    double late_start_us;
    size_t points;
} hc_contacts_result;

int hc_contacts(const int *grain_grain, const int *grain_wall, size_t n,
                hc_contacts_result *out);

/* One wall's cumulative impulse over the late window. */
typedef struct hc_wall_impulse_side {
    hc_section_status status;
    bool present;               /* the wall exists */
    double slope;               /* dI/dt, kN (mg·mm/µs²): the mean force */
    double slope_stderr;        /* sqrt(6/5) x the blocking error of the
                                   mean force (the slope of a cumulative
                                   sum weights the forces i(n-i)); driver */
    double slope_stderr_iid;    /* gsl_fit_linear's, as if independent */
    double intercept;           /* mg·mm/µs */
    double r2;
    double mean_force;          /* direct late-window mean of F, kN */
    double mean_force_stderr;   /* its blocking error (driver) */
    double overlap_32;          /* <delta^(3/2)> = D_w slope / sqrt(R), mm^1.5 */
    double overlap_32_direct;   /* same with mean_force */
    double d_w;                 /* D of the wall contact, mm·µs²/mg */
    double radius_mm;           /* of the end grain */
    size_t points;
} hc_wall_impulse_side;

typedef struct hc_wall_impulse_result {
    hc_section_status status;
    hc_wall_impulse_side left, right;
    double late_start_us;
} hc_wall_impulse_result;

/* <delta^(3/2)> = D_w F / sqrt(R): F = (5/2) a delta^(3/2) with
 * a = 2/(5 D_w) sqrt(R) for a grain of radius R on a flat wall. */
double hc_overlap_32(double d_w, double force, double radius_mm);

/* Fit the impulse I(t) of one wall (n late-window samples) and average
 * its force; d_w and radius_mm give the overlap. */
int hc_wall_impulse_fit(const double *t_us, const double *impulse,
                        const double *force, size_t n, double d_w,
                        double radius_mm, hc_wall_impulse_side *out);

/* The first reflection of the initial wave at the far wall. */
typedef struct hc_wall_rebound_result {
    hc_section_status status;
    int wall;                   /* 0 left, 1 right */
    double fraction;            /* of the peak force that defines the dwell */
    double contact_us;          /* first sample with F > 0 */
    double arrival_us;          /* F first reaches fraction * peak */
    double peak_us, peak_force; /* kN */
    double release_us;          /* F falls below fraction * peak */
    double dwell_us;            /* release_us - arrival_us */
    double sample_us;           /* resolution of the data used */
} hc_wall_rebound_result;

/* From a force series of the far wall (t ascending from the start of the
 * run): the pulse begins with the first F > 0; its peak is the running
 * maximum M until the first later sample with F < fraction * M, which is
 * the release; the arrival is the last up-crossing of fraction * M before
 * the peak.  Crossings are interpolated linearly.  out->wall is kept as
 * the caller set it (it only labels the result). */
int hc_wall_rebound(const double *t_us, const double *force, size_t n,
                    double fraction, hc_wall_rebound_result *out);

/* DCT-II spectrum of a signal and its strongest bands. */
#define HC_DCT_MAX_BANDS 5

typedef struct hc_dct_band {
    double lo_hz, hi_hz;        /* where the smoothed power falls to half
                                   of the band's maximum */
    double centre_hz;           /* power-weighted mean frequency */
    double peak_hz;             /* maximum of the smoothed power */
    double power;               /* sum of coefficient^2 in the band */
    double fraction;            /* of the power above the cut */
} hc_dct_band;

typedef struct hc_dct_result {
    hc_section_status status;
    int grain;                  /* 1-based, set by the driver */
    /* centre_hz of the strongest band when it is one: its smoothed maximum
     * at least HC_DCT_MIN_PEAK_OVER_FLOOR times the median smoothed power
     * above the cut (a peak, not the noise), and its power at least
     * HC_DCT_MIN_LEAD times the runner-up's (the strongest is defined);
     * NaN otherwise, with the reason in peak_reason.  The bands are listed
     * either way. */
    double peak_hz;
    bool peak_defined;
    char peak_reason[HC_SECTION_MESSAGE_MAX];
    int n_bands;
    hc_dct_band bands[HC_DCT_MAX_BANDS];   /* strongest first */
    double window_us, dt_us, resolution_hz, cut_hz, smoothing_hz;
    size_t samples;
} hc_dct_result;

#define HC_DCT_MIN_PEAK_OVER_FLOOR 5.0
#define HC_DCT_MIN_LEAD 1.25

/* Default width of the moving average applied to the power spectrum. */
#define HC_DCT_SMOOTHING_HZ 250.0

/* DCT-II (FFTW_REDFT10) of n samples x taken every dt_us: coefficient k
 * (normalised X_k/n) is at frequency k/(2 n dt) (converted to Hz);
 * coefficients below cut_hz are zeroed.  freq_hz, coef and smoothed (each
 * of n values, may be NULL) receive the spectrum.  Needs n >= 16.
 * out->grain is kept as the caller set it. */
int hc_dct_spectrum(const double *x, size_t n, double dt_us, double cut_hz,
                    double smoothing_hz, double *freq_hz, double *coef,
                    double *smoothed, hc_dct_result *out);

/* Thirumalai–Mountain energy metric. */
typedef struct hc_ergodicity_result {
    hc_section_status status;   /* HC_ENOCONVERGE when a power law does not
                                   describe Omega over the window: the rms
                                   of ln Omega about the line is above
                                   HC_ERGODICITY_MAX_RMS or 1.5 times the
                                   scatter a variance over N grains has
                                   anyway, sqrt(2/(N-1)), whichever is
                                   larger (R^2 would refuse a flat,
                                   non-ergodic Omega, exponent 0) */
    bool converged;
    double exponent;            /* Omega ~ t^-exponent over the fit window */
    /* Omega is a running average: its residuals about the line are
     * correlated over the whole window, so the line's own error is
     * meaningless (exponent_stderr_iid).  exponent_stderr is the Newey–West
     * error over those residuals (uncertainty.c). */
    double exponent_stderr, exponent_stderr_iid;
    double r2;                  /* of the line in log-log */
    double rms_log;             /* rms of ln Omega about the line */
    /* Local exponents over the first and second halves (in log t) of the
     * window, to show how Omega bends (one realisation of a running
     * average wanders: independent exponential energies of 40 grains give
     * 1.3 and 0.4 around their true 1). */
    double exponent_early, exponent_late;
    double fit_from_us, fit_to_us;
    double omega_first, omega_final;   /* J^2 */
    int grains;
    size_t points;
} hc_ergodicity_result;

/* Omega(t_k) = (1/N) sum_i [ebar_i(t_k) - <ebar(t_k)>]^2 with ebar_i(t_k)
 * the mean of grain i's energy over samples 0..k: energies is rows x grains
 * row-major; omega receives rows values. */
int hc_ergodicity_omega(const double *energies, size_t rows, size_t grains,
                        double *omega);

#define HC_ERGODICITY_MAX_RMS 0.1

/* Fit the late decay of Omega: the points with t in [0.1 t_last, t_last].
 * out->grains is kept as the caller set it. */
int hc_ergodicity_exponent(const double *t_us, const double *omega,
                           size_t n, hc_ergodicity_result *out);

/* ------------------------------------------------------------------------
 * The collector and the driver.
 * ---------------------------------------------------------------------- */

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

/* The collector's state as bytes, for a checkpoint: what it has gathered
 * (bounded by the caps of analysis_internal.h), bit for bit, so that a
 * collector created for the same spec, system and plan and loaded from it
 * goes on exactly as the saved one would have.  The stored streams are
 * decimated and can no longer rebuild it by replay.
 *   hc_collector_state_size: the bytes hc_collector_state_save writes now;
 *   hc_collector_state_save: HC_EINVAL when size is too small;
 *   hc_collector_state_load: into a fresh collector; HC_ECHECKPOINT when
 *     the bytes belong to another configuration or are damaged (the
 *     collector is then unusable: free it), HC_ENOMEM. */
size_t hc_collector_state_size(const hc_collector *c);
/* Upper bounds, in bytes, from a run's predicted rows (cost: see
 * hc_record_cost_predict, with the plan hc_analysis_extend_plan made):
 * *state_bytes of hc_collector_state_size at any point of the run, and
 * *output_bytes of results.json and every curve as stored JSON text (at
 * most 26 characters per number).  Pure arithmetic on the caps of
 * analysis_internal.h. */
void hc_analysis_storage_bound(const hc_spec *spec,
                               const hc_record_cost *cost,
                               double *state_bytes, double *output_bytes);
int hc_collector_state_save(const hc_collector *c, void *buf, size_t size);
int hc_collector_state_load(hc_collector *c, const void *buf, size_t size,
                            hc_error *err);

struct hc__curve_slot;

/* Everything hc_analysis_run computed.  The section structs are valid
 * where the analysis's bit is in selected; its status says whether it was
 * computed.  Owned by the results; free with hc_analysis_results_free. */
typedef struct hc_analysis_results {
    unsigned selected;          /* HC_ANALYSIS_BIT mask asked for */
    unsigned computed;          /* those whose status is HC_OK */
    hc_erfc_fit_result erfc_fit;
    hc_ke_fluctuation_result ke_fluctuation;
    hc_energy_partition_result energy_partition;
    hc_maxwell_boltzmann_result maxwell_boltzmann;
    hc_contacts_result contacts;
    hc_wall_impulse_result wall_impulse;
    hc_wall_rebound_result wall_rebound;
    hc_section_status dct_status;   /* of the dct section as a whole */
    int n_dct;
    hc_dct_result dct[HC_MAX_LISTED_GRAINS];
    hc_ergodicity_result ergodicity;
    double analysis_seconds;    /* wall time of hc_analysis_run */
    size_t n_curves;
    struct hc__curve_slot *curves;  /* internal */
} hc_analysis_results;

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

/* The curve called name, or NULL. */
const hc_curve *hc_analysis_curve_find(const hc_analysis_results *r,
                                       const char *name);

#ifdef __cplusplus
}
#endif
#endif
