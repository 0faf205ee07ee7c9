/* Benchmark: the paper's scenes at their own dt/tolerance against the same
 * runs at a ten times finer dt.  Prints, for each point, the wall time and
 * the observables the figures use (tau*, sigma, kappa_final, dwell, DCT
 * peak, kT, impulse slope), then per scene the total wall time and the
 * largest relative difference of each observable.
 *
 *   sweep_bench [SCENE.json ...]      (default: wall-softness,
 *                                      homogeneous-materials, toy-n39, toy-n40)
 *   HC_SWEEP_BENCH_FINE=10            dt divisor of the comparison runs
 *   HC_SWEEP_BENCH_REPLICAS=K         replicas at the scene's dt (default:
 *                                     the scene's; nudged kicks) whose spread
 *                                     says how much of a difference is the
 *                                     chaos of the trajectory, not the dt
 *   HC_SWEEP_BENCH_EPS=1e-6           replica_perturbation (default: the
 *                                     scene's)
 *
 * Runs go through the same library path as `hertzchaind run` (record plan
 * widened by the analyses, collector, hc_analysis_run, results.json) but
 * write no files.  One run at a time: the machine is shared.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <jansson.h>

#include "common/clock.h"
#include "hc_config.h"
#include "hertzchain/analysis.h"
#include "hertzchain/sim.h"
#include "json/spec_json.h"
#include "sweep/sweep.h"
#include "sweep/sweep_internal.h"

typedef struct feed {
    hc_collector *collector;
} feed;

/* The sink's series callback: into the collector. */
static int feed_series(void *ctx, const hc_sample *s)
{
    return hc_collector_series(((feed *)ctx)->collector, s);
}

/* The sink's vector callback: into the collector. */
static int feed_vector(void *ctx, hc_stream stream, int64_t step, double t_us,
                       const double *values, size_t count)
{
    return hc_collector_vector(((feed *)ctx)->collector, stream, step, t_us,
                               values, count);
}

/* Runs one JSON spec to its results.json object (new reference), or NULL
 * with a message on stderr.  *wall_s gets run + analysis wall time. */
static json_t *run_spec(const json_t *spec_json, double *wall_s)
{
    json_t *results = NULL;
    hc_error err;
    hc_spec *spec = malloc(sizeof *spec);
    hc_sim *sim = NULL;
    hc_collector *col = NULL;
    hc_analysis_results *an = NULL;
    double t0 = hc__now_monotonic();
    if (!spec || hc_spec_from_json(spec_json, spec, &err) != HC_OK) {
        fprintf(stderr, "sweep_bench: bad spec: %s\n", spec ? err.message : "oom");
        goto out;
    }
    hc_record_plan plan;
    if (hc_record_plan_from_spec(spec, &plan, &err) != HC_OK) {
        fprintf(stderr, "sweep_bench: %s\n", err.message);
        goto out;
    }
    hc_analysis_extend_plan(spec, &plan);
    if (!(sim = hc_sim_new(spec, &plan, &err)) ||
        !(col = hc_collector_new(spec, hc_sim_system(sim), hc_sim_plan(sim),
                                 &err))) {
        fprintf(stderr, "sweep_bench: %s\n", err.message);
        goto out;
    }
    feed f = {col};
    hc_sink sink = {.ctx = &f, .series = feed_series, .vector = feed_vector};
    if (hc_sim_run(sim, &sink, &err) != HC_OK ||
        hc_analysis_run(col, hc_sim_summary(sim), &an, &err) != HC_OK) {
        fprintf(stderr, "sweep_bench: run failed: %s\n", err.message);
        goto out;
    }
    results = hc_results_to_json(spec, hc_sim_system(sim), hc_sim_summary(sim), an);
out:
    *wall_s = hc__now_monotonic() - t0;
    hc_analysis_results_free(an);
    hc_collector_free(col);
    hc_sim_free(sim);
    free(spec);
    return results;
}

/* The observables compared, by table column name. */
static const char *const k_obs[] = {"tau_star_us", "sigma_us", "kappa_final",
                                    "dwell_us", "dct_peak_hz", "kt_j",
                                    "impulse_slope_right_kn"};
#define N_OBS (sizeof k_obs / sizeof k_obs[0])

/* An observable of a results.json by table column name (NAN when missing). */
static double obs_value(const json_t *results, const char *name)
{
    size_t n;
    const hc_sweep_column *cols = hc_sweep_columns(&n);
    for (size_t i = 0; i < n; i++)
        if (strcmp(cols[i].name, name) == 0)
            return results ? hc_sweep_result_value(results, &cols[i]) : NAN;
    return NAN;
}

/* A scene's body as a sweep expansion: a "spec" scene is one point. */
static hc_sweep_expansion *scene_expansion(const json_t *scene, int replicas,
                                           double eps)
{
    const char *kind = json_string_value(json_object_get(scene, "kind"));
    json_t *body = json_object_get(scene, "body");
    json_t *req_json = kind && strcmp(kind, "spec") == 0
                           ? json_pack("{s:s, s:O}", "name",
                                       json_string_value(json_object_get(scene, "name")),
                                       "base", body)
                           : json_deep_copy(body);
    /* A single-spec scene has no replicas of its own: 3, nudged by 1e-6
     * (as the sweep scenes are), unless the environment says otherwise. */
    bool single = kind && strcmp(kind, "spec") == 0;
    if (single && replicas == 0)
        replicas = 3;
    if (single && eps == 0)
        eps = 1e-6;
    if (replicas > 0)
        json_object_set_new(req_json, "replicas", json_integer(replicas));
    if (eps > 0)
        json_object_set_new(req_json, "replica_perturbation", json_real(eps));
    hc_sweep_request *req = NULL;
    hc_sweep_expansion *ex = NULL;
    hc_error err;
    if (hc_sweep_request_from_json(req_json, &req, &err) != HC_OK ||
        hc_sweep_expand(req, &ex, &err) != HC_OK)
        fprintf(stderr, "sweep_bench: scene: %s\n", err.message);
    hc_sweep_request_free(req);
    json_decref(req_json);
    return ex;
}

/* x as %.4g, or a dash when there is no number. */
static const char *fmt(char buf[32], double x, const char *f)
{
    if (isnan(x))
        return "–";
    snprintf(buf, 32, f, x);
    return buf;
}

/* Runs a scene at its settings and at dt/fine; prints the comparison. */
static int bench_scene(const char *path, double fine, int replicas, double eps)
{
    json_error_t jerr;
    json_t *scene = json_load_file(path, 0, &jerr);
    if (!scene) {
        fprintf(stderr, "sweep_bench: %s: %s\n", path, jerr.text);
        return 1;
    }
    hc_sweep_expansion *ex = scene_expansion(scene, replicas, eps);
    if (!ex) {
        json_decref(scene);
        return 1;
    }
    printf("\n### %s (%s)\n\n", json_string_value(json_object_get(scene, "name")),
           json_string_value(json_object_get(scene, "figure")));
    printf("| point | dt (µs) | wall (s) | wall at dt/%g (s) |", fine);
    for (size_t o = 0; o < N_OBS; o++)
        printf(" %s: dt · dt/%g · spread of %d replicas |", k_obs[o], fine,
               ex->replicas);
    printf("\n|---|---|---|---|");
    for (size_t o = 0; o < N_OBS; o++)
        printf("---|");
    printf("\n");

    /* worst_rel: largest |coarse - fine| / |fine|; worst_z: largest
     * |coarse - fine| / replica spread (below ~2: the dt change is no
     * larger than the trajectory's own chaos). */
    double wall_coarse = 0, wall_fine = 0, worst_rel[N_OBS], worst_z[N_OBS];
    for (size_t o = 0; o < N_OBS; o++)
        worst_rel[o] = worst_z[o] = 0.0;
    int failed = 0;
    size_t ncol;
    hc_sweep_columns(&ncol);
    json_t **res = calloc(ex->n_runs, sizeof *res);
    hc_sweep_stat *stats = calloc(ncol, sizeof *stats);
    for (size_t p = 0; p < ex->n_points; p++) {
        double w1 = 0, w2 = NAN, w;
        for (int k = 0; k < ex->replicas; k++) {
            size_t r = p * (size_t)ex->replicas + (size_t)k;
            res[r] = run_spec(ex->runs[r].spec, &w);
            failed += !res[r];
            if (k == 0)
                w1 = w;
            wall_coarse += w;
        }
        json_t *coarse = res[p * (size_t)ex->replicas];
        double dt = coarse ? json_number_value(json_object_get(coarse, "dt_us")) : NAN;
        json_t *fine_spec = json_deep_copy(ex->runs[p * (size_t)ex->replicas].spec);
        json_t *fine_res = NULL;
        hc_error err;
        if (coarse && fine_spec &&
            hc_sweep_set_path(fine_spec, "dt_us", json_real(dt / fine), &err) == HC_OK)
            fine_res = run_spec(fine_spec, &w2);
        failed += !fine_res;
        if (!isnan(w2))
            wall_fine += w2;
        hc_sweep_point_stats(ex, p, res, stats);

        const json_t *vals = ex->points[p].values;
        char *label = json_array_size(vals)
                          ? hc__sweep_value_text(json_array_get(vals, 0))
                          : strdup("(the spec)");
        printf("| %s | %.4g | %.2f | %.2f |", label ? label : "?", dt, w1, w2);
        free(label);
        for (size_t o = 0; o < N_OBS; o++) {
            double a = obs_value(coarse, k_obs[o]), b = obs_value(fine_res, k_obs[o]);
            double spread = NAN;
            for (size_t c = 0; c < ncol; c++)
                if (strcmp(hc_sweep_columns(&ncol)[c].name, k_obs[o]) == 0)
                    spread = stats[c].std;
            double rel = fabs(a - b) / fabs(b), z = fabs(a - b) / spread;
            char ba[32], bb[32], bs[32];
            printf(" %s · %s · %s |", fmt(ba, a, "%.4g"), fmt(bb, b, "%.4g"),
                   fmt(bs, spread, "%.2g"));
            if (isfinite(rel) && rel > worst_rel[o])
                worst_rel[o] = rel;
            if (isfinite(z) && z > worst_z[o])
                worst_z[o] = z;
        }
        printf("\n");
        fflush(stdout);
        json_decref(fine_res);
        json_decref(fine_spec);
    }
    for (size_t r = 0; r < ex->n_runs; r++)
        json_decref(res[r]);
    free(res);
    free(stats);
    printf("\n%s: %zu points; wall time %.1f s for %zu runs at the scene's "
           "settings, %.1f s for %zu runs at dt/%g%s\n",
           json_string_value(json_object_get(scene, "name")), ex->n_points,
           wall_coarse, ex->n_runs, wall_fine, ex->n_points, fine,
           failed ? " (some runs FAILED, see stderr)" : "");
    printf("\n| observable | largest \\|dt − dt/%g\\| / \\|dt/%g\\| | largest "
           "\\|dt − dt/%g\\| / replica spread |\n|---|---|---|\n", fine, fine, fine);
    for (size_t o = 0; o < N_OBS; o++)
        printf("| %s | %.2g | %.2g |\n", k_obs[o], worst_rel[o], worst_z[o]);
    hc_sweep_expansion_free(ex);
    json_decref(scene);
    return failed ? 1 : 0;
}

/* Benchmarks the scenes given, or the default ones. */
int main(int argc, char **argv)
{
    static const char *const defaults[] = {"wall-softness", "homogeneous-materials",
                                           "toy-n39", "toy-n40"};
    const char *f = getenv("HC_SWEEP_BENCH_FINE");
    const char *rp = getenv("HC_SWEEP_BENCH_REPLICAS");
    int replicas = rp ? atoi(rp) : 0;   /* 0: the scene's own */
    const char *ep = getenv("HC_SWEEP_BENCH_EPS");
    double eps = ep ? atof(ep) : 0.0;   /* 0: the scene's own */
    if (replicas < 0 || replicas > HC_SWEEP_MAX_REPLICAS) {
        fprintf(stderr, "sweep_bench: HC_SWEEP_BENCH_REPLICAS must be 0..%d\n",
                HC_SWEEP_MAX_REPLICAS);
        return 2;
    }
    double fine = f ? atof(f) : 10.0;
    if (!(fine >= 1.0)) {
        fprintf(stderr, "sweep_bench: HC_SWEEP_BENCH_FINE must be >= 1\n");
        return 2;
    }
    int rc = 0;
    if (argc > 1) {
        for (int i = 1; i < argc; i++)
            rc |= bench_scene(argv[i], fine, replicas, eps);
    } else {
        for (size_t i = 0; i < sizeof defaults / sizeof defaults[0]; i++) {
            char path[512];
            snprintf(path, sizeof path, "%s/scenes/%s.json", HC_SOURCE_SCHEMA_DIR,
                     defaults[i]);
            rc |= bench_scene(path, fine, replicas, eps);
        }
    }
    return rc;
}
