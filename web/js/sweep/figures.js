// What a sweep's table and the paper's across-sweep figures are made of,
// from the sweep object of GET /v1/sweeps/{id} (schema/api-v1.md "Sweeps
// and scenes").  Pure (no DOM): node's unit test checks it.

// Final sweep states: nothing will change any more.
export const SWEEP_FINAL = ['succeeded', 'partial', 'failed', 'cancelled'];
export const isSweepFinal = (s) => SWEEP_FINAL.includes(s);

// The result columns of the API's table, with the symbol and unit shown in
// the page's table header.
export const RESULT_COLUMNS = [
  ['tau_star_us', 'τ*', 'µs'], ['sigma_us', 'σ', 'µs'], ['r2', 'R²', ''], ['v_b_mm_us', 'v_B', 'mm/µs'],
  ['kappa_final', 'κ_final', ''], ['ke_fraction', 'KE/E', ''], ['kt_j', 'kT', 'J'], ['ke_ratio', 'KE_MB/KE', ''],
  ['contacts_grain_grain_mean', 'contacts g–g', ''], ['contacts_grain_wall_mean', 'contacts g–w', ''],
  ['impulse_slope_left_kn', 'dI/dt left', 'kN'], ['impulse_slope_right_kn', 'dI/dt right', 'kN'],
  ['overlap_32_left_mm1_5', '⟨δ^3/2⟩ left', 'mm^1.5'], ['overlap_32_right_mm1_5', '⟨δ^3/2⟩ right', 'mm^1.5'],
  ['dwell_us', 'rebound', 'µs'], ['ergodicity_exponent', 'ergodicity exp.', ''], ['dct_peak_hz', 'DCT peak', 'Hz'],
  ['energy_max_rel_error', 'max |ΔE|/E', ''], ['wall_seconds', 'wall time', 's'],
].map(([key, symbol, unit]) => ({ key, symbol, unit }));

// The result columns any point of sweep has a value of (the table leaves
// out columns that are empty everywhere, e.g. the DCT peak without a
// listed grain).
export function presentColumns(sweep) {
  const pts = sweep.points || [];
  return RESULT_COLUMNS.filter((c) => pts.some((p) => p.results && p.results[c.key] && p.results[c.key].n > 0));
}

// x of a point for the figures: the walls' quantities only when both walls
// agree (a symmetric system, as in the paper and the server's fits), else
// null.
export function pointX(derived, x) {
  if (!derived) return null;
  const both = (l, r) => (l !== null && l !== undefined && l === r ? l : null);
  if (x === 'rho_d') return derived.rho_d_us2_mm2 ?? null;
  if (x === 'n') return derived.n ?? null;
  if (x === 'd_w') return both(derived.d_w_left_mm_us2_mg, derived.d_w_right_mm_us2_mg);
  if (x === 'rho_d_w') return both(derived.rho_d_w_left_us2_mm2, derived.rho_d_w_right_us2_mm2);
  return null;
}

// The paper's figures across a sweep.  fit: the name in the sweep's "fits";
// subset: which points the server fits ('walls': walls differ from the
// grains; 'homogeneous'; 'all' — then homogeneous and wall points are drawn
// as two marker series, as Figs. 7 and 8 compare them); y: result columns
// (two: the mean of both walls, as the server's fit takes); ref: exponent
// of a reference line through the data (the paper's κ ~ N^-1/2).
export const FIGURES = [
  { id: 'fig4a', figure: 'Fig. 4a', what: 'τ* against ρD_w', fit: 'tau_star_vs_rho_d_w', x: 'rho_d_w', subset: 'walls',
    y: ['tau_star_us'], xlabel: 'ρD_w (µs²/mm²)', ylabel: 'τ* (µs)' },
  { id: 'fig4b', figure: 'Fig. 4b', what: 'σ against ρD_w', fit: 'sigma_vs_rho_d_w', x: 'rho_d_w', subset: 'walls',
    y: ['sigma_us'], xlabel: 'ρD_w (µs²/mm²)', ylabel: 'σ (µs)' },
  { id: 'fig4c', figure: 'Fig. 4c', what: 'τ* against ρD (homogeneous chains)', fit: 'tau_star_vs_rho_d', x: 'rho_d', subset: 'homogeneous',
    y: ['tau_star_us'], xlabel: 'ρD (µs²/mm²)', ylabel: 'τ* (µs)' },
  { id: 'fig4d', figure: 'Fig. 4d', what: 'σ against ρD (homogeneous chains)', fit: 'sigma_vs_rho_d', x: 'rho_d', subset: 'homogeneous',
    y: ['sigma_us'], xlabel: 'ρD (µs²/mm²)', ylabel: 'σ (µs)' },
  { id: 'fig5', figure: 'Fig. 5b/d', what: 'κ_final against N', fit: 'kappa_final_vs_n', x: 'n', subset: 'all',
    y: ['kappa_final'], xlabel: 'N (grains)', ylabel: 'κ_final', ref: -0.5, refLabel: 'paper: N^−1/2' },
  { id: 'fig7', figure: 'Fig. 7b/d', what: 'impulse slope against D_w (= D for homogeneous chains)', fit: 'impulse_slope_vs_d_w', x: 'd_w', subset: 'all',
    y: ['impulse_slope_left_kn', 'impulse_slope_right_kn'], xlabel: 'D_w (mm·µs²/mg)', ylabel: 'dI/dt, mean of both walls (kN)' },
  { id: 'fig8', figure: 'Fig. 8', what: '⟨δ^3/2⟩ against ρD_w', fit: 'overlap_32_vs_rho_d_w', x: 'rho_d_w', subset: 'all',
    y: ['overlap_32_left_mm1_5', 'overlap_32_right_mm1_5'], xlabel: 'ρD_w (µs²/mm²)', ylabel: '⟨δ^3/2⟩ wall contact (mm^1.5)' },
];

const X_WORDS = { rho_d: 'ρD', rho_d_w: 'ρD_w', d_w: 'D_w', n: 'N' };

// y of a point for figure fig: {mean, std, stderr, median, n} averaged over
// the figure's columns that have a value (both walls: the two walls of one
// run are not independent, so their errors are averaged, not added in
// quadrature), or null.
export function pointY(point, fig) {
  const rs = fig.y.map((k) => point.results && point.results[k]).filter((r) => r && r.n > 0 && r.mean !== null);
  if (rs.length === 0) return null;
  const avg = (f) => {
    const v = rs.map(f).filter((x) => x !== null && x !== undefined);
    return v.length ? v.reduce((a, b) => a + b, 0) / v.length : null;
  };
  return { mean: avg((r) => r.mean), std: avg((r) => r.std), stderr: avg((r) => r.stderr), median: avg((r) => r.median), n: Math.min(...rs.map((r) => r.n)) };
}

// The data of figure fig in sweep: {ok, reason?, groups: [{label, rows:
// [{point, x, mean, std, median, n}]}], fit, distinct}.  A log–log figure
// needs at least two distinct positive x with a positive y; otherwise ok
// is false and reason says what the sweep lacks.
export function figureData(sweep, fig) {
  const pts = sweep.points || [];
  const inSubset = (p) => (fig.subset === 'all' ? true
    : fig.subset === 'homogeneous' ? p.derived && p.derived.homogeneous === true
      : p.derived && p.derived.homogeneous === false);
  const cand = pts.filter(inSubset);
  const fit = (sweep.fits || []).find((f) => f.name === fig.fit) || null;
  const word = X_WORDS[fig.x];
  if (cand.length === 0) {
    return { ok: false, groups: [], fit, reason: fig.subset === 'homogeneous' ? 'no homogeneous points (walls of the grains’ material) in this sweep'
      : 'no points whose walls differ from the grains in this sweep' };
  }
  const rows = [];
  for (const p of cand) {
    const x = pointX(p.derived, fig.x);
    const y = pointY(p, fig);
    if (x === null || !(x > 0) || !y || !(y.mean > 0)) continue;
    rows.push({ point: p.point, x, mean: y.mean, std: y.std, stderr: y.stderr, median: y.median, n: y.n, homogeneous: !!(p.derived && p.derived.homogeneous),
      values: p.values || {} });
  }
  rows.sort((a, b) => a.x - b.x || a.point - b.point);
  const distinct = new Set(rows.map((r) => r.x)).size;
  if (distinct < 2) {
    const xs = new Set(cand.map((p) => pointX(p.derived, fig.x)).filter((x) => x !== null));
    const reason = xs.size < 2
      ? `every point has the same ${word}${xs.size === 1 ? ` (${[...xs][0]})` : ''}: the sweep does not vary it`
      : `fewer than two ${word} values have a positive result yet`;
    return { ok: false, groups: [], fit, reason, distinct };
  }
  let groups;
  if (fig.subset === 'all') {
    groups = [
      { label: 'walls ≠ grains', rows: rows.filter((r) => !r.homogeneous) },
      { label: 'homogeneous', rows: rows.filter((r) => r.homogeneous) },
    ].filter((g) => g.rows.length > 0);
  } else {
    groups = [{ label: fig.subset === 'homogeneous' ? 'homogeneous chains' : 'points', rows }];
  }
  return { ok: true, groups: groups.flatMap((g) => splitSameX(g, sweep.axes || [], groups.length > 1)), fit, distinct };
}

// One marker series holds one y per x, so a group whose points share an x
// (a product sweep: D_w × N) is split by the axes that differ between such
// points ("chain.n = 38"); points alike in every axis (a list of specs)
// are split by their order; prefix: keep the group's label in front
// (homogeneous/walls beside each other).  Returns the groups replacing group.
export function splitSameX(group, axes, prefix) {
  const byX = new Map();
  for (const r of group.rows) byX.set(r.x, (byX.get(r.x) || []).concat([r]));
  const shared = [...byX.values()].filter((rs) => rs.length > 1);
  if (shared.length === 0) return [group];
  const key = (r, a) => JSON.stringify(r.values[a] === undefined ? null : r.values[a]);
  const split = axes.filter((a) => shared.some((rs) => new Set(rs.map((r) => key(r, a))).size > 1));
  const out = new Map();
  const seen = new Map();
  for (const r of group.rows) {
    let k, label;
    if (split.length) {
      k = split.map((a) => key(r, a)).join('|');
      label = split.map((a) => `${a.split('+')[0]} = ${typeof r.values[a] === 'object' ? JSON.stringify(r.values[a]) : r.values[a]}`).join(', ');
    } else {
      const i = seen.get(r.x) || 0;
      seen.set(r.x, i + 1);
      k = String(i);
      label = `set ${i + 1}`;
    }
    if (!out.has(k)) out.set(k, { label: prefix ? `${group.label}, ${label}` : label, rows: [] });
    out.get(k).rows.push(r);
  }
  return [...out.values()];
}

// The fitted power law y = prefactor·x^exponent at x, or null when the
// server did not compute the fit.
export function fitAt(fit, x) {
  if (!fit || !fit.computed || !(fit.prefactor > 0) || !Number.isFinite(fit.exponent)) return null;
  return fit.prefactor * Math.pow(x, fit.exponent);
}

// A reference power law of exponent k through the geometric centre of rows
// (the paper's −1/2 drawn beside the fit): its value at x.
export function referenceAt(rows, k, x) {
  const ok = rows.filter((r) => r.x > 0 && r.mean > 0);
  if (ok.length === 0) return null;
  const lx = ok.reduce((a, r) => a + Math.log(r.x), 0) / ok.length;
  const ly = ok.reduce((a, r) => a + Math.log(r.mean), 0) / ok.length;
  return Math.exp(ly + k * (Math.log(x) - lx));
}

// "exponent −0.21 ± 0.008 (R² 0.998, 3 points)" of a fit, or why not.
export function fitText(fit) {
  if (!fit) return 'no fit in the sweep';
  if (!fit.computed) return `fit not computed: ${fit.message || 'too few points'}`;
  const p = (v, d) => (v === null || v === undefined ? '—' : Number(v.toPrecision(d)));
  return `exponent ${p(fit.exponent, 3)} ± ${p(fit.exponent_stderr, 2)} (R² ${p(fit.r2, 3)}, ${fit.points} points)`;
}

// Parse the text of an axis' values: a JSON array ("[0.5, 5, {…}]"), or a
// list separated by commas/spaces whose items are numbers, true/false or
// words (material names).  Returns an array.
export function parseAxisValues(text) {
  const t = String(text).trim();
  if (t === '') return [];
  if (t.startsWith('[')) return JSON.parse(t);
  return t.split(/[,;\s]+/).filter((s) => s !== '').map((s) => {
    if (s === 'true') return true;
    if (s === 'false') return false;
    const n = Number(s);
    return Number.isFinite(n) && /^[-+0-9.]/.test(s) ? n : s;
  });
}

// Parse an axis' paths: dotted spec fields separated by commas, '+' or
// spaces ("walls.left.d_prefactor + walls.right.d_prefactor").
export function parseAxisPaths(text) {
  return String(text).split(/[,+\s]+/).filter((s) => s !== '');
}

// The CSV of one figure's points (x, group, mean, stderr, std, median, replicas,
// the fitted line's value) with unit-carrying column names.
export function figureCsv(fig, data) {
  const unitless = (s) => s.replace(/[^A-Za-z0-9_.]+/g, '_').replace(/^_|_$/g, '');
  const lines = [['point', unitless(fig.x), 'group', ...fig.y.length > 1 ? ['y_mean_of_walls'] : [fig.y[0]], 'stderr', 'std', 'median', 'replicas', 'fit'].join(',')];
  for (const g of data.groups) {
    for (const r of g.rows) {
      const f = fitAt(data.fit, r.x);
      lines.push([r.point, r.x, `"${g.label}"`, r.mean, r.stderr ?? '', r.std ?? '', r.median ?? '', r.n, f ?? ''].join(','));
    }
  }
  return lines.join('\n') + '\n';
}
