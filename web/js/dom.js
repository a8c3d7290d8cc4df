// Small DOM helpers: elements are built with properties and children, never from HTML text.

/**
 * h('a', {href: '#/runs', class: 'x', onclick: fn, 'aria-label': '...'}, 'text', child...)
 * Attributes: class, for (htmlFor), data-*, aria-*, role... set as attributes; on* as listeners;
 * value/checked/disabled/indeterminate/hidden as properties. null/undefined/false are skipped.
 */
export function h(tag, attrs, ...children) {
  const el = document.createElement(tag);
  if (attrs) {
    for (const [k, v] of Object.entries(attrs)) {
      if (v === null || v === undefined || v === false) continue;
      if (k.startsWith('on') && typeof v === 'function') el.addEventListener(k.slice(2), v);
      else if (k === 'value' || k === 'checked' || k === 'indeterminate' || k === 'selected') el[k] = v;
      else if (k === 'disabled' || k === 'hidden' || k === 'open' || k === 'multiple' || k === 'required')
        el.toggleAttribute(k, Boolean(v));
      else if (k === 'class' && Array.isArray(v)) el.className = v.filter(Boolean).join(' ');
      else el.setAttribute(k, v === true ? '' : String(v));
    }
  }
  append(el, children);
  return el;
}

export function append(el, children) {
  for (const c of children.flat(Infinity)) {
    if (c === null || c === undefined || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

/** replace the children of el */
export function setChildren(el, ...children) {
  el.replaceChildren();
  return append(el, children);
}

/** announce a status message to screen readers (the polite live region in index.html) */
export function announce(text) {
  const live = document.getElementById('live');
  if (!live) return;
  live.textContent = '';
  // a new text node after a tick is read out even when the text repeats
  setTimeout(() => {
    live.textContent = text;
  }, 50);
}

/** a status badge: the word itself carries the meaning, colour only repeats it */
export function statusBadge(status) {
  return h('span', { class: `badge status-${status}` }, status.replace('_', ' '));
}

/** progress bar with its text */
export function progressBar(fraction, label) {
  const pct = Math.round(Math.max(0, Math.min(1, fraction ?? 0)) * 100);
  return h(
    'span',
    { class: 'progress' },
    h('progress', { max: '100', value: String(pct), 'aria-label': label ?? `${pct} %` }),
    h('span', { class: 'progress-text' }, `${pct} %`),
  );
}

export function errorBox(err, heading = 'Something went wrong') {
  const box = h('div', { class: 'notice error', role: 'alert' }, h('strong', null, heading), ': ', err?.message ?? String(err));
  if (err?.errors?.length)
    box.append(h('ul', null, err.errors.map((e) => h('li', null, e.path ? h('code', null, e.path) : null, e.path ? ' ' : null, e.message))));
  return box;
}

export function loading(text = 'Loading…') {
  return h('p', { class: 'loading', role: 'status' }, text);
}

/** a page heading that takes focus after navigation */
export function pageHeading(text, ...extra) {
  return h('h1', { tabindex: '-1', id: 'page-title' }, text, ...extra);
}

/** the text shown while the server's plot renderer is busy (503 with Retry-After) */
export function busyText(seconds) {
  return `The server is busy rendering plots; retrying in ${seconds} s.`;
}

/** the notice for a busy plot renderer; not a live region itself (callers announce it) */
export function busyNotice(seconds) {
  return h('p', { class: 'notice busy' }, busyText(seconds));
}
