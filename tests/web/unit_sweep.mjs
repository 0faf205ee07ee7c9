// Unit checks of web/js/sweep/figures.js (no browser): which points go
// into which of the paper's across-sweep figures, the walls' x only for a
// symmetric system, the two walls' mean, why a figure is not drawn, the
// fitted and reference power laws, and the axis text parsing of the form.
// Run: node tests/web/unit_sweep.mjs  (meson: suite 'web').
import test from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const src = process.env.HC_SOURCE_ROOT || path.resolve(here, '..', '..');
const sf = await import(path.join(src, 'web', 'js', 'sweep', 'figures.js'));
const fig = (id) => sf.FIGURES.find((f) => f.id === id);

// A point as GET /v1/sweeps/{id} gives it; results: {column: mean} with
// std 10 % of the mean over 3 replicas (stderr std/√3).
function point(i, d, results) {
  const r = {};
  for (const [k, v] of Object.entries(results)) r[k] = { mean: v, std: v === null ? null : 0.1 * v, stderr: v === null ? null : 0.1 * v / Math.sqrt(3), stderr_from: 'replicas', median: v, n: v === null ? 0 : 3 };
  return { point: i, state: 'succeeded', values: {}, derived: d, results: r, runs: [] };
}
const steel = (dw, n = 38) => ({ n, rho_mg_mm3: 7.82, d_grain_mm_us2_mg: 0.00705, rho_d_us2_mm2: 0.0551,
  d_w_left_mm_us2_mg: dw, d_w_right_mm_us2_mg: dw, rho_d_w_left_us2_mm2: 7.82 * dw, rho_d_w_right_us2_mm2: 7.82 * dw, homogeneous: false });
const homog = (rhoD, dw) => ({ n: 38, rho_d_us2_mm2: rhoD, d_w_left_mm_us2_mg: dw, d_w_right_mm_us2_mg: dw,
  rho_d_w_left_us2_mm2: rhoD, rho_d_w_right_us2_mm2: rhoD, homogeneous: true });

test('walls’ x only when both walls agree; ρD and N always', () => {
  const d = steel(5);
  assert.equal(sf.pointX(d, 'd_w'), 5);
  assert.equal(sf.pointX(d, 'rho_d_w'), 39.1);
  assert.equal(sf.pointX(d, 'rho_d'), 0.0551);
  assert.equal(sf.pointX(d, 'n'), 38);
  const asym = Object.assign({}, d, { d_w_right_mm_us2_mg: 19, rho_d_w_right_us2_mm2: 148.58 });
  assert.equal(sf.pointX(asym, 'd_w'), null);
  assert.equal(sf.pointX(asym, 'rho_d_w'), null);
  assert.equal(sf.pointX(Object.assign({}, d, { d_w_left_mm_us2_mg: null, d_w_right_mm_us2_mg: null }), 'd_w'), null);
});

test('Fig. 4a takes the wall points, Fig. 4c the homogeneous ones, each sorted by x', () => {
  const sweep = { points: [
    point(0, steel(19), { tau_star_us: 9000 }), point(1, steel(0.5), { tau_star_us: 5000 }),
    point(2, homog(52.4, 6.7), { tau_star_us: 80000 }), point(3, homog(0.0551, 0.00705), { tau_star_us: 4000 }),
    point(4, steel(5), { tau_star_us: null }),     // the erfc fit failed: no value, not a zero
  ], fits: [] };
  const a = sf.figureData(sweep, fig('fig4a'));
  assert.equal(a.ok, true);
  assert.deepEqual(a.groups[0].rows.map((r) => [r.point, r.x]), [[1, 3.91], [0, 148.58]]);
  const c = sf.figureData(sweep, fig('fig4c'));
  assert.deepEqual(c.groups[0].rows.map((r) => [r.point, r.x, r.mean]), [[3, 0.0551, 4000], [2, 52.4, 80000]]);
  // error bars come from the replica spread
  assert.equal(c.groups[0].rows[1].std, 8000);
});

test('Figs. 7 and 8: the mean of both walls, homogeneous and wall points in two groups', () => {
  const sweep = { points: [
    point(0, steel(0.5), { impulse_slope_left_kn: 4e-4, impulse_slope_right_kn: 6e-4 }),
    point(1, steel(19), { impulse_slope_left_kn: 8e-4, impulse_slope_right_kn: null }),
    point(2, homog(0.0551, 0.00705), { impulse_slope_left_kn: 2e-3, impulse_slope_right_kn: 2e-3 }),
  ], fits: [] };
  const d = sf.figureData(sweep, fig('fig7'));
  assert.equal(d.ok, true);
  assert.deepEqual(d.groups.map((g) => g.label), ['walls ≠ grains', 'homogeneous']);
  assert.ok(Math.abs(d.groups[0].rows[0].mean - 5e-4) < 1e-18);   // (4 + 6)/2 · 1e-4
  assert.equal(d.groups[0].rows[1].mean, 8e-4);                    // one wall only: that wall
  assert.deepEqual(d.groups[1].rows.map((r) => r.x), [0.00705]);
});

test('a figure the sweep cannot draw says why', () => {
  const one = { points: [point(0, steel(19, 38), { kappa_final: 0.15 }), point(1, steel(0.5, 38), { kappa_final: 0.2 })], fits: [] };
  const k = sf.figureData(one, fig('fig5'));
  assert.equal(k.ok, false);
  assert.match(k.reason, /same N \(38\)/);
  const h = sf.figureData(one, fig('fig4c'));
  assert.equal(h.ok, false);
  assert.match(h.reason, /no homogeneous points/);
  // two D_w but only one with a τ*: not enough for a line on log axes
  const t = sf.figureData({ points: [point(0, steel(19), { tau_star_us: 9000 }), point(1, steel(0.5), { tau_star_us: null })] }, fig('fig4a'));
  assert.equal(t.ok, false);
  assert.match(t.reason, /fewer than two ρD_w values have a positive result/);
});

test('the fitted power law and the −1/2 reference through the points’ geometric centre', () => {
  const fit = { computed: true, exponent: -0.5, prefactor: 2, exponent_stderr: 0.01, r2: 0.99, points: 3 };
  assert.equal(sf.fitAt(fit, 4), 1);
  assert.equal(sf.fitAt({ computed: false, message: 'x' }, 4), null);
  assert.match(sf.fitText(fit), /^exponent -0\.5 ± 0\.01 \(R² 0\.99, 3 points\)$/);
  assert.match(sf.fitText({ computed: false, message: 'needs 3 points' }), /not computed: needs 3 points/);
  const rows = [{ x: 10, mean: 0.4 }, { x: 40, mean: 0.1 }];
  // through (√(10·40), √(0.4·0.1)) = (20, 0.2), falling as N^-1/2
  assert.ok(Math.abs(sf.referenceAt(rows, -0.5, 20) - 0.2) < 1e-15);
  assert.ok(Math.abs(sf.referenceAt(rows, -0.5, 80) / sf.referenceAt(rows, -0.5, 20) - 0.5) < 1e-15);
});

test('axis values and paths typed in the form', () => {
  assert.deepEqual(sf.parseAxisValues('0.5, 5, 19'), [0.5, 5, 19]);
  assert.deepEqual(sf.parseAxisValues('10 20;40'), [10, 20, 40]);
  assert.deepEqual(sf.parseAxisValues('rubber, stainless_steel, -1e-4, true'), ['rubber', 'stainless_steel', -1e-4, true]);
  assert.deepEqual(sf.parseAxisValues('[{"youngs_modulus_gpa": 100}, "rubber"]'), [{ youngs_modulus_gpa: 100 }, 'rubber']);
  assert.throws(() => sf.parseAxisValues('[1, 2'));
  assert.deepEqual(sf.parseAxisValues('  '), []);
  assert.deepEqual(sf.parseAxisPaths('walls.left.d_prefactor + walls.right.d_prefactor'), ['walls.left.d_prefactor', 'walls.right.d_prefactor']);
  assert.deepEqual(sf.parseAxisPaths('chain.n'), ['chain.n']);
});

test('table columns: only results some point has; a figure’s CSV has its points and fit', () => {
  const sweep = { id: 1, points: [point(0, steel(0.5), { tau_star_us: 5000, dct_peak_hz: null }), point(1, steel(19), { tau_star_us: 9000 })],
    fits: [{ name: 'tau_star_vs_rho_d_w', computed: true, exponent: 0.1, prefactor: 4000, exponent_stderr: 0.01, r2: 1, points: 2 }] };
  const keys = sf.presentColumns(sweep).map((c) => c.key);
  assert.deepEqual(keys, ['tau_star_us']);
  const d = sf.figureData(sweep, fig('fig4a'));
  const lines = sf.figureCsv(fig('fig4a'), d).trim().split('\n');
  assert.equal(lines[0], 'point,rho_d_w,group,tau_star_us,stderr,std,median,replicas,fit');
  assert.equal(lines.length, 3);
  assert.equal(Number(lines[1].split(',')[8]), 4000 * Math.pow(3.91, 0.1));
  assert.equal(Number(lines[1].split(',')[4]), 500 / Math.sqrt(3));   // stderr = std/√n
});

test('a product sweep (D_w × N): one marker series per N, every point drawn', () => {
  const ax = ['walls.left.d_prefactor+walls.right.d_prefactor', 'chain.n'];
  const pts = [];
  let i = 0;
  for (const dw of [0.5, 19]) for (const n of [38, 76]) {
    const p = point(i++, steel(dw, n), { tau_star_us: 1000 * dw + n });
    p.values = { [ax[0]]: dw, [ax[1]]: n };
    pts.push(p);
  }
  const d = sf.figureData({ axes: ax, points: pts }, fig('fig4a'));
  assert.deepEqual(d.groups.map((g) => g.label), ['chain.n = 38', 'chain.n = 76']);
  assert.deepEqual(d.groups.map((g) => g.rows.map((r) => r.mean)), [[538, 19038], [576, 19076]]);
  // a list of specs alike in every axis: split by order
  const twins = [point(0, steel(1), { tau_star_us: 1 }), point(1, steel(1), { tau_star_us: 2 }), point(2, steel(2), { tau_star_us: 3 })];
  const t = sf.figureData({ axes: [], points: twins }, fig('fig4a'));
  assert.deepEqual(t.groups.map((g) => [g.label, g.rows.length]), [['set 1', 2], ['set 2', 1]]);
});

// The paper's claims (web/js/sweep/claims.js): the rule of `hertzchain
// report` — a value agrees when it lies within 2 errors of the paper's
// value or range — on a sweep of the API's shape.
const claims = await import(path.join(src, 'web', 'js', 'sweep', 'claims.js'));

test('claims agree within 2 errors of the paper’s value or range, and say when there is no error', () => {
  // |0.56 − 5/9| = 0.00444: within 2 × 0.0023, beyond 2 × 0.0021
  assert.equal(claims.agrees(0.56, 0.0023, 5 / 9, 5 / 9), 'yes');
  assert.equal(claims.agrees(0.56, 0.0021, 5 / 9, 5 / 9), 'no');
  assert.equal(claims.agrees(1600, 50, 1440, 1760), 'yes');
  assert.equal(claims.agrees(1900, 60, 1440, 1760), 'no');               // 140 above the range, > 2 x 60
  assert.equal(claims.agrees(1850, 60, 1440, 1760), 'yes');              // 90 above: within 2 x 60
  assert.equal(claims.agrees(4500, NaN, 4000, 5000), 'yes (no error)');
  assert.equal(claims.agrees(NaN, 1, 0, 1), '-');
});

test('the wall-softness claims read the table’s mean ± stderr (D_w = 19 for the dwell, the points’ mean for K/E) and the fits', () => {
  const st = (mean, stderr) => ({ mean, stderr, std: stderr * Math.sqrt(5), median: mean, n: 5, stderr_from: 'replicas' });
  const sweep = { points: [
    { point: 0, derived: steel(5), results: { dwell_us: st(1270, 10), ke_fraction: st(0.55, 0.003), kappa_final: st(0.16, 0.004), ke_ratio: st(1.0, 0.002) } },
    { point: 1, derived: steel(19), results: { dwell_us: st(2170, 12), ke_fraction: st(0.57, 0.004), kappa_final: st(0.15, 0.004), ke_ratio: st(0.99, 0.002) } },
  ], fits: [{ name: 'tau_star_vs_rho_d_w', computed: true, exponent: 0.05, exponent_stderr: 0.01 },
    { name: 'sigma_vs_rho_d_w', computed: false, message: 'x spans less than a factor 2' }] };
  const cs = claims.claimsFor('wall-softness', sweep);
  const by = (w) => cs.find((c) => c.what === w);
  assert.equal(by('dwell_us').x, 2170);                      // the D_w = 19 point
  assert.equal(by('dwell_us').agrees, 'no');                 // 2170 ± 12 is not ~1600 ± 10 %
  assert.equal(by('ke_fraction').x, 0.56);                   // the points' mean
  assert.equal(by('ke_fraction').err, Math.sqrt(0.003 ** 2 + 0.004 ** 2) / 2);
  assert.equal(by('ke_fraction').agrees, 'yes');
  // 0.995 ± 0.0014: a drift of 0.5 % is within Fig. 6b's ~2 %, not a
  // disagreement (a bare ratio of 1 said 'no').
  assert.equal(by('ke_ratio').agrees, 'yes');
  const fits = cs.filter((c) => c.what === 'exponent');
  assert.equal(fits[0].agrees, 'yes');                       // 0.05 ± 0.01 > 0
  assert.equal(fits[1].agrees, '-');
  assert.equal(fits[1].why, 'x spans less than a factor 2');
  assert.deepEqual(claims.claimsFor('no-such-scene', sweep), []);
});

// An ensemble job's aggregate (web/js/job/ensemble.js): every STAT found
// with its dotted path, text "mean ± stderr" or "k of n true".
const ens = await import(path.join(src, 'web', 'js', 'job', 'ensemble.js'));

test('ensemble figures: every STAT with its path; mean ± stderr, booleans counted, none when n = 0', async () => {
  const a = { erfc_fit: { converged: { true: 7, n: 8, values: [] }, tau_star_us: { mean: 14712.8, stderr: 320, std: 905, median: 14650, n: 7, values: [] },
    stderr: { tau_star_us: { mean: 974, stderr: 40, std: 113, median: 970, n: 7, values: [] } } },
  dct: [{ peak_hz: { mean: 4500, stderr: null, std: null, median: 4500, n: 1, values: [] } }],
  maxwell_boltzmann: { kt_hist_j: { mean: null, stderr: null, std: null, median: null, n: 0, values: [null] } } };
  const flat = ens.flattenStats(a);
  assert.deepEqual(flat.map(([p]) => p), ['erfc_fit.converged', 'erfc_fit.tau_star_us', 'erfc_fit.stderr.tau_star_us', 'dct[0].peak_hz', 'maxwell_boltzmann.kt_hist_j']);
  assert.equal(ens.statText(a.erfc_fit.converged), '7 of 8 true');
  const { fmt } = await import(path.join(src, 'web', 'js', 'format.js'));
  assert.equal(ens.statText(a.erfc_fit.tau_star_us), `${fmt(14712.8)} ± ${fmt(320, 2)}`);
  assert.equal(ens.statText(a.dct[0].peak_hz).includes('±'), false);   // one replica: no stderr
  assert.equal(ens.statText(a.maxwell_boltzmann.kt_hist_j), 'no replica gave a number');
});
