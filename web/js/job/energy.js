// The energy partition: K(t)/E with the virial share p/(p+2), and the
// kinetic-energy fluctuation κ(t) (paper Eqs. 4–5, Fig. 5).  The virial
// share is the server's (results.json energy_partition.virial).

import { el } from '../dom.js';
import { fmt } from '../format.js';
import { linePlot, addDownloads, column } from '../plot.js';
import { pick, sectionState, paramTable, curvePlot } from './common.js';

async function keFraction(ctx) {
  const { r, spec, base } = ctx;
  const title = 'K(t)/E and the virial share';
  const st = sectionState(r, 'energy_partition');
  const s = st.section || {};
  const p = spec.contact_exponent;
  const vir = st.ok ? pick(s, 'virial') : undefined;
  const e0 = pick(r.energy, 'initial_j');
  const c = ctx.add(title, Number.isFinite(vir)
    ? `kinetic energy over the total; virial theorem p/(p+2) = ${fmt(vir)} for p = ${fmt(p)}`
    : `kinetic energy over the total; the virial share p/(p+2) (p = ${fmt(p)}) comes with the energy_partition analysis`, 'ke_fraction');
  await ctx.guard(c, async () => {
    const plot = await linePlot(c.body, {
      xlabel: 't (µs)', ylabel: 'K / E', zoomFetch: true,
      series: [{ label: 'K/E' }].concat(Number.isFinite(vir) ? [{ label: `virial ${fmt(vir)}`, color: '#d55e00', width: 2, dash: [6, 4] }] : []),
      load: async (w) => {
        const d = await ctx.loadSeries(w);
        const t = column(d, 't_us'), k = column(d, 'kinetic_j'), tot = column(d, 'total_j');
        if (!t || !k) return null;
        const e = e0 || (tot && tot[0]);
        return [t, k.map((x) => x / e)].concat(Number.isFinite(vir) ? [t.map(() => vir)] : []);
      },
    });
    if (plot) addDownloads(c.buttons, `${ctx.name}-ke-fraction`, { route: `${base}/series`, query: plot.window, png: ctx.pngOf(c, title) });
  });
  c.params.append(st.ok ? paramTable([
    ['late-window ⟨K/E⟩', 'ke_fraction', pick(s, 'ke_fraction'), '', pick(s, 'ke_fraction_std')],
    ['virial p/(p+2)', 'virial', pick(s, 'virial'), ''],
    ['deviation', 'deviation', pick(s, 'deviation'), ''],
    ['late window from', 'late_start_us', pick(s, 'late_start_us'), 'µs'],
  ]) : el('p', { class: 'notice', 'data-section': 'energy_partition' }, 'energy partition ' + st.why));
}

function kappa(ctx) {
  return curvePlot(ctx, 'ke_fluctuation', 'Kinetic-energy fluctuation κ(t)', 'σ_K over intervals τ and their running mean κ (paper Eq. 5, Fig. 5)', {
    ylabel: 'σ_K, κ (relative to ⟨K⟩_v)', xlog: false,
    params: (s) => [['τ', 'interval_us', pick(s, 'interval_us'), 'µs'], ['κ(t → end)', 'kappa_final', pick(s, 'kappa_final'), ''],
      ['σ_K, last interval', 'sigma_k_final', pick(s, 'sigma_k_final'), ''], ['⟨K⟩_v', 'virial_ke_j', pick(s, 'virial_ke_j'), 'J'],
      ['intervals', 'intervals', pick(s, 'intervals'), '']],
  });
}

export async function draw(ctx) {
  await keFraction(ctx);
  await kappa(ctx);
}
