// The user's jobs, newest first, with live state and progress: running jobs
// are followed through their event streams (at most MAX_STREAMS at once, as
// a browser keeps only ~6 connections per server), and the list itself is
// re-read every few seconds while any job is not final.  Filter by state;
// cancel queued or running jobs.

import * as api from '../api.js';
import { el } from '../dom.js';
import { badge, progressBar, fmtTime, jobTitle, cachedText, isJobFinal as isFinal } from '../widgets.js';

const STATES = ['', 'queued', 'running', 'succeeded', 'failed', 'cancelled'];
const MAX_STREAMS = 3;
const REFRESH_MS = 3000;

export async function jobsPage({ main, route }) {
  const filter = el('select', { id: 'state-filter', name: 'state' },
    STATES.map((s) => el('option', { value: s }, s || 'all states')));
  filter.value = route.query.get('state') || '';
  const tbody = el('tbody');
  const more = el('button', { type: 'button', hidden: true }, 'Older jobs…');
  const status = el('p', { class: 'notice', id: 'jobs-status' });
  main.append(el('section', { class: 'card' },
    el('div', { class: 'toolbar' }, el('h2', {}, 'Jobs'),
      el('label', {}, 'Show ', filter),
      el('a', { class: 'button primary', href: '#/new' }, 'New job')),
    el('table', { class: 'jobs', id: 'jobs-table' },
      el('thead', {}, el('tr', {}, ['#', 'name', 'state', 'progress', 'created', 'finished', ''].map((h) => el('th', {}, h)))),
      tbody),
    status, more));

  const rows = new Map();      // id → {tr, job}
  const streams = new Map();   // id → stop()
  let cursor = null;
  let timer = 0;
  let gone = false;

  // One table row of job.  Its state, progress and finish cells are patched
  // in place by update() so that the Cancel button under the pointer is not
  // replaced by every progress event (a click needs the same element under
  // mouse-down and mouse-up).
  function render(job) {
    const cancel = el('button', { class: 'small danger', type: 'button', 'data-cancel': job.id, hidden: isFinal(job.state) }, 'Cancel');
    cancel.addEventListener('click', async () => {
      cancel.disabled = true;
      try { update(await api.post(`/v1/jobs/${job.id}/cancel`)); } catch (e) { alert(`Cancel: ${e.message}`); cancel.disabled = false; }
    });
    const cells = { state: el('td'), progress: el('td'), finished: el('td'), cancel };
    const tr = el('tr', { 'data-job': job.id },
      el('td', {}, el('a', { href: `#/job/${job.id}` }, String(job.id))),
      el('td', {}, el('a', { href: `#/job/${job.id}` }, jobTitle(job)), job.cached ? el('span', { class: 'tag', 'data-cached': job.cached_from ?? '', title: cachedText(job) }, 'cached') : null),
      cells.state, cells.progress,
      el('td', {}, fmtTime(job.created_at)),
      cells.finished,
      el('td', {}, cancel));
    tr._cells = cells;
    patch(tr, job);
    return tr;
  }

  // Show job's state, progress and finish time in its row.
  function patch(tr, job) {
    const c = tr._cells;
    tr.dataset.state = job.state;
    c.state.replaceChildren(badge(job.state), job.error ? el('div', { class: 'err-small' }, job.error) : '');
    c.progress.replaceChildren(progressBar(job));
    c.finished.textContent = fmtTime(job.finished_at);
    c.cancel.hidden = isFinal(job.state);
  }

  // Merge news of a job (an event's data lacks list fields) into its row.
  function update(job) {
    const old = rows.get(job.id);
    if (!old) return;
    old.job = Object.assign({}, old.job, job);
    patch(old.tr, old.job);
    follow(old.job);
  }

  // Stream the progress of a running job while streams are free.
  function follow(job) {
    if (isFinal(job.state)) {
      const stop = streams.get(job.id);
      if (stop) { stop(); streams.delete(job.id); }
      return;
    }
    if (job.state !== 'running' || streams.has(job.id) || streams.size >= MAX_STREAMS) return;
    streams.set(job.id, api.followJob(job.id, {
      onProgress: (p) => { const r = rows.get(job.id); if (r) update(Object.assign({}, r.job, { state: p.state || r.job.state, progress: p })); },
      onJob: (j) => update(j),
    }));
  }

  // (Re)load the first page of the list, or append the next page.
  async function load(append) {
    const q = { state: filter.value, limit: 50, cursor: append ? cursor : null };
    const reply = await api.get('/v1/jobs', q);
    if (gone) return;
    // Rows of jobs still listed are kept (and patched), in the new order.
    const keep = new Set(reply.jobs.map((j) => j.id));
    if (!append) for (const [jid, r] of rows) if (!keep.has(jid)) { r.tr.remove(); rows.delete(jid); }
    let i = append ? tbody.children.length : 0;
    for (const job of reply.jobs) {
      let tr;
      if (rows.has(job.id)) {
        update(job);
        tr = rows.get(job.id).tr;
      } else {
        tr = render(job);
        rows.set(job.id, { tr, job });
        follow(job);
      }
      // move only what is out of place (a moved row loses the hover)
      if (tbody.children[i] !== tr) tbody.insertBefore(tr, tbody.children[i] || null);
      i++;
    }
    cursor = reply.next_cursor;
    more.hidden = !cursor;
    status.textContent = rows.size === 0
      ? (filter.value ? `No ${filter.value} jobs.` : 'No jobs yet: start one with “New job”.') : '';
    clearTimeout(timer);
    if ([...rows.values()].some((r) => !isFinal(r.job.state))) timer = setTimeout(() => load(false).catch(() => {}), REFRESH_MS);
  }

  filter.addEventListener('change', () => {
    history.replaceState(null, '', filter.value ? `#/jobs?state=${filter.value}` : '#/jobs');
    load(false).catch((e) => { status.textContent = e.message; });
  });
  more.addEventListener('click', () => load(true).catch((e) => { status.textContent = e.message; }));
  await load(false);

  return () => {
    gone = true;
    clearTimeout(timer);
    for (const stop of streams.values()) stop();
  };
}
