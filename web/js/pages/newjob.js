// New job: the spec form (or its JSON), the paper's systems as one-click
// presets (web/presets/, copies of schema/examples/), and the server's
// validation error shown at the field its JSON pointer names.

import * as api from '../api.js';
import { el } from '../dom.js';
import { specForm } from '../spec_form.js';
import { showFieldError, loadPresets } from '../widgets.js';

export async function newJobPage({ main, route }) {
  const [tables, presets] = await Promise.all([api.specTables(), loadPresets()]);

  const banner = el('div', { class: 'banner', id: 'form-banner', hidden: true });
  const holder = el('div', { id: 'spec-form' });
  const json = el('textarea', { id: 'spec-json', rows: 24, spellcheck: 'false', hidden: true, 'data-pointer': '' });
  const submit = el('button', { type: 'submit', class: 'primary', id: 'submit-job' }, 'Submit job');
  const modeBtn = el('button', { type: 'button', id: 'json-mode' }, 'Edit as JSON');
  let form = null;
  let jsonMode = false;

  const setSpec = (spec) => {
    form = specForm(spec, tables);
    holder.replaceChildren(form.node);
    json.value = JSON.stringify(form.spec(), null, 2);
  };

  const presetBar = el('div', { class: 'presets' }, el('span', { class: 'lab' }, 'The paper’s systems:'),
    presets.length === 0 ? el('small', {}, 'no presets installed') : null,
    presets.map((p) => {
      const b = el('button', { type: 'button', class: 'preset', 'data-preset': p.file, title: p.description || '' }, p.title || p.file);
      b.addEventListener('click', async () => {
        const spec = await (await fetch('presets/' + p.file)).json();
        setSpec(spec);
        if (jsonMode) json.value = JSON.stringify(spec, null, 2);
        banner.hidden = true;
      });
      return b;
    }));

  modeBtn.addEventListener('click', () => {
    if (!jsonMode) {
      json.value = JSON.stringify(form.spec(), null, 2);
    } else {
      try { setSpec(JSON.parse(json.value)); } catch (e) { banner.hidden = false; banner.textContent = `The JSON does not parse: ${e.message}`; return; }
    }
    jsonMode = !jsonMode;
    json.hidden = !jsonMode;
    holder.hidden = jsonMode;
    modeBtn.textContent = jsonMode ? 'Back to the form' : 'Edit as JSON';
  });

  const f = el('form', { class: 'card', id: 'new-job', novalidate: true },
    el('div', { class: 'toolbar' }, el('h2', {}, 'New job'), modeBtn),
    presetBar, banner, holder, json,
    el('div', { class: 'actions' }, submit));

  f.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    banner.hidden = true;
    let body;
    if (jsonMode) body = json.value;
    else body = form.spec();
    submit.disabled = true;
    try {
      const job = await api.post('/v1/jobs', body);
      location.hash = `#/job/${job.id}`;
    } catch (e) {
      banner.hidden = false;
      banner.className = 'banner error';
      banner.textContent = `The server rejected the job: ${e.message}`;
      if (e.field !== null && !jsonMode) showFieldError(holder, e.field, e.message);
    } finally {
      submit.disabled = false;
    }
  });

  const from = route.query.get('from');
  let initial = null;
  if (from) {
    try { initial = (await api.get(`/v1/jobs/${from}`)).spec; } catch { /* fall back to the defaults */ }
  }
  // a first job to start from: the default chain, 20 ms, the KE map on
  setSpec(initial || { chain: { n: 38, material: tables.defaults.chain?.material }, t_end_us: 20000, tolerance: tables.defaults.tolerance,
    record: { ke_density_every_us: 10 } });
  main.append(f);
  return null;
}
