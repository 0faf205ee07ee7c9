// Log colour scale of the kinetic-energy density maps (paper Figs. 1, 2, 9)
// and the raster helper that bins a decimated grain × time matrix into
// pixel columns.  Pure functions: node's unit test checks them.

// Viridis (matplotlib's perceptually uniform map) sampled at 0, 0.1, … 1:
// monotone in lightness, so a log scale reads as "hotter = brighter" and
// survives greyscale printing.
const VIRIDIS = [
  [68, 1, 84], [72, 36, 117], [65, 68, 135], [53, 95, 141], [42, 120, 142],
  [33, 145, 140], [34, 168, 132], [68, 191, 112], [122, 209, 81], [189, 223, 38],
  [253, 231, 37],
];

// Colour of u in [0, 1] (clamped) as [r, g, b] bytes, by linear
// interpolation between the viridis stops.
export function viridis(u) {
  if (!(u > 0)) u = 0;            // also maps NaN to the bottom colour
  if (u > 1) u = 1;
  const x = u * (VIRIDIS.length - 1);
  const i = Math.min(Math.floor(x), VIRIDIS.length - 2);
  const f = x - i;
  const a = VIRIDIS[i], b = VIRIDIS[i + 1];
  return [0, 1, 2].map((k) => Math.round(a[k] + (b[k] - a[k]) * f));
}

// How many decades below the maximum the colour scale reaches at most:
// KE/E of grains ahead of a solitary wave decays faster than exponentially
// (to 1e-30 and below), which would squash the wave itself into the top
// colour; eight decades show the ISW, the SSWs and the QEQ noise.
export const LOG_DECADES = 8;

// The colour range of a KE/E matrix: hi is the largest value, lo the
// smallest positive value but no lower than hi·10^-LOG_DECADES.  values is
// any iterable of numbers (zeros and non-finite values are skipped).
// Returns {lo, hi} or null when there is no positive value.
export function logRange(values, decades = LOG_DECADES) {
  let hi = -Infinity, lo = Infinity;
  for (const v of values) {
    if (!(v > 0) || !Number.isFinite(v)) continue;
    if (v > hi) hi = v;
    if (v < lo) lo = v;
  }
  if (hi === -Infinity) return null;
  const floor = hi * Math.pow(10, -decades);
  return { lo: Math.max(lo, floor), hi };
}

// Position of v on the colour bar of range {lo, hi}: 0 at lo (and for
// anything at or below it, including 0), 1 at hi, linear in log10.
export function logPosition(v, range) {
  if (!(v > range.lo)) return 0;
  if (range.hi <= range.lo) return 1;
  const u = (Math.log10(v) - Math.log10(range.lo)) / (Math.log10(range.hi) - Math.log10(range.lo));
  return u > 1 ? 1 : u;
}

// Tick values of a log axis from lo to hi: the whole decades inside it
// (every k-th one so that at most maxTicks remain).
export function decadeTicks(lo, hi, maxTicks = 9) {
  const a = Math.ceil(Math.log10(lo) - 1e-9), b = Math.floor(Math.log10(hi) + 1e-9);
  const n = b - a + 1;
  if (n <= 0) return [];
  const step = Math.max(1, Math.ceil(n / maxTicks));
  const out = [];
  for (let e = b; e >= a; e -= step) out.unshift(Number('1e' + e));   // exact decimal powers
  return out;
}

// Bin the rows of a column-oriented matrix into width pixel columns over
// [t0, t1]: times is the t_us column, cols[g] the values of grain g.
// Each pixel column keeps, per grain, the maximum of the rows that fall in
// it, so a solitary wave narrower than a pixel still shows; a pixel column
// with no row (zoomed in past the sampling interval) repeats the last
// sample before it (the value holds until the next sample).  Returns a
// Float64Array of width × ngrains, grain-major: out[g * width + x].
export function rasterize(times, cols, t0, t1, width) {
  const ng = cols.length;
  const out = new Float64Array(ng * width).fill(NaN);
  const span = t1 - t0;
  if (!(span > 0) || width <= 0) return out;
  for (let r = 0; r < times.length; r++) {
    const t = times[r];
    if (t < t0 || t > t1) continue;
    let x = Math.floor(((t - t0) / span) * width);
    if (x >= width) x = width - 1;
    for (let g = 0; g < ng; g++) {
      const v = cols[g][r];
      const k = g * width + x;
      if (!(out[k] >= v)) out[k] = v;   // NaN (empty) or smaller: take v
    }
  }
  // Fill empty columns from the sample in force: the last row before t0
  // for the leading ones, then the column to the left.
  let prev = -1;
  for (let r = 0; r < times.length && times[r] < t0; r++) prev = r;
  for (let g = 0; g < ng; g++) {
    let last = prev >= 0 ? cols[g][prev] : NaN;
    for (let x = 0; x < width; x++) {
      const k = g * width + x;
      if (Number.isNaN(out[k])) out[k] = last;
      else last = out[k];
    }
  }
  return out;
}

// The number of points to ask the API for a plot of width CSS pixels: about
// one point per device pixel, as the API's min/max decimation keeps two rows
// per bin (peaks survive at that density).
export function maxPointsFor(widthPx, dpr = 1) {
  const n = Math.round(widthPx * Math.max(1, dpr));
  return Math.max(200, Math.min(n, 8000)) & ~1;
}

// "Nice" linear ticks (1, 2, 5 × 10^k steps) covering [a, b], about n of
// them.
export function linearTicks(a, b, n = 6) {
  if (!(b > a)) return [a];
  const raw = (b - a) / Math.max(1, n);
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const m = raw / p;
  const step = (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  const out = [];
  for (let v = Math.ceil(a / step - 1e-9) * step; v <= b + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return out;
}

// 10^e written with Unicode superscripts ("10⁻³"), for the colour bar.
export function powerOfTen(e) {
  const sup = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
  return '10' + String(e).split('').map((c) => sup[c]).join('');
}
