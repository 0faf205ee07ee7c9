// Contacts and the walls: grain–grain / grain–wall contacts in compression
// (paper Figs. 7a, c) and the cumulative wall impulse with the late-window
// linear fit the server made (Figs. 7b, d and 8), drawn from the fitted
// curves it stored (wall_impulse_left/right: t_us, impulse_mg_mm_us,
// fit_mg_mm_us) over the window it fitted.

import * as api from '../api.js';
import { el } from '../dom.js';
import { linePlot, addDownloads, column, interpolateAt } from '../plot.js';
import { pick, sectionState, paramTable } from './common.js';

async function contacts(ctx) {
  const { r, base } = ctx;
  const title = 'Contacts';
  const c = ctx.add(title, 'grain–grain and grain–wall contacts in compression (δ > 0) (paper Fig. 7a, c)', 'contacts');
  await ctx.guard(c, async () => {
    const plot = await linePlot(c.body, {
      xlabel: 't (µs)', ylabel: 'contacts', zoomFetch: true,
      series: [{ label: 'grain–grain' }, { label: 'grain–wall' }],
      load: async (w) => {
        const s = await ctx.loadSeries(w);
        const t = column(s, 't_us'), gg = column(s, 'contacts_grain_grain'), gw = column(s, 'contacts_grain_wall');
        return t && gg && gw ? [t, gg, gw] : null;
      },
    });
    if (plot) addDownloads(c.buttons, `${ctx.name}-contacts`, { route: `${base}/series`, query: plot.window, png: ctx.pngOf(c, title) });
  });
  const st = sectionState(r, 'contacts');
  const s = st.section || {};
  c.params.append(st.ok ? paramTable([
    ['late ⟨grain–grain⟩', 'grain_grain_mean', pick(s, 'grain_grain_mean'), '', pick(s, 'grain_grain_std')],
    ['late ⟨grain–wall⟩', 'grain_wall_mean', pick(s, 'grain_wall_mean'), '', pick(s, 'grain_wall_std')],
    ['late window from', 'late_start_us', pick(s, 'late_start_us'), 'µs'],
  ]) : el('p', { class: 'notice', 'data-section': 'contacts' }, 'contacts ' + st.why));
}

async function wallImpulse(ctx) {
  const { r, base } = ctx;
  const title = 'Cumulative wall impulse';
  const c = ctx.add(title, 'I(t) = ∫F dt on each wall, with the late-window linear fit (paper Figs. 7b, d and 8)', 'wall_impulse');
  ctx.used.add('wall_impulse_left');
  ctx.used.add('wall_impulse_right');
  const st = sectionState(r, 'wall_impulse');
  const s = st.section || {};
  const side = (k) => (s[k] && s[k].present !== false && Number.isFinite(pick(s[k], 'slope')) ? s[k] : null);
  const L = st.ok ? side('left') : null, R = st.ok ? side('right') : null;
  const lateFrom = pick(s, 'late_start_us') ?? r.late_start_us;
  await ctx.guard(c, async () => {
    // the stored fit line of each wall that has one
    const fitOf = async (q, side) => {
      if (!q || !ctx.curves.includes(`wall_impulse_${side}`)) return null;
      const curve = await api.get(`${base}/curves/wall_impulse_${side}`);
      const t = column(curve, 't_us'), y = column(curve, 'fit_mg_mm_us');
      return t && y ? { t, y } : null;
    };
    const fits = [await fitOf(L, 'left'), await fitOf(R, 'right')];
    const extra = [];
    if (fits[0]) extra.push({ label: 'left fit', color: '#56b4e9', width: 2, dash: [6, 4] });
    if (fits[1]) extra.push({ label: 'right fit', color: '#e69f00', width: 2, dash: [6, 4] });
    const plot = await linePlot(c.body, {
      xlabel: 't (µs)', ylabel: 'I (mg·mm/µs = mN·s)', zoomFetch: true,
      series: [{ label: 'left wall' }, { label: 'right wall' }].concat(extra),
      load: async (w) => {
        const d = await ctx.loadSeries(w);
        const t = column(d, 't_us'), il = column(d, 'impulse_left'), ir = column(d, 'impulse_right');
        if (!t || !il || !ir) return null;
        // the server's line over the window it fitted
        const line = (f) => t.map((x) => (lateFrom === undefined || x >= lateFrom ? interpolateAt(f.t, f.y, x) : null));
        return [t, il, ir].concat(fits.filter(Boolean).map(line));
      },
    });
    if (plot) addDownloads(c.buttons, `${ctx.name}-wall-impulse`, { route: `${base}/series`, query: plot.window, png: ctx.pngOf(c, title) });
  });
  const rows = [];
  for (const [lab, q, k] of [['left', L, 'left'], ['right', R, 'right']]) {
    if (!q) continue;
    rows.push([`${lab}: slope dI/dt`, `${k}.slope`, pick(q, 'slope'), 'kN (mean force)', pick(q, 'slope_stderr')],
      [`${lab}: R²`, `${k}.r2`, pick(q, 'r2'), ''],
      [`${lab}: ⟨δ^3/2⟩`, `${k}.overlap_32`, pick(q, 'overlap_32'), 'mm^1.5'],
      [`${lab}: D_w`, `${k}.d_w`, pick(q, 'd_w'), 'mm·µs²/mg']);
  }
  c.params.append(rows.length ? paramTable(rows) : el('p', { class: 'notice', 'data-section': 'wall_impulse' }, 'wall impulse ' + (st.ok ? 'not computed: no wall is present' : st.why)));
}

export async function draw(ctx) {
  await contacts(ctx);
  await wallImpulse(ctx);
}
