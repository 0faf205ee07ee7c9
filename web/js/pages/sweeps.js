// The Sweeps page: the user's sweeps (newest first) with state and
// progress, re-read every 2 s while any is not final, with Cancel; the
// paper's scenes (GET /v1/scenes) each started with one click; and a form
// for a sweep of one's own: a base spec (JSON, from the new-job presets or
// a job's stored spec, also #/sweeps?from=JOB) and axes (dotted paths
// moving together + their values).  A server error is shown at the field
// its JSON pointer names.

import * as api from '../api.js';
import { el } from '../dom.js';
import { badge, fmtTime, sweepProgress, showFieldError, loadPresets } from '../widgets.js';
import { isSweepFinal, parseAxisPaths, parseAxisValues } from '../sweep/figures.js';

const REFRESH_MS = 2000;

// The form of a sweep of one's own.  Returns the <form>.
function sweepForm(presets, fromId) {
  const banner = el('div', { class: 'banner', id: 'sweep-banner', hidden: true });
  const name = el('input', { type: 'text', id: 'sweep-name', 'data-pointer': '/name', size: 30, placeholder: 'wall softness' });
  const base = el('textarea', { id: 'sweep-base', rows: 12, spellcheck: 'false', 'data-pointer': '/base' });
  base.value = JSON.stringify({ chain: { n: 38, material: 'stainless_steel' }, walls: { left: { d_prefactor: 19 }, right: { d_prefactor: 19 } },
    t_end_us: 20000, tolerance: 1e-6 }, null, 2);
  const replicas = el('input', { type: 'text', id: 'sweep-replicas', 'data-pointer': '/replicas', value: '1', size: 4, inputmode: 'numeric' });
  const mode = el('select', { id: 'sweep-replica-mode', 'data-pointer': '/replica_mode' },
    el('option', { value: 'nudge' }, 'nudge (grain (n+1)/2 by k·ε·v_ref)'),
    el('option', { value: 'scale' }, 'scale (every kick by 1 + k·ε)'));
  const eps = el('input', { type: 'text', id: 'sweep-eps', 'data-pointer': '/replica_perturbation', value: '1e-9', size: 8, inputmode: 'decimal' });
  const axesBox = el('div', { class: 'axes', id: 'sweep-axes' });

  // One axis row: paths (moving together) and values; pointers /axes/i/…
  const addAxis = (paths, values) => {
    const row = el('div', { class: 'axis-row' });
    const p = el('input', { type: 'text', class: 'axis-paths', size: 48, value: paths || '', placeholder: 'walls.left.d_prefactor + walls.right.d_prefactor' });
    const v = el('input', { type: 'text', class: 'axis-values', size: 30, value: values || '', placeholder: '0.5, 5, 19' });
    const rm = el('button', { type: 'button', class: 'small', title: 'remove this axis' }, '×');
    rm.addEventListener('click', () => { row.remove(); renumber(); });
    row.append(el('label', { class: 'field' }, el('span', { class: 'lab' }, 'paths (dotted spec fields, moving together)'), p),
      el('label', { class: 'field' }, el('span', { class: 'lab' }, 'values (comma-separated, or a JSON array)'), v), rm);
    axesBox.append(row);
    renumber();
  };
  const renumber = () => [...axesBox.children].forEach((row, i) => {
    row.querySelector('.axis-paths').dataset.pointer = `/axes/${i}/paths`;
    row.querySelector('.axis-values').dataset.pointer = `/axes/${i}/values`;
    row.dataset.pointer = `/axes/${i}`;
  });
  addAxis('walls.left.d_prefactor + walls.right.d_prefactor', '0.5, 5, 19');
  axesBox.dataset.pointer = '/axes';
  const more = el('button', { type: 'button', class: 'small', id: 'sweep-add-axis' }, '+ axis (a product with the axes above)');
  more.addEventListener('click', () => addAxis('', ''));

  // The stored spec of a job as the base (also #/sweeps?from=ID).
  const fromJob = {
    input: el('input', { type: 'text', id: 'sweep-from-job', size: 6, placeholder: 'job #', inputmode: 'numeric', value: fromId || '' }),
    button: el('button', { type: 'button', class: 'small', id: 'sweep-load-job' }, 'Load'),
  };
  const loadJob = async () => {
    const jid = fromJob.input.value.trim().replace(/^#/, '');
    if (!jid) return;
    try {
      base.value = JSON.stringify((await api.get(`/v1/jobs/${encodeURIComponent(jid)}`)).spec, null, 2);
      banner.hidden = true;
    } catch (e) {
      banner.hidden = false;
      banner.className = 'banner error';
      banner.textContent = `Job ${jid}: ${e.message}`;
    }
  };
  fromJob.button.addEventListener('click', loadJob);
  if (fromId) loadJob();
  const presetBar = el('div', { class: 'presets' }, el('span', { class: 'lab' }, 'Base from a preset:'),
    presets.map((p) => {
      const b = el('button', { type: 'button', class: 'preset', 'data-preset': p.file, title: p.description || '' }, p.title || p.file);
      b.addEventListener('click', async () => {
        const spec = await (await fetch('presets/' + p.file)).json();
        base.value = JSON.stringify(spec, null, 2);
      });
      return b;
    }),
    el('small', {}, ' or paste the JSON of the ', el('a', { href: '#/new' }, 'new-job form'), ' (“Edit as JSON”), or take a job’s spec:'),
    fromJob.input, fromJob.button);

  const submit = el('button', { type: 'submit', class: 'primary', id: 'submit-sweep' }, 'Start sweep');
  const f = el('form', { class: 'card', id: 'new-sweep', novalidate: true },
    el('div', { class: 'toolbar' }, el('h2', {}, 'New sweep'),
      el('span', { class: 'sub' }, 'One job per point and replica; the first axis varies slowest.')),
    banner,
    el('div', { class: 'line' }, el('label', { class: 'field' }, el('span', { class: 'lab' }, 'name'), name),
      el('label', { class: 'field' }, el('span', { class: 'lab' }, 'replicas per point'), replicas),
      el('label', { class: 'field' }, el('span', { class: 'lab' }, 'replica mode'), mode),
      el('label', { class: 'field' }, el('span', { class: 'lab' }, 'ε (replica perturbation)'), eps)),
    el('div', { class: 'sub-legend' }, 'Base spec (v1 job spec, JSON)'), presetBar, base,
    el('div', { class: 'sub-legend' }, 'Axes'), axesBox, more,
    el('div', { class: 'actions' }, submit));

  // The request the form describes; a local parse error names its field.
  const request = () => {
    const req = { axes: [] };
    if (name.value.trim()) req.name = name.value.trim();
    try { req.base = JSON.parse(base.value); } catch (e) { throw Object.assign(new Error(`the base spec is not JSON: ${e.message}`), { field: '/base' }); }
    [...axesBox.children].forEach((row, i) => {
      let values;
      try { values = parseAxisValues(row.querySelector('.axis-values').value); } catch (e) {
        throw Object.assign(new Error(`axis ${i + 1}: the values are not a JSON array: ${e.message}`), { field: `/axes/${i}/values` });
      }
      req.axes.push({ paths: parseAxisPaths(row.querySelector('.axis-paths').value), values });
    });
    const num = (s) => (s.trim() === '' ? undefined : Number(s.trim()));
    const r = num(replicas.value), e = num(eps.value);
    if (r !== undefined) req.replicas = Number.isFinite(r) ? r : replicas.value;
    if (e !== undefined) req.replica_perturbation = Number.isFinite(e) ? e : eps.value;
    req.replica_mode = mode.value;
    return req;
  };

  f.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    banner.hidden = true;
    submit.disabled = true;
    try {
      const s = await api.post('/v1/sweeps', request());
      location.hash = `#/sweep/${s.id}`;
    } catch (e) {
      banner.hidden = false;
      banner.className = 'banner error';
      banner.textContent = `The sweep was not started: ${e.message}`;
      if (e.field) showFieldError(f, e.field, e.message);
    } finally {
      submit.disabled = false;
    }
  });
  return f;
}

// The scenes of the paper, one click each.
function scenesCard(scenes) {
  const status = el('p', { class: 'notice', id: 'scene-status' });
  const list = el('div', { class: 'scenes', id: 'scenes' }, scenes.map((sc) => {
    const go = el('button', { type: 'button', class: 'primary small', 'data-scene': sc.name,
      title: `POST /v1/sweeps {"scene": "${sc.name}"}` }, `Run (${sc.runs} run${sc.runs === 1 ? '' : 's'})`);
    go.addEventListener('click', async () => {
      go.disabled = true;
      status.textContent = '';
      try {
        const s = await api.post('/v1/sweeps', { scene: sc.name });
        location.hash = `#/sweep/${s.id}`;
      } catch (e) {
        status.className = 'error';
        status.textContent = `${sc.name}: ${e.message}`;
        go.disabled = false;
      }
    });
    return el('div', { class: 'scene', 'data-scene-card': sc.name },
      el('div', { class: 'scene-head' }, el('strong', {}, sc.title), ' ', el('span', { class: 'tag' }, sc.figure)),
      el('p', { class: 'sub' }, sc.description),
      el('div', { class: 'scene-foot' }, el('code', {}, sc.name), el('small', {}, `${sc.points} point${sc.points === 1 ? '' : 's'}`), go));
  }));
  return el('section', { class: 'card' },
    el('div', { class: 'toolbar' }, el('h2', {}, 'The paper’s scenes'),
      el('span', { class: 'sub' }, 'Each starts the scene’s sweep with its own settings (schema/scenes).')),
    scenes.length ? list : el('p', { class: 'notice' }, 'The daemon serves no scenes.'), status);
}

export async function sweepsPage({ main, route }) {
  const [first, scenes, presets] = await Promise.all([
    api.get('/v1/sweeps', { limit: 50 }), api.get('/v1/scenes').then((r) => r.scenes || []), loadPresets()]);
  const tbody = el('tbody');
  const status = el('p', { class: 'notice', id: 'sweeps-status' });
  main.append(el('section', { class: 'card' },
    el('div', { class: 'toolbar' }, el('h2', {}, 'Sweeps')),
    el('table', { class: 'jobs', id: 'sweeps-table' },
      el('thead', {}, el('tr', {}, ['#', 'name', 'state', 'progress', 'points × replicas', 'created', ''].map((h) => el('th', {}, h)))),
      tbody), status),
  scenesCard(scenes), sweepForm(presets, route && route.query.get('from')));

  let timer = 0;
  let gone = false;
  // Show the list reply: one row per sweep, patched in place (a Cancel
  // button under the pointer must stay the same element).
  const rows = new Map();
  const show = (reply) => {
    const keep = new Set(reply.sweeps.map((s) => s.id));
    for (const [id, r] of rows) if (!keep.has(id)) { r.remove(); rows.delete(id); }
    reply.sweeps.forEach((s, i) => {
      let tr = rows.get(s.id);
      if (!tr) {
        const cancel = el('button', { type: 'button', class: 'small danger', 'data-cancel-sweep': s.id }, 'Cancel');
        cancel.addEventListener('click', async () => {
          cancel.disabled = true;
          try { await api.post(`/v1/sweeps/${s.id}/cancel`); await refresh(); } catch (e) { alert(`Cancel: ${e.message}`); }
          cancel.disabled = false;
        });
        tr = el('tr', { 'data-sweep': s.id },
          el('td', {}, el('a', { href: `#/sweep/${s.id}` }, String(s.id))),
          el('td', {}, el('a', { href: `#/sweep/${s.id}` }, s.name || `sweep ${s.id}`)),
          el('td', { class: 'st' }), el('td', { class: 'pr' }),
          el('td', {}, `${s.n_points} × ${s.replicas ?? Math.round(s.n_runs / Math.max(1, s.n_points))}`),
          el('td', {}, fmtTime(s.created_at)), el('td', {}, cancel));
        tr._cancel = cancel;
        rows.set(s.id, tr);
      }
      tr.dataset.state = s.state;
      tr.querySelector('.st').replaceChildren(badge(s.state));
      tr.querySelector('.pr').replaceChildren(sweepProgress(s));
      tr._cancel.hidden = isSweepFinal(s.state) || s.state === 'cancelling';
      if (tbody.children[i] !== tr) tbody.insertBefore(tr, tbody.children[i] || null);
    });
    status.textContent = reply.sweeps.length ? '' : 'No sweeps yet: run a scene or start one below.';
    clearTimeout(timer);
    if (!gone && reply.sweeps.some((s) => !isSweepFinal(s.state))) timer = setTimeout(() => refresh().catch(() => {}), REFRESH_MS);
  };
  const refresh = async () => { const r = await api.get('/v1/sweeps', { limit: 50 }); if (!gone) show(r); };
  show(first);
  return () => { gone = true; clearTimeout(timer); };
}
