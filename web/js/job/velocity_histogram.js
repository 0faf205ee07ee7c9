// The late-window velocity distribution with the Maxwell–Boltzmann fit
// (paper Fig. 6): the curve and the numbers the server stored.

import { pick, curvePlot } from './common.js';

export function draw(ctx) {
  return curvePlot(ctx, 'maxwell_boltzmann', 'Late-window velocity distribution', 'histogram of w = √m·v with the Maxwell–Boltzmann fit (paper Fig. 6)', {
    ylabel: 'p(w) (1/√J)', bars: true,
    params: (s) => [['kT', 'kt_j', pick(s, 'kt_j'), 'J', pick(s, 'kt_stderr_j')], ['kT from moments', 'kt_moment_j', pick(s, 'kt_moment_j'), 'J'],
      ['K = N kT/2', 'ke_from_kt_j', pick(s, 'ke_from_kt_j'), 'J'], ['⟨Σ m v²/2⟩', 'ke_mean_j', pick(s, 'ke_mean_j'), 'J'],
      ['ratio', 'ke_ratio', pick(s, 'ke_ratio'), ''], ['KS statistic', 'ks_statistic', pick(s, 'ks_statistic'), ''], ['R²', 'r2', pick(s, 'r2'), ''],
      ['samples', 'samples', pick(s, 'samples'), '']],
  });
}
