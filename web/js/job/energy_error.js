// The integrator's energy error E(t)/E0 − 1, with the run's maximum and
// final relative error from results.json.

import { linePlot, addDownloads, column } from '../plot.js';
import { pick, paramTable } from './common.js';

export async function draw(ctx) {
  const { r, base } = ctx;
  const title = 'Energy error';
  const e0 = pick(r.energy, 'initial_j');
  const c = ctx.add(title, 'total_j(t) / E0 − 1: the integrator’s drift', 'energy_error');
  await ctx.guard(c, async () => {
    const plot = await linePlot(c.body, {
      xlabel: 't (µs)', ylabel: 'E(t)/E0 − 1', zoomFetch: true, ySize: 84,
      series: [{ label: 'E/E0 − 1' }],
      load: async (w) => {
        const s = await ctx.loadSeries(w);
        const t = column(s, 't_us'), tot = column(s, 'total_j');
        if (!t || !tot) return null;
        const e = e0 || tot[0];
        return [t, tot.map((x) => x / e - 1)];
      },
    });
    if (plot) addDownloads(c.buttons, `${ctx.name}-energy-error`, { route: `${base}/series`, query: plot.window, png: ctx.pngOf(c, title) });
  });
  c.params.append(paramTable([['max |ΔE/E|', 'max_rel_error', pick(r.energy, 'max_rel_error'), ''], ['final ΔE/E', 'final_rel_error', pick(r.energy, 'final_rel_error'), '']]));
}
