// Pieces several pages show: state badges, progress bars, times, the
// server's error at the field its JSON pointer names, and the presets.
// Pages import from here (and from api.js, dom.js, format.js, plot.js),
// never from one another.

import { el } from './dom.js';
import { fmt } from './format.js';
import { fieldFor } from './spec_form.js';

// Final job states: nothing will change any more.
export const isJobFinal = (s) => s === 'succeeded' || s === 'failed' || s === 'cancelled';

// A state badge (of a job, a sweep or a sweep's point).
export function badge(state) {
  return el('span', { class: 'badge state-' + state, 'data-state': state }, state);
}

// A job's progress bar with its label (fraction, ETA).
export function progressBar(job) {
  const p = job.progress || {};
  const frac = isJobFinal(job.state) && job.state === 'succeeded' ? 1 : Math.max(0, Math.min(1, p.fraction || 0));
  const label = job.state === 'running'
    ? `${(frac * 100).toFixed(1)} %` + (p.eta_s != null ? `, ETA ${fmtSeconds(p.eta_s)}` : '')
    : job.state === 'succeeded' ? '100 %' : job.state === 'queued' ? 'waiting' : `${(frac * 100).toFixed(1)} %`;
  return el('div', { class: 'progress', title: p.t_us != null ? `t = ${fmt(p.t_us)} µs of the run` : '' },
    el('div', { class: 'bar', style: `width:${(frac * 100).toFixed(2)}%` }),
    el('span', { class: 'label' }, label));
}

// A sweep's progress bar: the share of runs done, and the counts.
export function sweepProgress(s) {
  const p = s.progress || {};
  const frac = Math.max(0, Math.min(1, p.fraction || 0));
  const parts = [`${p.done ?? 0}/${p.runs ?? s.n_runs} runs done`];
  for (const k of ['running', 'queued', 'failed', 'cancelled']) if (p[k]) parts.push(`${p[k]} ${k}`);
  return el('div', { class: 'sweep-progress' },
    el('div', { class: 'progress', title: parts.join(', ') },
      el('div', { class: 'bar', style: `width:${(frac * 100).toFixed(2)}%` }),
      el('span', { class: 'label' }, `${(frac * 100).toFixed(0)} %`)),
    el('small', {}, parts.join(', ')));
}

// The name a job is shown by: its own, or "job N" for an unnamed one (the
// jobs list, the job page and download names agree).
export function jobTitle(job) {
  return job.name || `job ${job.id}`;
}

// Seconds as "12 s", "3 min 5 s", "2 h 10 min".
export function fmtSeconds(s) {
  if (!(s >= 0)) return '—';
  if (s < 60) return `${s.toFixed(s < 10 ? 1 : 0)} s`;
  if (s < 3600) return `${Math.floor(s / 60)} min ${Math.round(s % 60)} s`;
  return `${Math.floor(s / 3600)} h ${Math.round((s % 3600) / 60)} min`;
}

// Local date-time of an RFC 3339 stamp, short.
export function fmtTime(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return iso;
  // local time, ISO order (unambiguous in every locale)
  const p = (n) => String(n).padStart(2, '0');
  return `${d.getFullYear()}-${p(d.getMonth() + 1)}-${p(d.getDate())} ${p(d.getHours())}:${p(d.getMinutes())}:${p(d.getSeconds())}`;
}

// Mark the input of pointer ptr (or its closest enclosing group) as the one
// the server rejected, with message beside it.  Returns the element marked.
export function showFieldError(root, ptr, message) {
  for (const e of root.querySelectorAll('.field-error[data-for]')) e.remove();
  for (const e of root.querySelectorAll('.invalid')) e.classList.remove('invalid');
  const target = fieldFor(root, ptr);
  if (!target) return null;
  target.classList.add('invalid');
  const note = el('div', { class: 'field-error', 'data-for': ptr, role: 'alert' }, message);
  target.insertAdjacentElement('afterend', note);
  target.scrollIntoView({ block: 'center' });
  if (typeof target.focus === 'function') target.focus({ preventScroll: true });
  return target;
}

// The preset list: web/presets/index.json names the example files.
export async function loadPresets() {
  try {
    const r = await fetch('presets/index.json');
    if (!r.ok) return [];
    return (await r.json()).presets || [];
  } catch { return []; }
}

// What a cache hit's tag says: the source job when the API names it (a job
// of the same owner), else only that the results are an identical earlier
// job's — another user's job id is never shown (the API leaves
// cached_from out), so nothing may print it as "undefined".
export function cachedText(job) {
  return job.cached_from !== undefined && job.cached_from !== null
    ? `results of job #${job.cached_from}` : 'results of an identical earlier job';
}
