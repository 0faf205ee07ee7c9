/* The speed/accuracy trade of the engine, measured (not a test: run with
 * `meson test -C build --benchmark --suite bench -v` or directly).
 *
 * Reference scene of issue 2: stainless steel, N = 38, D_w = 19 walls,
 * t_end = 100000 us, series every 1 us.  Prints
 *   - ns per grain-step at the default tolerance (1e-8);
 *   - for dt in {1e-4, 1e-3, 1e-2, 1e-1, 0.5} us: the max relative energy
 *     error and wall time of the whole run, and the largest deviation of
 *     K(t) (relative to E0) over the first 3000 us from a dt = 1e-5 us run
 *     (the paper's step), whose full-length cost is projected;
 *   - the cost of the precursor phase with and without the overlap floor;
 *   - what the analyses add: the reference scene with every analysis that
 *     applies (listed grain 19 for the DCT), recorder and collector in the
 *     loop, against the bare run.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/clock.h"
#include "hertzchain/analysis.h"
#include "hertzchain/sim.h"

#define T_END 100000.0
#define T_CMP 3000.0

typedef struct kt_sink {
    double *k;          /* K(t) at every 1 us up to T_CMP */
    size_t n, cap;
    double checksum;    /* what a real sink would touch */
} kt_sink;

static int on_series(void *ctx, const hc_sample *s)
{
    kt_sink *k = ctx;
    k->checksum += s->kinetic_j + s->vmax_mm_us + s->impulse_right;
    if (s->t_us <= T_CMP + 1e-9 && k->n < k->cap)
        k->k[k->n++] = s->kinetic_j;
    return 0;
}

static hc_spec *reference(double t_end, double dt)
{
    hc_spec *s = malloc(sizeof *s);
    hc_spec_init(s);
    s->n = 38;
    s->left.kind = s->right.kind = HC_WALL_PREFACTOR;
    s->left.d_prefactor = s->right.d_prefactor = 19.0;
    s->t_end_us = t_end;
    s->dt_us = dt;
    s->record.every_us = 1.0;
    return s;
}

/* This process's CPU seconds. */
static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static hc_run_summary run(hc_spec *s, kt_sink *k, double floor_rel)
{
    hc_record_plan plan;
    hc_error err;
    if (hc_record_plan_from_spec(s, &plan, &err) != HC_OK) {
        fprintf(stderr, "%s\n", err.message);
        exit(1);
    }
    hc_sim *sim = hc_sim_new(s, &plan, &err);
    if (!sim) {
        fprintf(stderr, "%s\n", err.message);
        exit(1);
    }
    if (floor_rel >= 0 && hc_sim_set_overlap_floor(sim, floor_rel) != HC_OK) {
        fprintf(stderr, "engine_bench: overlap floor %g refused\n", floor_rel);
        exit(1);
    }
    hc_sink sink = {k, on_series, NULL, NULL, 0};
    if (hc_sim_run(sim, &sink, &err)) {
        fprintf(stderr, "run failed: %s\n", err.message);
        exit(1);
    }
    hc_run_summary sum = *hc_sim_summary(sim);
    hc_sim_free(sim);
    return sum;
}

static int col_series(void *ctx, const hc_sample *s)
{
    return hc_collector_series(ctx, s);
}

static int col_vector(void *ctx, hc_stream st, int64_t step, double t,
                      const double *v, size_t n)
{
    return hc_collector_vector(ctx, st, step, t, v, n);
}

/* The reference scene with all analyses: (integration s, analysis s). */
static void analysis_cost(double tolerance)
{
    hc_spec *s = reference(T_END, 0);
    s->tolerance = tolerance;
    s->record.n_grain_velocities = 1;
    s->record.grain_velocities[0] = 19;
    hc_record_plan plan;
    if (hc_record_plan_from_spec(s, &plan, NULL) != HC_OK) {
        fprintf(stderr, "engine_bench: the reference plan is invalid\n");
        exit(1);
    }
    hc_record_plan bare = plan;
    hc_analysis_extend_plan(s, &plan);
    hc_error err;

    kt_sink k = {NULL, 0, 0, 0};
    hc_sim *sim = hc_sim_new(s, &bare, &err);
    hc_sink sink = {&k, on_series, NULL, NULL, 0};
    double t0 = hc__now_monotonic();
    if (hc_sim_run(sim, &sink, &err))
        exit(1);
    double bare_s = hc__now_monotonic() - t0;
    hc_sim_free(sim);

    sim = hc_sim_new(s, &plan, &err);
    hc_collector *c = hc_collector_new(s, hc_sim_system(sim), &plan, &err);
    hc_sink csink = {c, col_series, col_vector, NULL, 0};
    t0 = hc__now_monotonic();
    if (hc_sim_run(sim, &csink, &err))
        exit(1);
    double run_s = hc__now_monotonic() - t0;
    hc_analysis_results *res = NULL;
    t0 = hc__now_monotonic();
    if (hc_analysis_run(c, hc_sim_summary(sim), &res, &err))
        exit(1);
    double an_s = hc__now_monotonic() - t0;
    printf("  tolerance %g: bare run %.3f s; with every analysis's recording "
           "and collector %.3f s (+%.1f %%); analyses afterwards %.3f s "
           "(%.1f %% of the bare run)\n",
           tolerance, bare_s, run_s, 100.0 * (run_s - bare_s) / bare_s, an_s,
           100.0 * an_s / bare_s);
    hc_analysis_results_free(res);
    hc_collector_free(c);
    hc_sim_free(sim);
    free(s);
}

int main(void)
{
    size_t cap = (size_t)T_CMP + 2;
    kt_sink ref = {calloc(cap, sizeof(double)), 0, cap, 0};

    /* Default tolerance: the speed goal (<= 1.5 ns, aim < 1). */
    hc_spec *s = reference(T_END, 0);
    kt_sink k = {calloc(cap, sizeof(double)), 0, cap, 0};
    double c0 = cpu_now();
    hc_run_summary d = run(s, &k, -1);
    double dcpu = cpu_now() - c0;
    printf("reference scene: steel N=38, D_w=19, t_end=%g us, series every 1 us\n", T_END);
    printf("default tolerance 1e-8: dt = %.4g us, %lld steps, %.3f s, "
           "%.3f ns per grain-step (CPU %.3f s, %.3f ns per grain-step), max "
           "energy error %.2e\n\n",
           d.dt_us, (long long)d.steps, d.wall_seconds, d.ns_per_grain_step,
           dcpu, dcpu * 1e9 / (38.0 * (double)d.steps), d.max_rel_error);
    free(s);

    /* The finest run: the paper's dt over the comparison window. */
    s = reference(T_CMP, 1e-5);
    hc_run_summary r = run(s, &ref, -1);
    free(s);
    double paper_cost = r.ns_per_grain_step * 1e-9 * 38 * (T_END / 1e-5);
    printf("paper's dt = 1e-5 us: %.3f ns per grain-step; the full %g us "
           "would take %.0f s (measured over the first %g us: %.1f s)\n\n",
           r.ns_per_grain_step, T_END, paper_cost, T_CMP, r.wall_seconds);

    const double dts[] = {1e-4, 1e-3, 1e-2, 1e-1, 0.5};
    /* CPU seconds beside the wall: on a shared machine the wall time
     * counts the other processes too, the CPU time (nearly) not. */
    printf("| dt (us) | steps | max rel. energy error | wall time (s) | "
           "ns/grain-step | CPU time (s) | ns/grain-step (CPU) | "
           "max |K - K_ref|/E0, first %g us |\n", T_CMP);
    printf("|---|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < sizeof dts / sizeof dts[0]; i++) {
        s = reference(T_END, dts[i]);
        k.n = 0;
        double x0 = cpu_now();
        hc_run_summary x = run(s, &k, -1);
        double cpu = cpu_now() - x0;
        double dev = 0;
        size_t m = k.n < ref.n ? k.n : ref.n;
        for (size_t j = 0; j < m; j++)
            dev = fmax(dev, fabs(k.k[j] - ref.k[j]) / x.initial_energy_j);
        printf("| %g | %lld | %.2e | %.2f | %.3f | %.2f | %.3f | %.2e |\n",
               dts[i], (long long)x.steps, x.max_rel_error, x.wall_seconds,
               x.ns_per_grain_step, cpu, cpu * 1e9 / (38.0 * (double)x.steps),
               dev);
        free(s);
    }

    /* The precursor phase: the solitary wave's leading edge drives overlaps
     * towards the subnormal range unless the overlap floor cuts them. */
    printf("\nprecursor phase (first 300 us, dt = 1e-3 us, N = 38):\n");
    s = reference(300, 1e-3);
    k.n = 0;
    hc_run_summary on = run(s, &k, -1);
    k.n = 0;
    hc_run_summary off = run(s, &k, 0);
    printf("  overlap floor on:  %.3f ns per grain-step\n", on.ns_per_grain_step);
    printf("  overlap floor off: %.3f ns per grain-step (x%.2f)\n",
           off.ns_per_grain_step, off.ns_per_grain_step / on.ns_per_grain_step);
    free(s);
    s = reference(20, 1e-3);
    s->n = 100000;
    s->record.every_us = 1.0;
    k.n = 0;
    on = run(s, &k, -1);
    k.n = 0;
    off = run(s, &k, 0);
    printf("  N = 100000, first 20 us: floor on %.3f, off %.3f ns per grain-step (x%.2f)\n",
           on.ns_per_grain_step, off.ns_per_grain_step,
           off.ns_per_grain_step / on.ns_per_grain_step);
    free(s);
    printf("\nwhat the analyses add (reference scene, all analyses that apply):\n");
    analysis_cost(1e-8);
    analysis_cost(1e-6);
    printf("(checksum %g)\n", k.checksum + ref.checksum);
    free(k.k);
    free(ref.k);
    return 0;
}
