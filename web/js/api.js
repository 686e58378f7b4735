// The console's HTTP API and WebSocket, for every page. Errors carry the server's `kind`, its
// `params` (what the catalogue words them with) and its English sentence.

import { errorText, languageSwitch, translate } from './i18n.js';

export class ApiError extends Error {
  constructor(status, kind, message, params = {}) {
    super(message);
    this.status = status;
    this.kind = kind;
    this.params = params;
  }
}

async function call(method, path, body) {
  const options = { method, credentials: 'same-origin', headers: {} };
  if (body !== undefined) {
    options.headers['content-type'] = 'application/json';
    options.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(path, options);
  } catch (e) {
    const detail = e.message;
    throw new ApiError(0, 'network', `the console does not answer (${detail}): is trajeto serve still running?`, { detail });
  }
  const text = await response.text();
  let data = null;
  try {
    data = text ? JSON.parse(text) : null;
  } catch {
    data = text;
  }
  if (!response.ok) {
    const message = (data && data.message) || `HTTP ${response.status}`;
    throw new ApiError(response.status, (data && data.kind) || 'error', message, (data && data.params) || {});
  }
  return data;
}

export const get = (path) => call('GET', path);
export const post = (path, body = {}) => call('POST', path, body);

export function param(name) {
  return new URLSearchParams(location.search).get(name);
}

/// The URL's query without the token (the cookie carries it from the first page on), with
/// `changes` applied.
export function rewriteUrl(changes) {
  const query = new URLSearchParams(location.search);
  query.delete('token');
  for (const [k, v] of Object.entries(changes)) {
    if (v === null || v === undefined) query.delete(k);
    else query.set(k, v);
  }
  const text = query.toString();
  history.replaceState(null, '', location.pathname + (text ? `?${text}` : ''));
}

/// This tab's session: the one in the URL, the one the page's first script asked for
/// (`window.trajetoBoot`, while the modules loaded), or a new one; a trajectory in `?open=`
/// opens in it when `openTrajectory` (Simula), and other pages read `?open=` themselves.
export async function tabSession(openTrajectory = false) {
  let id = param('session') || (await window.trajetoBoot?.session);
  const open = openTrajectory ? param('open') : null;
  if (!id) {
    id = (await post('/api/sessions', {})).id;
  }
  rewriteUrl({ session: id, open: null });
  if (open) await attempt(() => post(`/api/s/${id}/command`, { op: 'open', path: open }));
  return id;
}

/// Starts over with a new session when the server no longer knows this one.
export function sessionLost(error) {
  if (error instanceof ApiError && error.kind === 'no_session') {
    rewriteUrl({ session: null });
    location.reload();
    return true;
  }
  return false;
}

/// The tab's WebSocket: `handlers[type](message)` for each message; reconnects when dropped.
export function connect(id, handlers, onStatus = () => {}) {
  stream(`/api/s/${id}/ws`, handlers, onStatus);
}

/// The WebSocket at `path`: `handlers[type](message)` for each message; reconnects when
/// dropped. The socket the page's first script opened on `path` is taken over with the
/// messages it already received.
/// `onStatus(up, socket)` hears each opening (with the socket, for the page to speak on it) and
/// each closing.
export function stream(path, handlers, onStatus = () => {}) {
  let delay = 250;
  const receive = (event) => {
    const message = JSON.parse(event.data);
    const handler = handlers[message.type];
    if (handler) handler(message);
  };
  const watch = (socket) => {
    socket.onopen = () => {
      delay = 250;
      onStatus(true, socket);
    };
    socket.onmessage = receive;
    socket.onclose = () => {
      onStatus(false);
      setTimeout(open, delay);
      delay = Math.min(delay * 2, 5000);
    };
  };
  const open = () => {
    const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
    watch(new WebSocket(`${scheme}://${location.host}${path}`));
  };
  const early = window.trajetoBoot?.socket;
  if (early?.path !== path) return open();
  window.trajetoBoot.socket = null;
  watch(early.socket);
  for (const event of early.held) receive(event);
  if (early.socket.readyState === WebSocket.OPEN) onStatus(true, early.socket);
  else if (early.socket.readyState === WebSocket.CLOSED) early.socket.onclose();
}

/// The navigation bar's links carry the tab's session; the page's static text is put in its
/// language, and the header gets the language switch.
export function navigation(id) {
  translate();
  languageSwitch();
  for (const a of document.querySelectorAll('nav a[data-page]')) {
    const page = a.dataset.page;
    a.href = id && page !== 'index' ? `${page}.html?session=${id}` : `${page}.html`;
    if (location.pathname.endsWith(`/${page}.html`) || (page === 'index' && location.pathname === '/')) {
      a.classList.add('here');
    }
  }
}

/// Shows `text` in the page's message line (`error` in red).
export function say(text, error = false) {
  const line = document.getElementById('message');
  if (!line) return;
  line.textContent = text;
  line.classList.toggle('error', error);
}

/// Runs `work`, showing its error in the message line.
export async function attempt(work) {
  try {
    return await work();
  } catch (e) {
    if (!sessionLost(e)) say(errorText(e), true);
    return undefined;
  }
}

/// `v` to `digits` decimals; a value that rounds to zero shows as 0, not −0.
export const fmt = (v, digits = 2) => {
  if (!Number.isFinite(v)) return String(v);
  const text = v.toFixed(digits);
  return Number(text) === 0 ? (0).toFixed(digits) : text;
};
