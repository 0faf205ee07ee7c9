// What the job page's figures share: the analysis section helpers, the
// table of fitted parameters, and a figure drawn from a stored curve.
// Every figure module (this folder) exports draw(ctx), ctx being made by
// pages/job.js:
//   ctx.base        "/v1/jobs/ID", the API path of the job
//   ctx.name        the job's name as a file-name slug (downloads)
//   ctx.spec, ctx.r the stored spec and results.json ({} when missing)
//   ctx.curves      the names GET /v1/jobs/ID/curves lists
//   ctx.used        names of curves drawn already (the last figure draws
//                   the rest)
//   ctx.add(title, subtitle, key)  a new plot card on the page
//   ctx.guard(card, fn)            run fn, a failed load noted in the card
//   ctx.pngOf(card, title)         the card's PNG maker
//   ctx.loadSeries(window)         the series, one fetch per window

import * as api from '../api.js';
import { el, slug } from '../dom.js';
import { fmt } from '../format.js';
import { linePlot, addDownloads, notice } from '../plot.js';

// A column name with its unit suffix written out: "t_us" → "t (µs)".
const SYMBOLS = { sigma_k: 'σ_K', kappa: 'κ', omega_j2: 'Ω (J²)', vmax_mm_us: '|v_max| (mm/µs)', fit_mm_us: 'fit (mm/µs)' };

export function prettyColumn(name) {
  if (SYMBOLS[name]) return SYMBOLS[name];
  const units = [['_per_sqrt_j', '1/√J'], ['_mm2_us2', 'mm²/µs²'], ['_mm4_us4', 'mm⁴/µs⁴'], ['_mg_mm_us', 'mg·mm/µs'], ['_j2', 'J²'], ['_sqrt_j', '√J'], ['_mm_us', 'mm/µs'], ['_us', 'µs'], ['_hz', 'Hz'], ['_j', 'J'], ['_mm', 'mm'], ['_kn', 'kN']];
  for (const [suf, u] of units) if (name.endsWith(suf)) return `${name.slice(0, -suf.length).replace(/_/g, ' ')} (${u})`;
  return name.replace(/_/g, ' ');
}

// A DCT spectrum up to where its content ends: the rows up to the last
// frequency whose |coefficient| reaches 1e-3 of the largest, plus a quarter
// more (the full range runs to the Nyquist frequency of the samples, far
// above the bands of a granular chain).  The download keeps every row.
export function trimSpectrum(data) {
  const y = data[1] || [];
  let max = 0;
  for (const v of y) if (Math.abs(v) > max) max = Math.abs(v);
  let last = y.length - 1;
  while (last > 0 && !(Math.abs(y[last]) >= 1e-3 * max)) last--;
  const end = Math.min(y.length, Math.max(16, Math.ceil((last + 1) * 1.25)));
  return data.map((c) => c.slice(0, end));
}

// values / their largest magnitude (unchanged when all are 0).
export function normalise(c) {
  let m = 0;
  for (const v of c) if (Math.abs(v) > m) m = Math.abs(v);
  return m > 0 ? c.map((v) => (v === null ? null : v / m)) : c;
}

// The first of keys that obj has (analysis sections name values with their
// units: "tau_star_us"); undefined when none.
export function pick(obj, ...keys) {
  if (!obj) return undefined;
  for (const k of keys) if (obj[k] !== undefined && obj[k] !== null) return obj[k];
  return undefined;
}

// Whether an analysis section holds valid numbers, and if not why:
// {ok, why}.  A missing section was not selected or does not apply.
export function sectionState(results, key) {
  const s = results && results[key];
  if (s === undefined || s === null) return { ok: false, why: `not computed: the “${key}” analysis was not selected or does not apply to this system` };
  const st = s.status;
  const msg = s.message || (st && typeof st === 'object' ? st.message : '') || s.error || '';
  const ok = st === undefined ? !s.error && s.computed !== false
    : st === 'ok' || st === 0 || st === true || (typeof st === 'object' && (st.code === 0 || st.code === 'ok' || st.ok === true));
  return ok ? { ok: true, section: s } : { ok: false, section: s, why: `not computed: ${msg || (typeof st === 'string' ? st : 'no reason given')}` };
}

// A table of fitted parameters; every value carries data-param and
// data-value (the number as the API gave it) for the tests and for copying.
export function paramTable(rows) {
  return el('table', { class: 'params' }, el('tbody', {}, rows.filter(Boolean).map(([label, key, value, unit, err]) =>
    el('tr', {}, el('th', {}, label),
      el('td', { class: 'num', 'data-param': key, 'data-value': value === undefined || value === null ? '' : String(value) },
        fmt(value) + (err !== undefined && err !== null && Number.isFinite(err) ? ` ± ${fmt(err, 2)}` : '')),
      el('td', { class: 'unit' }, unit || '')))));
}

// A curve of an analysis, columns[0] on x and the rest as lines (bars:
// the second column as a histogram).  Says so when it is missing.
//   o.section   the analysis section to take the parameters from (else
//               the results' section named like the curve)
//   o.params(section) → rows of paramTable
//   o.ylabel, o.xlog, o.ylog, o.bars, o.trim (a DCT spectrum), o.y2 (the
//   column drawn relative to its maximum on a second axis)
export async function curvePlot(ctx, cname, title, subtitle, o) {
  const { r, curves, base } = ctx;
  ctx.used.add(cname);
  const c = ctx.add(title, subtitle, cname);
  const key = cname.startsWith('dct_grain_') ? 'dct' : cname;
  const st = o.section ? { ok: true, section: o.section } : sectionState(r, key);
  if (!curves.includes(cname)) {
    notice(c.body, st.ok ? `The “${cname}” analysis stored no curve.` : `${title}: ${st.why}`);
    return;
  }
  await ctx.guard(c, async () => {
    // curve routes take no query: the whole curve (they are short)
    const reply = await api.get(`${base}/curves/${cname}`);
    const cols = reply.columns || [];
    const plot = await linePlot(c.body, {
      xlabel: prettyColumn(cols[0] || 'x'), ylabel: o.ylabel || prettyColumn(cols[1] || 'y'), xlog: o.xlog, ylog: o.ylog,
      y2label: o.y2 ? `${prettyColumn(cols[o.y2] || '').replace(/ \(.*\)$/, '')} / its maximum` : undefined,
      series: cols.slice(1).map((cn, i) => ({ label: prettyColumn(cn), bars: o.bars && i === 0, width: o.bars && i > 0 ? 2 : undefined,
        y2: o.y2 === i + 1, color: o.y2 === i + 1 ? '#d55e00' : undefined })).map((x, i) => (o.y2 === i + 1 ? Object.assign(x, { label: x.label.replace(/ \(.*\)$/, '') + ' (relative)' }) : x)),
      load: async () => {
        let d = o.trim ? trimSpectrum(reply.data) : reply.data;
        // log axes: only rows with positive values on them
        if (o.xlog || o.ylog) {
          const keep = d[0].map((x, i) => (!o.xlog || x > 0) && (!o.ylog || d[1][i] > 0));
          d = d.map((col) => col.filter((_, i) => keep[i]));
        }
        // the y2 series relative to its maximum: powers of ~1e-20 are
        // below what uPlot's tick steps reach, and the band shape is
        // what Fig. 10 is read for
        if (o.y2) d = d.map((col, i) => (i === o.y2 ? normalise(col) : col));
        return d;
      },
    });
    if (plot) addDownloads(c.buttons, `${ctx.name}-${slug(cname)}`, { json: () => reply, png: ctx.pngOf(c, title) });
  });
  if (o.params && st.ok) c.params.append(paramTable(o.params(st.section)));
  else if (o.params) c.params.append(el('p', { class: 'notice', 'data-section': key }, st.why));
}
