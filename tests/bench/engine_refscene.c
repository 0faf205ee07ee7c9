/* hertzchain — the engine on the reference scene, as a process of its own
 * (the other half of the speed comparison with reference_loop.c).
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Stainless steel, N = 38, D_w = 19 walls, t_end = 100000 us, the series
 * every 1 us written to stdout as raw rows (t, K, V, E, |v|max), like the
 * reference loop.  Usage: engine_refscene DT_US [T_END_US]
 * [INTEGRATOR [PRECISION]]; prints "steps N checksum X" on stderr. */
#include <stdio.h>
#include <stdlib.h>

#include "hertzchain/sim.h"

static int on_series(void *ctx, const hc_sample *s)
{
    double *checksum = ctx;
    double row[5] = {s->t_us, s->kinetic_j, s->potential_j, s->total_j,
                     s->vmax_mm_us};
    *checksum += s->kinetic_j;
    return fwrite(row, sizeof row, 1, stdout) != 1;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: engine_refscene DT_US [T_END_US]\n");
        return 2;
    }
    hc_spec *s = malloc(sizeof *s);
    if (!s)
        return 3;
    hc_spec_init(s);
    s->n = 38;
    s->left.kind = s->right.kind = HC_WALL_PREFACTOR;
    s->left.d_prefactor = s->right.d_prefactor = 19.0;
    s->dt_us = atof(argv[1]);
    s->t_end_us = argc > 2 ? atof(argv[2]) : 100000.0;
    s->record.every_us = 1.0;
    hc_record_plan plan;
    hc_error err;
    hc_sim *sim = NULL;
    if (hc_record_plan_from_spec(s, &plan, &err) != HC_OK ||
        !(sim = hc_sim_new(s, &plan, &err))) {
        fprintf(stderr, "engine_refscene: %s\n", err.message);
        return 2;
    }
    double checksum = 0;
    hc_sink sink = {&checksum, on_series, NULL, NULL, 0};
    if (hc_sim_run(sim, &sink, &err) != HC_OK) {
        fprintf(stderr, "engine_refscene: %s\n", err.message);
        return 1;
    }
    fprintf(stderr, "steps %lld checksum %.17g\n",
            (long long)hc_sim_summary(sim)->steps, checksum);
    hc_sim_free(sim);
    free(s);
    return 0;
}
