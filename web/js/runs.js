// #/runs: the runs, newest first, filtered by status and preset, paged by next_cursor, and
// kept current by polling every 2 s while the page is visible.
import * as api from './api.js';
import { h, setChildren, announce, statusBadge, progressBar, errorBox, pageHeading } from './dom.js';
import { timeAgo } from './format.js';
import { href } from './router.js';

export const STATUSES = ['queued', 'running', 'retry_wait', 'succeeded', 'failed', 'cancelled', 'timed_out'];
const POLL_MS = 2000;

export const page = {
  title: 'Runs',
  async mount(el, ctx) {
    const state = {
      status: ctx.query.get('status') ?? '',
      preset: ctx.query.get('preset') ?? '',
      sweep: ctx.query.get('sweep') ?? '',
      limit: ctx.query.get('limit') ?? '',
      cursor: ctx.query.get('cursor') ?? '',
      pageNo: Number(ctx.query.get('page') ?? 1) || 1,
    };
    const cursors = []; // cursors of the pages before this one (Previous)

    const statusSel = h(
      'select',
      { id: 'filter-status', name: 'status' },
      h('option', { value: '' }, 'any'),
      STATUSES.map((s) => h('option', { value: s }, s.replace('_', ' '))),
    );
    statusSel.value = state.status;
    const presetSel = h('select', { id: 'filter-preset', name: 'preset' }, h('option', { value: '' }, 'any'));
    api
      .presets()
      .then((ps) => {
        for (const p of ps) presetSel.append(h('option', { value: p.id }, p.id));
        presetSel.value = state.preset;
      })
      .catch(() => {});
    if (state.preset) presetSel.append(h('option', { value: state.preset }, state.preset));
    presetSel.value = state.preset;

    const tbody = h('tbody');
    const table = h(
      'table',
      { class: 'data runs', id: 'runs-table' },
      h('caption', { class: 'visually-hidden' }, 'Runs, newest first'),
      h(
        'thead',
        null,
        h(
          'tr',
          null,
          h('th', { scope: 'col' }, 'Run'),
          h('th', { scope: 'col' }, 'Status'),
          h('th', { scope: 'col' }, 'Preset'),
          h('th', { scope: 'col' }, 'Progress'),
          h('th', { scope: 'col' }, 'Sweep'),
          h('th', { scope: 'col' }, 'Created'),
        ),
      ),
      tbody,
    );
    const empty = h('p', { class: 'empty', hidden: true }, 'No runs match. ', h('a', { href: '#/new' }, 'Start a run'), '.');
    const errorSlot = h('div');
    const updated = h('span', { class: 'muted', id: 'runs-updated' });
    const first = h('button', { type: 'button', id: 'page-first', class: 'secondary' }, 'First');
    const prev = h('button', { type: 'button', id: 'page-prev', class: 'secondary' }, 'Previous');
    const next = h('button', { type: 'button', id: 'page-next', class: 'secondary' }, 'Next');
    const pageLabel = h('span', { class: 'muted', id: 'page-no' });

    el.append(
      h('div', { class: 'title-row' }, pageHeading('Runs'), h('a', { class: 'button', href: '#/new' }, 'New run')),
      h(
        'form',
        { class: 'filters', role: 'search', 'aria-label': 'Filter runs', onsubmit: (e) => e.preventDefault() },
        h('div', { class: 'field inline' }, h('label', { for: 'filter-status' }, 'Status'), statusSel),
        h('div', { class: 'field inline' }, h('label', { for: 'filter-preset' }, 'Preset'), presetSel),
        state.sweep
          ? h('p', { class: 'chip' }, `sweep ${state.sweep} `, h('a', { href: href('/runs', { status: state.status, preset: state.preset }) }, 'show all runs'))
          : null,
        updated,
      ),
      errorSlot,
      h('div', { class: 'table-scroll' }, table),
      empty,
      h('nav', { class: 'pager', 'aria-label': 'Pages of runs' }, first, prev, pageLabel, next),
    );

    const rows = new Map(); // run id -> {tr, status, cells}
    let nextCursor = null;
    let timer = null;
    let inflight = null;
    let stopped = false;

    const syncHash = () => {
      const q = { status: state.status, preset: state.preset, sweep: state.sweep, limit: state.limit };
      if (state.cursor) Object.assign(q, { cursor: state.cursor, page: state.pageNo });
      history.replaceState(null, '', href('/runs', q));
    };

    const load = async ({ reset = false } = {}) => {
      if (stopped) return;
      inflight?.abort();
      const ac = new AbortController();
      inflight = ac;
      try {
        const d = await api.get('/v1/runs', {
          query: { status: state.status, preset: state.preset, sweep: state.sweep, limit: state.limit, cursor: state.cursor },
          // aborted by a newer load or by leaving the page; adds no listener that outlives the request
          signal: AbortSignal.any([ctx.signal, ac.signal]),
        });
        setChildren(errorSlot);
        render(d.runs, reset);
        nextCursor = d.next_cursor;
        next.disabled = !nextCursor;
        first.disabled = !state.cursor;
        prev.disabled = cursors.length === 0 && !state.cursor;
        pageLabel.textContent = `page ${state.pageNo}`;
        updated.textContent = `updated ${new Date().toLocaleTimeString()}`;
      } catch (e) {
        if (e.name === 'AbortError') return;
        setChildren(errorSlot, errorBox(e, 'The runs could not be loaded'));
      } finally {
        if (inflight === ac) inflight = null;
      }
    };

    const render = (runs, reset) => {
      if (reset) {
        rows.clear();
        setChildren(tbody);
      }
      const seen = new Set();
      const changes = [];
      let prevRow = null;
      for (const r of runs) {
        seen.add(r.id);
        let row = rows.get(r.id);
        if (!row) {
          row = makeRow(r);
          rows.set(r.id, row);
          if (!reset && tbody.children.length) changes.push(`run ${r.id} ${r.status.replace('_', ' ')}`);
        } else if (row.status !== r.status) {
          changes.push(`run ${r.id} ${r.status.replace('_', ' ')}`);
        }
        updateRow(row, r);
        // keep the order without moving rows that are already in place (focus stays)
        const want = prevRow ? prevRow.tr.nextSibling : tbody.firstChild;
        if (want !== row.tr) tbody.insertBefore(row.tr, want);
        prevRow = row;
      }
      for (const [id, row] of rows)
        if (!seen.has(id)) {
          row.tr.remove();
          rows.delete(id);
        }
      empty.hidden = runs.length > 0;
      table.hidden = runs.length === 0;
      if (changes.length && changes.length <= 3) announce(changes.join(', '));
      else if (changes.length) announce(`${changes.length} runs changed`);
    };

    const makeRow = (r) => {
      const cells = {
        id: h('td', null, h('a', { href: `#/runs/${r.id}` }, `run ${r.id}`)),
        status: h('td', { class: 'status-cell' }),
        preset: h('td'),
        progress: h('td', { class: 'progress-cell' }),
        sweep: h('td'),
        age: h('td', { class: 'age' }),
      };
      const tr = h('tr', { 'data-run-id': String(r.id) }, Object.values(cells));
      return { tr, cells, status: null, key: '' };
    };

    const updateRow = (row, r) => {
      const { cells } = row;
      row.tr.setAttribute('data-status', r.status);
      if (row.status !== r.status) {
        setChildren(cells.status, statusBadge(r.status), r.cancel_requested && r.status === 'running' ? h('span', { class: 'muted' }, ' cancelling') : null);
        row.status = r.status;
      }
      const key = JSON.stringify([r.progress, r.preset, r.sweep, r.error, r.cancel_requested]);
      if (row.key !== key) {
        row.key = key;
        setChildren(cells.preset, r.preset ? r.preset : h('span', { class: 'muted' }, 'custom spec'));
        const msg = r.error ? r.error.message : r.progress?.message ?? '';
        setChildren(cells.progress, 
          progressBar(r.progress?.fraction ?? 0, `progress of run ${r.id}`),
          msg ? h('span', { class: r.error ? 'progress-msg error-text' : 'progress-msg' }, msg) : null,
        );
        setChildren(cells.sweep, r.sweep ? h('a', { href: `#/sweeps/${r.sweep.id}` }, `sweep ${r.sweep.id} #${r.sweep.index}`) : '');
      }
      const age = timeAgo(r.created_at);
      if (cells.age.textContent !== age) {
        setChildren(cells.age, h('time', { datetime: r.created_at, title: r.created_at }, age));
      }
    };

    const schedule = () => {
      clearTimeout(timer);
      if (stopped) return;
      timer = setTimeout(async () => {
        if (document.visibilityState === 'visible') await load();
        schedule();
      }, POLL_MS);
    };
    const onVisible = () => {
      if (document.visibilityState === 'visible' && !stopped) load();
    };
    document.addEventListener('visibilitychange', onVisible);

    const refilter = () => {
      state.status = statusSel.value;
      state.preset = presetSel.value;
      state.cursor = '';
      state.pageNo = 1;
      cursors.length = 0;
      syncHash();
      load({ reset: true });
    };
    statusSel.addEventListener('change', refilter);
    presetSel.addEventListener('change', refilter);
    first.addEventListener('click', () => {
      state.cursor = '';
      state.pageNo = 1;
      cursors.length = 0;
      syncHash();
      load({ reset: true }).then(() => announce(`page ${state.pageNo} of the runs`));
    });
    prev.addEventListener('click', () => {
      state.cursor = cursors.pop() ?? '';
      state.pageNo = Math.max(1, state.pageNo - 1);
      syncHash();
      load({ reset: true }).then(() => announce(`page ${state.pageNo} of the runs`));
    });
    next.addEventListener('click', () => {
      if (!nextCursor) return;
      cursors.push(state.cursor);
      state.cursor = nextCursor;
      state.pageNo += 1;
      syncHash();
      load({ reset: true }).then(() => announce(`page ${state.pageNo} of the runs`));
    });

    await load({ reset: true });
    schedule();
    return () => {
      stopped = true;
      clearTimeout(timer);
      inflight?.abort();
      document.removeEventListener('visibilitychange', onVisible);
    };
  },
};
