// |v_max|(t) with the erfc fit of Eq. (3) (paper Figs. 3–4).  The data is
// the series (zoomable, decimated keeping peaks); the fitted curve is the
// one the server stored with the fit (curve "erfc_fit": t_us, vmax_mm_us,
// fit_mm_us), drawn at the series' times by linear interpolation between
// its rows — the web evaluates no erfc of its own.

import * as api from '../api.js';
import { el } from '../dom.js';
import { linePlot, addDownloads, column, interpolateAt } from '../plot.js';
import { pick, sectionState, paramTable } from './common.js';

export async function draw(ctx) {
  const { r, base } = ctx;
  const title = '|v_max|(t) and the erfc fit';
  const c = ctx.add(title, 'speed of the fastest grain; v_A·erfc((t − τ*)/σ) + v_B (paper Eq. 3, Figs. 3–4)', 'vmax');
  ctx.used.add('erfc_fit');
  const st = sectionState(r, 'erfc_fit');
  const f = st.section || {};
  const p = { v_a: pick(f, 'v_a_mm_us', 'v_a'), tau_star: pick(f, 'tau_star_us', 'tau_star'), sigma: pick(f, 'sigma_us', 'sigma'), v_b: pick(f, 'v_b_mm_us', 'v_b') };
  const haveFit = st.ok && [p.v_a, p.tau_star, p.sigma, p.v_b].every(Number.isFinite);
  await ctx.guard(c, async () => {
    let fit = null;
    if (haveFit && ctx.curves.includes('erfc_fit')) {
      try {
        const curve = await api.get(`${base}/curves/erfc_fit`);
        const t = column(curve, 't_us'), y = column(curve, 'fit_mm_us');
        if (t && y) fit = { t, y };
      } catch (e) {
        // the data is still worth drawing; say why the line is missing
        c.params.append(el('p', { class: 'notice' }, `The stored fitted curve could not be loaded: ${e.message}`));
      }
    }
    const plot = await linePlot(c.body, {
      xlabel: 't (µs)', ylabel: '|v_max| (mm/µs)', zoomFetch: true,
      series: [{ label: '|v_max|' }].concat(fit ? [{ label: 'erfc fit', color: '#d55e00', width: 2 }] : []),
      load: async (w) => {
        const s = await ctx.loadSeries(w);
        const t = column(s, 't_us'), v = column(s, 'vmax_mm_us');
        if (!t || !v) return null;
        return fit ? [t, v.map(Math.abs), t.map((x) => interpolateAt(fit.t, fit.y, x))] : [t, v.map(Math.abs)];
      },
    });
    if (plot) addDownloads(c.buttons, `${ctx.name}-vmax`, { route: `${base}/series`, query: plot.window, png: ctx.pngOf(c, title) });
  });
  // What the ± is and is not (results.json "uncertainties").
  if (haveFit) c.params.append(el('p', { class: 'note' }, '± accounts for the correlated residuals of this run; it does not include the chaotic spread between trajectories (a kick differing by 1e-6 moves τ* by 3–12 %): run an ensemble ("ensemble": {"replicas": 8} in the spec) or a sweep with replicas for that.'));
  c.params.append(haveFit ? paramTable([
    ['τ*', 'tau_star_us', p.tau_star, 'µs', pick(f.stderr, 'tau_star_us')],
    ['σ', 'sigma_us', p.sigma, 'µs', pick(f.stderr, 'sigma_us')],
    ['R²', 'r2', pick(f, 'r2'), ''],
    ['v_A', 'v_a_mm_us', p.v_a, 'mm/µs', pick(f.stderr, 'v_a_mm_us')],
    ['v_B', 'v_b_mm_us', p.v_b, 'mm/µs', pick(f.stderr, 'v_b_mm_us')],
    ['points', 'points', pick(f, 'points'), ''],
  ]) : el('p', { class: 'notice', 'data-section': 'erfc_fit' }, 'erfc fit ' + (st.why || 'not computed')));
}
