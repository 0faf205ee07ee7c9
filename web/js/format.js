// Number formatting shared by the pages.  The physics (Eq. (2), the erfc
// fit, the virial share, the defaults) is the server's: GET /v1/materials,
// /v1/spec/defaults, /v1/analyses and the stored curves; nothing here
// computes it.

// Format x with 4 significant digits, in exponent form when small or large.
export function fmt(x, digits = 4) {
  if (x === null || x === undefined || Number.isNaN(x)) return '—';
  if (typeof x !== 'number') return String(x);
  if (x === 0) return '0';
  const a = Math.abs(x);
  if (a >= 1e-3 && a < 1e5) return String(Number(x.toPrecision(digits)));
  return x.toExponential(digits - 1).replace(/\.?0+e/, 'e').replace('e+', 'e');
}
