// End-to-end test of the web UI in a real headless Chromium (Debian's
// /usr/bin/chromium driven by playwright-core; never a browser download)
// against the real daemon on a loopback port with a fresh SQLite file.
//
//   node tests/web/e2e.mjs <hertzchaind> <source web dir>
//
// Exit 77 (meson's skip) when chromium or tests/web/node_modules is missing
// and HC_WEB_TESTS is not "enabled"; with "enabled" (CI) that is a failure.
// Screenshots go to $HC_WEB_ARTIFACTS (default: ./artifacts).
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { openHarness } from './harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
// The wrong token (/v1/me) and the bad spec (/v1/jobs) are the HTTP errors
// this test provokes.
const { base, token, page, pageErrors, artifacts, check, apiGet, apiPost, shot, close, report } =
  await openHarness({ tmpPrefix: 'hc-web-', expectedErrorUrl: /\/v1\/me$|\/v1\/jobs$/ });

try {
  // --- sign in with the first-start token ---
  await page.goto(base + '/');
  await page.waitForSelector('#signin-form', { timeout: 10000 });
  check(page.url().endsWith('#/signin'), 'signed-out visitor is sent to the sign-in page');
  await shot('00-signin');
  await page.fill('#token', 'not-a-token');
  await page.click('#signin-form button[type=submit]');
  await page.waitForFunction(() => document.querySelector('#signin-error').textContent.length > 0);
  check(/not valid/.test(await page.textContent('#signin-error')), 'a wrong token is refused');
  await page.fill('#token', token);
  await page.click('#signin-form button[type=submit]');
  await page.waitForSelector('#jobs-table', { timeout: 10000 });
  check(await page.evaluate(() => localStorage.getItem('hertzchain.token')) === token, 'token kept in localStorage');
  check(/admin/.test(await page.textContent('#who')), 'header shows the signed-in admin');

  // --- new-job form: a server validation error appears at its field ---
  await page.goto(base + '/#/new');
  await page.waitForSelector('#new-job [data-pointer="/chain/n"]');
  await page.click('#new-job button[data-preset]');      // presets load into the form
  check(await page.inputValue('[data-pointer="/chain/n"]') !== '', 'a preset fills the form');
  await page.fill('[data-pointer="/chain/n"]', '38');
  await page.click('text=+ segment of other grains');
  await page.fill('[data-pointer="/chain/segments/0/first"]', '30');
  await page.fill('[data-pointer="/chain/segments/0/last"]', '45');
  await page.click('#submit-job');
  const errSel = '.field-error[data-for="/chain/segments/0/last"]';
  await page.waitForSelector(errSel, { timeout: 10000 });
  const errAt = await page.evaluate((sel) => {
    const e = document.querySelector(sel);
    const prev = e.previousElementSibling;
    return { text: e.textContent, prevPointer: prev && prev.dataset.pointer, invalid: prev && prev.classList.contains('invalid') };
  }, errSel);
  check(errAt.prevPointer === '/chain/segments/0/last' && errAt.invalid, 'server error shown beside the field its pointer names', JSON.stringify(errAt));
  check(/45/.test(errAt.text), 'the error message is the server’s', errAt.text);
  await shot('02-form-error');

  // --- custom material constants and a kick from the form reach the spec ---
  await page.goto(base + '/#/jobs');
  await page.goto(base + '/#/new');
  await page.waitForSelector('[data-pointer="/chain/n"]');
  await page.fill('[data-pointer="/name"]', 'custom grains');
  await page.fill('[data-pointer="/chain/n"]', '10');
  await page.selectOption('[data-pointer="/chain/material"]', '__custom');
  await page.fill('[data-pointer="/chain/material/youngs_modulus_gpa"]', '100');
  await page.fill('[data-pointer="/chain/material/poisson_ratio"]', '0.3');
  await page.fill('[data-pointer="/chain/material/density_mg_mm3"]', '5');
  await page.click('text=+ kick');
  await page.fill('[data-pointer="/kicks/1/grain"]', '10');
  await page.fill('[data-pointer="/kicks/1/velocity_mm_us"]', '-1e-4');
  await page.fill('[data-pointer="/t_end_us"]', '200');
  await page.click('#submit-job');
  await page.waitForURL(/#\/job\/\d+$/, { timeout: 10000 });
  const cid = Number(/#\/job\/(\d+)$/.exec(page.url())[1]);
  const cspec = (await apiGet(`/v1/jobs/${cid}`)).spec;
  check(JSON.stringify(cspec.chain.material) === JSON.stringify({ youngs_modulus_gpa: 100, poisson_ratio: 0.3, density_mg_mm3: 5 })
    && cspec.kicks.length === 2 && cspec.kicks[1].grain === 10 && cspec.kicks[1].velocity_mm_us === -1e-4,
    'custom Y, σ, ρ and a second kick from the form reach the stored spec', JSON.stringify({ m: cspec.chain.material, k: cspec.kicks }));

  // --- submit a small job from the form ---
  await page.goto(base + '/#/jobs');
  await page.goto(base + '/#/new');
  await page.waitForSelector('[data-pointer="/chain/n"]');
  const job = JSON.parse(fs.readFileSync(path.join(here, 'small-job.json'), 'utf8'));
  await page.fill('[data-pointer="/name"]', job.name);
  await page.fill('[data-pointer="/chain/n"]', String(job.chain.n));
  await page.selectOption('[data-pointer="/chain/material"]', job.chain.material);
  await page.selectOption('[data-pointer="/walls/left"]', 'd');
  await page.fill('[data-pointer="/walls/left/d_prefactor"]', String(job.walls.left.d_prefactor));
  await page.selectOption('[data-pointer="/walls/right"]', 'd');
  await page.fill('[data-pointer="/walls/right/d_prefactor"]', String(job.walls.right.d_prefactor));
  await page.fill('[data-pointer="/t_end_us"]', String(job.t_end_us));
  await page.selectOption('[data-pointer="/dt_us-kind"]', 'tolerance');
  await page.fill('[data-pointer="/tolerance"]', String(job.tolerance));
  await page.fill('[data-pointer="/record/ke_density_every_us"]', String(job.record.ke_density_every_us));
  await page.fill('[data-pointer="/record/grain_velocities"]', job.record.grain_velocities.join(', '));
  await page.uncheck('#analyses-auto');
  for (const a of await page.$$eval('input[name=analysis]', (xs) => xs.map((x) => x.value))) {
    if (job.analyses.includes(a)) await page.check(`input[name=analysis][value=${a}]`); else await page.uncheck(`input[name=analysis][value=${a}]`);
  }
  await shot('03-new-job');
  await page.click('#submit-job');
  await page.waitForURL(/#\/job\/\d+$/, { timeout: 10000 });
  const id = Number(/#\/job\/(\d+)$/.exec(page.url())[1]);
  const stored = await apiGet(`/v1/jobs/${id}`);
  check(stored.spec.chain.n === job.chain.n && stored.spec.t_end_us === job.t_end_us && stored.spec.walls.left.d_prefactor === job.walls.left.d_prefactor,
    'the form submitted the spec that was filled in', JSON.stringify(stored.spec).slice(0, 300));

  // --- watch it finish ---
  await page.waitForSelector('#job-progress[data-state=succeeded]', { timeout: 180000 });
  check(true, `job ${id} reached succeeded on the page`);
  await page.waitForSelector('#plot-ke_density canvas.heatmap', { timeout: 30000 });
  await page.waitForFunction(() => document.querySelectorAll('.plot-card').length >= 8 && !document.querySelector('.card-body.loading'), null, { timeout: 30000 });
  await page.waitForTimeout(500);
  await shot('04-job');

  const results = await apiGet(`/v1/jobs/${id}/results`);

  // every uPlot drew its first series: pixels of that series' colour in the plot area
  const drawn = await page.evaluate(() => [...document.querySelectorAll('.hc-plot')].map((b) => {
    const u = b._uplot;
    const card = b.closest('.plot-card').dataset.plot;
    const st = u.series[1].stroke;
    const c = typeof st === 'function' ? st(u, 1) : st;   // uPlot keeps it as a function
    const rgb = [1, 3, 5].map((i) => parseInt(c.slice(i, i + 2), 16));
    const { left, top, width, height } = u.bbox;
    const img = u.ctx.getImageData(left, top, width, height).data;
    let hits = 0;
    for (let k = 0; k < img.length; k += 4) {
      if (Math.abs(img[k] - rgb[0]) + Math.abs(img[k + 1] - rgb[1]) + Math.abs(img[k + 2] - rgb[2]) < 60 && img[k + 3] > 100) hits++;
    }
    const finite = u.data[1].filter((v) => v !== null && Number.isFinite(v)).length;
    return { card, hits, finite, points: u.data[0].length };
  }));
  for (const want of ['vmax', 'ke_fraction', 'contacts', 'wall_impulse', 'energy_error', 'ke_fluctuation', 'maxwell_boltzmann', 'grain_velocities']) {
    const d = drawn.find((x) => x.card === want);
    check(d && d.hits > 30 && d.finite > 5, `plot ${want} drew real data`, JSON.stringify(d));
  }
  const dctDrawn = drawn.filter((x) => /^dct_grain_/.test(x.card));
  check(dctDrawn.length === job.record.grain_velocities.length && dctDrawn.every((d) => d.hits > 30), 'a DCT spectrum drawn for each listed grain', JSON.stringify(dctDrawn));

  // the heatmap: many colours in the map, colour bar range = the data's
  const heat = await page.evaluate(() => {
    const c = document.querySelector('#plot-ke_density canvas.heatmap');
    const g = c.getContext('2d');
    const k = c.width / parseFloat(c.style.width);
    const img = g.getImageData(60 * k, 14 * k, (parseFloat(c.style.width) - 180) * k, 300 * k).data;
    const colours = new Set();
    for (let i = 0; i < img.length; i += 16) colours.add((img[i] << 16) | (img[i + 1] << 8) | img[i + 2]);
    return { lo: Number(c.dataset.lo), hi: Number(c.dataset.hi), colours: colours.size, caption: document.querySelector('#plot-ke_density .colorbar-range').textContent };
  });
  const ked = await apiGet(`/v1/jobs/${id}/ke_density?max_points=0`);
  let hi = -Infinity, lo = Infinity;
  for (const col of ked.data.slice(1)) for (const v of col) if (v > 0) { if (v > hi) hi = v; if (v < lo) lo = v; }
  lo = Math.max(lo, hi * 1e-8);
  check(heat.colours > 40, 'KE density map drew many colours', String(heat.colours));
  check(heat.hi === hi && Math.abs(heat.lo / lo - 1) < 1e-12, 'colour bar range = max KE/E of the data and its floor', `page ${heat.lo}..${heat.hi}, data ${lo}..${hi}`);
  check(ked.columns.length === job.chain.n + 1, 'KE density has one column per grain');

  // dragging across the map zooms in time: the rows of that window are fetched
  await page.locator('#plot-ke_density canvas.heatmap').scrollIntoViewIfNeeded();
  const box = await page.locator('#plot-ke_density canvas.heatmap').boundingBox();
  const y = box.y + box.height / 2;
  const zoomReq = page.waitForRequest((r) => /\/ke_density\?.*from_us=/.test(r.url()), { timeout: 10000 });
  await page.mouse.move(box.x + 60 + (box.width - 180) * 0.1, y);
  await page.mouse.down();
  await page.mouse.move(box.x + 60 + (box.width - 180) * 0.2, y, { steps: 5 });
  await page.mouse.up();
  const zr = await zoomReq.then((r) => new URL(r.url()).searchParams, () => null);
  await page.waitForTimeout(500);
  const win = await page.$eval('#plot-ke_density canvas.heatmap', (c) => [Number(c.dataset.t0), Number(c.dataset.t1)]);
  check(zr && Math.abs(Number(zr.get('from_us')) - win[0]) < 1e-6 && win[1] - win[0] < 0.2 * job.t_end_us && win[0] > 0,
    'dragging on the KE map fetches and shows that time window', `${zr}, shown ${win}`);
  await page.locator('#plot-ke_density').screenshot({ path: path.join(artifacts, '06-ke-density-zoomed.png') });
  await page.dblclick('#plot-ke_density canvas.heatmap');

  // erfc fit: the numbers shown are the API's
  const fit = results.erfc_fit || {};
  for (const [key, apiKey] of [['tau_star_us', 'tau_star_us'], ['sigma_us', 'sigma_us'], ['r2', 'r2']]) {
    const shown = await page.$eval(`#plot-vmax [data-param="${key}"]`, (e) => ({ value: Number(e.dataset.value), text: e.textContent })).catch(() => null);
    const want = fit[apiKey];
    check(shown && shown.value === want && Math.abs(parseFloat(shown.text) / want - 1) < 1e-3,
      `erfc ${key} shown equals the API's`, `${JSON.stringify(shown)} vs ${want}`);
  }

  // the log toggles redraw κ(t) on log–log axes (its long tail ~ 1/t)
  await page.check('#plot-ke_fluctuation .plot-tools input >> nth=0');
  await page.check('#plot-ke_fluctuation .plot-tools input >> nth=1');
  const logged = await page.evaluate(() => {
    const u = document.querySelector('#plot-ke_fluctuation .hc-plot')._uplot;
    return { x: u.scales.x.distr, y: u.scales.y.distr, n: u.data[0].length, min: u.scales.x.min };
  });
  check(logged.x === 3 && logged.y === 3 && logged.n > 5 && logged.min > 0, 'log toggles put κ(t) on log–log axes', JSON.stringify(logged));
  await page.locator('#plot-ke_fluctuation').screenshot({ path: path.join(artifacts, '07-kappa-loglog.png') });

  // downloads: CSV of the visible window and a PNG of the plot
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#plot-vmax .card-buttons button:text("CSV")')]);
  const csvText = fs.readFileSync(await csv.path(), 'utf8');
  check(csvText.startsWith('t_us,') && csvText.split('\n').length > 100, 'CSV download is the series at full resolution', csvText.slice(0, 80));
  const [png] = await Promise.all([page.waitForEvent('download'), page.click('#plot-vmax .card-buttons button:text("PNG")')]);
  const pngBytes = fs.readFileSync(await png.path());
  check(pngBytes.subarray(1, 4).toString() === 'PNG' && pngBytes.length > 5000, 'PNG download is a picture', String(pngBytes.length));

  // zooming the |v_max| plot fetches finer data for the window
  const zoom = await page.evaluate(async () => {
    const u = document.querySelector('#plot-vmax .hc-plot')._uplot;
    const x0 = u.data[0][0], x1 = u.data[0][u.data[0].length - 1];
    const before = u.data[0].length;
    u.setScale('x', { min: x0 + (x1 - x0) * 0.4, max: x0 + (x1 - x0) * 0.45 });
    await new Promise((r) => setTimeout(r, 1500));
    const xs = u.data[0];
    return { before, after: xs.length, first: xs[0], last: xs[xs.length - 1], min: x0 + (x1 - x0) * 0.4, max: x0 + (x1 - x0) * 0.45, spacing: (xs[xs.length - 1] - xs[0]) / xs.length };
  });
  check(zoom.first >= zoom.min - 1e-9 && zoom.last <= zoom.max + 1e-9 && zoom.after > 50, 'zooming refetches the visible window', JSON.stringify(zoom));
  await shot('05-job-zoomed');

  // "Edit as new job" opens the form filled with the stored spec; the JSON
  // view shows the same spec
  await page.goto(base + `/#/job/${id}`);
  await page.click('a:text("Edit as new job")');
  await page.waitForSelector('[data-pointer="/walls/left/d_prefactor"]');
  await page.waitForTimeout(300);
  const refill = {
    n: await page.inputValue('[data-pointer="/chain/n"]'),
    dw: await page.inputValue('[data-pointer="/walls/left/d_prefactor"]'),
    tEnd: await page.inputValue('[data-pointer="/t_end_us"]'),
  };
  check(Number(refill.n) === job.chain.n && Number(refill.dw) === job.walls.left.d_prefactor && Number(refill.tEnd) === job.t_end_us,
    'Edit as new job fills the form from the stored spec', JSON.stringify(refill));
  await page.click('#json-mode');
  const asJson = JSON.parse(await page.inputValue('#spec-json'));
  check(asJson.chain.n === job.chain.n && asJson.walls.right.d_prefactor === job.walls.right.d_prefactor && asJson.tolerance === job.tolerance,
    'the JSON view holds the form’s spec', JSON.stringify(asJson).slice(0, 200));

  // --- jobs list: state filter and cancel ---
  const long = await apiPost('/v1/jobs', Object.assign({}, job, { name: 'long job to cancel', t_end_us: 5e7, analyses: [], record: { every_us: 100 } }));
  await page.goto(base + '/#/jobs');
  await page.waitForSelector(`tr[data-job="${id}"][data-state=succeeded]`);
  await page.waitForSelector(`tr[data-job="${long.id}"]`);
  await shot('01-jobs');
  await page.click(`button[data-cancel="${long.id}"]`);
  let longState = '';
  for (let i = 0; i < 100 && longState !== 'cancelled'; i++) {
    longState = (await apiGet(`/v1/jobs/${long.id}`)).state;
    if (longState !== 'cancelled') await page.waitForTimeout(100);
  }
  check(longState === 'cancelled', 'cancel from the list cancels the job', longState);
  // the row follows without a reload (event stream or the list's refresh)
  const live = await page.waitForSelector(`tr[data-job="${long.id}"][data-state=cancelled]`, { timeout: 10000 }).then(() => true, () => false);
  check(live, 'the list shows the cancelled state live');
  await page.selectOption('#state-filter', 'succeeded');
  await page.waitForFunction((lid) => !document.querySelector(`tr[data-job="${lid}"]`), long.id);
  const shownStates = await page.$$eval('tr[data-job]', (rows) => rows.map((r) => r.dataset.state));
  check(shownStates.length >= 1 && shownStates.every((s) => s === 'succeeded'), 'state filter shows only that state', JSON.stringify(shownStates));

  check(pageErrors.length === 0, 'no script errors on the pages', pageErrors.join(' | '));
} catch (e) {
  check(false, 'test ran to the end', e.stack || String(e));
  await shot('99-failure').catch(() => {});
} finally {
  await close();
}
report();
