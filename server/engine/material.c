/* hertzchain — the paper's material table and the Hertz prefactors.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later. */
#include "hertzchain/material.h"

#include <math.h>
#include <string.h>

/* The appendix table of Przedborski, Harroun & Sen, sorted hard to soft by
 * rho*D.  Y in GPa, sigma, rho in mg/mm^3. */
static const hc_material material_list[] = {
    {"diamond", 1220, 0.2, 3.52},
    {"quartz", 720, 0.17, 2.2},
    {"boron_carbide", 449.65, 0.207, 2.52},
    {"magnesium_oxide", 249, 0.18, 3.58},
    {"pyrex", 67, 0.2, 2.23},
    {"stainless_steel", 193, 0.305, 7.82},
    {"red_oak_wood", 11, 0.35, 0.657},
    {"plutonium", 97, 0.21, 19.816},
    {"polyurethane_ii", 0.19, 0.5, 0.062},
    {"pvc", 4.1, 0.39, 1.45},
    {"polyurethane_iii", 0.1, 0.5, 0.062},
    {"polyurethane_i", 0.069, 0.5, 0.062},
    {"teflon", 1.46, 0.46, 2.17},
    {"parylene_teflon", 0.55, 0.46, 2.16},
    {"cork", 0.032, 0.25, 0.18},
    {"polyolefin_elastomer", 0.04, 0.4334, 0.87},
    {"rubber_hard", 0.03, 0.48, 1.2},
    {"silicone_rubber", 0.05, 0.49, 2.3},
};

enum { MATERIAL_COUNT = sizeof material_list / sizeof material_list[0] };

/* rho*D as the paper prints it, in (mm/µs)^-2, row for row with the table
 * above: kept so that a test can hold Eq. (2) to every printed digit. */
static const double paper_rho_d[MATERIAL_COUNT] = {
    0.00415, 0.00445, 0.00805, 0.0209, 0.0479, 0.0551, 0.0786, 0.293, 0.367,
    0.450,   0.698,   1.01,    1.76,   4.644,  7.91,   26.5,   46.2,  52.4,
};

const hc_material *hc_material_table(size_t *count)
{
    if (count)
        *count = MATERIAL_COUNT;
    return material_list;
}

const hc_material *hc_material_find(const char *name)
{
    if (!name)
        return NULL;
    for (size_t i = 0; i < MATERIAL_COUNT; i++)
        if (strcmp(material_list[i].name, name) == 0)
            return &material_list[i];
    return NULL;
}

double hc_material_paper_rho_d(const char *name)
{
    if (!name)
        return 0;
    for (size_t i = 0; i < MATERIAL_COUNT; i++)
        if (strcmp(material_list[i].name, name) == 0)
            return paper_rho_d[i];
    return 0;
}

double hc_material_compliance(const hc_material *m)
{
    return (1.0 - m->poisson_ratio * m->poisson_ratio) / m->youngs_modulus_gpa;
}

double hc_contact_d(const hc_material *a, const hc_material *b)
{
    return 0.75 * (hc_material_compliance(a) + hc_material_compliance(b));
}

double hc_contact_a_grains(double d, double r1_mm, double r2_mm)
{
    return 2.0 / (5.0 * d) * sqrt(r1_mm * r2_mm / (r1_mm + r2_mm));
}

double hc_contact_a_wall(double d, double r_mm)
{
    return 2.0 / (5.0 * d) * sqrt(r_mm);
}

double hc_sphere_mass_mg(double radius_mm, double density_mg_mm3)
{
    /* 4/3 pi R^3 rho */
    return 4.0 / 3.0 * 3.14159265358979323846 * radius_mm * radius_mm *
           radius_mm * density_mg_mm3;
}
