// The late-window velocity distribution with the Maxwell–Boltzmann fit
// (paper Fig. 6): the curve and the numbers the server stored.

import { pick, curvePlot } from './common.js';

export function draw(ctx) {
  return curvePlot(ctx, 'maxwell_boltzmann', 'Late-window velocity distribution', 'histogram of w = √m·v with the Maxwell–Boltzmann fit (paper Fig. 6)', {
    ylabel: 'p(w) (1/√J)', bars: true,
    params: (s) => [['kT (max. likelihood)', 'kt_j', pick(s, 'kt_j'), 'J', pick(s, 'kt_stderr_j')],
      ['kT of the histogram fit (curve)', 'kt_hist_j', pick(s, 'kt_hist_j'), 'J'],
      ['K = N kT/2', 'ke_from_kt_j', pick(s, 'ke_from_kt_j'), 'J'], ['⟨Σ m v²/2⟩', 'ke_mean_j', pick(s, 'ke_mean_j'), 'J', pick(s, 'ke_mean_stderr_j')],
      ['ratio', 'ke_ratio', pick(s, 'ke_ratio'), '', pick(s, 'ke_ratio_stderr')],
      ['consistent with MB (KS and kurtosis, 5 %)', 'consistent', s && s.consistent === true ? 'yes' : s && s.consistent === false ? 'no' : null, ''],
      ['KS D* (5 %: ≤ 0.895)', 'ks_modified', pick(s, 'ks_modified'), ''],
      ['excess kurtosis', 'excess_kurtosis', pick(s, 'excess_kurtosis'), '', pick(s, 'excess_kurtosis_stderr')],
      ['samples', 'samples', pick(s, 'samples'), '']],
  });
}
