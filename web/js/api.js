// fetch wrapper for the wingbeat REST API: JSON in and out, problem+json errors as ApiError.

export class ApiError extends Error {
  /** status: HTTP status (0 for a network failure); errors: [{path, message}] from problem+json */
  constructor(status, title, detail, errors = [], body = null) {
    super(detail || title || `HTTP ${status}`);
    this.name = 'ApiError';
    this.status = status;
    this.title = title;
    this.detail = detail;
    this.errors = Array.isArray(errors) ? errors : [];
    this.body = body;
  }
}

/**
 * request('GET', '/v1/runs', {query, body, headers, signal})
 * -> {status, data, etag, headers}; 304 gives data null. Anything else not 2xx throws ApiError.
 */
export async function request(method, path, opts = {}) {
  const url = new URL(path, location.origin);
  for (const [k, v] of Object.entries(opts.query ?? {}))
    if (v !== undefined && v !== null && v !== '') url.searchParams.set(k, String(v));
  const headers = { Accept: 'application/json, application/problem+json', ...(opts.headers ?? {}) };
  const init = { method, headers, signal: opts.signal, cache: 'no-store' };
  if (opts.body !== undefined) {
    headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(opts.body);
  }
  let res;
  try {
    res = await fetch(url, init);
  } catch (e) {
    if (e.name === 'AbortError') throw e;
    throw new ApiError(0, 'Network error', 'the server cannot be reached', []);
  }
  const etag = res.headers.get('ETag');
  if (res.status === 304) return { status: 304, data: null, etag, headers: res.headers };
  const type = res.headers.get('Content-Type') ?? '';
  let data = null;
  const text = await res.text();
  if (text && /json/.test(type)) {
    try {
      data = JSON.parse(text);
    } catch {
      data = null;
    }
  } else data = text;
  if (!res.ok) {
    const p = data && typeof data === 'object' ? data : {};
    throw new ApiError(res.status, p.title ?? res.statusText, p.detail ?? (typeof data === 'string' ? data.slice(0, 200) : ''), p.errors, p);
  }
  return { status: res.status, data, etag, headers: res.headers };
}

export const get = (path, opts) => request('GET', path, opts).then((r) => r.data);
export const post = (path, body, opts = {}) => request('POST', path, { ...opts, body }).then((r) => r.data);

/** GET that answers null for 404 (endpoints that a server may not have yet) */
export async function getOptional(path, opts) {
  try {
    return await get(path, opts);
  } catch (e) {
    if (e instanceof ApiError && e.status === 404) return null;
    throw e;
  }
}

// resources that do not change while the page lives
const cache = new Map();
export function cached(path) {
  if (!cache.has(path))
    cache.set(
      path,
      get(path).catch((e) => {
        cache.delete(path);
        throw e;
      }),
    );
  return cache.get(path);
}

export const presets = () => cached('/v1/presets').then((d) => d.presets);
export const preset = (id) => cached(`/v1/presets/${encodeURIComponent(id)}`);
export const runSpecSchema = () => cached('/v1/schemas/run_spec');

/** a refusal that asking again will not change: any 4xx except 429 Too Many Requests */
export function isPermanent(e) {
  return e instanceof ApiError && e.status >= 400 && e.status < 500 && e.status !== 429;
}

/** sleep(ms, signal): resolves after ms, rejects with an AbortError on abort; leaves no listener */
export function sleep(ms, signal) {
  return new Promise((resolve, reject) => {
    if (signal?.aborted) return reject(new DOMException('aborted', 'AbortError'));
    const onAbort = () => {
      clearTimeout(t);
      reject(new DOMException('aborted', 'AbortError'));
    };
    const t = setTimeout(() => {
      signal?.removeEventListener('abort', onAbort);
      resolve();
    }, ms);
    signal?.addEventListener('abort', onAbort, { once: true });
  });
}

/**
 * Whole seconds to wait from a Retry-After header (delta-seconds or an HTTP date), at least 1 and
 * at most max; null when the header is absent or unreadable.
 */
export function retryAfterSeconds(value, { now = Date.now(), max = 60 } = {}) {
  if (value === null || value === undefined || String(value).trim() === '') return null;
  const v = String(value).trim();
  let s;
  if (/^\d+$/.test(v)) s = Number(v);
  else {
    const t = /^[A-Za-z]/.test(v) ? Date.parse(v) : NaN; // an HTTP date starts with the day's name
    if (Number.isNaN(t)) return null;
    s = (t - now) / 1000;
  }
  return Math.min(max, Math.max(1, Math.ceil(s)));
}

/**
 * fetchPlot(url, {signal, cache, onBusy}): fetch a PNG rendered on demand. When the server's plot
 * renderer is busy (503 with Retry-After) onBusy(seconds) is called and the request is sent once
 * more after that wait. Returns the last Response (which may be that 503 again).
 */
export async function fetchPlot(url, { signal, cache, onBusy } = {}) {
  const res = await fetch(url, { signal, cache });
  const wait = res.status === 503 ? retryAfterSeconds(res.headers.get('Retry-After')) : null;
  if (wait === null) return res;
  res.body?.cancel().catch(() => {});
  onBusy?.(wait);
  await sleep(wait * 1000, signal);
  return fetch(url, { signal, cache });
}

/** the problem+json object of a failed Response ({} when its body is not JSON) */
export async function problemOf(res) {
  try {
    const p = await res.json();
    return p && typeof p === 'object' ? p : {};
  } catch {
    return {};
  }
}
