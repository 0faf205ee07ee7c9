// Small formulas of the paper the plots draw over the data.  Pure: node's
// unit test checks them against known values.

// Complementary error function, |relative error| < 1.2e-7 everywhere
// (Numerical Recipes' erfcc, a Chebyshev fit to exp(-z²)·erfc); enough for
// drawing the fitted curve of Eq. (vmax) over the data.
export function erfc(x) {
  const z = Math.abs(x);
  const t = 1 / (1 + 0.5 * z);
  const r = t * Math.exp(-z * z - 1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 +
    t * (-0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 +
    t * (-0.82215223 + t * 0.17087277)))))))));
  return x >= 0 ? r : 2 - r;
}

// The paper's fit |v_max|(t) = v_A·erfc((t − τ*)/σ) + v_B at time t (µs).
export function erfcModel(t, p) {
  return p.v_a * erfc((t - p.tau_star) / p.sigma) + p.v_b;
}

// Virial theorem: with V ~ δ^n the kinetic share of the energy is n/(n+2)
// (5/9 for the Hertz exponent 5/2).
export function virialKineticFraction(n) {
  return n / (n + 2);
}

// Format x with 4 significant digits, in exponent form when small or large.
export function fmt(x, digits = 4) {
  if (x === null || x === undefined || Number.isNaN(x)) return '—';
  if (typeof x !== 'number') return String(x);
  if (x === 0) return '0';
  const a = Math.abs(x);
  if (a >= 1e-3 && a < 1e5) return String(Number(x.toPrecision(digits)));
  return x.toExponential(digits - 1).replace(/\.?0+e/, 'e').replace('e+', 'e');
}
