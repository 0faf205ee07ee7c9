// The paper's stated numbers for the scenes (GET /v1/scenes), each beside
// a sweep's measured value ± its error and whether they agree — the same
// claims and rule as `hertzchain report` (client/cmd_sweep.c,
// print_paper): a value agrees when it lies within [lo − 2·err, hi + 2·err]
// (lo … hi the paper's value or range at its own precision).  The errors
// are the table's stderr: std/√n over a point's replicas (chaotic spread
// included) or, with one replica, the run's own (which lacks it).

// The mean over the points of a column's means, and its error
// √(Σ stderrᵢ²)/n (NaN when a point has none).
export function pointsMeanErr(sweep, col) {
  let sum = 0, v = 0, n = 0;
  for (const p of sweep.points || []) {
    const st = p.results && p.results[col];
    if (st && typeof st.mean === 'number') {
      sum += st.mean;
      v += typeof st.stderr === 'number' ? st.stderr * st.stderr : NaN;
      n++;
    }
  }
  return n ? { x: sum / n, err: Math.sqrt(v) / n } : { x: NaN, err: NaN };
}

// A column's mean and stderr at the point whose right wall has D_w = dw.
export function atDw(sweep, dw, col) {
  for (const p of sweep.points || []) {
    const d = p.derived && p.derived.d_w_right_mm_us2_mg;
    if (typeof d === 'number' && Math.abs(d - dw) < 1e-12) {
      const st = p.results && p.results[col];
      return { x: st && typeof st.mean === 'number' ? st.mean : NaN, err: st && typeof st.stderr === 'number' ? st.stderr : NaN };
    }
  }
  return { x: NaN, err: NaN };
}

// The verdict: 'yes', 'no', 'yes (no error)', 'no (no error)' or '-'.
export function agrees(x, err, lo, hi) {
  if (!Number.isFinite(x)) return '-';
  if (!Number.isFinite(err)) return x >= lo && x <= hi ? 'yes (no error)' : 'no (no error)';
  return x >= lo - 2 * err && x <= hi + 2 * err ? 'yes' : 'no';
}

function claim(paper, what, { x, err }, lo, hi) {
  return { paper, what, x, err, lo, hi, agrees: agrees(x, err, lo, hi) };
}

function claimFit(paper, sweep, name, lo, hi) {
  const f = (sweep.fits || []).find((q) => q.name === name);
  if (!f || !f.computed) return { paper, what: 'exponent', x: NaN, err: NaN, lo, hi, agrees: '-', why: f ? f.message : 'no such fit' };
  return claim(paper, 'exponent', { x: f.exponent, err: f.exponent_stderr }, lo, hi);
}

// The claims for a scene's sweep ([] for a sweep that is not a scene).
export function claimsFor(scene, sweep) {
  if (scene === 'wall-softness' || scene === 'reference-dw19') {
    return [
      // read off Fig. 1: the paper gives no precision; 10 %
      claim('rebound delay ~1600 µs for D_w = 19 (Fig. 1)', 'dwell_us', atDw(sweep, 19, 'dwell_us'), 1440, 1760),
      claim('late K/E = 5/9 = 0.556', 'ke_fraction', pointsMeanErr(sweep, 'ke_fraction'), 5 / 9, 5 / 9),
      claim('κ(t→∞) ~ 15 % for N = 38', 'kappa_final', pointsMeanErr(sweep, 'kappa_final'), 0.145, 0.155),
      // Fig. 6b: overlapping markers, ~2 % (as hertzchain report, cmd_sweep.c).
      claim('N kT/2 = measured KE (ratio 1, Fig. 6b)', 'ke_ratio', pointsMeanErr(sweep, 'ke_ratio'), 0.98, 1.02),
      claimFit('τ* grows as the walls soften (Fig. 4b)', sweep, 'tau_star_vs_rho_d_w', 0, Infinity),
      claimFit('σ grows as the walls soften (Fig. 4a)', sweep, 'sigma_vs_rho_d_w', 0, Infinity),
      claimFit('impulse slope falls as the walls soften (7b)', sweep, 'impulse_slope_vs_d_w', -Infinity, 0),
    ];
  }
  if (scene === 'homogeneous-materials') {
    return [
      claimFit('τ* ~ (ρD)^(2/5) (Fig. 4d)', sweep, 'tau_star_vs_rho_d', 0.4, 0.4),
      claimFit('σ ~ (ρD)^(2/5) (Fig. 4c)', sweep, 'sigma_vs_rho_d', 0.4, 0.4),
      claim('N kT/2 = measured KE (ratio 1, Fig. 6d)', 'ke_ratio', pointsMeanErr(sweep, 'ke_ratio'), 0.98, 1.02),
    ];
  }
  if (scene && scene.startsWith('chain-length')) {
    // "approximately": the paper's lines have slope −1/2; ±0.05
    return [claimFit('κ(t→∞) ~ N^−0.5 (Fig. 5b/d)', sweep, 'kappa_final_vs_n', -0.55, -0.45)];
  }
  if (scene === 'toy-n39') {
    return [claim('DCT of grain 19: one band in 4000–5000 Hz', 'peak Hz', { x: pointsMeanErr(sweep, 'dct_peak_hz').x, err: NaN }, 4000, 5000)];
  }
  if (scene === 'toy-n40') {
    const x = pointsMeanErr(sweep, 'dct_peak_hz').x;
    return [claim('DCT of grain 21: bands near 4000 and 1000 Hz', 'peak Hz', { x, err: NaN }, x < 2500 ? 500 : 3000, x < 2500 ? 1500 : 5000)];
  }
  return [];
}

// Which scene a sweep was started from: the scene whose name, or whose
// request's name, is the sweep's name; null otherwise.
export function sceneOf(sweep, scenes) {
  for (const s of scenes || []) {
    if (!s) continue;
    if (s.name === sweep.name || (s.body && s.body.name === sweep.name) || s.sweep_name === sweep.name) return s.name;
  }
  return null;
}
