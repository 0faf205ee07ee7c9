// End-to-end test of the web UI's sweeps (issue 7) in a real headless
// Chromium (Debian's /usr/bin/chromium driven by playwright-core) against
// the real daemon on a loopback port with a fresh SQLite file:
//   - a bad axis path: the server's error appears at that axis' field;
//   - a small wall-softness sweep submitted through the form (steel N = 10,
//     t_end 3000 µs, tolerance 1e-5, D_w = 0.5, 5, 19 on both walls, one
//     replica) is watched live to "succeeded";
//   - the table's rows equal GET /v1/sweeps/{id}: axis values, ρD, ρD_w,
//     the results' means, and the job links are the points' job ids;
//   - the log–log figures the axis allows (Figs. 7, 8, and 4a/b where the
//     erfc fits gave τ*, σ) drew markers, their exponent is the API's fit,
//     and the ones it does not allow (Figs. 4c/d, 5) say why;
//   - a chain-length sweep draws Fig. 5b with the paper's N^-1/2 line;
//   - error bars span mean ± stderr (std/√n over the replicas);
//   - a run refused by the size limit shows as a failed point with its error;
//   - a job's stored spec becomes a new sweep's base (#/sweeps?from=ID);
//   - the CSV download is the API's table; a scene starts with one click
//     and Cancel on the list cancels it; no script errors.
//
//   node tests/web/e2e_sweep.mjs <hertzchaind> <source web dir>
//
// The harness (daemon start, token, Chromium launch) is harness.mjs.  Exit 77
// (meson's skip) when chromium or tests/web/node_modules is missing and
// HC_WEB_TESTS is not "enabled"; with "enabled" (CI) that is a failure.
// Screenshots go to $HC_WEB_ARTIFACTS (default: ./artifacts), sweep-*.png.
import fs from 'node:fs';
import path from 'node:path';
import { openHarness } from './harness.mjs';

// the bad axis path is the one 400 the test provokes (POST /v1/sweeps); the
// job page probes data its job did not record (404 of /v1/jobs/ID/...)
const { base, token, page, pageErrors, artifacts, check, apiGet, apiPost, shot, close, report } =
  await openHarness({ tmpPrefix: 'hc-websweep-', expectedErrorUrl: /\/v1\/sweeps$|\/v1\/jobs\/\d+\/\w+/ });

const shotEl = (sel, name) => page.locator(sel).screenshot({ path: path.join(artifacts, name + '.png') });
const BASE = { name: 'web sweep base', chain: { n: 10, material: 'stainless_steel' },
  walls: { left: { d_prefactor: 1 }, right: { d_prefactor: 1 } }, t_end_us: 3000, tolerance: 1e-5 };
const DW = [0.5, 5, 19];
const t0 = Date.now();

try {
  // --- signed in (the token in localStorage, where the sign-in page keeps it) ---
  await page.goto(base + '/');
  await page.evaluate((t) => localStorage.setItem('hertzchain.token', t), token);
  await page.goto(base + '/#/sweeps');
  await page.waitForSelector('#new-sweep', { timeout: 10000 });
  check(await page.$eval('a[data-nav=sweeps]', (a) => a.classList.contains('active')), 'the Sweeps link in the header is active');

  // --- the scenes of GET /v1/scenes, one button each ---
  const scenes = (await apiGet('/v1/scenes')).scenes;
  const shownScenes = await page.$$eval('[data-scene-card]', (xs) => xs.map((x) => ({ name: x.dataset.sceneCard, text: x.textContent })));
  check(scenes.length > 0 && shownScenes.length === scenes.length
    && scenes.every((s) => { const c = shownScenes.find((x) => x.name === s.name); return c && c.text.includes(s.title) && c.text.includes(s.figure); }),
    'every scene is listed with its title and figure', `${scenes.length} vs ${shownScenes.length}`);

  // --- a bad axis path: the server's error at that axis' paths field ---
  await page.fill('#sweep-name', 'web sweep');
  await page.fill('#sweep-base', JSON.stringify(BASE, null, 2));
  await page.fill('[data-pointer="/axes/0/paths"]', 'walls.left.d_prefactor + chain.colour');
  await page.fill('[data-pointer="/axes/0/values"]', DW.join(', '));
  await page.fill('#sweep-replicas', '1');
  await page.click('#submit-sweep');
  await page.waitForSelector('.field-error[data-for="/axes/0/paths/1"]', { timeout: 10000 });
  const errAt = await page.$eval('.field-error[data-for="/axes/0/paths/1"]', (e) => {
    const prev = e.previousElementSibling;
    return { text: e.textContent, prevPointer: prev && prev.dataset.pointer, invalid: prev && prev.classList.contains('invalid') };
  });
  check(errAt.prevPointer === '/axes/0/paths' && errAt.invalid, 'the server’s error is shown at the axis paths field', JSON.stringify(errAt));
  check(/chain\.colour/.test(errAt.text) && /unknown path/.test(errAt.text), 'the message is the server’s (names the bad path)', errAt.text);
  check((await apiGet('/v1/sweeps')).sweeps.length === 0, 'the rejected sweep stored nothing');
  await shotEl('#new-sweep', 'sweep-02-form-error');

  // --- the sweep itself, from the form ---
  await page.fill('[data-pointer="/axes/0/paths"]', 'walls.left.d_prefactor + walls.right.d_prefactor');
  await page.click('#submit-sweep');
  await page.waitForURL(/#\/sweep\/\d+$/, { timeout: 10000 });
  const id = Number(/#\/sweep\/(\d+)$/.exec(page.url())[1]);
  // the state shown first (queued or running unless the runs beat the page)
  const firstState = await page.waitForSelector('#sweep-state[data-state]').then((e) => e.getAttribute('data-state'));
  const req = await apiGet(`/v1/sweeps/${id}`);
  check(req.n_points === 3 && req.replicas === 1 && req.axes.length === 1 && req.axes[0] === 'walls.left.d_prefactor+walls.right.d_prefactor'
    && req.points.map((p) => p.values[req.axes[0]]).join() === DW.join(), 'the form submitted the base, the axis and its values', JSON.stringify(req.axes));

  // --- watched live (the page polls) to succeeded ---
  await page.waitForSelector('#sweep-state[data-state=succeeded]', { timeout: 60000 });
  check(true, `sweep ${id} followed on the page from ${firstState} to succeeded without a reload (${((Date.now() - t0) / 1000).toFixed(1)} s into the test)`);
  await page.waitForFunction(() => document.querySelectorAll('#sweep-figures .sweep-fig').length >= 1, null, { timeout: 10000 });
  await page.waitForTimeout(300);
  const sweep = await apiGet(`/v1/sweeps/${id}`);
  const col = sweep.axes[0];

  // --- the table equals the API's points ---
  const rows = await page.$$eval('#sweep-table tbody tr', (trs) => trs.map((tr) => ({
    point: Number(tr.dataset.point), state: tr.dataset.state,
    axis: [...tr.querySelectorAll('td[data-axis]')].map((td) => JSON.parse(td.dataset.value)),
    rhoD: Number(tr.querySelector('[data-rho-d]').dataset.rhoD),
    rhoDw: JSON.parse(tr.querySelector('[data-rho-d-w]').dataset.rhoDW),
    jobs: [...tr.querySelectorAll('a[data-job]')].map((a) => ({ id: Number(a.dataset.job), href: a.getAttribute('href') })),
    means: [...tr.querySelectorAll('td[data-mean]')].map((td) => Number(td.dataset.mean)),
  })));
  const cols = await page.$$eval('#sweep-table th[data-col]', (ths) => ths.map((t) => t.dataset.col));
  check(rows.length === sweep.points.length, 'one table row per point', `${rows.length} rows, ${sweep.points.length} points`);
  for (const p of sweep.points) {
    const r = rows.find((x) => x.point === p.point) || {};
    const want = cols.map((c) => p.results[c]).filter((x) => x && x.n > 0 && x.mean !== null).map((x) => x.mean);
    check(r.axis && r.axis[0] === p.values[col] && r.rhoD === p.derived.rho_d_us2_mm2
      && r.rhoDw[0] === p.derived.rho_d_w_left_us2_mm2 && r.rhoDw[1] === p.derived.rho_d_w_right_us2_mm2 && r.state === p.state,
      `row ${p.point}: axis value, ρD, ρD_w and state are the API's`, JSON.stringify(r).slice(0, 200));
    check(r.means && want.length > 5 && r.means.length === want.length && r.means.every((v, i) => v === want[i]),
      `row ${p.point}: every result mean shown is the API's`, `${r.means} vs ${want}`);
    check(r.jobs && r.jobs.length === p.runs.length && p.runs.every((run, i) => r.jobs[i].id === run.job_id && r.jobs[i].href === `#/job/${run.job_id}`),
      `row ${p.point}: the job links are its runs' job ids`, JSON.stringify(r.jobs));
  }
  // τ* has a column only where some run's erfc fit converged: a 3000 µs
  // N = 10 run shows no relaxation Eq. (3) describes, and is refused.
  const anyTau = sweep.points.some((p) => p.results.tau_star_us && p.results.tau_star_us.n > 0);
  check(cols.includes('tau_star_us') === anyTau && cols.includes('kappa_final') && cols.includes('impulse_slope_left_kn') && !cols.includes('dct_peak_hz'),
    'result columns: those with values (no DCT peak without a listed grain, τ* only where a fit converged)', cols.join());
  // a link leads to that job's page
  const firstJob = sweep.points[0].runs[0].job_id;
  await page.click(`#sweep-table a[data-job="${firstJob}"]`);
  await page.waitForURL(new RegExp(`#/job/${firstJob}$`), { timeout: 5000 });
  await page.waitForSelector('#job-progress', { timeout: 10000 });
  check(true, 'a job link opens that job’s page');
  await page.goBack();
  await page.waitForSelector('#sweep-state[data-state=succeeded]', { timeout: 10000 });
  await page.waitForFunction(() => document.querySelectorAll('#sweep-figures .sweep-fig').length >= 1, null, { timeout: 10000 });
  await page.waitForTimeout(300);
  await shot('sweep-03-sweep');

  // --- the figures: drawn where the axis allows, else why not ---
  const figs = await page.evaluate(() => [...document.querySelectorAll('#sweep-figures .sweep-fig')].map((c) => {
    const u = c.querySelector('.hc-plot')._uplot;
    const st = u.series[1].points.fill;
    const colr = typeof st === 'function' ? st(u, 1) : st;
    const rgb = [1, 3, 5].map((i) => parseInt(colr.slice(i, i + 2), 16));
    const { left, top, width, height } = u.bbox;
    const img = u.ctx.getImageData(left, top, width, height).data;
    let hits = 0;
    for (let k = 0; k < img.length; k += 4) {
      if (Math.abs(img[k] - rgb[0]) + Math.abs(img[k + 1] - rgb[1]) + Math.abs(img[k + 2] - rgb[2]) < 60 && img[k + 3] > 100) hits++;
    }
    const f = c.querySelector('.fit-text');
    return { id: c.dataset.plot, colr, hits, xlog: u.scales.x.distr, ylog: u.scales.y.distr, fit: f.dataset.fit, exponent: f.dataset.exponent, text: f.textContent,
      markers: u.data[1].filter((v) => v !== null).length };
  }));
  const notDrawn = await page.$$eval('#sweep-not-drawn li[data-not-drawn]', (xs) => xs.map((x) => ({ id: x.dataset.notDrawn, text: x.textContent })));
  // Which figures this sweep can draw follows from the API's points: a
  // figure needs two distinct x with a positive y.  Figs. 7 and 8 (the
  // wall impulse) always have them here; the erfc fit behind τ*, σ (Fig. 4a/b)
  // may not converge in a run this short, and then the point has no value.
  const positive = (p, keys) => keys.some((k) => p.results[k] && p.results[k].n > 0 && p.results[k].mean > 0);
  const want = { fig4a: ['tau_star_us'], fig4b: ['sigma_us'], fig7: ['impulse_slope_left_kn', 'impulse_slope_right_kn'],
    fig8: ['overlap_32_left_mm1_5', 'overlap_32_right_mm1_5'] };
  const wantMarkers = Object.fromEntries(Object.entries(want).map(([k, keys]) => [k, sweep.points.filter((p) => positive(p, keys)).length]));
  const wantDrawn = Object.keys(want).filter((k) => wantMarkers[k] >= 2).sort().join();
  const drawnIds = figs.map((f) => f.id).sort().join();
  check(drawnIds === wantDrawn && /fig7/.test(drawnIds) && /fig8/.test(drawnIds),
    'a D_w sweep of one material draws those of Figs. 4a, 4b, 7, 8 that have two points', `${drawnIds} vs ${wantDrawn} ${JSON.stringify(wantMarkers)}`);
  for (const f of figs) {
    check(f.hits > 20 && f.markers === wantMarkers[f.id] && f.xlog === 3 && f.ylog === 3, `${f.id}: log–log plot drew its ${wantMarkers[f.id]} markers`, JSON.stringify(f));
    const apiFit = sweep.fits.find((x) => x.name === f.fit);
    check(apiFit && (apiFit.computed ? Number(f.exponent) === apiFit.exponent && f.text.includes(String(Number(apiFit.exponent.toPrecision(3))))
      : /not computed/.test(f.text) && f.text.includes(apiFit.message)), `${f.id}: the exponent shown is the API's fit ${f.fit} (or its reason)`, `${f.text} vs ${JSON.stringify(apiFit)}`);
  }
  const wantNot = ['fig4c', 'fig4d', 'fig5'].concat(Object.keys(want).filter((k) => wantMarkers[k] < 2)).sort().join();
  check(notDrawn.map((x) => x.id).sort().join() === wantNot
    && /no homogeneous points/.test(notDrawn.find((x) => x.id === 'fig4c').text)
    && /same N/.test(notDrawn.find((x) => x.id === 'fig5').text),
    'the figures not drawn (Figs. 4c/d, 5, …) say why', JSON.stringify(notDrawn));
  await shotEl('#plot-fig7', 'sweep-04-fig7');
  await shotEl('#plot-fig8', 'sweep-05-fig8');

  // --- downloads: the table as the API's CSV, a figure as PNG and CSV ---
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('button[data-download=CSV]')]);
  const csvText = fs.readFileSync(await csv.path(), 'utf8');
  const apiCsv = await (await fetch(base + `/v1/sweeps/${id}?format=csv`, { headers: { Authorization: 'Bearer ' + token } })).text();
  check(csvText === apiCsv && csvText.split('\n').filter((l) => l).length === 1 + DW.length, 'CSV download is the API’s table', csvText.slice(0, 80));
  const [png] = await Promise.all([page.waitForEvent('download'), page.click('#plot-fig8 .card-buttons button:text("PNG")')]);
  const pngBytes = fs.readFileSync(await png.path());
  check(pngBytes.subarray(1, 4).toString() === 'PNG' && pngBytes.length > 5000, 'a figure’s PNG download is a picture', String(pngBytes.length));
  const [fcsv] = await Promise.all([page.waitForEvent('download'), page.click('#plot-fig8 .card-buttons button:text("CSV")')]);
  const fcsvLines = fs.readFileSync(await fcsv.path(), 'utf8').trim().split('\n');
  check(fcsvLines.length === 1 + DW.length && /^point,rho_d_w,/.test(fcsvLines[0]), 'a figure’s CSV holds its points', fcsvLines[0]);

  // --- a chain-length sweep (through the API, 2 replicas): Fig. 5b with the
  // paper's N^-1/2 beside the fit, and Figs. 7, 8 not drawn (one D_w) ---
  const NS = [10, 20, 40];
  const len = await apiPost('/v1/sweeps', { name: 'chain length', base: Object.assign({}, BASE, { walls: { left: { d_prefactor: 19 }, right: { d_prefactor: 19 } } }),
    axes: [{ paths: ['chain.n'], values: NS }], replicas: 2, replica_perturbation: 1e-3 });
  await page.goto(base + `/#/sweep/${len.id}`);
  await page.waitForSelector('#sweep-state[data-state=succeeded]', { timeout: 60000 });
  await page.waitForSelector('#plot-fig5 .hc-plot', { timeout: 10000 });
  const lenApi = await apiGet(`/v1/sweeps/${len.id}`);
  const f5 = await page.evaluate(() => {
    const u = document.querySelector('#plot-fig5 .hc-plot')._uplot;
    const ref = u.series.findIndex((x) => /N\^−1\/2/.test(x.label));
    return { labels: u.series.map((x) => x.label), x: u.data[0], means: u.data[1], ref: ref > 0 ? u.data[ref] : null,
      text: document.querySelector('#plot-fig5 .fit-text').textContent, exponent: document.querySelector('#plot-fig5 .fit-text').dataset.exponent };
  });
  const kap = lenApi.points.map((p) => p.results.kappa_final.mean);
  check(JSON.stringify(f5.x) === JSON.stringify(NS) && f5.means.every((v, i) => v === kap[i]), 'Fig. 5b: κ_final markers at N = 10, 20, 40 are the API’s means', JSON.stringify(f5));
  // the reference is a power law of exponent −1/2: y(40)/y(10) = (40/10)^-1/2
  check(f5.ref && Math.abs(f5.ref[2] / f5.ref[0] - 0.5) < 1e-12, 'Fig. 5b: the dashed reference falls as N^-1/2', JSON.stringify(f5.ref));
  const kfit = lenApi.fits.find((x) => x.name === 'kappa_final_vs_n');
  check(kfit && kfit.computed && Number(f5.exponent) === kfit.exponent && f5.text.includes('±'), 'Fig. 5b: the fitted exponent ± error is the API’s', `${f5.text} vs ${JSON.stringify(kfit)}`);
  const lenNot = await page.$$eval('#sweep-not-drawn li[data-not-drawn]', (xs) => xs.map((x) => ({ id: x.dataset.notDrawn, text: x.textContent })));
  const f7 = lenNot.find((x) => x.id === 'fig7');
  check(f7 && /same D_w/.test(f7.text), 'Fig. 7 of a sweep at one D_w says why it is not drawn', JSON.stringify(lenNot));
  await shotEl('#plot-fig5', 'sweep-06-fig5');

  // --- a run the pool refuses (over the per-job size limit, 1e11 grain-steps:
  // 10 grains × 2e10 steps) fails its point; the others go on; the page
  // lists it with the server's message ---
  const part = await apiPost('/v1/sweeps', { name: 'one refused', base: Object.assign({}, BASE, { tolerance: undefined, dt_us: 0.05 }),
    axes: [{ paths: ['t_end_us'], values: [3000, 1e9] }] });
  await page.goto(base + `/#/sweep/${part.id}`);
  await page.waitForSelector('#sweep-state[data-state=partial]', { timeout: 60000 });
  const partApi = await apiGet(`/v1/sweeps/${part.id}`);
  const failedShown = await page.$$eval('#sweep-failed tr[data-failed-point]', (trs) => trs.map((tr) => ({ point: Number(tr.dataset.failedPoint), text: tr.textContent })));
  check(partApi.failed.length === 1 && failedShown.length === 1 && failedShown[0].point === partApi.failed[0].point
    && failedShown[0].text.includes(partApi.failed[0].error) && /over the limit/.test(partApi.failed[0].error),
    'a refused run is listed as failed with the server’s message', JSON.stringify({ failedShown, api: partApi.failed }));
  const rowStates = await page.$$eval('#sweep-table tbody tr', (trs) => trs.map((tr) => tr.dataset.state));
  check(JSON.stringify(rowStates) === JSON.stringify(partApi.points.map((p) => p.state)) && rowStates[1] === 'failed',
    'the table shows the failed point’s state', JSON.stringify(rowStates));
  await shot('sweep-07-partial');

  // --- error bars: ±1 stderr (std/√n of the replicas) above and below a marker.
  // The runs above are too short for a visible spread, so the figure module
  // is given a sweep object of the API's shape with a 30 % spread ---
  const bars = await page.evaluate(async () => {
    const { sweepFigure } = await import('/js/sweep/plot.js');
    const { FIGURES } = await import('/js/sweep/figures.js');
    const pt = (i, dw, m, sd) => ({ point: i, derived: { n: 38, rho_d_us2_mm2: 0.0551, d_w_left_mm_us2_mg: dw, d_w_right_mm_us2_mg: dw,
      rho_d_w_left_us2_mm2: 7.82 * dw, rho_d_w_right_us2_mm2: 7.82 * dw, homogeneous: false },
    results: { impulse_slope_left_kn: { mean: m, std: sd * Math.sqrt(5), stderr: sd, median: m, n: 5 }, impulse_slope_right_kn: { mean: m, std: sd * Math.sqrt(5), stderr: sd, median: m, n: 5 } } });
    const sw = { id: 0, name: 'bars', points: [pt(0, 0.05, 2e-3, 6e-4), pt(1, 0.5, 1e-3, 3e-4), pt(2, 5, 6e-4, 1e-4)], fits: [] };
    const f = sweepFigure(sw, FIGURES.find((x) => x.id === 'fig7'), 600);
    f.card.id = 'bars-check';
    document.getElementById('main').append(f.card);
    // uPlot draws in a later task
    await new Promise((r) => setTimeout(r, 200));
    const u = f.u;
    const colour = (x, y) => { const d = u.ctx.getImageData(Math.round(x), Math.round(y), 1, 1).data; return [d[0], d[1], d[2]]; };
    const isBlue = (c) => Math.abs(c[0] - 0x00) + Math.abs(c[1] - 0x72) + Math.abs(c[2] - 0xb2) < 90;
    // the 1.5 px line may fall on two pixel columns: either one will do
    const blueAt = (x, y) => [-1, 0, 1].some((dx) => isBlue(colour(x + dx, y)));
    // along the vertical through point 1: the bar from mean−stderr to mean+stderr
    const px = u.valToPos(0.5, 'x', true);
    const lo = u.valToPos(7e-4, 'y', true), hi = u.valToPos(1.3e-3, 'y', true), mean = u.valToPos(1e-3, 'y', true);
    const dpr = devicePixelRatio;
    let inBar = 0, n = 0;
    for (let y = hi + 2 * dpr; y < lo - 2 * dpr; y++) { if (Math.abs(y - mean) < 6 * dpr) continue; n++; if (blueAt(px, y)) inBar++; }
    const beyond = [hi - 6 * dpr, lo + 6 * dpr].map((y) => blueAt(px, y));
    f.card.remove();
    return { inBar, n, beyond, px, lo, hi, sample: colour(px, (lo + hi) / 2) };
  });
  check(bars.n > 10 && bars.inBar === bars.n && !bars.beyond[0] && !bars.beyond[1], 'error bars span mean ± stderr and stop there', JSON.stringify(bars));

  // --- a scene with one click, then Cancel on the list ---
  await page.goto(base + '/#/sweeps');
  await page.waitForSelector(`tr[data-sweep="${id}"][data-state=succeeded]`, { timeout: 10000 });
  await page.click('button[data-scene="wall-softness"]');
  await page.waitForURL(/#\/sweep\/\d+$/, { timeout: 10000 });
  const sid = Number(/#\/sweep\/(\d+)$/.exec(page.url())[1]);
  const scene = await apiGet(`/v1/sweeps/${sid}`);
  const wantScene = scenes.find((s) => s.name === 'wall-softness');
  check(sid !== id && scene.n_runs === wantScene.runs && scene.n_points === wantScene.points, 'one click starts the scene’s sweep', `${scene.n_points} points, ${scene.n_runs} runs`);
  await page.goto(base + '/#/sweeps');
  await page.waitForSelector(`button[data-cancel-sweep="${sid}"]`, { timeout: 10000 });
  await page.click(`button[data-cancel-sweep="${sid}"]`);
  const cancelled = await page.waitForSelector(`tr[data-sweep="${sid}"][data-state=cancelled]`, { timeout: 15000 }).then(() => true, () => false);
  const sceneState = (await apiGet(`/v1/sweeps/${sid}`)).state;
  check(cancelled && sceneState === 'cancelled', 'Cancel on the list cancels the sweep and the row shows it', sceneState);
  await shot('sweep-01-list');

  // --- a job's stored spec as the base of a new sweep: the job page's
  // "Sweep around this job" link (#/sweeps?from=ID) ---
  await page.goto(base + `/#/job/${firstJob}`);
  await page.click('a:text("Sweep around this job")');
  check(page.url().endsWith(`#/sweeps?from=${firstJob}`), 'the job page links a sweep around the job', page.url());
  await page.waitForFunction(() => { const b = document.querySelector('#sweep-base'); return b && /"t_end_us": 3000\b/.test(b.value); }, null, { timeout: 10000 })
    .catch(() => {});
  const fromSpec = JSON.parse(await page.inputValue('#sweep-base'));
  const jobSpec = (await apiGet(`/v1/jobs/${firstJob}`)).spec;
  check(JSON.stringify(fromSpec) === JSON.stringify(jobSpec) && fromSpec.walls.left.d_prefactor === DW[0],
    'a job’s stored spec becomes the base of a new sweep', JSON.stringify(fromSpec).slice(0, 200));

  check(pageErrors.length === 0, 'no script errors on the pages', pageErrors.join(' | '));
  console.log(`# test body took ${((Date.now() - t0) / 1000).toFixed(1)} s`);
} catch (e) {
  check(false, 'test ran to the end', (e.stack || String(e)) + (pageErrors.length ? '\npage errors: ' + pageErrors.join(' | ') : ''));
  await shot('sweep-99-failure').catch(() => {});
} finally {
  await close();
}
report();
