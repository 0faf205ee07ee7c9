// One job: its state (live while it runs), spec and run figures, and the
// paper's plots of its results, one module per figure in web/js/job/.
// Every plot is robust to a missing stream or analysis section: it says
// what was not recorded or computed and why.

import * as api from '../api.js';
import { el, slug } from '../dom.js';
import { fmt } from '../format.js';
import { card, notice, plotImage } from '../plot.js';
import { badge, progressBar, fmtTime, fmtSeconds, jobTitle, cachedText, isJobFinal as isFinal } from '../widgets.js';
import * as keDensity from '../job/ke_density.js';
import * as vmax from '../job/vmax.js';
import * as energy from '../job/energy.js';
import * as velocityHistogram from '../job/velocity_histogram.js';
import * as walls from '../job/walls.js';
import * as dct from '../job/dct.js';
import * as energyError from '../job/energy_error.js';
import * as more from '../job/more.js';
import * as ensemble from '../job/ensemble.js';

// An ensemble's figures over its replicas first (nothing for a single run),
// then the figures in the order of the paper's: KE density map (Figs. 1, 2, 9),
// |v_max| with the erfc fit (3–4), K/E and κ (5), the velocity histogram
// (6), contacts and wall impulse (7–8), DCT spectra (10), the energy error,
// then the listed grains, rebound, ergodicity and any other curve.
const FIGURES = [ensemble, keDensity, vmax, energy, velocityHistogram, walls, dct, energyError, more];

export async function jobPage({ main }, idText) {
  const id = Number(idText);
  if (!Number.isInteger(id) || id <= 0) { main.append(el('p', { class: 'error' }, `“${idText}” is not a job number.`)); return null; }
  let job = await api.get(`/v1/jobs/${id}`);
  let stop = null;
  let shownFinal = false;

  const head = el('section', { class: 'card job-head' });
  const summary = el('section', { class: 'card summary' });
  const plots = el('div', { class: 'plots', id: 'plots' });
  main.append(head, summary, plots);

  // The header: name, state, progress, times, actions.  Built once; the
  // parts that change are patched so that the Cancel button stays the same
  // element while progress events arrive.
  const cancel = el('button', { type: 'button', class: 'danger', id: 'cancel-job' }, 'Cancel');
  cancel.addEventListener('click', async () => {
    cancel.disabled = true;
    try { job = Object.assign({}, job, await api.post(`/v1/jobs/${id}/cancel`)); renderHead(); } catch (e) { alert(e.message); }
    cancel.disabled = false;
  });
  const stateBadge = el('span');
  const progress = el('div', { class: 'job-progress', id: 'job-progress' });
  const times = el('p', { class: 'times' });
  const errorLine = el('p', { class: 'error' });
  head.append(
    el('div', { class: 'toolbar' },
      el('h2', {}, `#${job.id} `, el('span', { id: 'job-title' }, jobTitle(job)), ' ', stateBadge),
      el('div', { class: 'actions' }, el('a', { class: 'button', href: `#/new?from=${id}` }, 'Edit as new job'),
        el('a', { class: 'button', href: `#/sweeps?from=${id}` }, 'Sweep around this job'), cancel)),
    progress, times, errorLine);

  function renderHead() {
    const p = job.progress || {};
    cancel.hidden = isFinal(job.state);
    stateBadge.replaceChildren(badge(job.state));
    progress.dataset.state = job.state;
    progress.replaceChildren(progressBar(job),
      el('small', {}, job.state === 'running' || job.state === 'queued'
        ? [p.t_us != null ? `t = ${fmt(p.t_us)} µs` : '', p.steps_per_s ? `, ${fmt(p.steps_per_s)} steps/s` : '',
            p.energy_rel_error != null ? `, |ΔE/E| = ${fmt(p.energy_rel_error)}` : '', p.eta_s != null ? `, ETA ${fmtSeconds(p.eta_s)}` : ''].join('')
        : ''));
    times.replaceChildren(`owner ${job.owner ?? '—'} · created ${fmtTime(job.created_at)} · started ${fmtTime(job.started_at)} · finished ${fmtTime(job.finished_at)}`,
      job.cached ? el('span', { class: 'tag', id: 'job-cached', 'data-cached': job.cached_from ?? '' }, ` ${cachedText(job)}`) : '');
    errorLine.textContent = job.error || '';
    errorLine.hidden = !job.error;
  }

  renderHead();
  if (!isFinal(job.state)) {
    stop = api.followJob(id, {
      onProgress: (p) => { job = Object.assign({}, job, { state: p.state || job.state, progress: p }); renderHead(); },
      onJob: (j) => {
        job = Object.assign({}, job, j);
        renderHead();
        if (isFinal(job.state) && !shownFinal) { shownFinal = true; renderResults(); }
      },
    });
  }

  async function renderResults() {
    let results = null;
    if (job.state === 'succeeded') {
      try { results = await api.get(`/v1/jobs/${id}/results`); } catch (e) { results = null; }
    }
    renderSummary(results);
    plots.replaceChildren();
    if (job.state !== 'succeeded') {
      plots.append(el('p', { class: 'notice' }, job.state === 'failed' ? 'The run failed: no plots.'
        : job.state === 'cancelled' ? 'The job was cancelled: no plots.' : 'The plots appear when the run has finished.'));
      return;
    }
    await drawPlots(results || {});
  }

  // Run figures and the spec.
  function renderSummary(r) {
    const spec = job.spec || {};
    const fig = r ? [
      ['grains N', r.n], ['dt (µs)', r.dt_us], ['steps', r.steps], ['t_end (µs)', r.t_end_us],
      ['E (J)', r.energy?.initial_j], ['max |ΔE/E|', r.energy?.max_rel_error], ['final ΔE/E', r.energy?.final_rel_error],
      ['tolerance', r.tolerance], ['wall time (s)', r.wall_seconds], ['ns per grain-step', r.ns_per_grain_step],
      ['shortest contact time (µs)', r.t_contact_min_us], ['stiffest contact', r.stiffest_contact],
      ['late window from (µs)', r.late_start_us],
    ].filter(([, v]) => v !== undefined) : [];
    const specText = JSON.stringify(spec, null, 2);
    summary.replaceChildren(
      el('div', { class: 'summary-grid' },
        el('div', {}, el('h3', {}, 'Run'), fig.length
          ? el('table', { class: 'params', id: 'run-figures' }, el('tbody', {}, fig.map(([k, v]) => el('tr', {}, el('th', {}, k), el('td', { class: 'num' }, typeof v === 'number' ? fmt(v) : String(v))))))
          : el('p', { class: 'notice' }, 'Run figures appear when the job has succeeded.'),
          r && r.intervals_us ? el('p', { class: 'sub' }, 'Recorded every (µs): ' + Object.entries(r.intervals_us).filter(([, v]) => v).map(([k, v]) => `${k} ${fmt(v)}`).join(', ')) : null),
        el('div', {}, el('h3', {}, 'Spec'),
          el('details', { open: true }, el('summary', {}, 'the spec as stored (defaults filled in)'), el('pre', { class: 'spec', id: 'job-spec' }, specText)),
          r ? el('details', {}, el('summary', {}, 'results.json'), el('pre', { class: 'spec', id: 'job-results' }, JSON.stringify(r, null, 2))) : null)));
  }

  // All plots, in the order of the paper's figures: one module per figure
  // (web/js/job/), each given the same context.
  async function drawPlots(r) {
    const base = `/v1/jobs/${id}`;
    const seriesCache = new Map();
    let curves = [];
    try { curves = (await api.get(`${base}/curves`)).curves || []; } catch { curves = []; }
    const ctx = {
      base, r, curves, spec: job.spec || {}, name: slug(jobTitle(job)), used: new Set(),
      // the series (shared by several plots): one fetch per window
      loadSeries: (w) => {
        const key = JSON.stringify(w);
        if (!seriesCache.has(key)) seriesCache.set(key, api.get(`${base}/series`, w).catch((e) => { seriesCache.delete(key); throw e; }));
        return seriesCache.get(key);
      },
      add: (title, subtitle, key) => { const c = card(title, subtitle, key); plots.append(c.card); return c; },
      guard: async (c, fn) => {
        try { await fn(); } catch (e) { notice(c.body, e.status === 404 || e.status === 409 ? `Not recorded for this run (${e.message}).` : `Could not load: ${e.message}`); }
      },
      pngOf: (c, title) => () => (c.body._uplot ? plotImage(c.body._uplot, title) : c.body.querySelector('canvas')),
    };
    for (const figure of FIGURES) await figure.draw(ctx);
  }

  if (isFinal(job.state)) { shownFinal = true; await renderResults(); } else renderSummary(null);
  return () => { if (stop) stop(); };
}
