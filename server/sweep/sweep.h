/* hertzchain — sweeps: one request, many points (a product of axes over a
 * base v1 spec, or an explicit list of specs), each point run as one job per
 * replica; then the sweep's table and the fits across it.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Pure logic on jansson values and the engine's structs: no HTTP, no SQL.
 * The store (server/store/sweeps.c) keeps what hc_sweep_expand produces and
 * the HTTP layer (server/http/handlers_sweeps.c) builds tables from the
 * stored results with hc_sweep_table_json / hc_sweep_table_csv.
 *
 * Request (schema/api-v1.md, "Sweeps and scenes"):
 *   {"name": "...", "base": {v1 spec},
 *    "axes": [{"paths": ["walls.left.d_prefactor", "walls.right.d_prefactor"],
 *              "values": [0.5, 5, 19]},
 *             {"paths": ["chain.n"], "values": [38, 76]}],
 *    "replicas": 1, "replica_perturbation": 1e-9, "replica_mode": "nudge"}
 * or {"name": "...", "specs": [spec, spec, ...], "replicas": 1}.
 * Several paths in one axis move together; several axes make a product
 * (the first axis varies slowest).
 */
#ifndef HC_SWEEP_H
#define HC_SWEEP_H

#include <stdbool.h>
#include <stddef.h>

#include <jansson.h>

#include "common/textbuf.h"

#include "hertzchain/error.h"
#include "hertzchain/spec.h"

/* Points x replicas may not exceed this: a sweep is a batch of jobs, and a
 * typo in an axis should not enqueue a million of them. */
#define HC_SWEEP_MAX_RUNS 10000
#define HC_SWEEP_MAX_AXES 8
#define HC_SWEEP_MAX_PATHS 8
#define HC_SWEEP_MAX_REPLICAS HC_ENSEMBLE_MAX_REPLICAS
#define HC_SWEEP_DEFAULT_PERTURBATION HC_ENSEMBLE_DEFAULT_PERTURBATION
#define HC_SWEEP_MAX_PERTURBATION HC_ENSEMBLE_MAX_PERTURBATION
#define HC_SWEEP_NAME_MAX 128

/* How replica k > 0 differs from the point (replica 0 is the point):
 * hc_replica_mode and hc_spec_replica (include/hertzchain/spec.h), the one
 * rule shared with ensemble jobs. */

typedef struct hc_sweep_axis {
    size_t n_paths;
    char *paths[HC_SWEEP_MAX_PATHS];   /* dotted spec paths, owned */
    json_t *values;                    /* array, owned reference */
} hc_sweep_axis;

typedef struct hc_sweep_request {
    char name[HC_SWEEP_NAME_MAX];
    json_t *base;                      /* NULL for an explicit list */
    size_t n_axes;
    hc_sweep_axis axes[HC_SWEEP_MAX_AXES];
    json_t *specs;                     /* explicit list, or NULL */
    int replicas;                      /* >= 1 */
    double replica_perturbation;       /* eps, >= 0 */
    hc_replica_mode replica_mode;
} hc_sweep_request;

/* Parse and check a sweep request (shape, paths, value types, limits; not
 * yet the point specs — hc_sweep_expand validates those).  On HC_OK *out
 * is a new request the caller frees with hc_sweep_request_free; on error
 * *out is NULL and err->field is the JSON pointer at fault
 * ("/axes/0/paths/1"). */
int hc_sweep_request_from_json(const json_t *root, hc_sweep_request **out,
                               hc_error *err);
void hc_sweep_request_free(hc_sweep_request *req);   /* accepts NULL */

/* Number of points (axis combinations or listed specs), without replicas. */
size_t hc_sweep_point_count(const hc_sweep_request *req);

/* Quantities derived from a point's spec, for the table and the fits. */
typedef struct hc_sweep_derived {
    int n;                           /* grains */
    double rho_mg_mm3;               /* density of the chain's material */
    double d_grain;                  /* D of a grain-grain contact, mm·µs²/mg */
    double rho_d;                    /* rho·D, µs²/mm² (the paper's table) */
    double d_w_left, d_w_right;      /* D of the wall contacts; NAN if absent */
    double rho_d_w_left, rho_d_w_right; /* rho of the grains x D_w */
    bool homogeneous;                /* one material everywhere, walls too */
} hc_sweep_derived;

/* One job of a sweep: point p, replica k. */
typedef struct hc_sweep_run {
    size_t point;
    int replica;
    json_t *spec;                    /* the full point spec, owned; NULL
                                        when read back from the store */
} hc_sweep_run;

typedef struct hc_sweep_point {
    json_t *values;                  /* array: one value per axis, owned */
    hc_sweep_derived derived;
} hc_sweep_point;

typedef struct hc_sweep_expansion {
    char name[HC_SWEEP_NAME_MAX];
    size_t n_axes;
    char *axis_labels[HC_SWEEP_MAX_AXES]; /* "walls.left.d_prefactor+…", owned */
    int replicas;                    /* runs per point: 1 (a point's
                                        replicas are one ensemble job); K
                                        in sweeps stored before */
    int ensemble_replicas;           /* the request's replicas K: each
                                        point's job is an ensemble of K */
    size_t n_points;
    hc_sweep_point *points;
    size_t n_runs;                   /* n_points * replicas, run = p*replicas+k */
    hc_sweep_run *runs;
} hc_sweep_expansion;

/* Expand a request into its runs and validate every point spec with
 * hc_spec_from_json, so that a bad point is reported (err->field
 * "/axes/a/values/i" when an axis value is at fault, else "/base/…" or
 * "/specs/i/…"; the message names the point) before anything is stored.
 * On HC_OK *out is new (hc_sweep_expansion_free); on error it is NULL. */
int hc_sweep_expand(const hc_sweep_request *req, hc_sweep_expansion **out,
                    hc_error *err);
void hc_sweep_expansion_free(hc_sweep_expansion *ex);  /* accepts NULL */

/* The expansion as stored: {"format": 2, "name", "replicas",
 * "ensemble_replicas"?, "axes": [labels], "points": [{"values",
 * "derived": [n, rho, D, rho D, D_w left, right, rho D_w left, right,
 * homogeneous]}]}, and back.  No run specs: each run's job row holds its own
 * (and the request is stored beside the expansion), so an expansion read
 * back has runs[r].spec NULL.  Sweeps stored before format 2 also have
 * "runs": [{"point","replica","spec"}] and still read (their derived
 * quantities recomputed from the specs).  New reference / new expansion. */
json_t *hc_sweep_expansion_to_json(const hc_sweep_expansion *ex);
int hc_sweep_expansion_from_json(const json_t *root, hc_sweep_expansion **out,
                                 hc_error *err);

/* The derived quantities of a parsed point spec (JSON form).  Returns
 * HC_OK or the spec's validation error. */
int hc_sweep_derive(const json_t *spec, hc_sweep_derived *out, hc_error *err);

/* Set a dotted path ("walls.left.d_prefactor") to value in the spec object
 * root (modified in place; intermediate objects are created).  Setting one
 * kind of wall (d_prefactor, material, absent) removes the others, and
 * setting dt_us removes tolerance and the other way round, so that a point
 * never carries two contradictory fields.  Returns HC_OK or HC_EINVAL. */
int hc_sweep_set_path(json_t *root, const char *path, json_t *value,
                      hc_error *err);

/* Does the path exist in the v1 spec, and may value go there?  Returns
 * HC_OK or HC_EINVAL with a message (no field: the caller knows it). */
int hc_sweep_check_path(const char *path, hc_error *err);
int hc_sweep_check_value(const char *path, const json_t *value,
                         hc_error *err);

/* ---- the table -------------------------------------------------------- */

/* The scalar results a table row carries: column name (with units) and the
 * path of the value in results.json. */
typedef struct hc_sweep_column {
    const char *name;
    const char *results_path;        /* dotted, in results.json */
    const char *stderr_path;         /* the run's own stderr of it, or NULL */
} hc_sweep_column;

const hc_sweep_column *hc_sweep_columns(size_t *count);

/* Statistics of one column over a point's replicas. */
typedef struct hc_sweep_stat {
    double mean, std;                /* std: sample std (n-1), NAN if n < 2 */
    /* The error of the mean: std/sqrt(n) over the replicas when n >= 2
     * (it includes the chaotic spread); with one replica, that run's own
     * stderr (correlation in time only, see results "uncertainties"), NAN
     * when the column has none.  stderr_from says which. */
    double stderr;
    const char *stderr_from;         /* "replicas", "run" or NULL */
    double median;                   /* NAN if n == 0 */
    size_t n;                        /* replicas with a finite value */
} hc_sweep_stat;

/* The value of column c from one results.json object (NAN when the
 * section was not computed or the value is not a finite number). */
double hc_sweep_result_value(const json_t *results, const hc_sweep_column *c);

/* Row statistics of point p from the runs' results (results[run] is a
 * results.json object, or NULL for a run without results). stats has
 * room for every column. */
void hc_sweep_point_stats(const hc_sweep_expansion *ex, size_t p,
                          json_t *const *results, hc_sweep_stat *stats);

/* One row of the table as JSON text: the members "point", "values"
 * ({label: value}), "derived" ({...}) and "results" ({column: {"mean",
 * "stderr", "stderr_from", "std", "median", "n"}}), without the braces
 * (the API's sweep object adds its own members to each point), in the
 * API's spelling (json/json_text.h).  false once b has failed. */
bool hc_sweep_point_write(hc__textbuf *b, const hc_sweep_expansion *ex,
                          size_t p, json_t *const *results);

/* The table as JSON: an array of {hc_sweep_point_write's members}.  New
 * reference, NULL when out of memory. */
json_t *hc_sweep_table_json(const hc_sweep_expansion *ex,
                            json_t *const *results);

/* The table as CSV text (RFC 4180; header row; one row per point; empty
 * cells for missing values; every result column X has X_stderr, X_std
 * and X_median beside it): hc_sweep_table_csv_header, then
 * hc_sweep_table_csv_row for each point (a streamed reply writes them a
 * few rows at a time).
 * The caller frees the string with free(); NULL when out of memory. */
bool hc_sweep_table_csv_header(hc__textbuf *b, const hc_sweep_expansion *ex);
bool hc_sweep_table_csv_row(hc__textbuf *b, const hc_sweep_expansion *ex,
                            size_t p, json_t *const *results);
char *hc_sweep_table_csv(const hc_sweep_expansion *ex,
                         json_t *const *results);

/* ---- fits across the sweep ------------------------------------------- */

/* Power laws across the points that apply (each fit is computed when at
 * least 3 points with distinct positive x and positive y exist):
 *   tau_star_us and sigma_us against rho_d (homogeneous points),
 *   tau_star_us and sigma_us against rho_d_w (points with prefactor or
 *   material walls that are not homogeneous: the D_w sweep),
 *   kappa_final against n, impulse slope against d_w, overlap_32 against
 *   rho_d_w.
 * Returns an array of {"name", "x", "y", "points", "computed",
 * "exponent", "exponent_stderr", "prefactor", "r2"} or {"computed":
 * false, "message"}.  Uses hc_power_law_fit on the per-point medians over
 * replicas (robust to one replica's failed fit; the mean for one or two).
 * New reference. */
json_t *hc_sweep_fits_json(const hc_sweep_expansion *ex,
                           json_t *const *results);

#endif
