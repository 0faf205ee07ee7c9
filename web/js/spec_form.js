// The v1 spec (schema/api-v1.md, server/json/spec_json.c) as a form, built
// from the server's tables (api.specTables(): materials with D and ρD, the
// defaults shown as placeholders, the analyses and their options).
// Every input carries data-pointer, the JSON pointer of the value it fills,
// so that a server error's "field" finds its input.  Empty optional inputs
// are left out of the spec and the server's defaults apply; text that is not
// a number is sent as typed, so that the server's type error names the field.

import { el } from './dom.js';
import { fmt } from './format.js';

// Labels of the analysis options (GET /v1/analyses says which analysis
// reads which option and its default; a key not listed here shows as is).
const OPTION_LABELS = {
  ke_interval_us: 'κ interval τ (µs)', histogram_bins: 'histogram bins', rebound_fraction: 'rebound fraction',
  sample_every_us: 'analysis sampling interval (µs)',
  dct_window_us: 'DCT window (µs)', dct_cut_hz: 'DCT cut (Hz)',
};

// A default as a placeholder: the number as the server gave it.
const ph = (v) => (v === undefined || v === null ? undefined : String(v));

// A number input's value: undefined when empty, a number when it parses,
// else the text itself (the server rejects it at this field).
export function numberOf(text) {
  const s = String(text ?? '').trim();
  if (s === '') return undefined;
  const v = Number(s);
  return Number.isFinite(v) ? v : s;
}

// Drop undefined members (recursively for plain objects) so that only what
// the user set is sent.
export function prune(o) {
  if (Array.isArray(o)) return o.map(prune);
  if (o && typeof o === 'object') {
    const out = {};
    for (const [k, v] of Object.entries(o)) if (v !== undefined) out[k] = prune(v);
    return out;
  }
  return o;
}

// The input (or the closest enclosing field) for JSON pointer ptr inside
// root: "/chain/segments/0/last" → its input; a pointer of a whole object
// ("/walls/left") → its group; "" → null.
export function fieldFor(root, ptr) {
  let p = ptr || '';
  while (p) {
    const e = root.querySelector(`[data-pointer="${CSS.escape(p)}"]`);
    if (e) return e;
    p = p.slice(0, p.lastIndexOf('/'));
  }
  return null;
}

function numInput(pointer, value, attrs) {
  return el('input', Object.assign({ type: 'text', inputmode: 'decimal', 'data-pointer': pointer, value: value ?? '', size: 10 }, attrs || {}));
}

function field(label, input, hint) {
  return el('label', { class: 'field' }, el('span', { class: 'lab' }, label), input, hint ? el('small', {}, hint) : null);
}

// A material picker filling pointer: a table name, or "custom" with Y, σ, ρ.
// inherit: label of an "unset" choice (segment: the chain's material).
// Returns {node, get(), describe()}.
function materialPicker(pointer, value, materials, inherit) {
  const sel = el('select', { 'data-pointer': pointer },
    inherit ? el('option', { value: '' }, inherit) : null,
    materials.map((m) => el('option', { value: m.name }, m.name.replace(/_/g, ' '))),
    el('option', { value: '__custom' }, 'custom Y, σ, ρ…'));
  const c = value && typeof value === 'object' ? value : {};
  const y = numInput(pointer + '/youngs_modulus_gpa', c.youngs_modulus_gpa, { size: 7 });
  const s = numInput(pointer + '/poisson_ratio', c.poisson_ratio, { size: 6 });
  const r = numInput(pointer + '/density_mg_mm3', c.density_mg_mm3, { size: 7 });
  const custom = el('span', { class: 'custom' }, field('Y (GPa)', y), field('σ', s), field('ρ (mg/mm³)', r));
  const info = el('small', { class: 'mat-info' });
  sel.value = typeof value === 'string' ? value : value && typeof value === 'object' ? '__custom' : inherit ? '' : (materials[0]?.name ?? '');
  const get = () => {
    if (sel.value === '') return undefined;
    if (sel.value === '__custom') return { youngs_modulus_gpa: numberOf(y.value), poisson_ratio: numberOf(s.value), density_mg_mm3: numberOf(r.value) };
    return sel.value;
  };
  const constants = () => {
    const v = get();
    if (typeof v === 'string') return materials.find((m) => m.name === v);
    if (v && [v.youngs_modulus_gpa, v.poisson_ratio, v.density_mg_mm3].every((x) => typeof x === 'number')) return v;
    return null;
  };
  // D and ρD of a table material are the server's (Eq. (2) for two bodies
  // of it); a custom material's are computed by the server when it runs.
  const sync = () => {
    custom.hidden = sel.value !== '__custom';
    const m = constants();
    if (!m) info.textContent = '';
    else if (m.d_mm_us2_mg !== undefined) {
      info.textContent = `Y = ${fmt(m.youngs_modulus_gpa)} GPa, σ = ${fmt(m.poisson_ratio)}, ρ = ${fmt(m.density_mg_mm3)} mg/mm³; D = ${fmt(m.d_mm_us2_mg)} mm·µs²/mg, ρD = ${fmt(m.rho_d_us2_mm2)} µs²/mm²`;
    } else info.textContent = `Y = ${fmt(m.youngs_modulus_gpa)} GPa, σ = ${fmt(m.poisson_ratio)}, ρ = ${fmt(m.density_mg_mm3)} mg/mm³; D of Eq. (2) is computed by the server`;
  };
  sel.addEventListener('change', sync);
  for (const i of [y, s, r]) i.addEventListener('input', sync);
  sync();
  return { node: el('span', { class: 'material' }, sel, custom, info), get, constants };
}

// A list of rows with add/remove buttons; make(i, value) → {node, get()}.
function rowList(pointer, values, make, addLabel, blank) {
  const box = el('div', { class: 'rows', 'data-pointer': pointer });
  const rows = [];
  const renumber = () => {
    // rows carry pointers with their index: rebuild after a removal
    const vals = rows.map((r) => r.get());
    rows.length = 0;
    box.replaceChildren();
    vals.forEach(add);
  };
  function add(v) {
    const i = rows.length;
    const r = make(i, v);
    const del = el('button', { type: 'button', class: 'small', title: 'remove' }, '✕');
    del.addEventListener('click', () => { rows.splice(rows.indexOf(r), 1); renumber(); });
    r.row = el('div', { class: 'row' }, r.node, del);
    rows.push(r);
    box.append(r.row);
  }
  (values || []).forEach(add);
  const addBtn = el('button', { type: 'button', class: 'small' }, addLabel);
  addBtn.addEventListener('click', () => add(blank()));
  return { node: el('div', {}, box, addBtn), get: () => rows.map((r) => r.get()) };
}

// A wall: by material, by D_w directly, or absent.
// fallback: the material a wall picker starts from (the server's default
// chain material).
function wallPicker(pointer, value, materials, fallback) {
  const v = value || {};
  const kind = el('select', { 'data-pointer': pointer },
    el('option', { value: 'chain' }, "chain's material (homogeneous)"),
    el('option', { value: 'material' }, 'material'),
    el('option', { value: 'd' }, 'prefactor D_w'),
    el('option', { value: 'absent' }, 'absent (free end)'));
  kind.value = value === undefined ? 'chain' : v.absent ? 'absent' : v.d_prefactor !== undefined ? 'd' : 'material';
  const mat = materialPicker(pointer + '/material', v.material ?? fallback, materials, null);
  const d = numInput(pointer + '/d_prefactor', v.d_prefactor, { size: 8 });
  const matBox = el('span', {}, mat.node);
  const dBox = el('span', {}, field('D_w (mm·µs²/mg)', d, 'paper: 0.0041 … 75; 19 ≈ rubber'));
  const sync = () => { matBox.hidden = kind.value !== 'material'; dBox.hidden = kind.value !== 'd'; };
  kind.addEventListener('change', sync);
  sync();
  return {
    node: el('span', { class: 'wall' }, kind, matBox, dBox),
    get: () => kind.value === 'chain' ? undefined : kind.value === 'absent' ? { absent: true }
      : kind.value === 'd' ? { d_prefactor: numberOf(d.value) } : { material: mat.get() },
  };
}

// Build the form of spec into a container; returns {node, spec()} where
// spec() reads the inputs back into a v1 spec object.  tables: what
// api.specTables() resolves to.
export function specForm(initial, tables) {
  const { materials, defaults: dflt, analyses, choices = {} } = tables;
  const s = initial || {};
  const drec = dflt.record || {};
  const dao = dflt.analysis_options || {};
  const dkicks = dflt.kicks || [];
  // a new kick row: the server's default kick (grain 1 at the paper's v0)
  const newKick = () => Object.assign({}, dkicks[0] || { grain: 1 });
  const chain = s.chain || {};
  const rec = s.record || {};
  const ao = s.analysis_options || {};

  const name = el('input', { type: 'text', 'data-pointer': '/name', value: s.name ?? '', size: 40, placeholder: 'e.g. steel grains, rubber walls' });
  const n = numInput('/chain/n', chain.n ?? 38, { size: 6 });
  const radius = numInput('/chain/radius_mm', chain.radius_mm, { size: 6, placeholder: ph(dflt.chain?.radius_mm) });
  const material = materialPicker('/chain/material', chain.material ?? dflt.chain?.material, materials, null);

  const segments = rowList('/chain/segments', chain.segments, (i, v) => {
    v = v || {};
    const first = numInput(`/chain/segments/${i}/first`, v.first, { size: 5 });
    const last = numInput(`/chain/segments/${i}/last`, v.last, { size: 5 });
    const r = numInput(`/chain/segments/${i}/radius_mm`, v.radius_mm, { size: 5, placeholder: "chain's" });
    const m = materialPicker(`/chain/segments/${i}/material`, v.material, materials, "chain's material");
    return {
      node: el('span', { class: 'seg' }, field('first grain', first), field('last grain', last), field('R (mm)', r), field('material', m.node)),
      get: () => ({ first: numberOf(first.value), last: numberOf(last.value), radius_mm: numberOf(r.value), material: m.get() }),
    };
  }, '+ segment of other grains', () => ({}));

  const walls = s.walls || {};
  const left = wallPicker('/walls/left', walls.left, materials, dflt.chain?.material);
  const right = wallPicker('/walls/right', walls.right, materials, dflt.chain?.material);

  const kicks = rowList('/kicks', s.kicks ?? dkicks.map((k) => Object.assign({}, k)), (i, v) => {
    v = v || {};
    const g = numInput(`/kicks/${i}/grain`, v.grain, { size: 5 });
    const vel = numInput(`/kicks/${i}/velocity_mm_us`, v.velocity_mm_us, { size: 10 });
    return {
      node: el('span', {}, field('grain', g), field('v (mm/µs)', vel, '+ points to the right wall')),
      get: () => ({ grain: numberOf(g.value), velocity_mm_us: numberOf(vel.value) }),
    };
  }, '+ kick', newKick);

  const exponent = numInput('/contact_exponent', s.contact_exponent, { size: 5, placeholder: ph(dflt.contact_exponent) });
  const tEnd = numInput('/t_end_us', s.t_end_us, { size: 10 });
  const stepKind = el('select', { 'data-pointer': '/dt_us-kind' },
    el('option', { value: 'tolerance' }, 'tolerance on |ΔE/E|'), el('option', { value: 'dt' }, 'fixed dt (µs)'));
  stepKind.value = s.dt_us !== undefined ? 'dt' : 'tolerance';
  const tol = numInput('/tolerance', s.tolerance, { size: 8, placeholder: ph(dflt.tolerance) });
  const dt = numInput('/dt_us', s.dt_us, { size: 8, placeholder: 'paper: 1e-5' });
  const tolBox = el('span', {}, tol), dtBox = el('span', {}, dt);
  const syncStep = () => { tolBox.hidden = stepKind.value !== 'tolerance'; dtBox.hidden = stepKind.value !== 'dt'; };
  stepKind.addEventListener('change', syncStep);
  syncStep();

  // integrator and precision: the values GET /v1/spec/defaults lists, the
  // server's default first-selected; an unset select leaves the member out
  const choice = (key) => {
    const sel = el('select', { 'data-pointer': '/' + key },
      el('option', { value: '' }, `default (${dflt[key] ?? '?'})`),
      (choices[key] || []).map((c) => el('option', { value: c.name, title: c.description || '' }, c.name)));
    sel.value = s[key] ?? '';
    return sel;
  };
  const integrator = choice('integrator');
  const precision = choice('precision');
  const every = numInput('/record/every_us', rec.every_us, { size: 6, placeholder: ph(drec.every_us) });
  const keEvery = numInput('/record/ke_density_every_us', rec.ke_density_every_us, { size: 6, placeholder: 'off' });
  const gv = el('input', { type: 'text', 'data-pointer': '/record/grain_velocities', size: 16, placeholder: 'e.g. 19, 20',
    value: (rec.grain_velocities || []).join(', ') });
  const gvEvery = numInput('/record/grain_velocities_every_us', rec.grain_velocities_every_us, { size: 6, placeholder: 'as series' });
  const lateFrac = numInput('/record/late_fraction', rec.late_fraction, { size: 5, placeholder: ph(drec.late_fraction) });
  const lateVel = el('input', { type: 'checkbox', 'data-pointer': '/record/late_velocities', checked: !!rec.late_velocities });

  const auto = el('input', { type: 'checkbox', id: 'analyses-auto', checked: s.analyses === undefined });
  const checks = analyses.map((a) => {
    const key = a.name;
    const c = el('input', { type: 'checkbox', name: 'analysis', value: key, checked: s.analyses === undefined || s.analyses.includes(key) });
    return { key, c, node: el('label', { class: 'check', title: a.needs ? `in the default set when the spec has ${a.needs}` : 'in the default set of every spec' },
      c, ' ', el('code', {}, key), ' ', el('small', {}, a.description + (a.needs ? ` — needs ${a.needs}` : ''))) };
  });
  const analysesBox = el('div', { class: 'checks', 'data-pointer': '/analyses' }, checks.map((x) => x.node));
  const syncAuto = () => { for (const x of checks) x.c.disabled = auto.checked; };
  auto.addEventListener('change', syncAuto);
  syncAuto();

  // one input per option (an option several analyses read, such as
  // sample_every_us, once), its default as the placeholder
  const seen = new Set();
  const options = analyses.flatMap((a) => Object.keys(a.options || {})
    .filter((k) => !seen.has(k) && seen.add(k))
    .map((k) => ({
      key: k, input: numInput('/analysis_options/' + k, ao[k], { size: 7, placeholder: ph(a.options[k] ?? dao[k]) }),
    })));
  const cache = el('input', { type: 'checkbox', 'data-pointer': '/cache', checked: s.cache !== false });

  const node = el('div', { class: 'spec-form' },
    el('fieldset', {}, el('legend', {}, 'Run'), field('Name', name)),
    el('fieldset', { 'data-pointer': '/chain' }, el('legend', {}, 'Chain'),
      el('div', { class: 'line' }, field('N grains', n), field('R (mm)', radius)),
      el('div', { class: 'line' }, field('Grain material', material.node)),
      el('div', { class: 'sub-legend' }, 'Segments (grain ranges of another radius or material; a later one wins)'), segments.node),
    el('fieldset', { 'data-pointer': '/walls' }, el('legend', {}, 'Walls'),
      el('div', { class: 'line' }, el('span', { class: 'lab' }, 'Left'), left.node),
      el('div', { class: 'line' }, el('span', { class: 'lab' }, 'Right'), right.node)),
    el('fieldset', {}, el('legend', {}, 'Initial kicks (δ-function velocity perturbations)'), kicks.node),
    el('fieldset', {}, el('legend', {}, 'Time'),
      el('div', { class: 'line' }, field('t_end (µs)', tEnd), field('Step', stepKind), tolBox, dtBox, field('Contact exponent p', exponent, 'V = a·δ^p')),
      el('div', { class: 'line' }, field('Integrator', integrator, 'auto: the tolerance rule chooses'), field('Precision', precision))),
    el('fieldset', { 'data-pointer': '/record' }, el('legend', {}, 'Record'),
      el('div', { class: 'line' }, field('series every (µs)', every), field('KE density every (µs)', keEvery, 'empty = off'),
        field('grain velocities of', gv, 'grain numbers'), field('every (µs)', gvEvery)),
      el('div', { class: 'line' }, field('late window (fraction of run)', lateFrac), el('label', { class: 'check' }, lateVel, ' all grain velocities in the late window'))),
    el('fieldset', {}, el('legend', {}, 'Analyses'),
      el('label', { class: 'check' }, auto, ' all that apply to this system (server chooses)'), analysesBox,
      el('div', { class: 'line', 'data-pointer': '/analysis_options' }, options.map((o) => field(OPTION_LABELS[o.key] || o.key, o.input))),
      el('label', { class: 'check' }, cache, ' reuse the results of an identical earlier job')));

  const grainList = (text) => {
    const t = text.trim();
    if (!t) return undefined;
    return t.split(/[\s,;]+/).filter(Boolean).map(numberOf);
  };

  const read = () => prune({
    name: name.value.trim() || undefined,
    chain: { n: numberOf(n.value), radius_mm: numberOf(radius.value), material: material.get(), segments: segments.get().length ? segments.get() : undefined },
    walls: (left.get() || right.get()) ? { left: left.get(), right: right.get() } : undefined,
    kicks: kicks.get(),
    contact_exponent: numberOf(exponent.value),
    t_end_us: numberOf(tEnd.value),
    dt_us: stepKind.value === 'dt' ? numberOf(dt.value) : undefined,
    tolerance: stepKind.value === 'tolerance' ? numberOf(tol.value) : undefined,
    integrator: integrator.value || undefined,
    precision: precision.value || undefined,
    record: {
      every_us: numberOf(every.value), ke_density_every_us: numberOf(keEvery.value), grain_velocities: grainList(gv.value),
      grain_velocities_every_us: numberOf(gvEvery.value), late_fraction: numberOf(lateFrac.value),
      late_velocities: lateVel.checked ? true : undefined,
    },
    analyses: auto.checked ? undefined : checks.filter((x) => x.c.checked).map((x) => x.key),
    analysis_options: Object.fromEntries(options.map((o) => [o.key, numberOf(o.input.value)])),
    cache: cache.checked ? undefined : false,
  });
  // empty sub-objects are noise in the submitted spec
  const spec = () => {
    const o = read();
    for (const k of ['record', 'analysis_options']) if (o[k] && Object.keys(o[k]).length === 0) delete o[k];
    return o;
  };
  return { node, spec };
}
