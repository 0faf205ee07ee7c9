// One sweep: its state and progress (GET /v1/sweeps/{id} re-read every 2 s
// while not final), Cancel, the table of its points (axis values, ρD,
// ρD_w, each result's replica mean ± stderr with n, the runs' job links), its failed
// runs with their errors, CSV/JSON downloads, and the paper's log–log
// figures that its axes allow (sweep/figures.js says which and why not).

import * as api from '../api.js';
import { el, downloadText } from '../dom.js';
import { fmt } from '../format.js';
import { badge, fmtTime, sweepProgress } from '../widgets.js';
import { FIGURES, isSweepFinal, presentColumns } from '../sweep/figures.js';
import { sweepFigure } from '../sweep/plot.js';
import { claimsFor } from '../sweep/claims.js';

const POLL_MS = 2000;

// "mean ± stderr (n)" of a result cell: the error of the mean — std/√n
// over the n replicas that have the value (chaotic spread included) or,
// with one replica, that run's own stderr (stderr_from "run": its
// correlation in time only); std and median on hover.
export function resultCell(r) {
  if (!r || !(r.n > 0) || r.mean === null) return el('td', { class: 'num empty' }, '—');
  const se = r.stderr !== null && r.stderr !== undefined ? r.stderr : null;
  const from = r.stderr_from === 'run' ? ' (the run’s own error: no chaotic spread)' : r.stderr_from === 'replicas' ? ' (std/√n over the replicas)' : '';
  return el('td', { class: 'num', 'data-mean': r.mean, 'data-stderr': se ?? '', 'data-std': r.std ?? '', 'data-n': r.n,
    title: `stderr ${se === null ? '—' : fmt(se, 2)}${from}; std ${r.std === null || r.std === undefined ? '—' : fmt(r.std, 2)}, median ${fmt(r.median)}, n = ${r.n} replica${r.n === 1 ? '' : 's'}` },
    fmt(r.mean), se !== null ? el('span', { class: 'pm' }, ` ± ${fmt(se, 2)}`) : null,
    el('span', { class: 'n' }, ` (${r.n})`));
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

// The paper's claims for scene beside sweep's values ± errors and whether
// they agree (the rule and claims of `hertzchain report`).
function claimsTable(scene, sweep) {
  const cs = claimsFor(scene, sweep);
  if (!cs.length) return el('p', { class: 'notice' }, scene ? `The paper states no number for the scene ${scene}.` : 'Choose the scene this sweep reproduces to compare it with the paper.');
  return el('table', { class: 'jobs', id: 'claims-table' },
    el('thead', {}, el('tr', {}, ['the paper', 'here', 'agrees (2 errors)'].map((h) => el('th', {}, h)))),
    el('tbody', {}, cs.map((c) => el('tr', { 'data-claim': c.what, 'data-agrees': c.agrees },
      el('td', {}, c.paper),
      el('td', { class: 'num', 'data-value': Number.isFinite(c.x) ? c.x : '', 'data-err': Number.isFinite(c.err) ? c.err : '' },
        Number.isFinite(c.x) ? `${c.what} ${fmt(c.x)}${Number.isFinite(c.err) ? ` ± ${fmt(c.err, 2)}` : ' (no error)'}` : (c.why || 'no value')),
      el('td', { class: c.agrees.startsWith('yes') ? 'agree-yes' : c.agrees.startsWith('no') ? 'agree-no' : '' }, c.agrees)))));
}

// The name of the scene sweep was started from (its request's name is the
// sweep's), or ''; and every scene's name.
async function findScene(sweep) {
  let list = [];
  try { list = (await api.get('/v1/scenes')).scenes || []; } catch { return { scene: '', names: [] }; }
  const names = list.map((s) => s.name);
  for (const s of list) {
    try {
      const full = await api.get(`/v1/scenes/${s.name}`);
      const reqName = full.kind === 'sweep' ? full.body && full.body.name : full.name;
      if (reqName === sweep.name || s.name === sweep.name) return { scene: s.name, names };
    } catch { /* a scene that does not load is not this sweep's */ }
  }
  return { scene: '', names };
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
  const claimsBox = el('div', { id: 'claims-box' });
  const sceneSelect = el('select', { id: 'claims-scene' }, el('option', { value: '' }, '—'));
  const claimsCard = el('section', { class: 'card', id: 'sweep-claims' },
    el('div', { class: 'toolbar' }, el('h3', {}, 'The paper’s claims'), el('label', {}, 'scene ', sceneSelect),
      el('span', { class: 'sub' }, 'each beside this sweep’s value ± its error (std/√n over the replicas, or one run’s own error); agrees when within 2 errors of the paper’s value or range')),
    claimsBox);
  let scene = '';
  sceneSelect.addEventListener('change', () => { scene = sceneSelect.value; claimsBox.replaceChildren(claimsTable(scene, sweep)); });
  main.append(
    el('section', { class: 'card job-head' },
      el('div', { class: 'toolbar' }, title, state, el('div', { class: 'actions' }, cancel)),
      progress, times),
    failedBox,
    el('section', { class: 'card' },
      el('div', { class: 'toolbar' }, el('h3', {}, 'Points'),
        el('span', { class: 'sub' }, 'results: mean ± stderr (n): std/√n over the n replicas that have the value, or with one replica the run’s own error (hover: std, median)'),
        el('div', { class: 'card-buttons actions' },
          dl('CSV', 'the API’s table (format=csv)', async () => downloadText(await api.getText(`/v1/sweeps/${id}`, { format: 'csv' }), `sweep-${id}.csv`, 'text/csv')),
          dl('JSON', 'the sweep object', async () => downloadText(JSON.stringify(await api.get(`/v1/sweeps/${id}`), null, 2), `sweep-${id}.json`, 'application/json')))),
      tableBox),
    claimsCard,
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
    const ens = sweep.replicas > 1 && sweep.runs_per_point === 1;
    times.textContent = `${sweep.n_points} point${sweep.n_points === 1 ? '' : 's'} × ${sweep.replicas} replica${sweep.replicas === 1 ? '' : 's'} = ${ens ? `${sweep.n_runs} ensemble jobs of ${sweep.replicas} replicas` : `${sweep.n_runs} runs`}; axes: ${(sweep.axes || []).join(' × ') || 'a list of specs'}; owner ${sweep.owner}; created ${fmtTime(sweep.created_at)}` +
      (sweep.cancelled_at ? `; cancelled ${fmtTime(sweep.cancelled_at)}` : '');
    cancel.hidden = isSweepFinal(sweep.state) || sweep.state === 'cancelling';
    tableBox.replaceChildren(pointsTable(sweep));
    claimsBox.replaceChildren(claimsTable(scene, sweep));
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
  findScene(sweep).then(({ scene: s, names }) => {
    sceneSelect.replaceChildren(el('option', { value: '' }, '—'), names.map((n) => el('option', { value: n }, n)));
    scene = s;
    sceneSelect.value = s;
    claimsBox.replaceChildren(claimsTable(scene, sweep));
  });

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
