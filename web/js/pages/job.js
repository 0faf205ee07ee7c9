// One job: its state (live while it runs), spec and run figures, and the
// paper's plots of its results.  Every plot is robust to a missing stream or
// analysis section: it says what was not recorded or computed and why.

import * as api from '../api.js';
import { el, slug } from '../dom.js';
import { fmt, erfcModel, virialKineticFraction } from '../physics.js';
import { card, notice, linePlot, addDownloads, column, plotImage } from '../plot.js';
import { heatmap } from '../heatmap.js';
import { badge, progressBar, fmtTime, fmtSeconds } from './jobs.js';

// A column name with its unit suffix written out: "t_us" → "t (µs)".
const SYMBOLS = { sigma_k: 'σ_K', kappa: 'κ', omega_j2: 'Ω (J²)', vmax_mm_us: '|v_max| (mm/µs)', fit_mm_us: 'fit (mm/µs)' };

export function prettyColumn(name) {
  if (SYMBOLS[name]) return SYMBOLS[name];
  const units = [['_per_sqrt_j', '1/√J'], ['_mm2_us2', 'mm²/µs²'], ['_mm4_us4', 'mm⁴/µs⁴'], ['_mg_mm_us', 'mg·mm/µs'], ['_j2', 'J²'], ['_sqrt_j', '√J'], ['_mm_us', 'mm/µs'], ['_us', 'µs'], ['_hz', 'Hz'], ['_j', 'J'], ['_mm', 'mm'], ['_kn', 'kN']];
  for (const [suf, u] of units) if (name.endsWith(suf)) return `${name.slice(0, -suf.length).replace(/_/g, ' ')} (${u})`;
  return name.replace(/_/g, ' ');
}

// A DCT spectrum up to where its content ends: the rows up to the last
// frequency whose |coefficient| reaches 1e-3 of the largest, plus a quarter
// more (the full range runs to the Nyquist frequency of the samples, far
// above the bands of a granular chain).  The download keeps every row.
export function trimSpectrum(data) {
  const y = data[1] || [];
  let max = 0;
  for (const v of y) if (Math.abs(v) > max) max = Math.abs(v);
  let last = y.length - 1;
  while (last > 0 && !(Math.abs(y[last]) >= 1e-3 * max)) last--;
  const end = Math.min(y.length, Math.max(16, Math.ceil((last + 1) * 1.25)));
  return data.map((c) => c.slice(0, end));
}

// values / their largest magnitude (unchanged when all are 0).
export function normalise(c) {
  let m = 0;
  for (const v of c) if (Math.abs(v) > m) m = Math.abs(v);
  return m > 0 ? c.map((v) => (v === null ? null : v / m)) : c;
}

const isFinal = (s) => s === 'succeeded' || s === 'failed' || s === 'cancelled';

// The first of keys that obj has (analysis sections name values with their
// units: "tau_star_us"); undefined when none.
export function pick(obj, ...keys) {
  if (!obj) return undefined;
  for (const k of keys) if (obj[k] !== undefined && obj[k] !== null) return obj[k];
  return undefined;
}

// Whether an analysis section holds valid numbers, and if not why:
// {ok, why}.  A missing section was not selected or does not apply.
export function sectionState(results, key) {
  const s = results && results[key];
  if (s === undefined || s === null) return { ok: false, why: `not computed: the “${key}” analysis was not selected or does not apply to this system` };
  const st = s.status;
  const msg = s.message || (st && typeof st === 'object' ? st.message : '') || s.error || '';
  const ok = st === undefined ? !s.error && s.computed !== false
    : st === 'ok' || st === 0 || st === true || (typeof st === 'object' && (st.code === 0 || st.code === 'ok' || st.ok === true));
  return ok ? { ok: true, section: s } : { ok: false, section: s, why: `not computed: ${msg || (typeof st === 'string' ? st : 'no reason given')}` };
}

// A table of fitted parameters; every value carries data-param and
// data-value (the number as the API gave it) for the tests and for copying.
function paramTable(rows) {
  return el('table', { class: 'params' }, el('tbody', {}, rows.filter(Boolean).map(([label, key, value, unit, err]) =>
    el('tr', {}, el('th', {}, label),
      el('td', { class: 'num', 'data-param': key, 'data-value': value === undefined || value === null ? '' : String(value) },
        fmt(value) + (err !== undefined && err !== null && Number.isFinite(err) ? ` ± ${fmt(err, 2)}` : '')),
      el('td', { class: 'unit' }, unit || '')))));
}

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
      el('h2', {}, `#${job.id} `, job.name || 'unnamed job', ' ', stateBadge),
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
      job.cached ? el('span', { class: 'tag' }, ` results of job #${job.cached_from}`) : '');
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

  // All plots, in the order of the paper's figures.
  async function drawPlots(r) {
    const base = `/v1/jobs/${id}`;
    const spec = job.spec || {};
    const name = slug(job.name || `job-${id}`);
    const e0 = pick(r.energy, 'initial_j');
    const seriesCache = new Map();
    // The series (shared by several plots): one fetch per window.
    const loadSeries = (w) => {
      const key = JSON.stringify(w);
      if (!seriesCache.has(key)) seriesCache.set(key, api.get(`${base}/series`, w).catch((e) => { seriesCache.delete(key); throw e; }));
      return seriesCache.get(key);
    };
    let curves = [];
    try { curves = (await api.get(`${base}/curves`)).curves || []; } catch { curves = []; }
    // curves drawn from the series with the section's numbers instead
    const used = new Set(['erfc_fit', 'wall_impulse_left', 'wall_impulse_right']);

    const add = (title, subtitle, key) => { const c = card(title, subtitle, key); plots.append(c.card); return c; };
    const guard = async (c, fn) => {
      try { await fn(); } catch (e) { notice(c.body, e.status === 404 || e.status === 409 ? `Not recorded for this run (${e.message}).` : `Could not load: ${e.message}`); }
    };
    const pngOf = (c, title) => () => (c.body._uplot ? plotImage(c.body._uplot, title) : c.body.querySelector('canvas'));

    // 1. KE density map
    {
      const title = 'Kinetic-energy density, grain × time';
      const c = add(title, 'KE_i / E on a log colour scale (paper Figs. 1, 2, 9)', 'ke_density');
      await guard(c, async () => {
        const h = await heatmap(c.body, (w) => api.get(`${base}/ke_density`, w));
        if (!h) { notice(c.body, 'Not recorded: set record.ke_density_every_us to draw this map.'); return; }
        addDownloads(c.buttons, `${name}-ke-density`, { route: `${base}/ke_density`, query: h.window, png: () => h.canvas });
      });
    }

    // 2. |v_max|(t) with the erfc fit
    {
      const title = '|v_max|(t) and the erfc fit';
      const c = add(title, 'speed of the fastest grain; v_A·erfc((t − τ*)/σ) + v_B (paper Eq. 3, Figs. 3–4)', 'vmax');
      const st = sectionState(r, 'erfc_fit');
      const f = st.section || {};
      const p = { v_a: pick(f, 'v_a_mm_us', 'v_a'), tau_star: pick(f, 'tau_star_us', 'tau_star'), sigma: pick(f, 'sigma_us', 'sigma'), v_b: pick(f, 'v_b_mm_us', 'v_b') };
      const haveFit = st.ok && [p.v_a, p.tau_star, p.sigma, p.v_b].every(Number.isFinite);
      await guard(c, async () => {
        const plot = await linePlot(c.body, {
          xlabel: 't (µs)', ylabel: '|v_max| (mm/µs)', zoomFetch: true,
          series: [{ label: '|v_max|' }].concat(haveFit ? [{ label: 'erfc fit', color: '#d55e00', width: 2 }] : []),
          load: async (w) => {
            const s = await loadSeries(w);
            const t = column(s, 't_us'), v = column(s, 'vmax_mm_us');
            if (!t || !v) return null;
            return haveFit ? [t, v.map(Math.abs), t.map((x) => erfcModel(x, p))] : [t, v.map(Math.abs)];
          },
        });
        if (plot) addDownloads(c.buttons, `${name}-vmax`, { route: `${base}/series`, query: plot.window, png: pngOf(c, title) });
      });
      c.params.append(haveFit ? paramTable([
        ['τ*', 'tau_star_us', p.tau_star, 'µs', pick(f.stderr, 'tau_star_us')],
        ['σ', 'sigma_us', p.sigma, 'µs', pick(f.stderr, 'sigma_us')],
        ['R²', 'r2', pick(f, 'r2'), ''],
        ['v_A', 'v_a_mm_us', p.v_a, 'mm/µs', pick(f.stderr, 'v_a_mm_us')],
        ['v_B', 'v_b_mm_us', p.v_b, 'mm/µs', pick(f.stderr, 'v_b_mm_us')],
        ['points', 'points', pick(f, 'points'), ''],
      ]) : el('p', { class: 'notice', 'data-section': 'erfc_fit' }, 'erfc fit ' + (st.why || 'not computed')));
    }

    // 3. K(t)/E with the virial line
    {
      const title = 'K(t)/E and the virial share';
      const n = Number(spec.contact_exponent) || 2.5;
      const vir = virialKineticFraction(n);
      const c = add(title, `kinetic energy over the total; virial theorem n/(n+2) = ${fmt(vir)} for n = ${fmt(n)}`, 'ke_fraction');
      await guard(c, async () => {
        const plot = await linePlot(c.body, {
          xlabel: 't (µs)', ylabel: 'K / E', zoomFetch: true,
          series: [{ label: 'K/E' }, { label: `virial ${n === 2.5 ? '5/9' : fmt(vir)}`, color: '#d55e00', width: 2, dash: [6, 4] }],
          load: async (w) => {
            const s = await loadSeries(w);
            const t = column(s, 't_us'), k = column(s, 'kinetic_j'), tot = column(s, 'total_j');
            if (!t || !k) return null;
            const e = e0 || (tot && tot[0]);
            return [t, k.map((x) => x / e), t.map(() => vir)];
          },
        });
        if (plot) addDownloads(c.buttons, `${name}-ke-fraction`, { route: `${base}/series`, query: plot.window, png: pngOf(c, title) });
      });
      const st = sectionState(r, 'energy_partition');
      const s = st.section || {};
      c.params.append(st.ok ? paramTable([
        ['late-window ⟨K/E⟩', 'ke_fraction', pick(s, 'ke_fraction'), '', pick(s, 'ke_fraction_std')],
        ['virial n/(n+2)', 'virial', pick(s, 'virial'), ''],
        ['deviation', 'deviation', pick(s, 'deviation'), ''],
        ['late window from', 'late_start_us', pick(s, 'late_start_us'), 'µs'],
      ]) : el('p', { class: 'notice', 'data-section': 'energy_partition' }, 'energy partition ' + st.why));
    }

    // 4. κ(t)
    await curvePlot('ke_fluctuation', 'Kinetic-energy fluctuation κ(t)', 'σ_K over intervals τ and their running mean κ (paper Eq. 5, Fig. 5)', {
      ylabel: 'σ_K, κ (relative to ⟨K⟩_v)', xlog: false,
      params: (s) => [['τ', 'interval_us', pick(s, 'interval_us'), 'µs'], ['κ(t → end)', 'kappa_final', pick(s, 'kappa_final'), ''],
        ['σ_K, last interval', 'sigma_k_final', pick(s, 'sigma_k_final'), ''], ['⟨K⟩_v', 'virial_ke_j', pick(s, 'virial_ke_j'), 'J'],
        ['intervals', 'intervals', pick(s, 'intervals'), '']],
    });

    // 5. velocity histogram with the MB fit
    await curvePlot('maxwell_boltzmann', 'Late-window velocity distribution', 'histogram of w = √m·v with the Maxwell–Boltzmann fit (paper Fig. 6)', {
      ylabel: 'p(w) (1/√J)', bars: true,
      params: (s) => [['kT', 'kt_j', pick(s, 'kt_j'), 'J', pick(s, 'kt_stderr_j')], ['kT from moments', 'kt_moment_j', pick(s, 'kt_moment_j'), 'J'],
        ['K = N kT/2', 'ke_from_kt_j', pick(s, 'ke_from_kt_j'), 'J'], ['⟨Σ m v²/2⟩', 'ke_mean_j', pick(s, 'ke_mean_j'), 'J'],
        ['ratio', 'ke_ratio', pick(s, 'ke_ratio'), ''], ['KS statistic', 'ks_statistic', pick(s, 'ks_statistic'), ''], ['R²', 'r2', pick(s, 'r2'), ''],
        ['samples', 'samples', pick(s, 'samples'), '']],
    });

    // 6. contacts
    {
      const title = 'Contacts';
      const c = add(title, 'grain–grain and grain–wall contacts in compression (δ > 0) (paper Fig. 7a, c)', 'contacts');
      await guard(c, async () => {
        const plot = await linePlot(c.body, {
          xlabel: 't (µs)', ylabel: 'contacts', zoomFetch: true,
          series: [{ label: 'grain–grain' }, { label: 'grain–wall' }],
          load: async (w) => {
            const s = await loadSeries(w);
            const t = column(s, 't_us'), gg = column(s, 'contacts_grain_grain'), gw = column(s, 'contacts_grain_wall');
            return t && gg && gw ? [t, gg, gw] : null;
          },
        });
        if (plot) addDownloads(c.buttons, `${name}-contacts`, { route: `${base}/series`, query: plot.window, png: pngOf(c, title) });
      });
      const st = sectionState(r, 'contacts');
      const s = st.section || {};
      c.params.append(st.ok ? paramTable([
        ['late ⟨grain–grain⟩', 'grain_grain_mean', pick(s, 'grain_grain_mean'), '', pick(s, 'grain_grain_std')],
        ['late ⟨grain–wall⟩', 'grain_wall_mean', pick(s, 'grain_wall_mean'), '', pick(s, 'grain_wall_std')],
        ['late window from', 'late_start_us', pick(s, 'late_start_us'), 'µs'],
      ]) : el('p', { class: 'notice', 'data-section': 'contacts' }, 'contacts ' + st.why));
    }

    // 7. cumulative wall impulse with its fitted slope
    {
      const title = 'Cumulative wall impulse';
      const c = add(title, 'I(t) = ∫F dt on each wall, with the late-window linear fit (paper Figs. 7b, d and 8)', 'wall_impulse');
      const st = sectionState(r, 'wall_impulse');
      const s = st.section || {};
      const side = (k) => (s[k] && s[k].present !== false && Number.isFinite(pick(s[k], 'slope')) ? s[k] : null);
      const L = st.ok ? side('left') : null, R = st.ok ? side('right') : null;
      const lateFrom = pick(s, 'late_start_us') ?? r.late_start_us;
      await guard(c, async () => {
        const extra = [];
        if (L) extra.push({ label: 'left fit', color: '#56b4e9', width: 2, dash: [6, 4] });
        if (R) extra.push({ label: 'right fit', color: '#e69f00', width: 2, dash: [6, 4] });
        const plot = await linePlot(c.body, {
          xlabel: 't (µs)', ylabel: 'I (mg·mm/µs = mN·s)', zoomFetch: true,
          series: [{ label: 'left wall' }, { label: 'right wall' }].concat(extra),
          load: async (w) => {
            const d = await loadSeries(w);
            const t = column(d, 't_us'), il = column(d, 'impulse_left'), ir = column(d, 'impulse_right');
            if (!t || !il || !ir) return null;
            const fit = (q) => t.map((x) => (lateFrom === undefined || x >= lateFrom ? q.intercept + q.slope * x : null));
            return [t, il, ir].concat(L ? [fit(L)] : [], R ? [fit(R)] : []);
          },
        });
        if (plot) addDownloads(c.buttons, `${name}-wall-impulse`, { route: `${base}/series`, query: plot.window, png: pngOf(c, title) });
      });
      const rows = [];
      for (const [lab, q, k] of [['left', L, 'left'], ['right', R, 'right']]) {
        if (!q) continue;
        rows.push([`${lab}: slope dI/dt`, `${k}.slope`, pick(q, 'slope'), 'kN (mean force)', pick(q, 'slope_stderr')],
          [`${lab}: R²`, `${k}.r2`, pick(q, 'r2'), ''],
          [`${lab}: ⟨δ^3/2⟩`, `${k}.overlap_32`, pick(q, 'overlap_32'), 'mm^1.5'],
          [`${lab}: D_w`, `${k}.d_w`, pick(q, 'd_w'), 'mm·µs²/mg']);
      }
      c.params.append(rows.length ? paramTable(rows) : el('p', { class: 'notice', 'data-section': 'wall_impulse' }, 'wall impulse ' + (st.ok ? 'not computed: no wall is present' : st.why)));
    }

    // 8. DCT spectra
    const dct = curves.filter((n) => /^dct_grain_\d+$/.test(n)).sort((a, b) => Number(a.split('_')[2]) - Number(b.split('_')[2]));
    if (dct.length === 0) {
      const c = add('DCT spectra', 'discrete cosine transforms of listed grains’ velocities (paper Fig. 10)', 'dct');
      const st = r.dct_status ? sectionState({ dct: r.dct_status }, 'dct') : sectionState(r, 'dct');
      notice(c.body, 'DCT ' + (st.ok ? 'computed, but no spectrum was stored' : st.why + ' (list grains in record.grain_velocities)'));
    }
    const dctSections = Array.isArray(r.dct) ? r.dct : r.dct && Array.isArray(r.dct.grains) ? r.dct.grains : [];
    for (const cname of dct) {
      const g = Number(cname.split('_')[2]);
      const s = dctSections.find((x) => x && x.grain === g) || {};
      await curvePlot(cname, `DCT spectrum of grain ${g}`, 'coefficients of the velocity’s DCT-II, components below the cut removed (paper Fig. 10)', {
        section: s, trim: true, y2: 2,
        params: (q) => [['peak', 'peak_hz', pick(q, 'peak_hz'), 'Hz'],
          ...(q.bands || []).slice(0, 3).map((b, k) => [`band ${k + 1}: ${fmt(b.lo_hz)}–${fmt(b.hi_hz)} Hz, power share`, `bands.${k}.fraction`, b.fraction, '']),
          ['cut', 'cut_hz', pick(q, 'cut_hz'), 'Hz'],
          ['resolution', 'resolution_hz', pick(q, 'resolution_hz'), 'Hz'], ['window', 'window_us', pick(q, 'window_us'), 'µs']],
      });
    }

    // 9. energy error
    {
      const title = 'Energy error';
      const c = add(title, 'total_j(t) / E0 − 1: the integrator’s drift', 'energy_error');
      await guard(c, async () => {
        const plot = await linePlot(c.body, {
          xlabel: 't (µs)', ylabel: 'E(t)/E0 − 1', zoomFetch: true, ySize: 84,
          series: [{ label: 'E/E0 − 1' }],
          load: async (w) => {
            const s = await loadSeries(w);
            const t = column(s, 't_us'), tot = column(s, 'total_j');
            if (!t || !tot) return null;
            const e = e0 || tot[0];
            return [t, tot.map((x) => x / e - 1)];
          },
        });
        if (plot) addDownloads(c.buttons, `${name}-energy-error`, { route: `${base}/series`, query: plot.window, png: pngOf(c, title) });
      });
      c.params.append(paramTable([['max |ΔE/E|', 'max_rel_error', pick(r.energy, 'max_rel_error'), ''], ['final ΔE/E', 'final_rel_error', pick(r.energy, 'final_rel_error'), '']]));
    }

    // 10. velocities of the listed grains
    if ((spec.record?.grain_velocities || []).length) {
      const title = 'Velocities of the listed grains';
      const c = add(title, 'v_i(t) of record.grain_velocities', 'grain_velocities');
      await guard(c, async () => {
        const plot = await linePlot(c.body, {
          xlabel: 't (µs)', ylabel: 'v (mm/µs)', zoomFetch: true,
          series: spec.record.grain_velocities.map((g) => ({ label: `grain ${g}` })),
          load: async (w) => {
            const d = await api.get(`${base}/grain_velocities`, w);
            return d.data;
          },
        });
        if (plot) addDownloads(c.buttons, `${name}-grain-velocities`, { route: `${base}/grain_velocities`, query: plot.window, png: pngOf(c, title) });
      });
    }

    // 11. the far-wall force pulse of the first reflection (the soft-wall
    // dwell of Fig. 1) and the Thirumalai–Mountain metric (ergodicity)
    if (sectionState(r, 'wall_rebound').section || curves.includes('wall_rebound')) {
      await curvePlot('wall_rebound', 'Rebound at the far wall', 'force of the far wall during the first reflection of the initial wave; dwell = time above the fraction of its peak', {
        ylabel: 'F (kN)',
        params: (q) => [['dwell', 'dwell_us', pick(q, 'dwell_us'), 'µs'], ['arrival', 'arrival_us', pick(q, 'arrival_us'), 'µs'],
          ['peak at', 'peak_us', pick(q, 'peak_us'), 'µs'], ['peak force', 'peak_force', pick(q, 'peak_force'), 'kN'],
          ['release', 'release_us', pick(q, 'release_us'), 'µs'], ['fraction of peak', 'fraction', pick(q, 'fraction'), '']],
      });
    }
    if (sectionState(r, 'ergodicity').section || curves.includes('ergodicity')) {
      await curvePlot('ergodicity', 'Ergodicity: energy metric Ω(t)', 'Ω(t) = (1/N) Σ [ē_i(t) − ⟨ē(t)⟩]², decaying as t^−exponent for an ergodic chain', {
        ylog: true, xlog: true, ylabel: 'Ω (J²)',
        params: (q) => [['decay exponent', 'exponent', pick(q, 'exponent'), '', pick(q, 'exponent_stderr')],
          ['fit from', 'fit_from_us', pick(q, 'fit_from_us'), 'µs'], ['fit to', 'fit_to_us', pick(q, 'fit_to_us'), 'µs']],
      });
    }

    // 12. any further curve an analysis stored
    for (const cname of curves) {
      if (used.has(cname)) continue;
      await curvePlot(cname, cname.replace(/_/g, ' '), `curve “${cname}” of the analyses`, {});
    }

    // A curve of an analysis, columns[0] on x and the rest as lines (bars:
    // the second column as a histogram).  Says so when it is missing.
    async function curvePlot(cname, title, subtitle, o) {
      used.add(cname);
      const c = add(title, subtitle, cname);
      const key = cname.startsWith('dct_grain_') ? 'dct' : cname;
      const st = o.section ? { ok: true, section: o.section } : sectionState(r, key);
      if (!curves.includes(cname)) {
        notice(c.body, st.ok ? `The “${cname}” analysis stored no curve.` : `${title}: ${st.why}`);
        return;
      }
      await guard(c, async () => {
        // curve routes take no query: the whole curve (they are short)
        const reply = await api.get(`${base}/curves/${cname}`);
        const cols = reply.columns || [];
        const plot = await linePlot(c.body, {
          xlabel: prettyColumn(cols[0] || 'x'), ylabel: o.ylabel || prettyColumn(cols[1] || 'y'), xlog: o.xlog, ylog: o.ylog,
          y2label: o.y2 ? `${prettyColumn(cols[o.y2] || '').replace(/ \(.*\)$/, '')} / its maximum` : undefined,
          series: cols.slice(1).map((cn, i) => ({ label: prettyColumn(cn), bars: o.bars && i === 0, width: o.bars && i > 0 ? 2 : undefined,
            y2: o.y2 === i + 1, color: o.y2 === i + 1 ? '#d55e00' : undefined })).map((x, i) => (o.y2 === i + 1 ? Object.assign(x, { label: x.label.replace(/ \(.*\)$/, '') + ' (relative)' }) : x)),
          load: async () => {
            let d = o.trim ? trimSpectrum(reply.data) : reply.data;
            // log axes: only rows with positive values on them
            if (o.xlog || o.ylog) {
              const keep = d[0].map((x, i) => (!o.xlog || x > 0) && (!o.ylog || d[1][i] > 0));
              d = d.map((c) => c.filter((_, i) => keep[i]));
            }
            // the y2 series relative to its maximum: powers of ~1e-20 are
            // below what uPlot's tick steps reach, and the band shape is
            // what Fig. 10 is read for
            if (o.y2) d = d.map((c, i) => (i === o.y2 ? normalise(c) : c));
            return d;
          },
        });
        if (plot) addDownloads(c.buttons, `${name}-${slug(cname)}`, { json: () => reply, png: pngOf(c, title) });
      });
      if (o.params && st.ok) c.params.append(paramTable(o.params(st.section)));
      else if (o.params) c.params.append(el('p', { class: 'notice', 'data-section': key }, st.why));
    }
  }

  if (isFinal(job.state)) { shownFinal = true; await renderResults(); } else renderSummary(null);
  return () => { if (stop) stop(); };
}
