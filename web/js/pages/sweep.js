// One sweep: its state and progress (GET /v1/sweeps/{id} re-read every 2 s
// while not final), Cancel, the table of its points (axis values, ρD,
// ρD_w, each result's replica mean ± std, the runs' job links), its failed
// runs with their errors, CSV/JSON downloads, and the paper's log–log
// figures that its axes allow (sweep/figures.js says which and why not).

import * as api from '../api.js';
import { el, downloadText } from '../dom.js';
import { fmt } from '../format.js';
import { badge, fmtTime, sweepProgress } from '../widgets.js';
import { FIGURES, isSweepFinal, presentColumns } from '../sweep/figures.js';
import { sweepFigure } from '../sweep/plot.js';

const POLL_MS = 2000;

// "mean ± std" of a result cell (the std only with ≥ 2 replicas).
function resultCell(r) {
  if (!r || !(r.n > 0) || r.mean === null) return el('td', { class: 'num empty' }, '—');
  return el('td', { class: 'num', 'data-mean': r.mean, 'data-std': r.std ?? '', title: `median ${fmt(r.median)}, ${r.n} replica${r.n === 1 ? '' : 's'}` },
    fmt(r.mean), r.std !== null && r.std !== undefined ? el('span', { class: 'pm' }, ` ± ${fmt(r.std, 2)}`) : null);
}

// A value of an axis as the table shows it (material objects as JSON).
function axisText(v) {
  return typeof v === 'object' && v !== null ? JSON.stringify(v) : String(v);
}

// The walls' quantity of a point: one number when both walls agree.
function wallsText(l, r) {
  if (l === null || l === undefined) return r === null || r === undefined ? '—' : `—/${fmt(r)}`;
  return l === r ? fmt(l) : `${fmt(l)}/${fmt(r)}`;
}

// The table of sweep's points.
function pointsTable(sweep) {
  const cols = presentColumns(sweep);
  const head = el('tr', {}, el('th', {}, 'point'),
    (sweep.axes || []).map((a) => el('th', { 'data-axis': a }, a.split('+').join(' + '))),
    el('th', { class: 'num' }, 'N'), el('th', { class: 'num', title: 'ρ·D of a grain–grain contact (Eq. 2)' }, 'ρD (µs²/mm²)'),
    el('th', { class: 'num', title: 'ρ·D_w of the left/right wall contact' }, 'ρD_w (µs²/mm²)'),
    el('th', {}, 'state'), el('th', {}, 'jobs'),
    cols.map((c) => el('th', { class: 'num', 'data-col': c.key, title: c.key }, c.symbol + (c.unit ? ` (${c.unit})` : ''))));
  const body = el('tbody', {}, (sweep.points || []).map((p) => {
    const d = p.derived || {};
    return el('tr', { 'data-point': p.point, 'data-state': p.state },
      el('td', { class: 'num' }, String(p.point)),
      (sweep.axes || []).map((a) => el('td', { class: 'num', 'data-axis': a, 'data-value': JSON.stringify(p.values ? p.values[a] : null) }, axisText(p.values ? p.values[a] : '—'))),
      el('td', { class: 'num' }, d.n ?? '—'),
      el('td', { class: 'num', 'data-rho-d': d.rho_d_us2_mm2 ?? '' }, fmt(d.rho_d_us2_mm2)),
      el('td', { class: 'num', 'data-rho-d-w': JSON.stringify([d.rho_d_w_left_us2_mm2 ?? null, d.rho_d_w_right_us2_mm2 ?? null]) },
        wallsText(d.rho_d_w_left_us2_mm2, d.rho_d_w_right_us2_mm2), d.homogeneous ? el('span', { class: 'tag', title: 'grains and walls of one material' }, 'hom.') : null),
      el('td', {}, badge(p.state)),
      el('td', { class: 'runs' }, (p.runs || []).map((r) => (r.job_id
        ? el('a', { href: `#/job/${r.job_id}`, 'data-job': r.job_id, 'data-replica': r.replica, class: 'run-link state-' + r.state, title: `replica ${r.replica}: ${r.state}` }, `#${r.job_id}`)
        : el('span', { class: 'run-link state-failed', title: r.error || r.state }, r.state)))),
      cols.map((c) => resultCell(p.results && p.results[c.key])));
  }));
  return el('div', { class: 'table-scroll' }, el('table', { class: 'jobs sweep-table', id: 'sweep-table' }, el('thead', {}, head), body));
}

// The failed (or refused) runs with their errors.
function failedCard(sweep) {
  const f = sweep.failed || [];
  if (f.length === 0) return null;
  return el('section', { class: 'card', id: 'sweep-failed' },
    el('h3', {}, `Failed runs (${f.length})`),
    el('table', { class: 'jobs' },
      el('thead', {}, el('tr', {}, ['point', 'replica', 'job', 'state', 'error'].map((h) => el('th', {}, h)))),
      el('tbody', {}, f.map((r) => el('tr', { 'data-failed-point': r.point },
        el('td', { class: 'num' }, String(r.point)), el('td', { class: 'num' }, String(r.replica)),
        el('td', {}, r.job_id ? el('a', { href: `#/job/${r.job_id}` }, `#${r.job_id}`) : '—'),
        el('td', {}, badge(r.state)), el('td', { class: 'err-small' }, r.error || ''))))));
}

export async function sweepPage({ main }, id) {
  let sweep = await api.get(`/v1/sweeps/${id}`);
  const title = el('h2', {});
  const state = el('span', { id: 'sweep-state' });
  const progress = el('div', { id: 'sweep-progress' });
  const times = el('p', { class: 'times' });
  const cancel = el('button', { type: 'button', class: 'danger', id: 'sweep-cancel' }, 'Cancel sweep');
  const dl = (label, title2, fn) => {
    const b = el('button', { type: 'button', class: 'small', 'data-download': label, title: title2 }, label);
    b.addEventListener('click', async () => { b.disabled = true; try { await fn(); } catch (e) { alert(`${label}: ${e.message}`); } b.disabled = false; });
    return b;
  };
  const tableBox = el('div', { id: 'sweep-table-box' });
  const failedBox = el('div');
  const figs = el('div', { class: 'plots', id: 'sweep-figures' });
  const notDrawn = el('ul', { class: 'not-drawn', id: 'sweep-not-drawn' });
  main.append(
    el('section', { class: 'card job-head' },
      el('div', { class: 'toolbar' }, title, state, el('div', { class: 'actions' }, cancel)),
      progress, times),
    failedBox,
    el('section', { class: 'card' },
      el('div', { class: 'toolbar' }, el('h3', {}, 'Points'),
        el('span', { class: 'sub' }, 'results: mean ± sample std over the replicas that have the value (hover: median)'),
        el('div', { class: 'card-buttons actions' },
          dl('CSV', 'the API’s table (format=csv)', async () => downloadText(await api.getText(`/v1/sweeps/${id}`, { format: 'csv' }), `sweep-${id}.csv`, 'text/csv')),
          dl('JSON', 'the sweep object', async () => downloadText(JSON.stringify(await api.get(`/v1/sweeps/${id}`), null, 2), `sweep-${id}.json`, 'application/json')))),
      tableBox),
    el('section', { class: 'card' }, el('h3', {}, 'The paper’s figures across this sweep'),
      el('p', { class: 'sub' }, 'Log–log axes.  Figures whose data the sweep does not have are listed below with the reason.'),
      notDrawn),
    figs);

  cancel.addEventListener('click', async () => {
    cancel.disabled = true;
    try { sweep = await api.post(`/v1/sweeps/${id}/cancel`); render(); } catch (e) { alert(`Cancel: ${e.message}`); }
    cancel.disabled = false;
  });

  let figKey = '';
  // Redraw the page from sweep; the figures only when the results changed.
  function render() {
    title.replaceChildren(`Sweep ${sweep.id}: ${sweep.name || ''}`);
    state.replaceChildren(badge(sweep.state));
    state.dataset.state = sweep.state;
    progress.replaceChildren(sweepProgress(sweep));
    times.textContent = `${sweep.n_points} point${sweep.n_points === 1 ? '' : 's'} × ${sweep.replicas} replica${sweep.replicas === 1 ? '' : 's'} = ${sweep.n_runs} runs; axes: ${(sweep.axes || []).join(' × ') || 'a list of specs'}; owner ${sweep.owner}; created ${fmtTime(sweep.created_at)}` +
      (sweep.cancelled_at ? `; cancelled ${fmtTime(sweep.cancelled_at)}` : '');
    cancel.hidden = isSweepFinal(sweep.state) || sweep.state === 'cancelling';
    tableBox.replaceChildren(pointsTable(sweep));
    failedBox.replaceChildren(failedCard(sweep) || '');
    const key = JSON.stringify([sweep.progress && sweep.progress.done, sweep.fits]);
    if (key === figKey) return;
    figKey = key;
    figs.replaceChildren();
    notDrawn.replaceChildren();
    const width = Math.max(320, (main.clientWidth - 16) / 2 - 42);
    for (const fig of FIGURES) {
      const f = sweepFigure(sweep, fig, width);
      if (f.card) figs.append(f.card);
      else notDrawn.append(el('li', { 'data-not-drawn': fig.id }, el('strong', {}, `${fig.figure} (${fig.what}): `), f.reason));
    }
    if (!figs.children.length && !isSweepFinal(sweep.state)) notDrawn.prepend(el('li', {}, 'The figures appear as points finish.'));
  }
  render();

  let gone = false;
  let timer = 0;
  const poll = async () => {
    if (gone || isSweepFinal(sweep.state)) return;
    try { sweep = await api.get(`/v1/sweeps/${id}`); if (!gone) render(); } catch (e) { if (e.status === 404) return; }
    if (!gone && !isSweepFinal(sweep.state)) timer = setTimeout(poll, POLL_MS);
  };
  timer = setTimeout(poll, POLL_MS);
  return () => { gone = true; clearTimeout(timer); };
}
