// The harness the web end-to-end tests share: a real daemon on a loopback
// port with a fresh SQLite file and config dir, its first-start admin token,
// and a headless Chromium (Debian's /usr/bin/chromium driven by
// playwright-core; never a browser download) with one page whose script
// errors are collected.  e2e.mjs and e2e_sweep.mjs differ only in their
// temporary dir's prefix and in which HTTP errors they provoke on purpose.
//
// Exit 77 (meson's skip) when chromium or tests/web/node_modules is missing
// and HC_WEB_TESTS is not "enabled"; with "enabled" (CI) that is a failure.
// Screenshots go to $HC_WEB_ARTIFACTS (default: ./artifacts).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { spawn } from 'node:child_process';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));

// Start the daemon named by argv[2] (serving the web dir argv[3]) and a
// Chromium page on it.  tmpPrefix names the temporary dir (removed by
// close()); expectedErrorUrl matches the URLs whose HTTP errors (>= 400) the
// test provokes on purpose, every other one counts as a page error.  The
// caller owns the returned harness: it must await close() and then call
// report(), which exits the process with the test's status.
export async function openHarness({ tmpPrefix, expectedErrorUrl }) {
  const CHROMIUM = process.env.HC_CHROMIUM || '/usr/bin/chromium';
  const required = process.env.HC_WEB_TESTS === 'enabled';
  const daemon = process.argv[2];
  const webDir = process.argv[3] || path.resolve(here, '..', '..', 'web');
  const artifacts = process.env.HC_WEB_ARTIFACTS || path.join(process.cwd(), 'artifacts');

  function missing(what) {
    console.log(`${required ? 'FAIL' : 'SKIP'}: ${what}`);
    process.exit(required ? 1 : 77);
  }
  if (!fs.existsSync(CHROMIUM)) missing(`${CHROMIUM} not found (apt-get install chromium)`);
  const pwEntry = path.join(here, 'node_modules', 'playwright-core', 'index.mjs');
  if (!fs.existsSync(pwEntry)) missing(`playwright-core not installed: run npm ci --prefix ${here}`);
  if (!daemon || !fs.existsSync(daemon)) { console.log(`FAIL: daemon binary "${daemon}" not found`); process.exit(1); }
  const { chromium } = await import(pathToFileURL(pwEntry).href);

  let passed = 0, failed = 0;
  // Record one checked requirement.
  function check(ok, what, detail) {
    if (ok) { passed++; console.log(`ok - ${what}`); }
    else { failed++; console.log(`not ok - ${what}${detail ? ': ' + detail : ''}`); }
    return ok;
  }

  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), tmpPrefix));
  for (const d of ['config', 'data', 'home', 'chrome']) fs.mkdirSync(path.join(tmp, d));
  fs.mkdirSync(artifacts, { recursive: true });
  const env = Object.assign({}, process.env, {
    XDG_CONFIG_HOME: path.join(tmp, 'config'), XDG_DATA_HOME: path.join(tmp, 'data'), HOME: path.join(tmp, 'home'),
  });

  // Start the daemon and wait for its "listening on http://127.0.0.1:PORT".
  const proc = spawn(daemon, ['serve', '--listen', '127.0.0.1:0', '--db', path.join(tmp, 't.db'), '--init', '--web', webDir],
    { env, stdio: ['ignore', 'pipe', 'pipe'] });
  let daemonLog = '';
  const base = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('daemon did not say where it listens within 20 s:\n' + daemonLog)), 20000);
    const onData = (b) => {
      daemonLog += b.toString();
      const m = /listening on (http:\/\/127\.0\.0\.1:\d+)/.exec(daemonLog);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    };
    proc.stdout.on('data', onData);
    proc.stderr.on('data', onData);
    proc.on('exit', (c) => { clearTimeout(timer); reject(new Error(`daemon exited with ${c}:\n${daemonLog}`)); });
  });
  const tokenFile = path.join(env.XDG_CONFIG_HOME, 'hertzchain', 'token');
  for (let i = 0; i < 100 && !fs.existsSync(tokenFile); i++) await new Promise((r) => setTimeout(r, 100));
  const token = fs.readFileSync(tokenFile, 'utf8').trim();

  // The API as the test sees it (to compare with what the page shows).
  async function apiGet(p) {
    const r = await fetch(base + p, { headers: { Authorization: 'Bearer ' + token } });
    if (!r.ok) throw new Error(`${p}: ${r.status} ${await r.text()}`);
    return r.json();
  }
  async function apiPost(p, body) {
    const r = await fetch(base + p, { method: 'POST', headers: { Authorization: 'Bearer ' + token, 'Content-Type': 'application/json' }, body: body === undefined ? undefined : JSON.stringify(body) });
    if (!r.ok) throw new Error(`${p}: ${r.status} ${await r.text()}`);
    return r.json();
  }

  const ctx = await chromium.launchPersistentContext(path.join(tmp, 'chrome'), {
    executablePath: CHROMIUM, headless: true, acceptDownloads: true,
    viewport: { width: 1400, height: 900 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const page = ctx.pages()[0] || await ctx.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  // HTTP errors the test provokes (the wrong token, the bad spec) are logged
  // by Chromium as 'Failed to load resource'; anything else is a page bug.
  page.on('console', (m) => { if (m.type() === 'error' && !/^Failed to load resource/.test(m.text())) pageErrors.push(m.text()); });
  page.on('response', (r) => { if (r.status() >= 400 && !expectedErrorUrl.test(r.url())) pageErrors.push(`${r.status()} ${r.url()}`); });
  const shot = (name) => page.screenshot({ path: path.join(artifacts, name + '.png'), fullPage: true });

  // Close the browser, stop the daemon (its log's tail is printed when a
  // check failed) and remove the temporary dir.
  async function close() {
    await ctx.close().catch(() => {});
    proc.kill('SIGTERM');
    await new Promise((r) => { proc.on('exit', r); setTimeout(r, 5000); });
    if (failed) console.log('daemon log:\n' + daemonLog.slice(-4000));
    fs.rmSync(tmp, { recursive: true, force: true });
  }
  // Print the counts and exit: 1 when any check failed, else 0.
  function report() {
    console.log(`screenshots in ${artifacts}`);
    console.log(`${passed} passed, ${failed} failed`);
    process.exit(failed ? 1 : 0);
  }

  return { base, token, page, pageErrors, artifacts, check, apiGet, apiPost, shot, close, report };
}
