// One of the paper's across-sweep figures as a log–log uPlot card: the
// points' replica means as markers with ±1 stderr error bars (drawn on the
// canvas by a draw hook), the server's fitted power law as a line with its
// exponent ± error, and for Fig. 5 the paper's N^-1/2 as a dashed
// reference.  CSV of the figure's points and a PNG of the plot.

import uPlot from '../../vendor/uplot/uPlot.esm.js';
import { el, downloadBlob, downloadText, slug } from '../dom.js';
import { card, PALETTE, plotImage } from '../plot.js';
import { figureData, fitAt, referenceAt, fitText, figureCsv } from './figures.js';

const FIT_COLOR = '#000000';

// Tick labels of a log axis: the decades, and when the axis spans less
// than two decades also 2× and 5× (plot.js's tickLabels shows decades only,
// which leaves a figure within one decade unlabelled).
export function logTickLabels(u, splits, axisIdx) {
  const sc = u.scales[axisIdx === 0 ? 'x' : 'y'];
  const span = sc && sc.min > 0 ? Math.log10(sc.max / sc.min) : 99;
  const mantissas = span < 2 ? [1, 2, 5] : [1];
  return splits.map((v) => {
    if (v === null || !(v > 0)) return '';
    const e = Math.floor(Math.log10(v) + 1e-9);
    const m = v / 10 ** e;
    if (!mantissas.some((k) => Math.abs(m - k) < 1e-6 * k)) return '';
    return e >= -2 && e <= 4 ? String(Number(v.toPrecision(3))) : `${Math.round(m)}e${e}`;
  });
}
const REF_COLOR = '#7a7a7a';

// A card of figure fig for sweep, or {card: null, reason} when the sweep
// lacks its data.  Returns {card, u?, reason?}.
export function sweepFigure(sweep, fig, width) {
  const data = figureData(sweep, fig);
  if (!data.ok) return { card: null, reason: data.reason };
  const c = card(`${fig.figure}: ${fig.what}`, 'markers: mean over replicas, bars: ±1 stderr (std/√n over the replicas, or one run’s own error); line: the server’s power-law fit (through the per-point medians)', fig.id);
  c.card.classList.add('sweep-fig');

  // One x column for every series: the points' x and the fit's ends.
  const allRows = data.groups.flatMap((g) => g.rows);
  const xs = [...new Set(allRows.map((r) => r.x))].sort((a, b) => a - b);
  const cols = [xs];
  const series = [{ label: fig.xlabel }];
  data.groups.forEach((g, gi) => {
    const y = xs.map((x) => { const r = g.rows.find((q) => q.x === x); return r ? r.mean : null; });
    cols.push(y);
    const color = PALETTE[gi % PALETTE.length];
    series.push({ label: g.label, stroke: color, width: 0, paths: () => null,
      points: { show: true, size: 8, fill: color, stroke: color, width: 1 } });
  });
  // a power law is a straight line on log–log axes: its values at the
  // data's x joined by segments are the exact curve
  const fitCol = xs.map((x) => fitAt(data.fit, x));
  if (fitCol.some((v) => v !== null)) {
    cols.push(fitCol);
    series.push({ label: `fit ∝ x^${Number(data.fit.exponent.toPrecision(3))}`, stroke: FIT_COLOR, width: 1.5, points: { show: false }, spanGaps: true });
  }
  if (fig.ref !== undefined) {
    cols.push(xs.map((x) => referenceAt(allRows, fig.ref, x)));
    series.push({ label: fig.refLabel, stroke: REF_COLOR, width: 1.5, dash: [6, 4], points: { show: false }, spanGaps: true });
  }

  // Error bars of each group's rows: mean ± stderr, clipped to the plot area
  // (a lower end at or below 0 cannot be shown on a log axis).
  const drawBars = (u) => {
    const g = u.ctx;
    const { left, top, width: w, height: h } = u.bbox;
    g.save();
    g.beginPath();
    g.rect(left, top, w, h);
    g.clip();
    g.lineWidth = 1.5 * devicePixelRatio;
    const cap = 4 * devicePixelRatio;
    data.groups.forEach((grp, gi) => {
      if (!u.series[gi + 1].show) return;
      g.strokeStyle = PALETTE[gi % PALETTE.length];
      for (const r of grp.rows) {
        if (!(r.stderr > 0)) continue;
        const px = u.valToPos(r.x, 'x', true);
        const hi = u.valToPos(r.mean + r.stderr, 'y', true);
        const lo = r.mean - r.stderr > 0 ? u.valToPos(r.mean - r.stderr, 'y', true) : top + h;
        g.beginPath();
        g.moveTo(px, lo); g.lineTo(px, hi);
        g.moveTo(px - cap, hi); g.lineTo(px + cap, hi);
        if (r.mean - r.stderr > 0) { g.moveTo(px - cap, lo); g.lineTo(px + cap, lo); }
        g.stroke();
      }
    });
    g.restore();
  };

  // the error bars must fit on the y scale too
  let ymin = Infinity, ymax = -Infinity;
  for (const r of allRows) {
    ymin = Math.min(ymin, r.mean, r.stderr > 0 && r.mean - r.stderr > 0 ? r.mean - r.stderr : r.mean);
    ymax = Math.max(ymax, r.mean + (r.stderr > 0 ? r.stderr : 0));
  }
  for (const col of cols.slice(1 + data.groups.length)) for (const v of col) if (v > 0) { ymin = Math.min(ymin, v); ymax = Math.max(ymax, v); }
  // Whole decades: uPlot's log ticks start at the scale's minimum, so a
  // minimum off a power of ten would put ticks at unround values.  A point
  // within 5 % of a decade (in log) gets one more decade of room.
  const logRange = (lo, hi) => {
    let a = Math.floor(Math.log10(lo)), b = Math.ceil(Math.log10(hi));
    if (Math.log10(lo) - a < 0.05) a -= 1;
    if (b - Math.log10(hi) < 0.05) b += 1;
    return [10 ** a, 10 ** b];
  };
  const xr = logRange(xs[0], xs[xs.length - 1]);
  const yr = logRange(ymin, ymax);
  const axisFont = '12px system-ui, sans-serif';
  const labelFont = '13px system-ui, sans-serif';
  const host = el('div', { class: 'plot-host' });
  c.body.append(host);
  c.body.classList.add('hc-plot', 'sweep-plot');
  const u = new uPlot({
    width: Math.max(320, width), height: 300,
    scales: { x: { time: false, distr: 3, range: () => xr }, y: { distr: 3, range: () => yr } },
    axes: [
      { label: fig.xlabel, font: axisFont, labelFont, stroke: '#333', grid: { stroke: '#eee' }, ticks: { stroke: '#ccc' }, values: logTickLabels, labelSize: 20 },
      { label: fig.ylabel, font: axisFont, labelFont, stroke: '#333', grid: { stroke: '#eee' }, ticks: { stroke: '#ccc' }, values: logTickLabels, size: 70, labelSize: 22 },
    ],
    series, legend: { live: false }, cursor: { drag: { x: false, y: false } },
    hooks: { draw: [drawBars] },
  }, cols, host);
  c.body._uplot = u;

  c.params.append(el('span', { class: 'fit-text', 'data-fit': fig.fit,
    'data-exponent': data.fit && data.fit.computed ? data.fit.exponent : '',
    'data-stderr': data.fit && data.fit.computed ? data.fit.exponent_stderr : '' }, `Fit: ${fitText(data.fit)}`));
  if (data.groups.some((g) => / = |^set \d|, set \d/.test(g.label))) {
    c.params.append(el('span', { class: 'sub' }, 'The fit takes the points of every series together: sweep one figure’s axis at a time for the paper’s fit.'));
  }
  if (fig.ref !== undefined) c.params.append(el('span', { class: 'sub' }, `dashed: slope ${fig.ref} through the points’ geometric centre`));

  const name = `sweep-${sweep.id}-${fig.id}-${slug(fig.what)}`;
  const btn = (label, title, fn) => {
    const b = el('button', { class: 'small', type: 'button', title }, label);
    b.addEventListener('click', fn);
    c.buttons.append(b);
  };
  btn('CSV', 'the points and the fit of this figure', () => downloadText(figureCsv(fig, data), `${name}.csv`, 'text/csv'));
  btn('PNG', 'picture of the plot', async () => {
    // the picture carries the fitted exponent, as the card's foot does
    const fitNote = data.fit && data.fit.computed
      ? `, exponent ${Number(data.fit.exponent.toPrecision(3))} ± ${Number(data.fit.exponent_stderr.toPrecision(2))}` : '';
    const img = plotImage(u, `${fig.figure}: ${fig.what} (sweep ${sweep.id})${fitNote}`);
    const blob = await new Promise((r) => img.toBlob(r, 'image/png'));
    downloadBlob(blob, `${name}.png`);
  });
  return { card: c.card, u };
}
