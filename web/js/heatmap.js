// The kinetic-energy density map (paper Figs. 1, 2, 9): grain (vertical,
// grain 1 at the bottom) against time (horizontal), colour = KE_i/E on a log
// scale, with a colour bar that states its range.  Drawn on a canvas
// (uPlot has no heatmaps).  Drag across the map to zoom in time (the finer
// rows of that window are fetched); double click for the whole run.

import { viridis, logRange, logPosition, decadeTicks, rasterize, linearTicks, powerOfTen, maxPointsFor } from './colormap.js';
import { fmt } from './format.js';
import { el } from './dom.js';

const MARGIN = { left: 58, right: 118, top: 12, bottom: 46 };

// Draw the map of a ke_density reply into body.  load(window) fetches a
// reply ({columns: ["t_us","g1"…], data}) for {from_us, to_us, max_points}.
// Returns {canvas, range, window()} or null when there are no rows.
export async function heatmap(body, load, { height = 380 } = {}) {
  const cssW = Math.max(420, body.clientWidth || 800);
  const plotW = cssW - MARGIN.left - MARGIN.right;
  const dpr = Math.max(1, window.devicePixelRatio || 1);
  const full = await load({ max_points: maxPointsFor(plotW, dpr) });
  if (!full || !full.data || !full.data[0] || full.data[0].length === 0) return null;

  const canvas = el('canvas', { class: 'heatmap', width: Math.round(cssW * dpr), height: Math.round(height * dpr) });
  canvas.style.width = cssW + 'px';
  canvas.style.height = height + 'px';
  const tip = el('div', { class: 'heat-tip', hidden: true });
  const caption = el('p', { class: 'colorbar-range' });
  const wrap = el('div', { class: 'heat-wrap' }, canvas, tip);
  body.replaceChildren(wrap, caption);
  body.classList.add('hc-heatmap');

  // The colour range belongs to the whole run so that zooming keeps the
  // colours comparable.
  const grains = full.data.slice(1);
  const range = logRange((function* () { for (const c of grains) yield* c; })());
  const ngr = grains.length;
  const state = { reply: full, t0: full.data[0][0], t1: full.data[0][full.data[0].length - 1], zoomed: false, drag: null };
  if (state.t1 <= state.t0) state.t1 = state.t0 + 1;

  canvas.dataset.lo = range ? String(range.lo) : '';
  canvas.dataset.hi = range ? String(range.hi) : '';
  caption.dataset.lo = canvas.dataset.lo;
  caption.dataset.hi = canvas.dataset.hi;
  caption.textContent = range
    ? `Colour: log₁₀(KE_i/E) from ${fmt(range.lo)} to ${fmt(range.hi)} (${ngr} grains, ${full.total_points ?? full.data[0].length} rows recorded${full.decimated ? ', shown min/max-decimated' : ''}). Drag to zoom in time, double-click for the whole run.`
    : 'Every grain is at rest in this window: no kinetic energy to show.';

  const g = canvas.getContext('2d');
  const ph = height - MARGIN.top - MARGIN.bottom;

  function draw() {
    const { reply, t0, t1 } = state;
    canvas.dataset.t0 = String(t0);   // the window shown, for tests and the tip
    canvas.dataset.t1 = String(t1);
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = '#fff';
    g.fillRect(0, 0, cssW, height);
    // the map, one image row per grain
    const wpx = Math.round(plotW * dpr);
    const cols = reply.data.slice(1);
    const raster = rasterize(reply.data[0], cols, t0, t1, wpx);
    const img = new ImageData(wpx, ngr);
    for (let gi = 0; gi < ngr; gi++) {
      const row = ngr - 1 - gi;            // grain 1 at the bottom
      for (let x = 0; x < wpx; x++) {
        const v = raster[gi * wpx + x];
        const k = (row * wpx + x) * 4;
        if (Number.isNaN(v)) { img.data[k + 3] = 0; continue; }
        const [r, gg, b] = range ? viridis(logPosition(v, range)) : viridis(0);
        img.data[k] = r; img.data[k + 1] = gg; img.data[k + 2] = b; img.data[k + 3] = 255;
      }
    }
    const off = document.createElement('canvas');
    off.width = wpx; off.height = ngr;
    off.getContext('2d').putImageData(img, 0, 0);
    g.imageSmoothingEnabled = false;
    g.drawImage(off, MARGIN.left, MARGIN.top, plotW, ph);
    g.strokeStyle = '#333';
    g.lineWidth = 1;
    g.strokeRect(MARGIN.left + 0.5, MARGIN.top + 0.5, plotW - 1, ph - 1);

    // axes
    g.fillStyle = '#222';
    g.font = '12px system-ui, sans-serif';
    g.textAlign = 'center';
    g.textBaseline = 'top';
    for (const t of linearTicks(t0, t1, Math.max(3, Math.floor(plotW / 90)))) {
      const x = MARGIN.left + ((t - t0) / (t1 - t0)) * plotW;
      g.fillRect(Math.round(x), MARGIN.top + ph, 1, 5);
      g.fillText(fmt(t), x, MARGIN.top + ph + 7);
    }
    g.font = '13px system-ui, sans-serif';
    g.fillText('t (µs)', MARGIN.left + plotW / 2, MARGIN.top + ph + 26);
    g.font = '12px system-ui, sans-serif';
    g.textAlign = 'right';
    g.textBaseline = 'middle';
    const rowH = ph / ngr;
    for (const gi of linearTicks(1, ngr, Math.max(2, Math.floor(ph / 40)))) {
      if (gi < 1 || gi > ngr || gi !== Math.round(gi)) continue;
      const y = MARGIN.top + ph - (gi - 0.5) * rowH;
      g.fillRect(MARGIN.left - 5, Math.round(y), 5, 1);
      g.fillText(String(gi), MARGIN.left - 8, y);
    }
    g.save();
    g.translate(16, MARGIN.top + ph / 2);
    g.rotate(-Math.PI / 2);
    g.textAlign = 'center';
    g.font = '13px system-ui, sans-serif';
    g.fillText('grain i', 0, 0);
    g.restore();

    // colour bar
    const bx = MARGIN.left + plotW + 22, bw = 16;
    for (let y = 0; y < ph; y++) {
      const [r, gg, b] = viridis(1 - y / (ph - 1));
      g.fillStyle = `rgb(${r},${gg},${b})`;
      g.fillRect(bx, MARGIN.top + y, bw, 1.5);
    }
    g.strokeStyle = '#333';
    g.strokeRect(bx + 0.5, MARGIN.top + 0.5, bw - 1, ph - 1);
    g.fillStyle = '#222';
    g.textAlign = 'left';
    g.textBaseline = 'middle';
    if (range) {
      const y = (v) => MARGIN.top + ph - logPosition(v, range) * ph;
      for (const v of decadeTicks(range.lo, range.hi, 8)) {
        g.fillRect(bx + bw, Math.round(y(v)), 4, 1);
        g.fillText(powerOfTen(Math.round(Math.log10(v))), bx + bw + 6, y(v));
      }
    }
    g.save();
    g.translate(cssW - 12, MARGIN.top + ph / 2);
    g.rotate(-Math.PI / 2);
    g.textAlign = 'center';
    g.font = '13px system-ui, sans-serif';
    g.fillText('KE_i / E (log scale)', 0, 0);
    g.restore();

    // selection while dragging
    if (state.drag && state.drag.x1 !== undefined) {
      const a = Math.min(state.drag.x0, state.drag.x1), b = Math.max(state.drag.x0, state.drag.x1);
      g.fillStyle = 'rgba(255,255,255,0.25)';
      g.fillRect(a, MARGIN.top, b - a, ph);
      g.strokeStyle = '#fff';
      g.strokeRect(a + 0.5, MARGIN.top + 0.5, b - a, ph - 1);
    }
  }

  const tOf = (x) => state.t0 + ((x - MARGIN.left) / plotW) * (state.t1 - state.t0);
  const inPlot = (x, y) => x >= MARGIN.left && x <= MARGIN.left + plotW && y >= MARGIN.top && y <= MARGIN.top + ph;
  const pos = (ev) => { const r = canvas.getBoundingClientRect(); return [ev.clientX - r.left, ev.clientY - r.top]; };

  canvas.addEventListener('mousedown', (ev) => {
    const [x, y] = pos(ev);
    if (inPlot(x, y)) state.drag = { x0: x };
  });
  canvas.addEventListener('mousemove', (ev) => {
    const [x, y] = pos(ev);
    if (state.drag) { state.drag.x1 = Math.max(MARGIN.left, Math.min(MARGIN.left + plotW, x)); draw(); }
    if (!inPlot(x, y)) { tip.hidden = true; return; }
    const t = tOf(x);
    const gi = Math.min(ngr, Math.max(1, Math.ceil((MARGIN.top + ph - y) / (ph / ngr))));
    // the nearest recorded row at or before t
    const ts = state.reply.data[0];
    let lo = 0, hi = ts.length - 1;
    while (lo < hi) { const m = (lo + hi + 1) >> 1; if (ts[m] <= t) lo = m; else hi = m - 1; }
    tip.hidden = false;
    tip.textContent = `t = ${fmt(ts[lo])} µs, grain ${gi}: KE/E = ${fmt(state.reply.data[gi][lo])}`;
    tip.style.left = Math.min(x + 12, cssW - 220) + 'px';
    tip.style.top = (y + 12) + 'px';
  });
  canvas.addEventListener('mouseleave', () => { tip.hidden = true; });
  window.addEventListener('mouseup', async () => {
    const d = state.drag;
    state.drag = null;
    if (!d || d.x1 === undefined || Math.abs(d.x1 - d.x0) < 5) { draw(); return; }
    const a = tOf(Math.min(d.x0, d.x1)), b = tOf(Math.max(d.x0, d.x1));
    await show(a, b);
  });
  canvas.addEventListener('dblclick', () => {
    state.reply = full;
    state.t0 = full.data[0][0];
    state.t1 = Math.max(full.data[0][full.data[0].length - 1], state.t0 + 1);
    state.zoomed = false;
    draw();
  });

  // Fetch and show the window [a, b] µs at one row per device pixel.
  async function show(a, b) {
    tip.hidden = true;   // it describes the old window
    body.classList.add('loading');
    try {
      const reply = await load({ from_us: a, to_us: b, max_points: maxPointsFor(plotW, dpr) });
      if (reply && reply.data[0].length) {
        state.reply = reply;
        state.t0 = a; state.t1 = b; state.zoomed = true;
      }
    } finally {
      body.classList.remove('loading');
      draw();
    }
  }

  draw();
  return {
    canvas, range,
    window: () => (state.zoomed ? { from_us: state.t0, to_us: state.t1 } : {}),
  };
}
