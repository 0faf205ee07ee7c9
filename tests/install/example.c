/* hertzchain — the smallest program against the installed libhertzchain:
 * built by tests/install against the installed headers, library and
 * pkg-config file (cc example.c $(pkg-config --cflags --libs hertzchain)).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Two equal steel grains, no walls, the first kicked at v0 = 0.01 mm/µs
 * (10 m/s): a Hertzian contact between equal masses is elastic, so after
 * the collision the grains have exchanged their velocities (v1 = 0,
 * v2 = v0) and momentum is kept exactly.  Prints the figures and exits 0
 * when they hold to the integrator's tolerance; also prints the virial
 * kinetic share of the analyses library, 5/9 for Hertz.
 */
#include <math.h>
#include <stdio.h>

#include <hertzchain/analysis.h>
#include <hertzchain/material.h>
#include <hertzchain/sim.h>
#include <hertzchain/spec.h>

int main(void)
{
    hc_spec spec;
    hc_spec_init(&spec);
    spec.n = 2;
    spec.material = *hc_material_find("stainless_steel");
    spec.left.kind = spec.right.kind = HC_WALL_ABSENT;
    spec.n_kicks = 1;
    spec.kicks[0].grain = 1;
    spec.kicks[0].velocity_mm_us = 0.01;
    spec.t_end_us = 500.0;
    spec.tolerance = 1e-10;
    spec.analyses_given = true;
    spec.analyses = 0;

    hc_error err;
    hc_error_clear(&err);
    hc_record_plan plan;
    if (hc_record_plan_from_spec(&spec, &plan, &err) != HC_OK) {
        fprintf(stderr, "plan: %s\n", err.message);
        return 1;
    }
    hc_sim *sim = hc_sim_new(&spec, &plan, &err);
    if (!sim || hc_sim_run(sim, NULL, &err) != HC_OK) {
        fprintf(stderr, "run: %s\n", err.message);
        hc_sim_free(sim);
        return 1;
    }
    double u[2], v[2];
    hc_sim_state(sim, u, v);
    const hc_run_summary *s = hc_sim_summary(sim);
    double v0 = spec.kicks[0].velocity_mm_us;
    printf("engine %s: %lld steps of %.3g us\n", HC_ENGINE_VERSION,
           (long long)s->steps, s->dt_us);
    printf("v1 = %.3e mm/us, v2 = %.9f mm/us (v0 = %g)\n", v[0], v[1], v0);
    printf("momentum error %.2e, energy error %.2e\n",
           fabs(v[0] + v[1] - v0) / v0, s->max_rel_error);
    printf("virial kinetic share %.6f (5/9 = %.6f)\n",
           hc_virial_ke_fraction(2.5), 5.0 / 9.0);
    int ok = fabs(v[0]) < 1e-6 * v0 && fabs(v[1] - v0) < 1e-6 * v0 &&
             fabs(v[0] + v[1] - v0) < 1e-12 * v0 &&
             fabs(hc_virial_ke_fraction(2.5) - 5.0 / 9.0) < 1e-15;
    hc_sim_free(sim);
    puts(ok ? "velocities exchanged: ok" : "velocities NOT exchanged");
    return ok ? 0 : 1;
}
