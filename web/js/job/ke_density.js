// The kinetic-energy density map, grain × time (paper Figs. 1, 2, 9).

import * as api from '../api.js';
import { notice, addDownloads } from '../plot.js';
import { heatmap } from '../heatmap.js';

export async function draw(ctx) {
  const { base } = ctx;
  const title = 'Kinetic-energy density, grain × time';
  const c = ctx.add(title, 'KE_i / E on a log colour scale (paper Figs. 1, 2, 9)', 'ke_density');
  await ctx.guard(c, async () => {
    const h = await heatmap(c.body, (w) => api.get(`${base}/ke_density`, w));
    if (!h) { notice(c.body, 'Not recorded: set record.ke_density_every_us to draw this map.'); return; }
    addDownloads(c.buttons, `${ctx.name}-ke-density`, { route: `${base}/ke_density`, query: h.window, png: () => h.canvas });
  });
}
