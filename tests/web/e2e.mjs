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

  // --- the form is built from the server's tables, not copies of them ---
  {
    const tables = { analyses: (await apiGet('/v1/analyses')).analyses, defaults: (await apiGet('/v1/spec/defaults')).spec,
      materials: (await apiGet('/v1/materials')).materials };
    const form = await page.evaluate(() => ({
      analyses: [...document.querySelectorAll('input[name=analysis]')].map((x) => x.value),
      descriptions: [...document.querySelectorAll('input[name=analysis]')].map((x) => x.closest('label').textContent),
      options: Object.fromEntries([...document.querySelectorAll('[data-pointer^="/analysis_options/"]')].map((x) => [x.dataset.pointer.split('/')[2], x.placeholder])),
      exponentPlaceholder: document.querySelector('[data-pointer="/contact_exponent"]').placeholder,
      exponentLabel: document.querySelector('[data-pointer="/contact_exponent"]').closest('label').textContent,
      kick: document.querySelector('[data-pointer="/kicks/0/velocity_mm_us"]')?.value,
      matInfo: document.querySelector('[data-pointer="/chain/material"]').closest('.material').querySelector('.mat-info').textContent,
      chainMaterial: document.querySelector('[data-pointer="/chain/material"]').value,
      text: document.querySelector('#new-job').textContent,
    }));
    check(JSON.stringify(form.analyses) === JSON.stringify(tables.analyses.map((a) => a.name))
      && tables.analyses.every((a, i) => form.descriptions[i].includes(a.description)),
      'the analysis choices are GET /v1/analyses, with its descriptions', JSON.stringify(form.analyses));
    const wantOpts = Object.fromEntries(Object.entries(tables.defaults.analysis_options).map(([k, v]) => [k, String(v)]));
    check(JSON.stringify(Object.keys(form.options).sort()) === JSON.stringify(Object.keys(wantOpts).sort())
      && Object.entries(wantOpts).every(([k, v]) => form.options[k] === v),
      'each analysis option shows the server’s default', JSON.stringify(form.options));
    check(form.exponentPlaceholder === String(tables.defaults.contact_exponent) && Number(form.exponentPlaceholder) === 2.5,
      'the contact exponent’s default is the server’s p = 2.5', form.exponentPlaceholder);
    // issue 16: the contact exponent is p (N is the grain count)
    check(/Contact exponent p/.test(form.exponentLabel) && /δ\^p/.test(form.exponentLabel) && !/exponent n\b/i.test(form.text),
      'the form calls the contact exponent p', form.exponentLabel);
    // the preset's chain material, D and rho*D as the paper's appendix prints
    // them for that material (steel: D_g = 0.0071, rho*D = 0.0551)
    const m = tables.materials.find((x) => x.name === form.chainMaterial);
    check(m && form.matInfo.includes(`ρD = ${Number(m.rho_d_us2_mm2.toPrecision(4))}`) && form.matInfo.includes(`D = ${Number(m.d_mm_us2_mg.toPrecision(4))}`),
      'the material line shows the server’s D and ρD', form.matInfo);
  }
  await page.goto(base + '/#/jobs');
  await page.goto(base + '/#/new');
  await page.waitForSelector('[data-pointer="/chain/material"]');
  {
    const info = await page.evaluate(() => ({
      kick: document.querySelector('[data-pointer="/kicks/0/velocity_mm_us"]').value,
      grain: document.querySelector('[data-pointer="/kicks/0/grain"]').value,
      matInfo: document.querySelector('[data-pointer="/chain/material"]').closest('.material').querySelector('.mat-info').textContent,
    }));
    check(Number(info.kick) === 9.899e-5 && Number(info.grain) === 1, 'the default kick is the paper’s v0 at grain 1, from the server', JSON.stringify(info));
    check(/D = 0\.007049 mm·µs²\/mg, ρD = 0\.05512 µs²\/mm²/.test(info.matInfo), 'stainless steel: D = 0.0070490, ρD = 0.0551 (paper)', info.matInfo);
    await page.locator('#new-job').screenshot({ path: path.join(artifacts, '10-new-job-form.png') });
  }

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

  // the erfc line is the server's stored fitted curve (no erfc in the web):
  // every drawn value lies between the stored curve's neighbouring values,
  // and at t = τ* it is v_A + v_B (erfc(0) = 1; the curve is straight there)
  {
    const fitCurve = await apiGet(`/v1/jobs/${id}/curves/erfc_fit`);
    const ef = results.erfc_fit || {};
    const drawn = await page.evaluate(async (tau) => {
      const u = document.querySelector('#plot-vmax .hc-plot')._uplot;
      const { interpolateAt } = await import('/js/plot.js');
      return { t: u.data[0], f: u.data[2], label: u.series[2]?.label, atTau: interpolateAt(u.data[0], u.data[2] || [], tau) };
    }, ef.tau_star_us);
    const ct = fitCurve.data[fitCurve.columns.indexOf('t_us')], cf = fitCurve.data[fitCurve.columns.indexOf('fit_mm_us')];
    let inside = 0, bad = [];
    drawn.t.forEach((t, i) => {
      if (t < ct[0] || t > ct[ct.length - 1]) { if (drawn.f[i] !== null) bad.push([t, drawn.f[i], 'outside']); return; }
      let k = 0;
      while (k + 1 < ct.length && ct[k + 1] < t) k++;
      const lo = Math.min(cf[k], cf[Math.min(k + 1, ct.length - 1)]), hi = Math.max(cf[k], cf[Math.min(k + 1, ct.length - 1)]);
      inside++;
      if (!(drawn.f[i] >= lo - 1e-15 && drawn.f[i] <= hi + 1e-15)) bad.push([t, drawn.f[i], lo, hi]);
    });
    check(drawn.label === 'erfc fit' && inside > 100 && bad.length === 0, 'the erfc line drawn is the stored fitted curve', JSON.stringify({ inside, bad: bad.slice(0, 3) }));
    check(Math.abs(drawn.atTau - (ef.v_a_mm_us + ef.v_b_mm_us)) <= 1e-3 * ef.v_a_mm_us, 'the drawn fit at τ* is v_A + v_B',
      `${drawn.atTau} vs ${ef.v_a_mm_us + ef.v_b_mm_us}`);
  }
  // the virial line is the server's p/(p+2): 5/9 for Hertz contacts
  {
    const vir = await page.evaluate(() => {
      const u = document.querySelector('#plot-ke_fraction .hc-plot')._uplot;
      return { line: [...new Set(u.data[2])], sub: document.querySelector('#plot-ke_fraction .sub').textContent,
        param: document.querySelector('#plot-ke_fraction [data-param="virial"]')?.closest('tr').textContent };
    });
    check(vir.line.length === 1 && vir.line[0] === results.energy_partition.virial && Math.abs(vir.line[0] - 5 / 9) < 1e-12,
      'the virial line is the server’s share, 5/9 for p = 5/2', JSON.stringify(vir.line));
    check(/p\/\(p\+2\)/.test(vir.sub) && /p = 2\.5/.test(vir.sub) && !/n\/\(n\+2\)|n = /.test(vir.sub + vir.param) && /p\/\(p\+2\)/.test(vir.param),
      'the job page calls the contact exponent p', `${vir.sub} | ${vir.param}`);
  }
  // the wall-impulse lines are the server's stored fits: intercept + slope·t
  // of results.json over the late window, nothing before it
  {
    const wi = results.wall_impulse;
    const lateFrom = wi.late_start_us ?? results.late_start_us;
    check(Number.isFinite(lateFrom) && lateFrom > 0, 'results name the late window', String(lateFrom));
    const lines = await page.evaluate(() => {
      const u = document.querySelector('#plot-wall_impulse .hc-plot')._uplot;
      return { labels: u.series.map((x) => x.label), data: u.data };
    });
    const bad = [];
    let drawnPts = 0;
    for (const [k, sideName] of [[3, 'left'], [4, 'right']]) {
      const q = wi[sideName];
      const f = lines.data[k];
      check(lines.labels[k] === `${sideName} fit` && f, `the ${sideName} wall's fit line is drawn`, JSON.stringify(lines.labels));
      if (!f) continue;
      lines.data[0].forEach((t, i) => {
        if (t < lateFrom) { if (f[i] !== null) bad.push([sideName, t, f[i], 'before the window']); return; }
        if (f[i] === null) return;       // past the stored curve's last row
        drawnPts++;
        const want = q.intercept + q.slope * t;
        if (Math.abs(f[i] - want) > 1e-9 * Math.abs(want)) bad.push([sideName, t, f[i], want]);
      });
    }
    check(bad.length === 0 && drawnPts > 20, 'the wall-impulse fit lines are intercept + slope·t over the late window', JSON.stringify({ drawnPts, bad: bad.slice(0, 3) }));
  }
  // issue 16: readable ticks: each label is its tick, no "0.2e5"
  {
    const ticks = await page.evaluate(() => {
      const u = document.querySelector('#plot-vmax .hc-plot')._uplot;
      return u.axes.map((a) => ({ splits: a._splits, values: a._values }));
    });
    const odd = [];
    for (const a of ticks) a.values.forEach((v, i) => {
      if (v === '' || v === null) return;
      if (/^-?0\.\d*e/.test(v) || Math.abs(Number(v) - a.splits[i]) > 1e-9 * Math.max(Math.abs(a.splits[i]), 1e-30)) odd.push([v, a.splits[i]]);
    });
    check(ticks.length === 2 && ticks.every((a) => a.values.length >= 3) && odd.length === 0, '|v_max| axis ticks read as their values (no 0.2e5)',
      JSON.stringify({ x: ticks[0]?.values, y: ticks[1]?.values, odd }));
  }
  await page.locator('#plot-vmax').screenshot({ path: path.join(artifacts, '08-vmax-fit.png') });
  await page.locator('#plot-ke_fraction').screenshot({ path: path.join(artifacts, '09-ke-fraction.png') });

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
  // issue 16: an unnamed job is "job N" in the list and on its page
  const unnamed = await apiPost('/v1/jobs', { chain: { n: 4 }, t_end_us: 50, analyses: [], record: { ke_density_every_us: 5 } });
  await page.goto(base + '/#/jobs');
  await page.waitForSelector(`tr[data-job="${id}"][data-state=succeeded]`);
  await page.waitForSelector(`tr[data-job="${long.id}"]`);
  await shot('01-jobs');
  await page.waitForSelector(`tr[data-job="${unnamed.id}"]`);
  const unnamedRow = await page.$eval(`tr[data-job="${unnamed.id}"] td:nth-child(2) a`, (a) => a.textContent);
  check(unnamedRow === `job ${unnamed.id}`, 'an unnamed job is “job N” in the list', unnamedRow);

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

  await page.goto(base + `/#/job/${unnamed.id}`);
  await page.waitForSelector('#job-title');
  const unnamedTitle = await page.textContent('#job-title');
  check(unnamedTitle === `job ${unnamed.id}`, 'an unnamed job is “job N” on its page', unnamedTitle);

  check(pageErrors.length === 0, 'no script errors on the pages', pageErrors.join(' | '));
} catch (e) {
  check(false, 'test ran to the end', e.stack || String(e));
  await shot('99-failure').catch(() => {});
} finally {
  await close();
}
report();
