/* hertzchain — the physical system derived from a spec: masses and contact
 * prefactors, in the mm–µs–mg unit system.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Contacts are numbered 0..n: contact 0 is left wall–grain 1, contact j
 * (1 <= j <= n-1) is grain j–grain j+1, contact n is grain n–right wall.
 * Arrays over grains are 0-based (grain i of the spec is index i-1).
 *
 * The potential of contact j is V_j = a_j * delta_j^p for delta_j > 0 and 0
 * otherwise (p = contact_exponent, 5/2 for spheres).  An absent wall has
 * a = 0.  Overlaps are measured from the initial configuration, in which
 * every neighbouring pair and both walls barely touch (delta = 0):
 *   delta_0 = -u_1,  delta_j = u_j - u_{j+1},  delta_n = u_n
 * where u_i is the displacement of grain i from its initial position.
 */
#ifndef HERTZCHAIN_SYSTEM_H
#define HERTZCHAIN_SYSTEM_H

#include "hertzchain/error.h"
#include "hertzchain/spec.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct hc_system {
    int n;                  /* grains */
    double exponent;        /* p */
    double *radius_mm;      /* [n] */
    double *mass_mg;        /* [n] */
    double *d;              /* [n+1] D of each contact, mm·µs²/mg; 0 absent */
    double *a;              /* [n+1] a of each contact; 0 when absent */
    double total_energy_j;  /* sum of the kicks' kinetic energies */
} hc_system;

/* Derive the system of a checked spec.  Returns NULL with err filled on
 * invalid input or allocation failure.  Free with hc_system_free. */
hc_system *hc_system_new(const hc_spec *spec, hc_error *err);

/* Accepts NULL. */
void hc_system_free(hc_system *sys);

/* Reduced mass of contact j in mg: m_j m_{j+1} / (m_j + m_{j+1}) between
 * grains, the end grain's mass against a wall (which never moves). */
double hc_system_contact_mass_mg(const hc_system *sys, int j);

/* Natural time of contact j: the duration of an isolated Hertz collision at
 * relative speed v_mm_us with the pair's reduced mass (the end grain's mass
 * against a wall):  t_c = 2 I_p * delta_max / v,  delta_max =
 * (mu v^2 / (2 a))^(1/p),  I_p = Int_0^1 dx / sqrt(1 - x^p)
 * (I_{5/2} = 1.4716, so t_c = 2.943 delta_max / v, the classic result).
 * Returns +inf for an absent contact. */
double hc_system_contact_time_us(const hc_system *sys, int j, double v_mm_us);

/* Human name of contact j ("grain 19–grain 20", "left wall–grain 1"),
 * written into buf of size len. */
void hc_system_contact_name(const hc_system *sys, int j, char *buf, size_t len);

#ifdef __cplusplus
}
#endif
#endif
