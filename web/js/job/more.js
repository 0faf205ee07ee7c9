// The figures after the paper's main ones: the velocities of the listed
// grains, the rebound at the far wall (the soft-wall dwell of Fig. 1), the
// Thirumalai–Mountain metric, and any further curve an analysis stored.

import * as api from '../api.js';
import { linePlot, addDownloads } from '../plot.js';
import { pick, sectionState, curvePlot } from './common.js';

async function grainVelocities(ctx) {
  const { spec, base } = ctx;
  if (!(spec.record?.grain_velocities || []).length) return;
  const title = 'Velocities of the listed grains';
  const c = ctx.add(title, 'v_i(t) of record.grain_velocities', 'grain_velocities');
  await ctx.guard(c, async () => {
    const plot = await linePlot(c.body, {
      xlabel: 't (µs)', ylabel: 'v (mm/µs)', zoomFetch: true,
      series: spec.record.grain_velocities.map((g) => ({ label: `grain ${g}` })),
      load: async (w) => {
        const d = await api.get(`${base}/grain_velocities`, w);
        return d.data;
      },
    });
    if (plot) addDownloads(c.buttons, `${ctx.name}-grain-velocities`, { route: `${base}/grain_velocities`, query: plot.window, png: ctx.pngOf(c, title) });
  });
}

async function reboundAndErgodicity(ctx) {
  const { r, curves } = ctx;
  if (sectionState(r, 'wall_rebound').section || curves.includes('wall_rebound')) {
    await curvePlot(ctx, 'wall_rebound', 'Rebound at the far wall', 'force of the far wall during the first reflection of the initial wave; dwell = time above the fraction of its peak', {
      ylabel: 'F (kN)',
      params: (q) => [['dwell', 'dwell_us', pick(q, 'dwell_us'), 'µs'], ['arrival', 'arrival_us', pick(q, 'arrival_us'), 'µs'],
        ['peak at', 'peak_us', pick(q, 'peak_us'), 'µs'], ['peak force', 'peak_force', pick(q, 'peak_force'), 'kN'],
        ['release', 'release_us', pick(q, 'release_us'), 'µs'], ['fraction of peak', 'fraction', pick(q, 'fraction'), '']],
    });
  }
  if (sectionState(r, 'ergodicity').section || curves.includes('ergodicity')) {
    await curvePlot(ctx, 'ergodicity', 'Ergodicity: energy metric Ω(t)', 'Ω(t) = (1/N) Σ [ē_i(t) − ⟨ē(t)⟩]², decaying as t^−exponent for an ergodic chain', {
      ylog: true, xlog: true, ylabel: 'Ω (J²)',
      params: (q) => [['decay exponent', 'exponent', pick(q, 'exponent'), '', pick(q, 'exponent_stderr')],
        ['fit from', 'fit_from_us', pick(q, 'fit_from_us'), 'µs'], ['fit to', 'fit_to_us', pick(q, 'fit_to_us'), 'µs']],
    });
  }
}

// Every stored curve no figure above drew.
async function otherCurves(ctx) {
  for (const cname of ctx.curves) {
    if (ctx.used.has(cname)) continue;
    await curvePlot(ctx, cname, cname.replace(/_/g, ' '), `curve “${cname}” of the analyses`, {});
  }
}

export async function draw(ctx) {
  await grainVelocities(ctx);
  await reboundAndErgodicity(ctx);
  await otherCurves(ctx);
}
