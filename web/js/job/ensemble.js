// An ensemble job's figures over its replicas (results.ensemble, see
// schema/api-v1.md "Ensembles"): the headline figures as mean ± std/√n
// with n of K (n counts the replicas that gave a number), then every
// scalar of every analysis in a table.  Nothing for a single run.

import { el } from '../dom.js';
import { fmt } from '../format.js';

// The headline figures: [label, section, key, unit].
export const HEADLINES = [
  ['τ*', 'erfc_fit', 'tau_star_us', 'µs'],
  ['σ', 'erfc_fit', 'sigma_us', 'µs'],
  ['late K/E', 'energy_partition', 'ke_fraction', ''],
  ['κ_final', 'ke_fluctuation', 'kappa_final', ''],
  ['kT (ML)', 'maxwell_boltzmann', 'kt_j', 'J'],
  ['N kT/2 over ⟨K⟩', 'maxwell_boltzmann', 'ke_ratio', ''],
  ['grain–grain contacts', 'contacts', 'grain_grain_mean', ''],
  ['rebound dwell', 'wall_rebound', 'dwell_us', 'µs'],
];

// Every STAT of the aggregate as [path, stat] in document order: objects
// with "n" and "values" are STATs; other objects and arrays (the DCT's
// grains) are descended with a dotted path ("dct[0].peak_hz").
export function flattenStats(node, path = '', out = []) {
  if (node && typeof node === 'object' && !Array.isArray(node) && 'n' in node && Array.isArray(node.values)) {
    out.push([path, node]);
  } else if (Array.isArray(node)) {
    node.forEach((v, i) => flattenStats(v, `${path}[${i}]`, out));
  } else if (node && typeof node === 'object') {
    for (const [k, v] of Object.entries(node)) flattenStats(v, path ? `${path}.${k}` : k, out);
  }
  return out;
}

// "mean ± stderr" of a number STAT, "k of n true" of a boolean one, or why
// there is none.
export function statText(st) {
  if (!st) return '—';
  if (st.true !== undefined) return `${st.true} of ${st.n} true`;
  if (!(st.n > 0)) return 'no replica gave a number';
  return fmt(st.mean) + (st.stderr !== null && st.stderr !== undefined ? ` ± ${fmt(st.stderr, 2)}` : '');
}

export async function draw(ctx) {
  const ens = ctx.r && ctx.r.ensemble;
  if (!ens || !ens.analyses) return;
  const k = ens.replicas;
  const c = ctx.add(`Ensemble of ${k} replicas`,
    `replica r nudges the middle grain by r·${fmt(ens.perturbation)}·v_ref (${ens.mode}); ± is std/√n over the replicas that gave a number (chaotic spread included); the plots below are replica 0’s (the spec itself)`,
    'ensemble');
  const rows = HEADLINES.map(([label, sec, key, unit]) => {
    const st = ens.analyses[sec] && ens.analyses[sec][key];
    if (!st) return null;
    return el('tr', { 'data-ensemble': `${sec}.${key}` }, el('th', {}, label),
      el('td', { class: 'num', 'data-mean': st.mean ?? '', 'data-stderr': st.stderr ?? '', 'data-n': st.n }, statText(st)),
      el('td', { class: 'unit' }, unit),
      el('td', { class: 'num sub' }, st.std !== null && st.std !== undefined ? `std ${fmt(st.std, 3)}` : ''),
      el('td', { class: 'num sub' }, `n ${st.n} of ${k}`));
  }).filter(Boolean);
  c.body.append(el('table', { class: 'params', id: 'ensemble-headlines' }, el('tbody', {}, rows)));
  const all = flattenStats(ens.analyses);
  c.params.append(el('details', {}, el('summary', {}, `every figure over the replicas (${all.length})`),
    el('table', { class: 'params', id: 'ensemble-all' }, el('tbody', {}, all.map(([p, st]) =>
      el('tr', {}, el('th', {}, p), el('td', { class: 'num' }, statText(st)),
        el('td', { class: 'num sub' }, st.true === undefined && st.std !== null && st.std !== undefined ? `std ${fmt(st.std, 3)}` : ''),
        el('td', { class: 'num sub' }, `n ${st.n} of ${k}`)))))));
}
