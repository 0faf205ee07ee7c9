/* hertzchain — what sim.c shares with the rest of the engine (not
 * installed).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_ENGINE_INTERNAL_H
#define HC_ENGINE_INTERNAL_H

#include <stdint.h>

#include "hertzchain/sim.h"

/* One sampling clock: fires at every step >= first that is a multiple of
 * stride (stride 0: never). */
typedef struct hc__clock {
    int64_t stride;
    int64_t first;
} hc__clock;

/* The timing of a run: its step, step count and every clock, exactly as
 * hc_sim_new sets them up, so that a prediction made without running
 * (record_cost.c) counts the very rows the run will emit. */
typedef struct hc__timing {
    double dt;
    int64_t steps;
    double t_contact_min_us;
    int stiffest;
    hc_settings settings;       /* integrator, precision, and why */
    hc__clock series, series_an, ke_density, grains, grains_an, late,
        energies, check;
} hc__timing;

/* Fill t for spec (checked) with plan on sys.  Never fails. */
void hc__sim_timing(const hc_system *sys, const hc_spec *spec,
                    const hc_record_plan *plan, hc__timing *t);

/* Samples of clock c over steps 0..steps. */
int64_t hc__clock_count(const hc__clock *c, int64_t steps);

#endif
