// The single-page shell: hash routes (#/signin, #/jobs, #/new, #/job/17,
// #/sweeps, #/sweep/3),
// the signed-in user in the header, and the daemon's health in the footer.

import * as api from './api.js';
import { el } from './dom.js';
import { signinPage } from './pages/signin.js';
import { jobsPage } from './pages/jobs.js';
import { newJobPage } from './pages/newjob.js';
import { jobPage } from './pages/job.js';
import { sweepsPage } from './pages/sweeps.js';
import { sweepPage } from './pages/sweep.js';

const main = document.getElementById('main');
let leave = null;   // clean-up of the page shown (stops its event streams)

// Parse location.hash into {name, arg, query}.
function route() {
  const h = location.hash.replace(/^#\/?/, '');
  const [path, qs] = h.split('?');
  const [name, arg] = path.split('/');
  return { name: name || 'jobs', arg, query: new URLSearchParams(qs || '') };
}

// Show the page of the current hash; pages return a clean-up function.
async function show() {
  if (leave) { try { leave(); } catch { /* page already gone */ } leave = null; }
  const r = route();
  document.querySelectorAll('[data-nav]').forEach((a) => a.classList.toggle('active', a.dataset.nav === (r.name === 'sweep' ? 'sweeps' : r.name)));
  if (!api.getToken() && r.name !== 'signin') {
    location.hash = '#/signin';
    return;
  }
  main.replaceChildren();
  const ctx = { main, route: r, refreshWho };
  try {
    if (r.name === 'signin') leave = await signinPage(ctx);
    else if (r.name === 'jobs') leave = await jobsPage(ctx);
    else if (r.name === 'new') leave = await newJobPage(ctx);
    else if (r.name === 'job') leave = await jobPage(ctx, r.arg);
    else if (r.name === 'sweeps') leave = await sweepsPage(ctx);
    else if (r.name === 'sweep') leave = await sweepPage(ctx, r.arg);
    else main.append(el('p', { class: 'notice' }, `No page called “${r.name}”.`));
  } catch (e) {
    if (e instanceof api.ApiError && e.status === 401) {
      api.setToken('');
      location.hash = '#/signin';
      return;
    }
    main.append(el('p', { class: 'error' }, `Could not show this page: ${e.message}`));
  }
}

// The header's user name and sign-out link.
async function refreshWho() {
  const who = document.getElementById('who');
  who.replaceChildren();
  if (!api.getToken()) return;
  try {
    const me = await api.get('/v1/me');
    who.append(el('span', { class: 'me', title: me.admin ? 'administrator' : 'user' }, me.name + (me.admin ? ' (admin)' : '')), ' ',
      el('a', { href: '#/signin', onclick: () => { api.setToken(''); refreshWho(); } }, 'sign out'));
  } catch (e) {
    if (e.status === 401) { api.setToken(''); location.hash = '#/signin'; }
  }
}

// Daemon version and load, shown in the footer.
async function health() {
  try {
    const h = await (await fetch('/v1/health')).json();
    document.getElementById('health').textContent =
      `Daemon ${h.version}, engine ${h.engine}, ${h.workers} workers, ${h.running} running, ${h.queued} queued.`;
  } catch { /* footer stays short */ }
}

window.addEventListener('hashchange', show);
refreshWho();
health();
setInterval(health, 10000);
show();
