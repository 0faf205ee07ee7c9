/* hertzchain — how long the far wall holds the initial solitary wave on its
 * first arrival (the paper's "≈ 1600 µs for D_w = 19" delay, Fig. 1).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Definition, on the force F(t) the far wall exerts (the wall the larger
 * share of the kick energy travels towards):
 *   - contact: the first sample with F > 0;
 *   - from there the running peak M is followed until the first sample
 *     after it with F < f M: the release (f = rebound_fraction, default
 *     0.1);
 *   - the arrival is the last time before the peak at which F rose
 *     through f M;
 *   - dwell = release - arrival, crossings interpolated linearly.
 * A softer wall stores the wave's energy in a longer, lower force pulse, so
 * the dwell grows with D_w (tested).  The resolution is the series
 * interval (sample_us).
 */
#include "analysis/analysis_internal.h"

#include <math.h>
#include <string.h>

/* Time at which the segment (t0,F0)-(t1,F1) crosses level. */
static double crossing(double t0, double f0, double t1, double f1, double level)
{
    if (f1 == f0)
        return t1;
    return t0 + (level - f0) * (t1 - t0) / (f1 - f0);
}

/* See the header. */
int hc_wall_rebound(const double *t_us, const double *force, size_t n,
                    double fraction, hc_wall_rebound_result *out)
{
    int wall = out->wall;
    memset(out, 0, sizeof *out);
    out->wall = wall;
    out->fraction = fraction;
    out->contact_us = out->arrival_us = out->peak_us = out->peak_force = NAN;
    out->release_us = out->dwell_us = out->sample_us = NAN;
    if (!t_us || !force)
        return hc__status_set(&out->status, HC_EINVAL,
                              "wall_rebound: arrays must not be NULL");
    if (!(fraction > 0.0 && fraction < 1.0))
        return hc__status_set(&out->status, HC_EINVAL,
                              "wall_rebound: rebound_fraction must be in (0, 1)");
    size_t i0 = 0;
    while (i0 < n && !(force[i0] > 0.0))
        i0++;
    if (i0 == n)
        return hc__status_set(&out->status, HC_ENODATA,
                              "wall_rebound: the wave never reached the wall");
    size_t ipk = i0, rel = 0;
    for (size_t i = i0; i < n; i++) {
        if (force[i] > force[ipk])
            ipk = i;
        else if (force[i] < fraction * force[ipk]) {
            rel = i;
            break;
        }
    }
    if (rel == 0)
        return hc__status_set(&out->status, HC_ENODATA,
                              "wall_rebound: the first force pulse does not "
                              "end within the recorded data");
    double level = fraction * force[ipk];
    size_t up = ipk;
    while (up > 0 && force[up - 1] >= level)
        up--;
    out->contact_us = t_us[i0];
    out->peak_us = t_us[ipk];
    out->peak_force = force[ipk];
    out->arrival_us = up > 0 ? crossing(t_us[up - 1], force[up - 1], t_us[up],
                                        force[up], level)
                             : t_us[0];
    out->release_us = crossing(t_us[rel - 1], force[rel - 1], t_us[rel],
                               force[rel], level);
    out->dwell_us = out->release_us - out->arrival_us;
    out->sample_us = rel > 0 ? t_us[rel] - t_us[rel - 1] : NAN;
    hc__status_ok(&out->status);
    return HC_OK;
}
