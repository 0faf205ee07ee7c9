/* hertzchain — the plain C reference loop the engine's speed is measured
 * against (issue 15, item 5; benchmark engine_vs_reference_loop).
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The reference scene (stainless steel, N = 38, R = 6 mm, D_w = 19 walls,
 * grain 1 kicked at v0 = 9.899e-5 mm/us, t_end = 100000 us) integrated by
 * velocity Verlet with the two half kicks fused, written the plain way:
 * absolute positions, one loop for kick and drift, one for the forces
 * F = k delta sqrt(delta) with a clamp, and a series row (t, K, V, E,
 * |v|max) every 1 us written to stdout.  It is the engine's own algorithm
 * without the engine (no displacement state, padding, instruction-set
 * clones or record plan), built with the engine's optimisation flags for
 * baseline x86-64, so the ratio measures what the engine's engineering
 * buys.  Usage: reference_loop DT_US [T_END_US]; "steps N checksum X" on
 * stderr. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define N 38

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: reference_loop DT_US [T_END_US]\n");
        return 2;
    }
    double dt = atof(argv[1]);
    double t_end = argc > 2 ? atof(argv[2]) : 100000.0;
    if (!(dt > 0) || !(t_end > dt)) {
        fprintf(stderr, "reference_loop: bad DT_US or T_END_US\n");
        return 2;
    }
    const double pi = 3.14159265358979323846;
    const double R = 6.0, rho = 7.82, Y = 193.0, sigma = 0.305, Dw = 19.0;
    const double m = 4.0 / 3.0 * pi * R * R * R * rho;
    const double D = 0.75 * 2.0 * (1.0 - sigma * sigma) / Y;
    /* F = p a delta^(p-1) with a = 2/(5D) sqrt(R_i R_j/(R_i + R_j)); a
     * wall is a sphere of infinite radius: a = 2/(5 D_w) sqrt(R). */
    const double kg = 2.5 * 2.0 / (5.0 * D) * sqrt(R * R / (2.0 * R));
    const double kw = 2.5 * 2.0 / (5.0 * Dw) * sqrt(R);
    double x[N], v[N], f[N + 1], k[N + 1];
    for (int i = 0; i < N; i++) {
        x[i] = R + 2.0 * R * i; /* barely touching, left wall at 0 */
        v[i] = 0;
    }
    const double right_wall = 2.0 * R * N;
    for (int j = 0; j <= N; j++) {
        k[j] = (j == 0 || j == N) ? kw : kg;
        f[j] = 0;
    }
    v[0] = 9.899e-5;
    long long steps = llround(t_end / dt);
    long long every = llround(1.0 / dt);
    if (every < 1)
        every = 1;
    double checksum = 0;
    for (long long s = 1; s <= steps; s++) {
        for (int i = 0; i < N; i++) {
            v[i] += dt / m * (f[i] - f[i + 1]);
            x[i] += dt * v[i];
        }
        for (int j = 0; j <= N; j++) {
            double left = j == 0 ? 0.0 : x[j - 1] + R;
            double right = j == N ? right_wall : x[j] - R;
            double d = left - right;
            f[j] = d > 0 ? k[j] * d * sqrt(d) : 0.0;
        }
        if (s % every == 0) {
            double ke = 0, pe = 0, vmax = 0;
            for (int i = 0; i < N; i++) {
                /* synchronised velocity, as the engine samples it */
                double vs = v[i] + 0.5 * dt / m * (f[i] - f[i + 1]);
                ke += 0.5 * m * vs * vs;
                vmax = fmax(vmax, fabs(vs));
            }
            for (int j = 0; j <= N; j++) {
                double left = j == 0 ? 0.0 : x[j - 1] + R;
                double right = j == N ? right_wall : x[j] - R;
                double d = left - right;
                pe += d > 0 ? f[j] * d / 2.5 : 0.0;
            }
            double row[5] = {(double)s * dt, ke, pe, ke + pe, vmax};
            checksum += ke;
            if (fwrite(row, sizeof row, 1, stdout) != 1)
                return 3;
        }
    }
    fprintf(stderr, "steps %lld checksum %.17g\n", steps, checksum);
    return 0;
}
