// REST client: the coach token, problem+json errors, and how errors are shown.
import { el, clear } from './util.js';

const TOKEN_KEY = 'pingpong.coachToken';

// Reads ?token= once, keeps it for the session and takes it out of the address bar.
export function initToken() {
  const url = new URL(window.location.href);
  const fromUrl = url.searchParams.get('token');
  if (fromUrl !== null) {
    if (fromUrl) sessionStorage.setItem(TOKEN_KEY, fromUrl);
    url.searchParams.delete('token');
    history.replaceState(history.state, '', url.pathname + url.search + url.hash);
  }
  return token();
}

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || '';
}

export function forgetToken() {
  sessionStorage.removeItem(TOKEN_KEY);
}

export function isCoach() {
  return token() !== '';
}

// An error answer of the server (RFC 9457) or a network failure.
export class ApiError extends Error {
  constructor(problem) {
    super(problem.detail || problem.title || 'request failed');
    this.problem = problem;
  }
}

// `path` with the query string of `query` (members undefined, null or '' left out).
function withQuery(path, query) {
  const params = new URLSearchParams();
  for (const [k, v] of Object.entries(query || {})) {
    if (v !== undefined && v !== null && v !== '') params.set(k, String(v));
  }
  const qs = params.toString();
  return qs ? path + '?' + qs : path;
}

// The address of a list's CSV export (docs/api.md, Export) for a download link: a link cannot
// set Accept, so ?format=csv. The CSV is every row, so no page_size or page_token.
export function csvUrl(path, query = {}) {
  const { page_size: _size, page_token: _token, ...rest } = query;
  return withQuery(path, { ...rest, format: 'csv' });
}

// A download link to a CSV export.
export function csvLink(id, label) {
  return el('a', { id, class: 'download', download: true, href: '#' }, label);
}

export async function request(method, path, body, options = {}) {
  return (await send(method, path, body, options)).data;
}

// As request(), and the answer's ETag too: { data, etag } (etag null when the answer has none).
// `ifMatch`: the ETag the change is based on (sent as If-Match; the server answers 412 when the
// resource has changed since, see isStale()).
export async function send(method, path, body, { query, ifMatch } = {}) {
  const url = withQuery(path, query);
  const headers = { Accept: 'application/json, application/problem+json' };
  const write = method !== 'GET' && method !== 'HEAD';
  if (write) {
    if (!isCoach()) {
      throw new ApiError({ title: 'Read-only', status: 0,
        detail: 'this dashboard has no coach token, so it cannot change anything' });
    }
    headers.Authorization = 'Bearer ' + token();
    if (ifMatch) headers['If-Match'] = ifMatch;
  }
  let payload;
  if (body !== undefined) {
    headers['Content-Type'] = 'application/json';
    payload = JSON.stringify(body);
  }
  let res;
  try {
    res = await fetch(url, { method, headers, body: payload, cache: 'no-store' });
  } catch (err) {
    throw new ApiError({ title: 'Network error', status: 0,
      detail: `${method} ${path}: the server did not answer (${err.message})` });
  }
  const text = await res.text();
  let data = null;
  if (text) {
    try {
      data = JSON.parse(text);
    } catch {
      data = null;
    }
  }
  if (!res.ok) {
    const problem = data && typeof data === 'object' ? { ...data } : {};
    problem.status = problem.status || res.status;
    problem.title = problem.title || res.statusText || 'Error';
    if (!problem.detail && !data && text) problem.detail = text.slice(0, 300);
    throw new ApiError(problem);
  }
  return { data, etag: res.headers.get('ETag') };
}

// The change was refused because someone else changed the resource first (412).
export function isStale(err) {
  return err instanceof ApiError && err.problem && err.problem.status === 412;
}

export const get = (path, query) => request('GET', path, undefined, { query });
export const post = (path, body) => request('POST', path, body ?? {});
export const put = (path, body) => request('PUT', path, body);
export const getTagged = (path) => send('GET', path);
export const putIfMatch = (path, body, etag) => send('PUT', path, body, { ifMatch: etag });

// Shows an error plainly in `box` (an element with role=alert): title, status, detail, field.
export function showProblem(box, err) {
  clear(box);
  if (!err) {
    box.hidden = true;
    return;
  }
  const p = err.problem || { title: 'Error', detail: String(err.message || err) };
  box.append(
    el('strong', { class: 'problem-title' }, p.title || 'Error'),
    p.status ? el('span', { class: 'problem-status' }, ` (${p.status})`) : null,
    p.detail ? el('span', { class: 'problem-detail' }, ': ' + p.detail) : null,
    p.field ? el('span', { class: 'problem-field' }, ' — field ', el('code', {}, p.field)) : null,
  );
  box.hidden = false;
}

export function problemBox() {
  return el('div', { class: 'problem', role: 'alert', hidden: true });
}
