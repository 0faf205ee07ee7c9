/* hertzchain — the sweep table: one row per point, the axis values, the
 * derived quantities and each point's scalar results (mean and spread over
 * its replicas), as JSON and as CSV.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Results come from each run's results.json (server/json/results_json.c
 * and analysis_json.c): a section whose "computed" is false, a null or a
 * missing value gives no number, and the row's n says how many replicas
 * did.  Each cell is mean ± stderr with n: stderr = std/sqrt(n) over the
 * replicas (the chaotic spread included), or one run's own stderr when
 * there is one replica (stderr_from says which).
 */
#include "sweep/sweep.h"
#include "sweep/sweep_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/textbuf.h"
#include "json/json_build.h"
#include "json/json_text.h"

static const hc_sweep_column k_columns[] = {
    {"tau_star_us", "erfc_fit.tau_star_us", "erfc_fit.stderr.tau_star_us"},
    {"sigma_us", "erfc_fit.sigma_us", "erfc_fit.stderr.sigma_us"},
    {"r2", "erfc_fit.r2", NULL},
    {"v_b_mm_us", "erfc_fit.v_b_mm_us", "erfc_fit.stderr.v_b_mm_us"},
    {"kappa_final", "ke_fluctuation.kappa_final", "ke_fluctuation.kappa_stderr"},
    {"ke_fraction", "energy_partition.ke_fraction",
     "energy_partition.ke_fraction_stderr"},
    {"kt_j", "maxwell_boltzmann.kt_j", "maxwell_boltzmann.kt_stderr_j"},
    {"ke_ratio", "maxwell_boltzmann.ke_ratio", "maxwell_boltzmann.ke_ratio_stderr"},
    {"contacts_grain_grain_mean", "contacts.grain_grain_mean",
     "contacts.grain_grain_stderr"},
    {"contacts_grain_wall_mean", "contacts.grain_wall_mean",
     "contacts.grain_wall_stderr"},
    {"impulse_slope_left_kn", "wall_impulse.left.slope",
     "wall_impulse.left.slope_stderr"},
    {"impulse_slope_right_kn", "wall_impulse.right.slope",
     "wall_impulse.right.slope_stderr"},
    {"overlap_32_left_mm1_5", "wall_impulse.left.overlap_32", NULL},
    {"overlap_32_right_mm1_5", "wall_impulse.right.overlap_32", NULL},
    {"dwell_us", "wall_rebound.dwell_us", NULL},
    {"ergodicity_exponent", "ergodicity.exponent", "ergodicity.exponent_stderr"},
    {"dct_peak_hz", "dct.0.peak_hz", NULL},
    {"energy_max_rel_error", "energy.max_rel_error", NULL},
    {"wall_seconds", "wall_seconds", NULL},
};

#define N_COLUMNS (sizeof k_columns / sizeof k_columns[0])

/* The result columns; static, read-only. */
const hc_sweep_column *hc_sweep_columns(size_t *count)
{
    *count = N_COLUMNS;
    return k_columns;
}

/* The node at a dotted path through objects (and arrays by index), or
 * NULL; a section marked "computed": false on the way yields NULL. */
static const json_t *node_at(const json_t *results, const char *path)
{
    char buf[128];
    snprintf(buf, sizeof buf, "%s", path);
    const json_t *cur = results;
    char *save = NULL;
    for (char *seg = strtok_r(buf, ".", &save); seg && cur;
         seg = strtok_r(NULL, ".", &save)) {
        if (json_is_object(cur)) {
            const json_t *computed = json_object_get(cur, "computed");
            if (json_is_false(computed))
                return NULL;
            cur = json_object_get(cur, seg);
        } else if (json_is_array(cur)) {
            char *end;
            unsigned long i = strtoul(seg, &end, 10);
            cur = *end ? NULL : json_array_get(cur, i);
        } else {
            cur = NULL;
        }
    }
    return cur;
}

/* The finite number at a dotted path, or NAN. */
static double value_at(const json_t *results, const char *path)
{
    const json_t *cur = node_at(results, path);
    if (!json_is_number(cur))
        return NAN;
    double v = json_number_value(cur);
    return isfinite(v) ? v : NAN;
}

/* The values of column c in one run's results into vals (room for cap):
 * an ensemble job's every replica's number (results.ensemble.analyses at
 * the column's path: its values[], nulls left out), else the run's one
 * value.  Figures of the run rather than of an analysis (the energy
 * error, the wall time) are replica 0's.  Returns how many. */
static size_t run_values(const json_t *r, const hc_sweep_column *c,
                         double *vals, size_t cap)
{
    const json_t *an = json_object_get(json_object_get(r, "ensemble"),
                                       "analyses");
    const json_t *st = an ? node_at(an, c->results_path) : NULL;
    const json_t *values = json_object_get(st, "values");
    if (json_is_array(values)) {
        size_t n = 0, i;
        const json_t *v;
        json_array_foreach(values, i, v) {
            double x = json_is_number(v) ? json_number_value(v) : NAN;
            if (isfinite(x) && n < cap)
                vals[n++] = x;
        }
        return n;
    }
    double x = value_at(r, c->results_path);
    if (isnan(x) || cap == 0)
        return 0;
    vals[0] = x;
    return 1;
}

/* Replicas with results of point p: an ensemble job counts its replicas. */
static size_t point_replicas_with_results(const hc_sweep_expansion *ex,
                                          size_t p, json_t *const *results)
{
    size_t with = 0;
    for (int k = 0; results && k < ex->replicas; k++) {
        const json_t *r = results[p * (size_t)ex->replicas + (size_t)k];
        const json_t *w = json_object_get(json_object_get(r, "ensemble"),
                                          "with_results");
        with += !r ? 0 : json_is_integer(w) ? (size_t)json_integer_value(w) : 1;
    }
    return with;
}

double hc_sweep_result_value(const json_t *results, const hc_sweep_column *c)
{
    return value_at(results, c->results_path);
}

/* qsort order of doubles, ascending. */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Mean, sample standard deviation and median of each column over point
 * p's replicas that have a finite value.  The median is there because one
 * replica's fit can land in a far minimum (a negative tau*), which moves
 * the mean but not the median. */
void hc_sweep_point_stats(const hc_sweep_expansion *ex, size_t p,
                          json_t *const *results, hc_sweep_stat *stats)
{
    double vals[HC_SWEEP_MAX_REPLICAS];
    for (size_t c = 0; c < N_COLUMNS; c++) {
        size_t n = 0;
        double run_se = NAN;
        for (int k = 0; results && k < ex->replicas; k++) {
            const json_t *r = results[p * (size_t)ex->replicas + (size_t)k];
            size_t got = r ? run_values(r, &k_columns[c], vals + n,
                                        HC_SWEEP_MAX_REPLICAS - n)
                           : 0;
            /* One number from a single run: its own stderr (correlation
             * in time only) is the error when it is the only one. */
            if (got == 1 && k_columns[c].stderr_path &&
                !json_object_get(r, "ensemble"))
                run_se = value_at(r, k_columns[c].stderr_path);
            n += got;
        }
        double sum = 0.0, sum2 = 0.0;
        for (size_t i = 0; i < n; i++)
            sum += vals[i];
        double mean = n ? sum / (double)n : NAN;
        for (size_t i = 0; i < n; i++)
            sum2 += (vals[i] - mean) * (vals[i] - mean);
        qsort(vals, n, sizeof vals[0], cmp_double);
        stats[c].mean = mean;
        stats[c].std = n >= 2 ? sqrt(sum2 / (double)(n - 1)) : NAN;
        if (n >= 2) {
            stats[c].stderr = stats[c].std / sqrt((double)n);
            stats[c].stderr_from = "replicas";
        } else {
            stats[c].stderr = n == 1 ? run_se : NAN;
            stats[c].stderr_from = isfinite(stats[c].stderr) ? "run" : NULL;
        }
        stats[c].median = n == 0       ? NAN
                          : n % 2 == 1 ? vals[n / 2]
                                       : 0.5 * (vals[n / 2 - 1] + vals[n / 2]);
        stats[c].n = n;
    }
}

/* The hard maximum of a whole table's text: a row is a few hundred bytes
 * of numbers (a few KiB as JSON) plus the axis values (one spec field
 * each), so even HC_SWEEP_MAX_RUNS points stay far below it; past it the
 * table is refused like an allocation failure. */
#define SWEEP_TEXT_MAX ((size_t)256 << 20)

/* One row's members; see sweep.h. */
bool hc_sweep_point_write(hc__textbuf *b, const hc_sweep_expansion *ex,
                          size_t p, json_t *const *results)
{
    hc_sweep_stat stats[N_COLUMNS];
    hc__textbuf_puts(b, "\"point\":");
    hc__json_put_int(b, (int64_t)p);
    hc__textbuf_puts(b, ",\"values\":{");
    for (size_t a = 0; a < ex->n_axes; a++) {
        if (a)
            hc__textbuf_append(b, ",", 1);
        hc__json_put_string(b, ex->axis_labels[a]);
        hc__textbuf_append(b, ":", 1);
        hc__json_put_value(b, json_array_get(ex->points[p].values, a));
    }
    hc__textbuf_puts(b, "},\"derived\":");
    json_t *derived = hc__sweep_derived_to_json(&ex->points[p].derived);
    if (!derived)
        b->failed = true;
    hc__json_put_value(b, derived);
    json_decref(derived);
    hc__textbuf_puts(b, ",\"results\":{");
    hc_sweep_point_stats(ex, p, results, stats);
    for (size_t c = 0; c < N_COLUMNS; c++) {
        const hc_sweep_stat *st = &stats[c];
        if (c)
            hc__textbuf_append(b, ",", 1);
        hc__json_put_key(b, k_columns[c].name);
        hc__textbuf_puts(b, "{\"mean\":");
        hc__json_put_real(b, st->mean);
        hc__textbuf_puts(b, ",\"stderr\":");
        hc__json_put_real(b, st->stderr);
        hc__textbuf_puts(b, ",\"stderr_from\":");
        hc__json_put_string(b, st->stderr_from);
        hc__textbuf_puts(b, ",\"std\":");
        hc__json_put_real(b, st->std);
        hc__textbuf_puts(b, ",\"median\":");
        hc__json_put_real(b, st->median);
        hc__textbuf_puts(b, ",\"n\":");
        hc__json_put_int(b, (int64_t)st->n);
        hc__textbuf_append(b, "}", 1);
    }
    return hc__textbuf_append(b, "}", 1);
}

/* The table as JSON: the rows as hc_sweep_point_write writes them, read
 * back (one writer of a row's content). */
json_t *hc_sweep_table_json(const hc_sweep_expansion *ex,
                            json_t *const *results)
{
    hc__textbuf b;
    hc__textbuf_init(&b, SWEEP_TEXT_MAX);
    hc__textbuf_append(&b, "[", 1);
    for (size_t p = 0; p < ex->n_points; p++) {
        hc__textbuf_puts(&b, p ? ",{" : "{");
        hc_sweep_point_write(&b, ex, p, results);
        hc__textbuf_append(&b, "}", 1);
    }
    hc__textbuf_append(&b, "]", 1);
    json_t *rows = b.failed ? NULL : json_loadb(b.data, b.len, 0, NULL);
    hc__textbuf_finish(&b);
    return rows;
}

/* Appends x by %.10g, or nothing (an empty cell) when it is not finite. */
static void put_num(hc__textbuf *b, double x)
{
    char tmp[40] = "";
    if (isfinite(x))
        snprintf(tmp, sizeof tmp, "%.10g", x);
    hc__textbuf_puts(b, tmp);
}

/* The CSV header row; see sweep.h. */
bool hc_sweep_table_csv_header(hc__textbuf *b, const hc_sweep_expansion *ex)
{
    static const char *const derived_cols[] = {
        "n", "rho_d_us2_mm2", "d_w_left_mm_us2_mg", "d_w_right_mm_us2_mg",
        "rho_d_w_left_us2_mm2", "rho_d_w_right_us2_mm2", "homogeneous"};
    hc__textbuf_puts(b, "point");
    for (size_t a = 0; a < ex->n_axes; a++) {
        hc__textbuf_puts(b, ",");
        hc__textbuf_csv_cell(b, ex->axis_labels[a]);
    }
    for (size_t i = 0; i < sizeof derived_cols / sizeof derived_cols[0]; i++) {
        hc__textbuf_puts(b, ",");
        hc__textbuf_puts(b, derived_cols[i]);
    }
    for (size_t c = 0; c < N_COLUMNS; c++) {
        hc__textbuf_puts(b, ",");
        hc__textbuf_puts(b, k_columns[c].name);
        hc__textbuf_puts(b, ",");
        hc__textbuf_puts(b, k_columns[c].name);
        hc__textbuf_puts(b, "_stderr,");
        hc__textbuf_puts(b, k_columns[c].name);
        hc__textbuf_puts(b, "_std,");
        hc__textbuf_puts(b, k_columns[c].name);
        hc__textbuf_puts(b, "_median");
    }
    return hc__textbuf_puts(b, ",replicas_with_results\r\n");
}

/* One CSV row; see sweep.h. */
bool hc_sweep_table_csv_row(hc__textbuf *b, const hc_sweep_expansion *ex,
                            size_t p, json_t *const *results)
{
    hc_sweep_stat stats[N_COLUMNS];
    char tmp[32];
    snprintf(tmp, sizeof tmp, "%zu", p);
    hc__textbuf_puts(b, tmp);
    for (size_t a = 0; a < ex->n_axes; a++) {
        char *vt = hc__sweep_value_text(json_array_get(ex->points[p].values, a));
        hc__textbuf_puts(b, ",");
        hc__textbuf_csv_cell(b, vt ? vt : "");
        free(vt);
    }
    const hc_sweep_derived *d = &ex->points[p].derived;
    snprintf(tmp, sizeof tmp, ",%d,", d->n);
    hc__textbuf_puts(b, tmp);
    put_num(b, d->rho_d);
    hc__textbuf_puts(b, ",");
    put_num(b, d->d_w_left);
    hc__textbuf_puts(b, ",");
    put_num(b, d->d_w_right);
    hc__textbuf_puts(b, ",");
    put_num(b, d->rho_d_w_left);
    hc__textbuf_puts(b, ",");
    put_num(b, d->rho_d_w_right);
    hc__textbuf_puts(b, d->homogeneous ? ",true" : ",false");
    hc_sweep_point_stats(ex, p, results, stats);
    size_t with = point_replicas_with_results(ex, p, results);
    for (size_t c = 0; c < N_COLUMNS; c++) {
        hc__textbuf_puts(b, ",");
        put_num(b, stats[c].mean);
        hc__textbuf_puts(b, ",");
        put_num(b, stats[c].stderr);
        hc__textbuf_puts(b, ",");
        put_num(b, stats[c].std);
        hc__textbuf_puts(b, ",");
        put_num(b, stats[c].median);
    }
    snprintf(tmp, sizeof tmp, ",%zu\r\n", with);
    return hc__textbuf_puts(b, tmp);
}

/* The table as CSV; see sweep.h. */
char *hc_sweep_table_csv(const hc_sweep_expansion *ex, json_t *const *results)
{
    hc__textbuf b;
    hc__textbuf_init(&b, SWEEP_TEXT_MAX);
    hc_sweep_table_csv_header(&b, ex);
    for (size_t p = 0; p < ex->n_points; p++)
        hc_sweep_table_csv_row(&b, ex, p, results);
    if (b.failed) {
        hc__textbuf_finish(&b);
        return NULL;
    }
    return hc__textbuf_take(&b, NULL);
}
