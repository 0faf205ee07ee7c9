// Sign-in: paste a token (the daemon's first-start admin token, or one an
// admin made with POST /v1/users); it is checked with GET /v1/me and kept in
// localStorage.

import * as api from '../api.js';
import { el } from '../dom.js';

export async function signinPage({ main, refreshWho }) {
  const input = el('input', { type: 'password', id: 'token', name: 'token', autocomplete: 'off', spellcheck: 'false',
    placeholder: 'paste your API token', size: 60 });
  const msg = el('p', { class: 'field-error', id: 'signin-error' });
  const form = el('form', { class: 'card signin', id: 'signin-form' },
    el('h2', {}, 'Sign in'),
    el('p', {}, 'Paste the API token you were given. On a new server the first-start admin token is in ',
      el('code', {}, '$XDG_CONFIG_HOME/hertzchain/token'), ' of the account that runs ', el('code', {}, 'hertzchaind'), '.'),
    el('label', { for: 'token' }, 'Token'), input, msg,
    el('div', { class: 'actions' }, el('button', { type: 'submit', class: 'primary' }, 'Sign in')));
  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    msg.textContent = '';
    const token = input.value.trim();
    if (!token) { msg.textContent = 'Paste a token first.'; return; }
    api.setToken(token);
    try {
      await api.get('/v1/me');
      await refreshWho();
      location.hash = '#/jobs';
    } catch (e) {
      api.setToken('');
      msg.textContent = e.status === 401 ? 'This token is not valid (or was revoked).' : `Could not check the token: ${e.message}`;
    }
  });
  main.append(form);
  input.focus();
  return null;
}
