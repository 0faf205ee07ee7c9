// End-to-end test of the web UI with two users and an ensemble job, in a
// real headless Chromium against the real daemon:
//   - admin runs a small job; bob submits the identical spec and gets a
//     cache hit whose source is admin's job: the API leaves cached_from out
//     (another user's job id is never shown), and bob's jobs list and job
//     page say "results of an identical earlier job" — never "results of
//     job undefined" (the bug of issue 14);
//   - admin's own cache hit names its source job (#N);
//   - bob's ensemble job (3 replicas) shows its figures over the replicas
//     on the job page: the headline table's mean, stderr and n are the
//     API's results.ensemble; every figure is listed;
//   - no script errors.
//
//   node tests/web/e2e_users.mjs <hertzchaind> <source web dir>
//
// The harness (daemon start, token, Chromium launch) is harness.mjs.
import { openHarness } from './harness.mjs';

const { base, token, page, pageErrors, check, apiGet, apiPost, shot, close, report } =
  await openHarness({ tmpPrefix: 'hc-webusers-', expectedErrorUrl: /\/v1\/me$|\/v1\/jobs\/\d+\/\w+/ });

const SPEC = { name: 'shared spec', chain: { n: 10 }, walls: { left: { d_prefactor: 19 }, right: { d_prefactor: 19 } },
  t_end_us: 2000, tolerance: 1e-5 };

// The API as bob sees it.
function as(tok) {
  return {
    get: async (p) => { const r = await fetch(base + p, { headers: { Authorization: 'Bearer ' + tok } }); if (!r.ok) throw new Error(`${p}: ${r.status}`); return r.json(); },
    post: async (p, body) => {
      const r = await fetch(base + p, { method: 'POST', headers: { Authorization: 'Bearer ' + tok, 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
      if (!r.ok) throw new Error(`${p}: ${r.status} ${await r.text()}`);
      return r.json();
    },
  };
}
async function waitFinal(api, id) {
  for (let i = 0; i < 600; i++) {
    const j = await api.get(`/v1/jobs/${id}`);
    if (['succeeded', 'failed', 'cancelled'].includes(j.state)) return j;
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`job ${id} did not finish`);
}

try {
  const admin = as(token);
  const first = await apiPost('/v1/jobs', SPEC);
  check((await waitFinal(admin, first.id)).state === 'succeeded', 'admin’s job succeeded');
  const bobUser = await apiPost('/v1/users', { name: 'bob', admin: false });
  const bob = as(bobUser.token);
  const hit = await bob.post('/v1/jobs', SPEC);
  check(hit.cached === true && !('cached_from' in hit), 'bob’s identical spec is a cache hit without cached_from (another user’s job)',
    JSON.stringify({ cached: hit.cached, cached_from: hit.cached_from }));
  const own = await apiPost('/v1/jobs', SPEC);
  check(own.cached === true && own.cached_from === first.id, 'admin’s own cache hit names its source', JSON.stringify(own));
  const ens = await bob.post('/v1/jobs', Object.assign({}, SPEC, { name: 'bob ensemble', t_end_us: 3000, ensemble: { replicas: 3, perturbation: 1e-6 } }));
  check((await waitFinal(bob, ens.id)).state === 'succeeded', 'bob’s ensemble job succeeded');

  // Bob signs in.
  await page.goto(base + '/');
  await page.waitForSelector('#signin-form', { timeout: 10000 });
  await page.fill('#token', bobUser.token);
  await page.click('#signin-form button[type=submit]');
  await page.waitForSelector(`#jobs-table tr[data-job="${hit.id}"]`, { timeout: 10000 });
  const row = await page.evaluate((id) => {
    const tr = document.querySelector(`#jobs-table tr[data-job="${id}"]`);
    const tag = tr.querySelector('.tag');
    return { text: tr.textContent, title: tag ? tag.title : null };
  }, hit.id);
  check(row.title === 'results of an identical earlier job' && !/undefined/.test(row.title + row.text),
    'bob’s jobs list: the cache hit says “results of an identical earlier job”', JSON.stringify(row));
  await shot('users-01-bob-jobs');
  await page.goto(base + `/#/job/${hit.id}`);
  await page.waitForSelector('#job-cached', { timeout: 10000 });
  const tag = await page.textContent('#job-cached');
  check(tag.trim() === 'results of an identical earlier job' && !/undefined/.test(tag), 'bob’s job page: no “job undefined”', tag);
  const headText = await page.textContent('.job-head');
  check(!/undefined/.test(headText), 'bob’s job header shows no “undefined” anywhere', headText.slice(0, 300));
  await shot('users-02-bob-cached-job');

  // The ensemble on bob's job page.
  const res = await bob.get(`/v1/jobs/${ens.id}/results`);
  await page.goto(base + `/#/job/${ens.id}`);
  await page.waitForSelector('#ensemble-headlines', { timeout: 20000 });
  const cells = await page.evaluate(() => [...document.querySelectorAll('#ensemble-headlines tr[data-ensemble]')].map((tr) => {
    const td = tr.querySelector('td[data-mean]');
    return { key: tr.dataset.ensemble, mean: td.dataset.mean, stderr: td.dataset.stderr, n: td.dataset.n, text: tr.textContent };
  }));
  const an = res.ensemble.analyses;
  const same = cells.length >= 4 && cells.every((c) => {
    const [sec, key] = c.key.split('.');
    const st = an[sec][key];
    return Number(c.mean) === st.mean && Number(c.n) === st.n && (st.stderr === null ? c.stderr === '' : Number(c.stderr) === st.stderr)
      && c.text.includes(`n ${st.n} of 3`);
  });
  check(same, 'the ensemble’s headline figures are the API’s mean, stderr and n of 3', JSON.stringify(cells));
  const kappa = cells.find((c) => c.key === 'ke_fluctuation.kappa_final');
  check(kappa && Number(kappa.n) === 3 && Number(kappa.stderr) > 0, 'κ_final over 3 replicas has a stderr', JSON.stringify(kappa));
  const all = await page.evaluate(() => document.querySelectorAll('#ensemble-all tr').length);
  let stats = 0;
  const walk = (o) => { if (o && typeof o === 'object' && !Array.isArray(o) && 'n' in o && Array.isArray(o.values)) stats++; else if (o && typeof o === 'object') Object.values(o).forEach(walk); };
  walk(an);
  check(all === stats && stats > 30, `every figure over the replicas is listed (${all} rows, ${stats} in the API)`);
  await shot('users-03-ensemble-job');
  check(pageErrors.length === 0, 'no script errors', pageErrors.join('\n'));
} catch (e) {
  check(false, 'the test ran to the end', e.stack || String(e));
} finally {
  await close();
  report();
}
