/* hertzchain — masses and contact prefactors of a chain.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include "hertzchain/system.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* D of the contact between a wall and the end grain g (0-based), or 0 when
 * the wall is absent. */
static double wall_d(const hc_spec *spec, const hc_wall *w, int g)
{
    switch (w->kind) {
    case HC_WALL_MATERIAL:
        return hc_contact_d(&w->material, hc_spec_grain_material(spec, g + 1));
    case HC_WALL_PREFACTOR:
        return w->d_prefactor;
    case HC_WALL_ABSENT:
        break;
    }
    return 0;
}

hc_system *hc_system_new(const hc_spec *spec, hc_error *err)
{
    int rc = hc_spec_check(spec, err);
    if (rc)
        return NULL;

    int n = spec->n;
    hc_system *sys = calloc(1, sizeof *sys);
    if (!sys)
        goto fail;
    sys->n = n;
    sys->exponent = spec->contact_exponent;
    sys->radius_mm = malloc(sizeof(double) * (size_t)n);
    sys->mass_mg = malloc(sizeof(double) * (size_t)n);
    sys->d = calloc((size_t)n + 1, sizeof(double));
    sys->a = calloc((size_t)n + 1, sizeof(double));
    if (!sys->radius_mm || !sys->mass_mg || !sys->d || !sys->a)
        goto fail_sys;

    for (int i = 0; i < n; i++) {
        sys->radius_mm[i] = hc_spec_grain_radius(spec, i + 1);
        sys->mass_mg[i] = hc_sphere_mass_mg(
            sys->radius_mm[i], hc_spec_grain_material(spec, i + 1)->density_mg_mm3);
    }
    for (int j = 1; j < n; j++) {
        sys->d[j] = hc_contact_d(hc_spec_grain_material(spec, j),
                                 hc_spec_grain_material(spec, j + 1));
        sys->a[j] = hc_contact_a_grains(sys->d[j], sys->radius_mm[j - 1],
                                        sys->radius_mm[j]);
    }
    sys->d[0] = wall_d(spec, &spec->left, 0);
    sys->a[0] = sys->d[0] > 0 ? hc_contact_a_wall(sys->d[0], sys->radius_mm[0]) : 0;
    sys->d[n] = wall_d(spec, &spec->right, n - 1);
    sys->a[n] = sys->d[n] > 0 ? hc_contact_a_wall(sys->d[n], sys->radius_mm[n - 1]) : 0;

    double e = 0;
    for (int k = 0; k < spec->n_kicks; k++) {
        double v = spec->kicks[k].velocity_mm_us;
        e += 0.5 * sys->mass_mg[spec->kicks[k].grain - 1] * v * v;
    }
    sys->total_energy_j = e;
    if (!(e > 0) || !isfinite(e)) {
        hc_error_set(err, HC_EINVAL, "/kicks",
                     "/kicks: the kicks give the chain an energy of %g J, "
                     "which cannot be simulated",
                     e);
        hc_system_free(sys);
        return NULL;
    }
    return sys;

fail_sys:
    hc_system_free(sys);
fail:
    hc_error_set(err, HC_ENOMEM, NULL, "out of memory for a chain of %d grains", n);
    return NULL;
}

void hc_system_free(hc_system *sys)
{
    if (!sys)
        return;
    free(sys->a);
    free(sys->d);
    free(sys->mass_mg);
    free(sys->radius_mm);
    free(sys);
}

double hc_system_contact_mass_mg(const hc_system *sys, int j)
{
    if (j <= 0)
        return sys->mass_mg[0];
    if (j >= sys->n)
        return sys->mass_mg[sys->n - 1];
    return sys->mass_mg[j - 1] * sys->mass_mg[j] /
           (sys->mass_mg[j - 1] + sys->mass_mg[j]);
}

double hc_system_contact_time_us(const hc_system *sys, int j, double v_mm_us)
{
    if (j < 0 || j > sys->n || !(sys->a[j] > 0) || !(v_mm_us > 0))
        return INFINITY;
    double mu = hc_system_contact_mass_mg(sys, j);
    double p = sys->exponent;
    /* Energy balance mu v^2 / 2 = a delta_max^p; the collision lasts
     * 2 * Int_0^dmax d(delta) / sqrt(v^2 - 2 a delta^p / mu)
     *  = 2 (dmax / v) Int_0^1 dx / sqrt(1 - x^p),
     * and Int_0^1 (1 - x^p)^(-1/2) dx = Gamma(1/p) Gamma(1/2) /
     * (p Gamma(1/p + 1/2)). */
    double dmax = pow(mu * v_mm_us * v_mm_us / (2.0 * sys->a[j]), 1.0 / p);
    double ip = tgamma(1.0 / p) * sqrt(3.14159265358979323846) /
                (p * tgamma(1.0 / p + 0.5));
    return 2.0 * ip * dmax / v_mm_us;
}

void hc_system_contact_name(const hc_system *sys, int j, char *buf, size_t len)
{
    if (j == 0)
        snprintf(buf, len, "left wall–grain 1");
    else if (j == sys->n)
        snprintf(buf, len, "grain %d–right wall", sys->n);
    else
        snprintf(buf, len, "grain %d–grain %d", j, j + 1);
}
