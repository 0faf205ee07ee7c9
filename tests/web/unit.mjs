// Unit checks of the web UI's pure helpers (no browser): the SSE parser,
// the log colour scale and raster binning of the KE density map, the
// interpolation the server's fitted curve is drawn with, readable axis
// ticks, and the presets shipped with the pages.  (The physics the form
// once computed itself — Eq. (2), the erfc, the virial share — is the
// server's now and checked against the paper in tests/daemon/e2e_api.py
// and, as drawn, in e2e.mjs.)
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
const pl = await mod('plot.js');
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

test('the stored fitted curve is drawn at the series times by linear interpolation, nothing outside it', () => {
  const xs = [0, 10, 20, 40], ys = [4, 2, 1, 0.5];
  assert.equal(pl.interpolateAt(xs, ys, 0), 4);
  assert.equal(pl.interpolateAt(xs, ys, 40), 0.5);
  assert.equal(pl.interpolateAt(xs, ys, 5), 3);
  assert.equal(pl.interpolateAt(xs, ys, 30), 0.75);
  assert.equal(pl.interpolateAt(xs, ys, 20), 1);
  assert.equal(pl.interpolateAt(xs, ys, -1), null);
  assert.equal(pl.interpolateAt(xs, ys, 41), null);
  assert.equal(pl.interpolateAt(xs, [4, null, 1, 0.5], 5), null);   // a missing fit value is a gap
  assert.equal(pl.interpolateAt([], [], 0), null);
});

test('axis ticks are readable: each label is its tick, no "0.2e5" forms, distinct labels', () => {
  const u = { scales: { x: { distr: 1 }, y: { distr: 1 } }, axes: [{ scale: 'x' }, { scale: 'y' }] };
  const cases = [
    [[0, 2e4, 4e4, 6e4, 8e4, 1e5], ['0', '20000', '40000', '60000', '80000', '100000']],   // t (µs) of a 0.1 s run
    [[0, 2e-5, 4e-5, 6e-5, 8e-5, 1e-4], ['0', '2e-5', '4e-5', '6e-5', '8e-5', '1e-4']],     // |v_max| (mm/µs)
    [[1e-4, 1.2e-4, 1.4e-4], ['1e-4', '1.2e-4', '1.4e-4']],
    [[0, 5e6, 1e7], ['0', '5e6', '1e7']],
    [[-2e-10, 0, 2e-10], ['-2e-10', '0', '2e-10']],
  ];
  for (const [splits, want] of cases) {
    const got = pl.tickLabels(u, splits, 1);
    assert.deepEqual(got, want);
    got.forEach((t, i) => {
      assert.ok(!/^-?0\.\d*e/.test(t), `${t}: a mantissa below 1`);
      assert.ok(Math.abs(Number(t) - splits[i]) <= 1e-12 * Math.abs(splits[i]), `${t} reads as ${splits[i]}`);
    });
    assert.equal(new Set(got).size, got.length);
  }
  // log axes label the decades only
  const ul = { scales: { x: { distr: 3 }, y: { distr: 3 } }, axes: [{ scale: 'x' }, { scale: 'y' }] };
  assert.deepEqual(pl.tickLabels(ul, [1e-10, 2e-10, 0.01, 1, 100, 1e5], 0), ['1e-10', '', '0.01', '1', '100', '1e5']);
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
