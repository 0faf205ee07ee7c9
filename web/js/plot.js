// A line plot card: uPlot with axis labels carrying units, a header with
// the figure's name, a box of fitted parameters, and download buttons
// (the API's CSV/JSON of the data behind the plot, PNG of the plot).
// Long series are fetched decimated to about one point per pixel; zooming
// (drag on the plot) fetches the finer data of the visible window, and a
// double click goes back to the whole run.

import uPlot from '../vendor/uplot/uPlot.esm.js';
import * as api from './api.js';
import { maxPointsFor } from './colormap.js';
import { el, downloadBlob, downloadText, slug } from './dom.js';

// Colours of the series, in order: readable on white and distinct for the
// common forms of colour blindness (Okabe–Ito).
export const PALETTE = ['#0072b2', '#d55e00', '#009e73', '#cc79a7', '#e69f00', '#56b4e9', '#000000', '#f0e442'];

// A card element holding a plot: head (title, subtitle, buttons), body
// (the plot or a message), foot (parameters).  Returns {card, body, params, buttons}.
export function card(title, subtitle, id) {
  const buttons = el('div', { class: 'card-buttons' });
  const body = el('div', { class: 'card-body' });
  const params = el('div', { class: 'card-params' });
  const c = el('section', { class: 'card plot-card', id: id ? 'plot-' + id : undefined, 'data-plot': id || '' },
    el('header', {}, el('div', {}, el('h3', {}, title), subtitle ? el('p', { class: 'sub' }, subtitle) : null), buttons),
    body, params);
  return { card: c, body, params, buttons };
}

// Put a "not computed" / "no data" note where a plot would be.
export function notice(body, text) {
  body.replaceChildren(el('p', { class: 'notice' }, text));
}

// Buttons that download the data behind a plot from the API (CSV and JSON
// of the current window at full resolution) and a PNG of what is drawn.
// route: API path or null; query(): the window; png(): a canvas or null.
export function addDownloads(buttons, name, { route, query, png, json }) {
  const btn = (label, title, fn) => {
    const b = el('button', { class: 'small', type: 'button', title }, label);
    b.addEventListener('click', async () => {
      b.disabled = true;
      try { await fn(); } catch (e) { alert(`${label}: ${e.message}`); } finally { b.disabled = false; }
    });
    buttons.append(b);
  };
  if (route) {
    btn('CSV', 'data of the visible window, full resolution (format=csv)', async () => {
      downloadText(await api.getText(route, Object.assign({ max_points: 0, format: 'csv' }, query ? query() : {})),
        `${name}.csv`, 'text/csv');
    });
    btn('JSON', 'data of the visible window, full resolution', async () => {
      const body = await api.get(route, Object.assign({ max_points: 0 }, query ? query() : {}));
      downloadText(JSON.stringify(body), `${name}.json`, 'application/json');
    });
  } else if (json) {
    // a curve of an analysis: the API serves it whole, as JSON only
    btn('CSV', 'the curve as CSV', async () => downloadText(columnsToCsv(json()), `${name}.csv`, 'text/csv'));
    btn('JSON', 'the curve as the API serves it', async () => downloadText(JSON.stringify(json()), `${name}.json`, 'application/json'));
  }
  if (png) {
    btn('PNG', 'picture of the plot', async () => {
      const c = png();
      const blob = await new Promise((r) => c.toBlob(r, 'image/png'));
      downloadBlob(blob, `${name}.png`);
    });
  }
}

// CSV of a column-oriented reply: the header row of column names, then one
// row per point (the layout of the API's format=csv).
export function columnsToCsv(reply) {
  const cols = reply.columns, data = reply.data;
  const rows = [cols.join(',')];
  const n = data.length ? data[0].length : 0;
  for (let i = 0; i < n; i++) rows.push(data.map((c) => (c[i] === null ? '' : String(c[i]))).join(','));
  return rows.join('\n') + '\n';
}

// The column called name of a column-oriented API reply, or null.
export function column(reply, name) {
  const i = reply.columns.indexOf(name);
  return i < 0 ? null : reply.data[i];
}

// A PNG-ready canvas of a uPlot: white background, the title, the plot
// canvas (axes and labels are drawn on it) and a legend line of the series.
export function plotImage(u, title) {
  const src = u.ctx.canvas;
  const pad = 34 * (src.width / u.width);
  const out = document.createElement('canvas');
  out.width = src.width;
  out.height = src.height + pad * 1.6;
  const g = out.getContext('2d');
  const k = src.width / u.width;
  g.fillStyle = '#fff';
  g.fillRect(0, 0, out.width, out.height);
  g.fillStyle = '#111';
  g.font = `${14 * k}px system-ui, sans-serif`;
  g.fillText(title, 10 * k, 20 * k);
  g.drawImage(src, 0, pad);
  // legend below the plot
  let x = 10 * k;
  const y = out.height - 10 * k;
  g.font = `${12 * k}px system-ui, sans-serif`;
  u.series.forEach((s, i) => {
    if (i === 0 || !s.show) return;
    const stroke = typeof s.stroke === 'function' ? s.stroke(u, i) : s.stroke;
    g.fillStyle = stroke || '#000';
    g.fillRect(x, y - 8 * k, 14 * k, 3 * k);
    g.fillStyle = '#111';
    g.fillText(s.label, x + 18 * k, y);
    x += (24 + g.measureText(s.label).width / k) * k;
  });
  return out;
}

// Tick labels that keep small and large values readable (uPlot's default
// rounds 3e-9 to "0"): plain numbers in [1e-3, 1e6) — times in µs up to a
// second read as 20000, 100000 — and outside it each tick in exponent form
// with a mantissa in [1, 10) and as many digits as the tick step needs
// (2e-5, 4e-5, 1e-4; 1.2e-4, 1.4e-4), never "0.2e5".
export function tickLabels(u, splits, axisIdx) {
  const scale = u.scales[u.axes[axisIdx]?.scale || (axisIdx === 0 ? 'x' : 'y')];
  if (scale && scale.distr === 3) {
    // log axis: label the decades only (1e-10, 0.01, 1, 100, 1e5)
    return splits.map((v) => {
      if (v === null || !(v > 0)) return '';
      const e = Math.log10(v);
      if (Math.abs(e - Math.round(e)) > 1e-9) return '';
      const k = Math.round(e);
      return k >= -2 && k <= 4 ? String(Number(v.toPrecision(3))) : `1e${k}`;
    });
  }
  const finite = splits.filter((v) => v !== null && Number.isFinite(v));
  const big = Math.max(...finite.map(Math.abs), 0);
  if (big === 0 || (big >= 1e-3 && big < 1e6)) return splits.map((v) => (v === null ? '' : String(Number(v.toPrecision(6)))));
  // the smallest gap between ticks sets the digits a mantissa needs
  let step = Infinity;
  for (let i = 1; i < finite.length; i++) { const d = Math.abs(finite[i] - finite[i - 1]); if (d > 0 && d < step) step = d; }
  const stepExp = Number.isFinite(step) ? Math.floor(Math.log10(step) + 1e-9) : Math.floor(Math.log10(big));
  return splits.map((v) => {
    if (v === null) return '';
    if (v === 0 || Math.abs(v) < step * 1e-6) return '0';
    const digits = Math.min(6, Math.max(1, Math.floor(Math.log10(Math.abs(v)) + 1e-9) - stepExp + 1));
    return v.toExponential(digits - 1).replace(/\.?0+e/, 'e').replace('e+', 'e');
  });
}

// The value of the piecewise-linear curve through (xs[i], ys[i]) (xs
// ascending) at x: null outside [xs[0], xs[last]] or next to a missing y.
// Draws a stored curve (the server's fitted erfc) at a series' times.
export function interpolateAt(xs, ys, x) {
  const n = xs.length;
  if (!(n > 0) || !(x >= xs[0]) || !(x <= xs[n - 1])) return null;
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (xs[mid] <= x) lo = mid; else hi = mid; }
  const y0 = ys[lo], y1 = ys[hi];
  if (y0 === null || y1 === null || !Number.isFinite(y0) || !Number.isFinite(y1)) return null;
  if (xs[hi] === xs[lo]) return y0;
  return y0 + (y1 - y0) * (x - xs[lo]) / (xs[hi] - xs[lo]);
}

// Draw a line plot into body.
//   opts.xlabel, opts.ylabel   axis labels with units
//   opts.series                [{label, color?, width?, dash?, bars?, points?}]
//   opts.load(window)          async (window = {from_us, to_us, max_points} or
//                              {max_points}) → [x, y1, y2, …] arrays
//   opts.zoomFetch             true: zooming refetches finer data
//   opts.ylog, opts.xlog       log axes
//   opts.yRange                fixed [min, max] of the y axis or null
//   opts.height                CSS pixels, default 300
//   opts.draw(u)               extra drawing on top (lines, labels)
// Returns {u, window()} where window() is the visible x range as the API's
// from_us/to_us (empty when zoomed out).
export async function linePlot(body, opts) {
  const width = Math.max(320, body.clientWidth || 800);
  const height = opts.height || 300;
  const full = await opts.load({ max_points: maxPointsFor(width, window.devicePixelRatio) });
  if (!full || !full[0] || full[0].length === 0) {
    notice(body, opts.emptyText || 'No data recorded for this plot.');
    return null;
  }
  body.replaceChildren();
  const state = { zoomed: null, loading: 0, timer: 0, ignoreNext: false };
  const flags = { xlog: !!opts.xlog, ylog: !!opts.ylog };
  const host = el('div', { class: 'plot-host' });
  // log toggles: the paper reads several of these figures on log axes
  const toggle = (key, label) => {
    const c = el('input', { type: 'checkbox', checked: flags[key] });
    c.addEventListener('change', () => { flags[key] = c.checked; state.zoomed = null; build(); });
    return el('label', { class: 'check', title: `${label} on a log scale` }, c, ` log ${label}`);
  };
  body.append(el('div', { class: 'plot-tools' }, toggle('xlog', (opts.xlabel || 'x').split(' ')[0].replace(/[,;:]$/, '')), toggle('ylog', (opts.ylabel || 'y').split(' ')[0].replace(/[,;:]$/, ''))), host);
  body.classList.add('hc-plot');

  // The data as the scales can show it: on a log x axis only rows with
  // x > 0, on a log y axis values <= 0 become gaps.
  const shown = (data) => {
    let d = data;
    if (flags.xlog) {
      const keep = d[0].map((x) => x > 0);
      d = d.map((c) => c.filter((_, i) => keep[i]));
    }
    if (flags.ylog) d = d.map((c, i) => (i === 0 || opts.series[i - 1]?.y2 ? c : c.map((v) => (v > 0 ? v : null))));
    return d;
  };

  const axisFont = '12px system-ui, sans-serif';
  const labelFont = '13px system-ui, sans-serif';
  // uPlot options for the current flags (a fresh object per build: uPlot
  // keeps and changes what it is given).
  const makeOpts = (w) => {
    const series = [{ label: opts.xlabel }].concat(opts.series.map((s, i) => {
      const color = s.color || PALETTE[i % PALETTE.length];
      const o = {
        label: s.label, stroke: color, width: s.width || 1.25, dash: s.dash,
        points: { show: !!s.points, size: 4, fill: color },
        spanGaps: false,
        scale: s.y2 ? 'y2' : 'y',
      };
      if (s.bars) {
        o.paths = uPlot.paths.bars({ size: [1, Infinity], align: 0 });
        o.fill = color + '55';
        o.width = 1;
      }
      return o;
    }));
    const uopts = {
      width: w, height,
      scales: {
        x: { time: false, distr: flags.xlog ? 3 : 1 },
        y: Object.assign({ distr: flags.ylog ? 3 : 1 }, opts.yRange && !flags.ylog ? { range: opts.yRange } : {}),
      },
      axes: [
        { label: opts.xlabel, font: axisFont, labelFont, stroke: '#333', grid: { stroke: '#eee' }, ticks: { stroke: '#ccc' },
          values: tickLabels, labelSize: 20 },
        { label: opts.ylabel, font: axisFont, labelFont, stroke: '#333', grid: { stroke: '#eee' }, ticks: { stroke: '#ccc' },
          values: tickLabels, size: opts.ySize || 78, labelSize: 22 },
      ],
      series,
      legend: { live: true },
      cursor: { drag: { x: true, y: false }, bind: {} },
      hooks: {
        setScale: [(uu, key) => { if (key === 'x' && opts.zoomFetch) onZoom(uu); }],
        draw: opts.draw ? [opts.draw] : [],
      },
    };
    // A double click shows the whole run again (uPlot's own would only
    // autoscale to the finer data of the zoomed window).
    uopts.cursor.bind.dblclick = (uu) => () => {
      state.zoomed = null;
      uu.setData(shown(full), true);
      return null;
    };
    // A second y axis on the right for series of other units (the smoothed
    // power beside the DCT coefficients).
    if (opts.series.some((s) => s.y2)) {
      uopts.scales.y2 = { distr: opts.y2log ? 3 : 1 };
      uopts.axes.push({ scale: 'y2', side: 1, label: opts.y2label || '', font: axisFont, labelFont, stroke: '#8a4b00',
        grid: { show: false }, ticks: { stroke: '#ccc' }, values: tickLabels, size: 78, labelSize: 22 });
    }
    return uopts;
  };

  let u = null;
  // (Re)create the plot for the current flags, showing the whole run.
  function build() {
    const w = u ? u.width : width;
    if (u) u.destroy();
    u = new uPlot(makeOpts(w), shown(full), host);
    body._uplot = u;
  }
  build();

  // Zoomed: fetch the visible window at one point per pixel, unless the full
  // data already is that fine there.
  function onZoom(uu) {
    if (state.ignoreNext) { state.ignoreNext = false; return; }
    const { min, max } = uu.scales.x;
    if (min == null || max == null) return;
    const x0 = full[0][0], x1 = full[0][full[0].length - 1];
    if (min <= x0 && max >= x1) { state.zoomed = null; return; }
    clearTimeout(state.timer);
    state.timer = setTimeout(async () => {
      const seq = ++state.loading;
      body.classList.add('loading');
      try {
        const data = await opts.load({ from_us: min, to_us: max, max_points: maxPointsFor(uu.width, window.devicePixelRatio) });
        if (seq !== state.loading || !data || !data[0].length) return;
        state.zoomed = { min, max };
        uu.batch(() => {
          uu.setData(shown(data), false);
          state.ignoreNext = true;
          uu.setScale('x', { min, max });
        });
      } catch (e) {
        console.warn('zoom fetch failed', e);
      } finally {
        if (seq === state.loading) body.classList.remove('loading');
      }
    }, 200);
  }

  // Follow the card's width.
  const ro = new ResizeObserver(() => {
    const w = Math.max(320, body.clientWidth);
    if (Math.abs(w - u.width) > 4) u.setSize({ width: w, height });
  });
  ro.observe(body);

  return {
    get u() { return u; },
    window: () => (state.zoomed ? { from_us: state.zoomed.min, to_us: state.zoomed.max } : {}),
  };
}

export { slug };
