// Unit checks of the web UI's pure helpers (no browser): the SSE parser,
// the log colour scale and raster binning of the KE density map, the erfc
// the fitted curve is drawn with, and the presets shipped with the pages.
// Run: node tests/web/unit.mjs  (meson: suite 'web').
import test from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const src = process.env.HC_SOURCE_ROOT || path.resolve(here, '..', '..');
const web = path.join(src, 'web');
const mod = (p) => import(path.join(web, 'js', p));

const { SseParser } = await mod('sse.js');
const cm = await mod('colormap.js');
const ph = await mod('physics.js');
const sf = await mod('spec_form.js');

test('SSE parser: events split across chunks, CRLF, comments, multi-line data', () => {
  const p = new SseParser();
  const text = ': keep-alive\r\nevent: progress\r\ndata: {"fraction":0.5,\r\ndata: "state":"running"}\r\n\r\nevent: state\ndata: {"state":"succeeded"}\n\n';
  const out = [];
  // feed one character at a time: the worst case of chunking, CR and LF of
  // one CRLF in different chunks included
  for (const ch of text) out.push(...p.feed(ch));
  assert.equal(out.length, 2);
  assert.equal(out[0].event, 'progress');
  assert.deepEqual(JSON.parse(out[0].data), { fraction: 0.5, state: 'running' });
  assert.equal(out[1].event, 'state');
  assert.equal(JSON.parse(out[1].data).state, 'succeeded');
  // an event without "event:" is a "message"; a blank line alone dispatches nothing
  assert.deepEqual(p.feed('\n\ndata:x\n\n').map((e) => [e.event, e.data]), [['message', 'x']]);
});

test('log colour range: max of the data, min positive, floor LOG_DECADES below the max', () => {
  assert.deepEqual(cm.logRange([0, 0.2, 1e-3, 0.5, NaN, 0]), { lo: 1e-3, hi: 0.5 });
  const r = cm.logRange([0.4, 1e-30]);
  assert.equal(r.hi, 0.4);
  assert.ok(Math.abs(r.lo / (0.4 * 10 ** -cm.LOG_DECADES) - 1) < 1e-12);
  assert.equal(cm.logRange([0, 0, -1]), null);
  assert.equal(cm.logPosition(0.5, { lo: 1e-3, hi: 0.5 }), 1);
  assert.equal(cm.logPosition(1e-3, { lo: 1e-3, hi: 0.5 }), 0);
  assert.equal(cm.logPosition(0, { lo: 1e-3, hi: 0.5 }), 0);
  // one decade below the top of a 0.001..1 range is 2/3 up
  assert.ok(Math.abs(cm.logPosition(0.1, { lo: 1e-3, hi: 1 }) - 2 / 3) < 1e-12);
  assert.deepEqual(cm.decadeTicks(2e-5, 0.5), [1e-4, 1e-3, 1e-2, 1e-1]);
});

test('viridis: dark purple at the bottom, yellow at the top, lightness increasing', () => {
  assert.deepEqual(cm.viridis(0), [68, 1, 84]);
  assert.deepEqual(cm.viridis(1), [253, 231, 37]);
  const lum = (c) => 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
  for (let u = 0; u < 1; u += 0.05) assert.ok(lum(cm.viridis(u + 0.05)) > lum(cm.viridis(u)));
});

test('raster binning keeps a one-sample peak and holds values over empty pixels', () => {
  // 1000 rows, one grain; a spike at row 501 only: it must show in its pixel
  const t = Array.from({ length: 1000 }, (_, i) => i * 1.0);
  const g = t.map((x) => (x === 501 ? 0.9 : 1e-6));
  const r = cm.rasterize(t, [g], 0, 999, 10);
  assert.equal(r.length, 10);
  assert.equal(r[5], 0.9);
  assert.equal(r[4], 1e-6);
  // zoomed in past the sampling: 4 rows, 40 pixels; every pixel holds the
  // sample in force (no holes)
  const r2 = cm.rasterize([0, 10, 20, 30], [[1, 2, 3, 4]], 0, 40, 40);
  assert.ok(!r2.some(Number.isNaN));
  assert.equal(r2[5], 1);
  assert.equal(r2[15], 2);
  assert.equal(r2[39], 4);
});

test('max_points follows the plot width, even and bounded', () => {
  assert.equal(cm.maxPointsFor(800, 1), 800);
  assert.equal(cm.maxPointsFor(801, 1) % 2, 0);
  assert.equal(cm.maxPointsFor(10, 1), 200);
  assert.equal(cm.maxPointsFor(1e6, 2), 8000);
});

test('erfc matches reference values; the fit model has the paper’s limits', () => {
  // reference values of erfc (Abramowitz & Stegun Table 7.1)
  for (const [x, y] of [[0, 1], [0.5, 0.4795001221869535], [1, 0.1572992070502851], [2, 0.004677734981047266], [-1, 1.842700792949715]]) {
    assert.ok(Math.abs(ph.erfc(x) - y) <= 1.2e-7 * Math.max(1, y), `erfc(${x})`);
  }
  const p = { v_a: 1e-4, tau_star: 5000, sigma: 1000, v_b: 2e-5 };
  assert.ok(Math.abs(ph.erfcModel(-1e9, p) - (2 * p.v_a + p.v_b)) < 1e-15);   // before: 2 v_A + v_B
  assert.ok(Math.abs(ph.erfcModel(p.tau_star, p) - (p.v_a + p.v_b)) < 1.2e-7 * p.v_a); // midpoint, erfc(0) = 1
  assert.ok(Math.abs(ph.erfcModel(1e9, p) - p.v_b) < 1e-15);                 // QEQ floor
  assert.equal(ph.virialKineticFraction(2.5), 5 / 9);
});

test('Eq. (2) in the form gives the paper’s D_g of stainless steel', () => {
  const steel = { youngs_modulus_gpa: 193, poisson_ratio: 0.305, density_mg_mm3: 7.82 };
  // paper: D_g = 0.0071 mm·µs²/mg for these constants (printed to 2 digits)
  assert.ok(Math.abs(sf.contactD(steel, steel) - 0.0071) < 0.00006);
});

test('form values: numbers parse, empty is left out, junk is sent as typed', () => {
  assert.equal(sf.numberOf(' 38 '), 38);
  assert.equal(sf.numberOf('9.899e-5'), 9.899e-5);
  assert.equal(sf.numberOf(''), undefined);
  assert.equal(sf.numberOf('abc'), 'abc');
  assert.deepEqual(sf.prune({ a: undefined, b: { c: undefined, d: 1 }, e: [1] }), { b: { d: 1 }, e: [1] });
});

test('presets: every file listed parses and is a spec; schema/examples are all shipped unchanged', () => {
  const dir = path.join(web, 'presets');
  const index = JSON.parse(fs.readFileSync(path.join(dir, 'index.json'), 'utf8'));
  assert.ok(index.presets.length >= 1);
  for (const p of index.presets) {
    const spec = JSON.parse(fs.readFileSync(path.join(dir, p.file), 'utf8'));
    assert.ok(Number.isInteger(spec.chain.n) && spec.chain.n >= 1, p.file);
    assert.ok(spec.t_end_us > 0, p.file);
  }
  const ex = path.join(src, 'schema', 'examples');
  const listed = new Set(index.presets.map((p) => p.file));
  for (const f of fs.existsSync(ex) ? fs.readdirSync(ex).filter((x) => x.endsWith('.json')) : []) {
    assert.ok(listed.has(f), `schema/examples/${f} is not offered as a preset`);
    // same document (whitespace may differ): cp schema/examples/*.json web/presets/
    assert.deepEqual(JSON.parse(fs.readFileSync(path.join(dir, f), 'utf8')), JSON.parse(fs.readFileSync(path.join(ex, f), 'utf8')), `web/presets/${f} differs from schema/examples/${f}`);
  }
});
