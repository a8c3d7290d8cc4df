// Hash routing: "#/runs/12?status=failed" -> the page whose pattern matches, with params
// and query. Pages are {title, mount(el, ctx)}; mount may return a clean-up function that
// runs when the page is left (stops polling, aborts requests).

const routes = [];
let current = null; // {cleanup, controller}

/** route('/runs/:id', page) */
export function route(pattern, page) {
  const names = [];
  const re = new RegExp(
    '^' +
      pattern.replace(/\/:([a-z]+)/gi, (_, n) => {
        names.push(n);
        return '/([^/]+)';
      }) +
      '/?$',
  );
  routes.push({ re, names, page });
}

export function parseHash(hash = location.hash) {
  const h = hash.replace(/^#/, '') || '/runs';
  const q = h.indexOf('?');
  const path = q >= 0 ? h.slice(0, q) : h;
  const query = new URLSearchParams(q >= 0 ? h.slice(q + 1) : '');
  return { path: path.startsWith('/') ? path : `/${path}`, query };
}

/** "#/runs" + {status: 'failed'} -> "#/runs?status=failed" (empty values left out) */
export function href(path, query = {}) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(query)) if (v !== undefined && v !== null && v !== '') q.set(k, String(v));
  const s = q.toString();
  return `#${path}${s ? `?${s}` : ''}`;
}

export function navigate(hash, { replace = false } = {}) {
  if (replace) {
    history.replaceState(null, '', hash);
    render();
  } else if (location.hash === hash) render();
  else location.hash = hash;
}

export function start(outlet, onRoute) {
  window.addEventListener('hashchange', () => render());
  render.outlet = outlet;
  render.onRoute = onRoute;
  render();
}

async function render() {
  const outlet = render.outlet;
  const { path, query } = parseHash();
  if (current) {
    current.controller.abort();
    try {
      current.cleanup?.();
    } catch (e) {
      console.error(e);
    }
    current = null;
  }
  let match = null;
  for (const r of routes) {
    const m = r.re.exec(path);
    if (m) {
      const params = {};
      r.names.forEach((n, i) => (params[n] = decodeURIComponent(m[i + 1])));
      match = { page: r.page, params };
      break;
    }
  }
  const controller = new AbortController();
  const ctx = { params: match?.params ?? {}, query, path, signal: controller.signal };
  current = { controller, cleanup: null };
  const mine = current;
  // each page gets its own container: a page that is left while it loads writes to a detached one
  const el = document.createElement('div');
  el.className = 'page';
  outlet.replaceChildren(el);
  render.onRoute?.(path, match?.page);
  const page = match?.page ?? notFound;
  document.title = `${typeof page.title === 'function' ? page.title(ctx) : page.title} · wingbeat`;
  try {
    const cleanup = await page.mount(el, ctx);
    if (mine === current) mine.cleanup = cleanup;
    else cleanup?.();
  } catch (e) {
    if (e.name === 'AbortError') return;
    console.error(e);
    const p = document.createElement('p');
    p.className = 'notice error';
    p.setAttribute('role', 'alert');
    p.textContent = `This page could not be shown: ${e.message}`;
    el.append(p);
  }
  if (mine === current) {
    // focus the page heading so that keyboard and screen reader users start at the page
    const h1 = el.querySelector('h1');
    if (h1 && !el.contains(document.activeElement)) h1.focus({ preventScroll: true });
  }
}

const notFound = {
  title: 'Not found',
  mount(el, ctx) {
    const h1 = document.createElement('h1');
    h1.tabIndex = -1;
    h1.textContent = 'Page not found';
    const p = document.createElement('p');
    p.textContent = `There is no page at ${ctx.path}. `;
    const a = document.createElement('a');
    a.href = '#/runs';
    a.textContent = 'Go to the runs';
    p.append(a);
    el.append(h1, p);
  },
};
