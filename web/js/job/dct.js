// DCT spectra of the listed grains' velocities (paper Fig. 10): one card
// per stored curve dct_grain_G, or one saying why there is none.

import { notice } from '../plot.js';
import { fmt } from '../format.js';
import { pick, sectionState, curvePlot } from './common.js';

export async function draw(ctx) {
  const { r, curves } = ctx;
  const dct = curves.filter((n) => /^dct_grain_\d+$/.test(n)).sort((a, b) => Number(a.split('_')[2]) - Number(b.split('_')[2]));
  if (dct.length === 0) {
    const c = ctx.add('DCT spectra', 'discrete cosine transforms of listed grains’ velocities (paper Fig. 10)', 'dct');
    const st = r.dct_status ? sectionState({ dct: r.dct_status }, 'dct') : sectionState(r, 'dct');
    notice(c.body, 'DCT ' + (st.ok ? 'computed, but no spectrum was stored' : st.why + ' (list grains in record.grain_velocities)'));
  }
  const sections = Array.isArray(r.dct) ? r.dct : r.dct && Array.isArray(r.dct.grains) ? r.dct.grains : [];
  for (const cname of dct) {
    const g = Number(cname.split('_')[2]);
    const s = sections.find((x) => x && x.grain === g) || {};
    await curvePlot(ctx, cname, `DCT spectrum of grain ${g}`, 'coefficients of the velocity’s DCT-II, components below the cut removed (paper Fig. 10)', {
      section: s, trim: true, y2: 2,
      params: (q) => [['peak', 'peak_hz', pick(q, 'peak_hz'), 'Hz'],
        ...(q.bands || []).slice(0, 3).map((b, k) => [`band ${k + 1}: ${fmt(b.lo_hz)}–${fmt(b.hi_hz)} Hz, power share`, `bands.${k}.fraction`, b.fraction, '']),
        ['cut', 'cut_hz', pick(q, 'cut_hz'), 'Hz'],
        ['resolution', 'resolution_hz', pick(q, 'resolution_hz'), 'Hz'], ['window', 'window_us', pick(q, 'window_us'), 'µs']],
    });
  }
}
