/* hertzchain — grain and wall materials, and the Hertz contact prefactors
 * of the paper's Eqs. (1)–(2).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Units: Young's modulus in GPa, which in the mm–µs–mg system is exactly the
 * unit of pressure (1 mg·mm/µs² per mm² = 1 GPa); density in mg/mm³; the
 * prefactor D in mm·µs²/mg; a in mg/(mm^(1/2)·µs²) for the 5/2 law.
 */
#ifndef HERTZCHAIN_MATERIAL_H
#define HERTZCHAIN_MATERIAL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define HC_MATERIAL_NAME_MAX 32

typedef struct hc_material {
    char name[HC_MATERIAL_NAME_MAX]; /* table name, or "custom" */
    double youngs_modulus_gpa;       /* Y > 0 */
    double poisson_ratio;            /* -1 < sigma <= 0.5 */
    double density_mg_mm3;           /* rho > 0 */
} hc_material;

/* The 18 materials of the paper's appendix table, sorted hard to soft by
 * rho*D as printed there.  *count receives the number of entries.  The table
 * is static and read-only. */
const hc_material *hc_material_table(size_t *count);

/* The table entry called name ("stainless_steel"), or NULL. */
const hc_material *hc_material_find(const char *name);

/* The rho*D value the paper's table prints for a table material, or 0 for
 * names that are not in the table.  Kept beside the table so that tests can
 * check Eq. (2) against every printed digit. */
double hc_material_paper_rho_d(const char *name);

/* Compliance term (1 - sigma^2)/Y of one body, in 1/GPa. */
double hc_material_compliance(const hc_material *m);

/* Eq. (2): D = 3/4 [ (1-s1^2)/Y1 + (1-s2^2)/Y2 ], in mm·µs²/mg. */
double hc_contact_d(const hc_material *a, const hc_material *b);

/* Eq. (1): a = 2/(5D) * sqrt(Ri Rj / (Ri + Rj)) for two grains. */
double hc_contact_a_grains(double d, double r1_mm, double r2_mm);

/* Grain on a fixed wall (R_wall -> infinity): a = 2/(5D) * sqrt(R). */
double hc_contact_a_wall(double d, double r_mm);

/* Mass of a sphere, in mg. */
double hc_sphere_mass_mg(double radius_mm, double density_mg_mm3);

#ifdef __cplusplus
}
#endif
#endif
