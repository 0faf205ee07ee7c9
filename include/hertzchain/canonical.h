/* hertzchain — the dimensionless canonical form of a spec, and the exact
 * rescaling between two specs that share it (issue 15, item 1).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Grain i obeys m_i ẍ_i = −∂/∂x_i Σ_j a_j δ_j^p.  With x = L ξ, t = T τ and
 * the reference values m = m_1 (grain 1), a = a_ref (contact 1, grain 1 –
 * grain 2; the left, else the right wall for a single grain) and
 * v₀ = |first kick|, the equation reads
 *     (m_i/m) ξ̈_i = −∂/∂ξ_i Σ_j (a_j/a) Δ_j^p   and   ξ̇_k(0) = v_k/v₀
 * exactly when  m L / T² = a L^(p−1)  and  v₀ T / L = 1, i.e.
 *     T = (m / a)^(1/p) · v₀^((2−p)/p),      L = v₀ T
 * (p = 5/2: T = (m/a)^(2/5) v₀^(−1/5); a homogeneous chain at fixed radii
 * has m/a ∝ ρD, so T ∝ (ρD)^(2/5) v₀^(−1/5): the paper's Figs. 4c–d).
 * The overlaps are measured from the touching start (system.h), so the
 * radii enter only through m and a.  Everything that fixes the trajectory
 * and what is sampled of it is then a pure number:
 *   the integrator and precision the run uses, p, n, the mass ratios m_i/m,
 *   the radius ratios R_i/R_1, the prefactor
 *   ratios a_j/a (0 for an absent wall), the kicks (grain, v_k/v₀), the
 *   step count and dt/T, every stream's stride in steps (stored and
 *   analysed clocks, the late window's first step), t_end/T, the late
 *   fraction, the listed grains, the selected analyses and their options
 *   in units of T (τ of κ, the DCT window, cut and smoothing × T, bins,
 *   the rebound fraction); for an ensemble (K > 1 replicas) also K, the
 *   replica mode and its perturbation eps, which is relative (a nudge of
 *   r·eps × the largest kick, or kicks × (1 + r·eps); hc_spec_replica) and
 *   so already dimensionless: replica r of two ensembles of one form are
 *   one system, and one set of factors (the base spec's) maps all K.
 * Two specs with the same canonical form are one system in two unit
 * systems: every quantity of one is the other's times a power of the
 * scale factors below (time T_B/T_A, velocity v₀B/v₀A, mass m_B/m_A;
 * length, energy m v², force m v/T, impulse m v, frequency 1/T follow).
 *
 * Rounding.  Real numbers enter the form rounded to 10 significant digits,
 * so two specs are "the same" when their dimensionless parameters agree to
 * a relative 5·10⁻¹⁰ (a spec and its image under a change of units differ
 * by round-off, ~10⁻¹⁵, which this absorbs; a pair straddling a rounding
 * boundary just gets two forms and runs twice).  Counts (steps, strides)
 * are exact integers: two specs with one form take the same steps and
 * sample at the same step indices.
 */
#ifndef HERTZCHAIN_CANONICAL_H
#define HERTZCHAIN_CANONICAL_H

#include <stdbool.h>

#include "hertzchain/error.h"
#include "hertzchain/spec.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Version of the canonical text; part of its hash with HC_ENGINE_VERSION. */
#define HC_CANONICAL_VERSION "hertzchain-canonical-1"
#define HC_CANONICAL_DIGITS 10

/* The units a spec's canonical system is measured in. */
typedef struct hc_canonical_scales {
    double time_us;         /* T */
    double length_mm;       /* L = v₀ T */
    double velocity_mm_us;  /* v₀ = |first kick| */
    double mass_mg;         /* m_1 */
} hc_canonical_scales;

typedef struct hc_canonical {
    bool defined;           /* false: the spec has no canonical form
                               (reason says why); run it directly */
    char reason[160];
    char key[65];           /* SHA-256 (hex) of the canonical text */
    hc_canonical_scales scales;
} hc_canonical;

/* The canonical form of a checked spec (record plan built and extended by
 * the analyses here, as the runner does).  HC_OK with out->defined false
 * and a reason when there is none (no kick, a first kick of 0, a lone
 * grain without walls, a spec too large for its text); HC_EINVAL for an
 * invalid spec, HC_ENOMEM. */
int hc_canonical_of(const hc_spec *spec, hc_canonical *out, hc_error *err);
/* The same, and the canonical text itself into *text (malloc'ed, free();
 * NULL when there is no form): to see why two specs differ. */
int hc_canonical_text(const hc_spec *spec, hc_canonical *out, char **text,
                      hc_error *err);

/* Factors that turn a quantity of the system measured in `from`'s units
 * into `to`'s: value_to = value_from × factor. */
typedef struct hc_canonical_factors {
    double time, velocity, mass;
    double length, energy, force, impulse, frequency;
} hc_canonical_factors;

void hc_canonical_factors_between(const hc_canonical_scales *from,
                                  const hc_canonical_scales *to,
                                  hc_canonical_factors *out);

/* The factor of a quantity named by the project's unit-carrying names
 * (columns, results keys): by suffix "_us" time, "_hz" frequency, "_mm"
 * length, "_mm1_5" length^1.5, "_mm_us" velocity, "_mm2_us2" velocity²,
 * "_mm4_us4" velocity⁴, "_j" energy, "_j2" energy², "_sqrt_j" √energy,
 * "_per_sqrt_j" 1/√energy, "_kn" force, "_mg_mm_us" impulse; by name
 * force_left/right, slope*, mean_force*, peak_force (force),
 * impulse_left/right, intercept (impulse), power (velocity⁴),
 * overlap_32_direct (length^1.5).  *known (may be NULL) is set false for a
 * name it cannot place: neither a unit nor a name of the dimensionless
 * list (hc_canonical_dimensionless); the factor is then 1. */
double hc_canonical_factor_of(const char *name, const hc_canonical_factors *f,
                              bool *known);

/* True for the names known to be pure numbers (counts, ratios, R², κ …). */
bool hc_canonical_dimensionless(const char *name);

#ifdef __cplusplus
}
#endif
#endif
