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
