/* hertzchain — power laws across a sweep (the paper's Figs. 4, 5b/d, 7b, 8).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Each fit takes one result column per point against one derived quantity,
 * over the points it applies to, and calls the analysis library's power-law
 * fit (a line through ln x, ln y) through the per-point medians over the
 * replicas (one replica's outlier does not move a median).  When every
 * point has an error, the fit is weighted by them and the exponent's error
 * includes them (scaled up by sqrt(chi^2/dof) when the points scatter more
 * than their errors say): the error of a median of n replicas is
 * sqrt(pi/2) std/sqrt(n) (its asymptotic efficiency against the mean for
 * normal scatter), with one replica that run's own stderr; otherwise the
 * fit is unweighted.
 * Fits are taken over every applicable point of the sweep: a product sweep
 * (D_w x N) mixes figures, so one figure's axis at a time gives the
 * paper's fits.
 */
#include "sweep/sweep.h"
#include "sweep/sweep_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hertzchain/analysis.h"

typedef enum fit_subset {
    SUB_ALL,
    SUB_HOMOGENEOUS,        /* grains and walls of one material */
    SUB_WALLS,              /* the rest: walls differ from the grains */
} fit_subset;

typedef enum fit_x {
    X_RHO_D,
    X_RHO_D_W,
    X_D_W,
    X_N,
} fit_x;

typedef struct fit_def {
    const char *name;
    const char *y_name;         /* the y of the fit, with units */
    fit_x x;
    const char *y_columns[2];   /* averaged when both present (two walls) */
    fit_subset subset;
} fit_def;

static const fit_def k_fits[] = {
    {"tau_star_vs_rho_d", "tau_star_us", X_RHO_D, {"tau_star_us", NULL}, SUB_HOMOGENEOUS},
    {"sigma_vs_rho_d", "sigma_us", X_RHO_D, {"sigma_us", NULL}, SUB_HOMOGENEOUS},
    {"tau_star_vs_rho_d_w", "tau_star_us", X_RHO_D_W, {"tau_star_us", NULL}, SUB_WALLS},
    {"sigma_vs_rho_d_w", "sigma_us", X_RHO_D_W, {"sigma_us", NULL}, SUB_WALLS},
    {"kappa_final_vs_n", "kappa_final", X_N, {"kappa_final", NULL}, SUB_ALL},
    {"impulse_slope_vs_d_w", "impulse_slope_kn", X_D_W,
     {"impulse_slope_left_kn", "impulse_slope_right_kn"}, SUB_ALL},
    {"overlap_32_vs_rho_d_w", "overlap_32_mm1_5", X_RHO_D_W,
     {"overlap_32_left_mm1_5", "overlap_32_right_mm1_5"}, SUB_ALL},
};

static const char *x_name(fit_x x)
{
    switch (x) {
    case X_RHO_D: return "rho_d_us2_mm2";
    case X_RHO_D_W: return "rho_d_w_us2_mm2";
    case X_D_W: return "d_w_mm_us2_mg";
    case X_N: return "n";
    }
    return "?";
}

static const char *subset_name(fit_subset s)
{
    switch (s) {
    case SUB_ALL: return "points";
    case SUB_HOMOGENEOUS: return "homogeneous points";
    case SUB_WALLS: return "points whose walls differ from the grains";
    }
    return "?";
}

/* x of a point: the walls' quantity is taken only when both walls agree
 * (a symmetric system, as in the paper), else NAN. */
static double point_x(const hc_sweep_derived *d, fit_x x)
{
    switch (x) {
    case X_RHO_D: return d->rho_d;
    case X_N: return (double)d->n;
    case X_D_W:
        return d->d_w_left == d->d_w_right ? d->d_w_left : NAN;
    case X_RHO_D_W:
        return d->rho_d_w_left == d->rho_d_w_right ? d->rho_d_w_left : NAN;
    }
    return NAN;
}

/* Index of a table column by name (the fit table only names existing ones). */
static size_t column_index(const char *name)
{
    size_t n;
    const hc_sweep_column *cols = hc_sweep_columns(&n);
    for (size_t i = 0; i < n; i++)
        if (strcmp(cols[i].name, name) == 0)
            return i;
    return (size_t)-1;
}

/* qsort order of doubles, ascending. */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One fit as JSON. */
static json_t *one_fit(const hc_sweep_expansion *ex, json_t *const *results,
                       const fit_def *f, hc_sweep_stat *stats)
{
    double *xs = malloc((ex->n_points + 1) * sizeof *xs);
    double *ys = malloc((ex->n_points + 1) * sizeof *ys);
    double *sorted = malloc((ex->n_points + 1) * sizeof *sorted);
    double *ms = malloc((ex->n_points + 1) * sizeof *ms);
    double *es = malloc((ex->n_points + 1) * sizeof *es);
    /* y_columns: the table columns y is taken from (averaged over the two
     * walls where there are two). */
    json_t *o = json_pack("{s:s, s:s, s:s, s:[s], s:s}", "name", f->name, "x",
                          x_name(f->x), "y", f->y_name, "y_columns",
                          f->y_columns[0], "subset", subset_name(f->subset));
    if (o && f->y_columns[1])
        json_array_append_new(json_object_get(o, "y_columns"),
                              json_string(f->y_columns[1]));
    if (!xs || !ys || !sorted || !ms || !es || !o) {
        json_decref(o);
        o = NULL;
        goto out;
    }
    size_t n = 0;
    for (size_t p = 0; p < ex->n_points; p++) {
        const hc_sweep_derived *d = &ex->points[p].derived;
        if (f->subset == SUB_HOMOGENEOUS && !d->homogeneous)
            continue;
        if (f->subset == SUB_WALLS && d->homogeneous)
            continue;
        double x = point_x(d, f->x);
        hc_sweep_point_stats(ex, p, results, stats);
        double sum = 0.0, msum = 0.0, evar = 0.0;
        int k = 0, km = 0;
        for (int j = 0; j < 2 && f->y_columns[j]; j++) {
            const hc_sweep_stat *st = &stats[column_index(f->y_columns[j])];
            if (isfinite(st->median)) {
                sum += st->median;
                k++;
            }
            if (isfinite(st->median)) {
                double se = st->stderr;            /* NaN when missing */
                if (st->stderr_from && strcmp(st->stderr_from, "replicas") == 0)
                    se *= 1.2533141373155003 /* sqrt(pi/2) */;
                msum += st->median;
                evar += se * se;
                km++;
            }
        }
        double y = k ? sum / k : NAN;
        /* A power law lives on x > 0, y > 0 (a log–log line). */
        if (!(isfinite(x) && x > 0.0 && isfinite(y) && y > 0.0))
            continue;
        xs[n] = x;
        ys[n] = y;
        /* The mean of two walls' values has the error sqrt(e1^2+e2^2)/2. */
        ms[n] = km ? msum / km : NAN;
        es[n] = km ? sqrt(evar) / km : NAN;
        sorted[n] = x;
        n++;
    }
    qsort(sorted, n, sizeof *sorted, cmp_double);
    size_t distinct = n ? 1 : 0;
    for (size_t i = 1; i < n; i++)
        distinct += sorted[i] != sorted[i - 1];
    json_object_set_new(o, "points", json_integer((json_int_t)n));
    if (distinct < 3) {
        json_object_set_new(o, "computed", json_false());
        json_object_set_new(
            o, "message",
            json_sprintf("needs results at 3 or more distinct positive values "
                         "of %s among the %s; has %zu",
                         x_name(f->x), subset_name(f->subset), distinct));
        goto out;
    }
    bool weighted = true;
    for (size_t i = 0; i < n; i++)
        weighted = weighted && isfinite(ms[i]) && ms[i] > 0.0 &&
                   isfinite(es[i]) && es[i] > 0.0;
    hc_power_law_result r;
    int frc = weighted ? hc_power_law_fit_weighted(xs, ms, es, n, &r)
                       : hc_power_law_fit(xs, ys, n, &r);
    json_object_set_new(o, "y_from", json_string(weighted ? "median ± its error (weighted)"
                                                          : "median (unweighted)"));
    if (frc != HC_OK) {
        json_object_set_new(o, "computed", json_false());
        json_object_set_new(o, "message", json_string(r.status.message));
        goto out;
    }
    json_object_set_new(o, "computed", json_true());
    json_object_set_new(o, "exponent", json_real(r.exponent));
    json_object_set_new(o, "exponent_stderr", isfinite(r.exponent_stderr)
                                                  ? json_real(r.exponent_stderr)
                                                  : json_null());
    json_object_set_new(o, "prefactor", json_real(r.prefactor));
    json_object_set_new(o, "r2", isfinite(r.r2) ? json_real(r.r2) : json_null());
    json_object_set_new(o, "weighted", json_boolean(r.weighted));
    json_object_set_new(o, "chi2_dof", isfinite(r.chi2_dof) ? json_real(r.chi2_dof)
                                                            : json_null());
out:
    free(es);
    free(ms);
    free(xs);
    free(ys);
    free(sorted);
    return o;
}

/* Every fit of the sweep; see sweep.h. */
json_t *hc_sweep_fits_json(const hc_sweep_expansion *ex,
                           json_t *const *results)
{
    size_t ncol;
    hc_sweep_columns(&ncol);
    hc_sweep_stat *stats = calloc(ncol, sizeof *stats);
    json_t *arr = json_array();
    if (!stats || !arr) {
        free(stats);
        json_decref(arr);
        return NULL;
    }
    for (size_t i = 0; i < sizeof k_fits / sizeof k_fits[0]; i++) {
        json_t *f = one_fit(ex, results, &k_fits[i], stats);
        if (!f || json_array_append_new(arr, f) != 0) {
            json_decref(arr);
            arr = NULL;
            break;
        }
    }
    free(stats);
    return arr;
}
