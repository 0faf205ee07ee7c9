// The public HTTP API (schema/api-v1.md) as seen from the browser: the
// bearer token kept in localStorage, JSON requests whose errors become
// ApiError objects carrying the server's code, message and JSON-pointer
// field, and a job's event stream with polling as the fall-back.

import { readEventStream } from './sse.js';

const TOKEN_KEY = 'hertzchain.token';

// An error reply of the API: status, code ("invalid_spec"), message and,
// when one field is at fault, its JSON pointer ("/chain/segments/0/last").
export class ApiError extends Error {
  constructor(status, code, message, field) {
    super(message);
    this.status = status;
    this.code = code;
    this.field = field || null;
  }
}

// The stored token, or '' when signed out.
export function getToken() {
  try { return localStorage.getItem(TOKEN_KEY) || ''; } catch { return ''; }
}

// Keep token for later visits; an empty token signs out.
export function setToken(token) {
  if (token) localStorage.setItem(TOKEN_KEY, token);
  else localStorage.removeItem(TOKEN_KEY);
}

// Headers of an authenticated request.
function authHeaders(extra) {
  const h = Object.assign({}, extra || {});
  const t = getToken();
  if (t) h['Authorization'] = 'Bearer ' + t;
  return h;
}

// Turn a non-2xx reply into an ApiError, reading the API's error object when
// the body is one.
async function errorOf(resp) {
  let body = null;
  try { body = await resp.json(); } catch { /* not JSON: keep the status */ }
  const e = body && body.error;
  if (e) return new ApiError(resp.status, e.code || 'error', e.message || resp.statusText, e.field);
  return new ApiError(resp.status, 'http_' + resp.status, `${resp.status} ${resp.statusText}`);
}

// Build "path?k=v&…" leaving out null/undefined/'' values.
export function withQuery(path, query) {
  const parts = [];
  for (const [k, v] of Object.entries(query || {})) {
    if (v === null || v === undefined || v === '') continue;
    parts.push(encodeURIComponent(k) + '=' + encodeURIComponent(String(v)));
  }
  return parts.length ? path + (path.includes('?') ? '&' : '?') + parts.join('&') : path;
}

// One JSON request: resolves to the parsed body, rejects with ApiError.
export async function request(method, path, body, signal) {
  const init = { method, headers: authHeaders({ Accept: 'application/json' }), signal };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = typeof body === 'string' ? body : JSON.stringify(body);
  }
  const resp = await fetch(path, init);
  if (!resp.ok) throw await errorOf(resp);
  const text = await resp.text();
  return text ? JSON.parse(text) : null;
}

export const get = (path, query, signal) => request('GET', withQuery(path, query), undefined, signal);
export const post = (path, body) => request('POST', path, body);

// A text download (CSV) of an authenticated route.
export async function getText(path, query, accept) {
  const resp = await fetch(withQuery(path, query), { headers: authHeaders({ Accept: accept || 'text/csv' }) });
  if (!resp.ok) throw await errorOf(resp);
  return resp.text();
}

// Follow job id live: onProgress(progress object with state) for "progress"
// events, onJob(job) for "state" events.  Uses the event stream read through
// fetch (so the Authorization header goes along); when the stream cannot be
// opened or breaks before the job is final, polls GET /v1/jobs/{id} every
// pollMs instead.  Returns a function that stops following.
export function followJob(id, { onProgress, onJob, pollMs = 1000 }) {
  const ctrl = new AbortController();
  let stopped = false;
  const isFinal = (s) => s === 'succeeded' || s === 'failed' || s === 'cancelled';
  let lastState = '';

  const poll = async () => {
    while (!stopped) {
      try {
        const job = await get(`/v1/jobs/${id}`, null, ctrl.signal);
        lastState = job.state;
        onJob(job);
        if (job.progress && onProgress) onProgress(Object.assign({ state: job.state }, job.progress));
        if (isFinal(job.state)) return;
      } catch (e) {
        if (stopped) return;
      }
      await new Promise((r) => setTimeout(r, pollMs));
    }
  };

  (async () => {
    try {
      const resp = await fetch(`/v1/jobs/${id}/events`, {
        headers: authHeaders({ Accept: 'text/event-stream' }), signal: ctrl.signal,
      });
      if (!resp.ok || !resp.body) throw await errorOf(resp);
      await readEventStream(resp, (ev) => {
        let data;
        try { data = JSON.parse(ev.data); } catch { return; }
        if (ev.event === 'progress' && onProgress) {
          if (data.state) lastState = data.state;
          onProgress(data);
        } else if (ev.event === 'state') {
          lastState = data.state;
          onJob(data);
        }
      }, ctrl.signal);
    } catch (e) {
      if (stopped) return;
    }
    // The stream ended: normally after the final state; otherwise (no
    // stream, a proxy cut it) poll until the job is final.
    if (!stopped && !isFinal(lastState)) await poll();
    else if (!stopped) {
      // Fetch the job once more so the page shows its final form.
      try { onJob(await get(`/v1/jobs/${id}`)); } catch { /* shown already */ }
    }
  })();

  return () => { stopped = true; ctrl.abort(); };
}

// What a spec is built from, as the server computes it (schema/api-v1.md,
// "Other"): the materials with D and ρD of Eq. (2), the defaults of every
// optional member, and the analyses with what they need and their options'
// defaults, and the values of the enumerated members (integrator,
// precision).  Read once per page load; these tables change only with the
// daemon.  Resolves to {materials, defaults, required, analyses, choices}.
let tablesOnce = null;
export function specTables() {
  if (!tablesOnce) {
    tablesOnce = Promise.all([get('/v1/materials'), get('/v1/spec/defaults'), get('/v1/analyses')])
      .then(([m, d, a]) => ({ materials: m.materials || [], defaults: d.spec || {}, required: d.required || [], analyses: a.analyses || [],
        choices: d.choices || {} }))
      .catch((e) => { tablesOnce = null; throw e; });
  }
  return tablesOnce;
}
