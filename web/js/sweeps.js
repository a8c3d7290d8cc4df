// #/sweeps: the sweeps, newest first, with their progress; polled while any is running.
import * as api from './api.js';
import { h, setChildren, errorBox, pageHeading, progressBar } from './dom.js';
import { timeAgo } from './format.js';

export const page = {
  title: 'Sweeps',
  async mount(el, ctx) {
    const tbody = h('tbody');
    const table = h(
      'table',
      { class: 'data', id: 'sweeps-table' },
      h('caption', { class: 'visually-hidden' }, 'Sweeps, newest first'),
      h(
        'thead',
        null,
        h(
          'tr',
          null,
          ['Sweep', 'Parameters', 'Mode', 'Members', 'Progress', 'Created'].map((t) => h('th', { scope: 'col' }, t)),
        ),
      ),
      tbody,
    );
    const errorSlot = h('div');
    const empty = h('p', { class: 'empty', hidden: true }, 'No sweeps yet. Open a run and choose “Create sweep from this run”.');
    const more = h('button', { type: 'button', class: 'secondary', hidden: true }, 'More sweeps');
    el.append(
      pageHeading('Sweeps'),
      h('p', { class: 'lead' }, 'A sweep runs one spec over a grid of parameter values. Start one from a run’s page.'),
      errorSlot,
      h('div', { class: 'table-scroll' }, table),
      empty,
      h('nav', { class: 'pager', 'aria-label': 'More sweeps' }, more),
    );
    let cursor = null;
    let timer = null;
    let shown = [];
    const load = async (append = false) => {
      try {
        const d = await api.get('/v1/sweeps', { query: { limit: 50, cursor: append ? cursor : '' }, signal: ctx.signal });
        setChildren(errorSlot);
        shown = append ? shown.concat(d.sweeps) : d.sweeps;
        if (!append) cursor = d.next_cursor;
        else cursor = d.next_cursor;
        setChildren(tbody, ...shown.map(row));
        empty.hidden = shown.length > 0;
        table.hidden = shown.length === 0;
        more.hidden = !cursor;
      } catch (e) {
        if (e.name !== 'AbortError') setChildren(errorSlot, errorBox(e, 'The sweeps could not be loaded'));
      }
    };
    more.addEventListener('click', () => load(true));
    await load();
    const tick = () => {
      timer = setTimeout(async () => {
        if (document.visibilityState === 'visible' && shown.some((s) => !s.done) && !cursor) await load();
        tick();
      }, 2000);
    };
    tick();
    return () => clearTimeout(timer);
  },
};

function row(s) {
  const done = Object.entries(s.counts ?? {})
    .filter(([k]) => ['succeeded', 'failed', 'cancelled', 'timed_out'].includes(k))
    .reduce((a, [, v]) => a + v, 0);
  return h(
    'tr',
    { 'data-sweep-id': String(s.id) },
    h('td', null, h('a', { href: `#/sweeps/${s.id}` }, `sweep ${s.id}`)),
    h('td', null, s.parameters.map((p) => h('div', null, h('code', null, p.path), ` × ${p.values.length}`))),
    h('td', null, s.mode),
    h('td', { class: 'num' }, String(s.size)),
    h('td', { class: 'progress-cell' }, progressBar(s.size ? done / s.size : 0, `progress of sweep ${s.id}`), h('span', { class: 'progress-msg' }, `${done} of ${s.size} finished${s.counts?.failed ? `, ${s.counts.failed} failed` : ''}`)),
    h('td', null, h('time', { datetime: s.created_at, title: s.created_at }, timeAgo(s.created_at))),
  );
}
