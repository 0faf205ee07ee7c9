/* hertzchain — the speed/accuracy trade of every integrator and precision
 * (issue 15, items 2–3): not a test; run with
 * `meson test -C build --benchmark --suite bench -v` (benchmark "pareto",
 * which plots the table with tests/bench/pareto_plot.py) or directly:
 * pareto_bench OUT_DIR [quick].
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Scenes: the reference chain (stainless steel, N = 38, D_w = 19, the
 * paper's v0) and the extremes, each one change from it: diamond
 * and silicone-rubber grains, D_w = 0.0041 and 75, v0 = 1e-9 and 1e-1
 * mm/us, N = 1e5.  Each runs over its pre-chaos window, 54.4 natural
 * contact times t_c,min (the reference's 3000 us; N = 1e5: 5 t_c, so that
 * it fits the 2-core machine), at dt = t_c/20 * 2^-j for both integrators
 * and both precisions; K(t) is sampled every t_c/20 (a whole number of
 * steps at every dt, at bit-identical times).  Per run: cost in ns of wall
 * time per simulated us (integration only; a run under 50 ms is repeated
 * and its fastest time kept), (a) the maximum relative
 * energy error and (b) max |K - K_conv| / E0 over the window, K_conv from
 * Blanes–Moan in compensated precision at the finest dt of the scene.
 * Then the tolerance rule ("auto", "auto") at 1e-4 … 1e-12 (N = 1e5: to
 * 1e-8): what it chose,
 * what that cost and achieved.  Writes OUT_DIR/pareto.csv (every run),
 * OUT_DIR/pareto.md (the README's tables) and prints both. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hertzchain/sim.h"

typedef struct scene {
    const char *name;
    const char *material;
    double d_w;
    double v0;
    int n;
    double window_tc;   /* window in units of t_c,min */
    int j_verlet, j_bm4; /* finest levels: dt = t_c/20 * 2^-j */
} scene;

static const scene scenes[] = {
    {"reference (steel N=38, D_w=19)", "stainless_steel", 19, HC_PAPER_V0_MM_US, 38, 54.4, 13, 10},
    {"diamond", "diamond", 19, HC_PAPER_V0_MM_US, 38, 54.4, 13, 10},
    {"silicone rubber", "silicone_rubber", 19, HC_PAPER_V0_MM_US, 38, 54.4, 13, 10},
    {"D_w = 0.0041", "stainless_steel", 0.0041, HC_PAPER_V0_MM_US, 38, 54.4, 13, 10},
    {"D_w = 75", "stainless_steel", 75, HC_PAPER_V0_MM_US, 38, 54.4, 13, 10},
    {"v0 = 1e-9 mm/us", "stainless_steel", 19, 1e-9, 38, 54.4, 13, 10},
    {"v0 = 1e-1 mm/us", "stainless_steel", 19, 1e-1, 38, 54.4, 13, 10},
    {"N = 1e5", "stainless_steel", 19, HC_PAPER_V0_MM_US, 100000, 5.0, 7, 4},
};
#define N_SCENES (sizeof scenes / sizeof scenes[0])

typedef struct k_sink {
    double *k;
    size_t n, cap;
} k_sink;

static int on_series(void *ctx, const hc_sample *s)
{
    k_sink *k = ctx;
    if (k->n < k->cap)
        k->k[k->n++] = s->kinetic_j;
    return 0;
}

static hc_spec *spec_of(const scene *sc, double t_end)
{
    hc_spec *s = malloc(sizeof *s);
    if (!s)
        exit(3);
    hc_spec_init(s);
    s->n = sc->n;
    s->material = *hc_material_find(sc->material);
    s->left.kind = s->right.kind = HC_WALL_PREFACTOR;
    s->left.d_prefactor = s->right.d_prefactor = sc->d_w;
    s->kicks[0].velocity_mm_us = sc->v0;
    s->t_end_us = t_end;
    return s;
}

static double t_contact(const scene *sc)
{
    hc_spec *s = spec_of(sc, 1.0);
    hc_system *sys = hc_system_new(s, NULL);
    double tc;
    hc_dt_for_tolerance(sys, s, 1e-6, &tc, NULL);
    hc_system_free(sys);
    free(s);
    return tc;
}

typedef struct outcome {
    int rc;
    hc_run_summary sum;
} outcome;

/* Run s (dt or tolerance mode already set), K(t) every every_us into k. */
static outcome run(hc_spec *s, double every_us, k_sink *k)
{
    outcome o;
    memset(&o, 0, sizeof o);
    s->record.every_us = every_us;
    hc_record_plan plan;
    hc_error err;
    if (hc_record_plan_from_spec(s, &plan, &err) != HC_OK) {
        fprintf(stderr, "pareto_bench: %s\n", err.message);
        exit(1);
    }
    hc_sim *sim = hc_sim_new(s, &plan, &err);
    if (!sim) {
        fprintf(stderr, "pareto_bench: %s\n", err.message);
        exit(1);
    }
    k->n = 0;
    hc_sink sink = {k, on_series, NULL, NULL, 0};
    o.rc = hc_sim_run(sim, &sink, &err);
    o.sum = *hc_sim_summary(sim);
    hc_sim_free(sim);
    /* A run shorter than 50 ms is timed again (up to 50 times) and the
     * fastest kept: one short run is mostly timer and cache noise. */
    double best = o.sum.wall_seconds;
    for (int r = 1; o.rc == HC_OK && r < 50 && best * (double)r < 0.05; r++) {
        sim = hc_sim_new(s, &plan, &err);
        k->n = 0;
        if (!sim || hc_sim_run(sim, &sink, &err) != HC_OK)
            exit(1);
        best = fmin(best, hc_sim_summary(sim)->wall_seconds);
        hc_sim_free(sim);
    }
    o.sum.wall_seconds = best;
    return o;
}

static double k_deviation(const k_sink *a, const k_sink *ref, double e0)
{
    if (a->n != ref->n)
        return NAN;
    double d = 0;
    for (size_t i = 0; i < a->n; i++)
        d = fmax(d, fabs(a->k[i] - ref->k[i]) / e0);
    return d;
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : ".";
    bool quick = argc > 2 && strcmp(argv[2], "quick") == 0;
    char path[4096];
    snprintf(path, sizeof path, "%s/pareto.csv", dir);
    FILE *csv = fopen(path, "w");
    snprintf(path, sizeof path, "%s/pareto.md", dir);
    FILE *md = fopen(path, "w");
    if (!csv || !md) {
        fprintf(stderr, "pareto_bench: cannot write into %s\n", dir);
        return 3;
    }
    fprintf(csv, "scene,kind,integrator,precision,tolerance,dt_us,steps,"
                 "window_us,ns_per_us,max_rel_energy_error,k_deviation,status\n");

    /* Costs at fixed accuracy: the cheapest run of each (integrator,
     * precision) whose error is within each target. */
    const double targets[] = {1e-4, 1e-6, 1e-8, 1e-10, 1e-12};
    enum { NT = 5 };
    static double best_e[N_SCENES][2][2][NT], best_k[N_SCENES][2][2][NT];
    static double floor_e[N_SCENES][2][2], floor_k[N_SCENES][2][2];
    static double rate[N_SCENES][2][2]; /* ns per step at the finest dt */

    fprintf(md, "Rule's choices (integrator, precision and dt chosen for "
                "a tolerance, \"auto\"), over each scene's pre-chaos "
                "window:\n\n| scene | tolerance | chosen | dt (us) | "
                "ns per simulated us | max rel. energy error | "
                "max \\|K - K_conv\\|/E0 |\n|---|---|---|---|---|---|---|\n");
    char rule_rows[N_SCENES * 8][256];
    size_t n_rule = 0;

    for (size_t si = 0; si < N_SCENES; si++) {
        const scene *sc = &scenes[si];
        double tc = t_contact(sc);
        double every = tc / 20.0;
        double window = sc->window_tc * tc;
        int jv = quick ? 3 : sc->j_verlet, jb = quick ? 2 : sc->j_bm4;
        window = every * ceil(window / every);
        size_t cap = (size_t)(window / every) + 4;
        k_sink ref = {calloc(cap, sizeof(double)), 0, cap};
        k_sink k = {calloc(cap, sizeof(double)), 0, cap};
        printf("\n%s: t_c,min = %.4g us, window %.5g us, K every %.4g us\n",
               sc->name, tc, window, every);

        /* the converged run */
        hc_spec *s = spec_of(sc, window);
        s->integrator = HC_INTEGRATOR_BLANES_MOAN4;
        s->precision = HC_PRECISION_COMPENSATED;
        s->tolerance = 0;
        s->dt_us = every * ldexp(1.0, -(jb + 2));
        outcome conv = run(s, every, &ref);
        if (conv.rc) {
            fprintf(stderr, "pareto_bench: the converged run failed\n");
            return 1;
        }
        double e0 = conv.sum.initial_energy_j;
        printf("  converged: blanes_moan4 compensated dt = %.4g us, energy "
               "error %.2e\n", s->dt_us, conv.sum.max_rel_error);
        free(s);

        for (int ig = 0; ig < 2; ig++)
            for (int pr = 0; pr < 2; pr++) {
                for (int t = 0; t < NT; t++)
                    best_e[si][ig][pr][t] = best_k[si][ig][pr][t] = INFINITY;
                floor_e[si][ig][pr] = floor_k[si][ig][pr] = INFINITY;
                int jmax = ig ? jb : jv;
                for (int j = 0; j <= jmax; j++) {
                    s = spec_of(sc, window);
                    s->integrator = ig;
                    s->precision = pr;
                    s->tolerance = 0;
                    s->dt_us = every * ldexp(1.0, -j);
                    outcome o = run(s, every, &k);
                    double ns = o.sum.wall_seconds * 1e9 / window;
                    double ee = o.rc ? NAN : o.sum.max_rel_error;
                    double kd = o.rc ? NAN : k_deviation(&k, &ref, e0);
                    fprintf(csv, "\"%s\",sweep,%s,%s,,%.17g,%lld,%.17g,%.6g,"
                                 "%.6g,%.6g,%s\n",
                            sc->name, hc_integrator_name(ig),
                            hc_precision_name(pr), s->dt_us,
                            (long long)o.sum.steps, window, ns, ee, kd,
                            o.rc ? "unstable" : "ok");
                    printf("  %-12s %-11s dt = t_c/20/2^%-2d %9.4g us: "
                           "%10.4g ns/us, energy %.2e, K %.2e%s\n",
                           hc_integrator_name(ig), hc_precision_name(pr), j,
                           s->dt_us, ns, ee, kd, o.rc ? " (unstable)" : "");
                    fflush(stdout);
                    if (!o.rc) {
                        for (int t = 0; t < NT; t++) {
                            if (ee <= targets[t])
                                best_e[si][ig][pr][t] =
                                    fmin(best_e[si][ig][pr][t], ns);
                            if (kd <= targets[t])
                                best_k[si][ig][pr][t] =
                                    fmin(best_k[si][ig][pr][t], ns);
                        }
                        floor_e[si][ig][pr] = fmin(floor_e[si][ig][pr], ee);
                        floor_k[si][ig][pr] = fmin(floor_k[si][ig][pr], kd);
                        rate[si][ig][pr] = ns * s->dt_us; /* ns/step */
                    }
                    free(s);
                }
            }

        /* the tolerance rule */
        const double tols[] = {1e-4, 1e-6, 1e-8, 1e-10, 1e-12};
        /* N = 1e5: to 1e-8 (1e-12 would take 4e5 steps of 1e5 grains) */
        int ntol = quick ? 2 : sc->n > 1000 ? 3 : 5;
        for (int t = 0; t < ntol; t++) {
            s = spec_of(sc, window);
            s->integrator = HC_CHOICE_AUTO;
            s->precision = HC_CHOICE_AUTO;
            s->dt_us = 0;
            s->tolerance = tols[t];
            /* K every t_c/20 needs dt to divide it: the rule fits dt to
             * the series rate when it is finer than 1 us, so ask for
             * that rate; the comparison then uses the samples that fall
             * on the converged run's times. */
            hc_system *sys = hc_system_new(s, NULL);
            hc_settings set;
            hc_choose_settings(sys, s, &set);
            hc_system_free(sys);
            /* a dt that divides every: the rule's, shortened */
            double dt = every / ceil(every / set.dt_us);
            s->integrator = set.integrator;
            s->precision = set.precision;
            s->tolerance = 0;
            s->dt_us = dt;
            outcome o = run(s, every, &k);
            double ns = o.sum.wall_seconds * 1e9 / window;
            double ee = o.rc ? NAN : o.sum.max_rel_error;
            double kd = o.rc ? NAN : k_deviation(&k, &ref, e0);
            fprintf(csv, "\"%s\",rule,%s,%s,%g,%.17g,%lld,%.17g,%.6g,%.6g,"
                         "%.6g,%s\n",
                    sc->name, hc_integrator_name(set.integrator),
                    hc_precision_name(set.precision), tols[t], dt,
                    (long long)o.sum.steps, window, ns, ee, kd,
                    o.rc ? "failed" : (ee <= tols[t] ? "met" : "MISSED"));
            snprintf(rule_rows[n_rule++], sizeof rule_rows[0],
                     "| %s | %g | %s, %s | %.4g | %.4g | %.2e%s | %.2e |",
                     sc->name, tols[t], hc_integrator_name(set.integrator),
                     hc_precision_name(set.precision), dt, ns, ee,
                     ee <= tols[t] ? "" : " (missed)", kd);
            printf("  rule, tolerance %g: %s %s dt = %.4g us: %.4g ns/us, "
                   "energy %.2e (%s), K %.2e\n",
                   tols[t], hc_integrator_name(set.integrator),
                   hc_precision_name(set.precision), dt, ns, ee,
                   ee <= tols[t] ? "met" : "MISSED", kd);
            free(s);
        }
        free(ref.k);
        free(k.k);
    }
    for (size_t i = 0; i < n_rule; i++)
        fprintf(md, "%s\n", rule_rows[i]);

    fprintf(md, "\nCheapest cost (ns per simulated us) at which each "
                "integrator and precision reaches a maximum relative energy "
                "error (E) or K(t) deviation (K) of at most 1e-4 … 1e-12 "
                "(— : not reached at any dt tried: the round-off floor, or "
                "finer steps than were run), and the lowest of each it "
                "reached:\n\n| scene | integrator, precision | E 1e-4 | "
                "E 1e-6 | E 1e-8 | E 1e-10 | E 1e-12 | lowest E | K 1e-4 | "
                "K 1e-6 | K 1e-8 | K 1e-10 | lowest K | ns per step |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (size_t si = 0; si < N_SCENES; si++)
        for (int ig = 0; ig < 2; ig++)
            for (int pr = 0; pr < 2; pr++) {
                fprintf(md, "| %s | %s, %s |", scenes[si].name,
                        hc_integrator_name(ig), hc_precision_name(pr));
                for (int t = 0; t < NT; t++)
                    isfinite(best_e[si][ig][pr][t])
                        ? fprintf(md, " %.3g |", best_e[si][ig][pr][t])
                        : fprintf(md, " — |");
                fprintf(md, " %.1e |", floor_e[si][ig][pr]);
                for (int t = 0; t < 4; t++)
                    isfinite(best_k[si][ig][pr][t])
                        ? fprintf(md, " %.3g |", best_k[si][ig][pr][t])
                        : fprintf(md, " — |");
                fprintf(md, " %.1e | %.3g |\n", floor_k[si][ig][pr],
                        rate[si][ig][pr]);
            }
    fclose(csv);
    fclose(md);
    snprintf(path, sizeof path, "%s/pareto.md", dir);
    FILE *in = fopen(path, "r");
    int c;
    printf("\n");
    while (in && (c = fgetc(in)) != EOF)
        putchar(c);
    if (in)
        fclose(in);
    return 0;
}
