// #/sweeps/ID: counts by state, the results table (GET /table with chosen summary fields,
// order and filter), and the server's plot of a summary value against the parameters.
import * as api from './api.js';
import { h, setChildren, errorBox, pageHeading, progressBar, statusBadge, announce, loading, busyNotice, busyText } from './dom.js';
import { formatNumber, splitUnit, labelOf, timeAgo } from './format.js';
import { href } from './router.js';

const STATES = ['queued', 'running', 'retry_wait', 'succeeded', 'failed', 'cancelled', 'timed_out'];
const FINISHED = ['succeeded', 'failed', 'cancelled', 'timed_out'];
const DEFAULT_FIELDS = ['vertical_force_mean_N', 'vertical_force_over_weight', 'total_power_mean_W', 'closed_loop_max_real_per_s', 'closed_loop_stable', 'longitudinal_max_real_per_s', 'rms_pitch_error_deg'];
// the default y: the headline value of the members' kind, as the server's sweep plot picks it
// (flight and control runs first; a quasi-steady run has none of their keys)
const DEFAULT_Y = ['rms_pitch_error_deg', 'delay_map_unstable_cells', 'closed_loop_max_real_per_s', 'longitudinal_max_real_per_s', 'free_flight_max_pitch_change_deg', 'trim_stroke_amplitude_deg', 'vertical_force_mean_N'];

export const page = {
  title: (ctx) => `Sweep ${ctx.params.id}`,
  async mount(el, ctx) {
    const id = ctx.params.id;
    el.append(h('p', { class: 'crumbs' }, h('a', { href: '#/sweeps' }, 'Sweeps'), ' / ', `sweep ${id}`), pageHeading(`Sweep ${id}`), loading());
    let sweep;
    try {
      sweep = await api.get(`/v1/sweeps/${encodeURIComponent(id)}`, { signal: ctx.signal });
    } catch (e) {
      if (e.name === 'AbortError') return;
      el.querySelector('.loading')?.remove();
      el.append(errorBox(e, e.status === 404 ? `There is no sweep ${id}` : 'The sweep could not be loaded'));
      return;
    }
    el.querySelector('.loading')?.remove();
    const paths = sweep.parameters.map((p) => p.path);

    // --- progress ---
    const progress = h('section', { 'aria-labelledby': 'progress-h', id: 'sweep-progress' });
    const pollError = h('div', { id: 'sweep-poll-error' });
    const describe = h(
      'section',
      { 'aria-labelledby': 'def-h' },
      h('h2', { id: 'def-h', class: 'visually-hidden' }, 'Definition'),
      h(
        'dl',
        { class: 'facts' },
        h('dt', null, 'Base'),
        h('dd', null, h('code', { class: 'inline-json' }, JSON.stringify(sweep.base))),
        h('dt', null, 'Parameters'),
        h('dd', null, sweep.parameters.map((p) => h('div', null, h('code', null, p.path), ': ', p.values.map((v) => formatNumber(v, 6)).join(', ')))),
        h('dt', null, 'Mode'),
        h('dd', null, `${sweep.mode}, ${sweep.size} runs`),
        h('dt', null, 'Created'),
        h('dd', null, h('time', { datetime: sweep.created_at, title: sweep.created_at }, timeAgo(sweep.created_at))),
        h('dt', null, 'Runs'),
        h('dd', null, h('a', { href: href('/runs', { sweep: id }) }, 'the member runs')),
      ),
    );

    // --- table controls ---
    const fieldsBox = h('fieldset', { class: 'group fields-choice', id: 'fields-choice' }, h('legend', null, 'Summary columns'));
    const whereInput = h('input', { type: 'text', id: 'table-where', placeholder: 'e.g. vertical_force_mean_N>0.0005', spellcheck: 'false', autocomplete: 'off', 'aria-describedby': 'table-where-help' });
    const controls = h(
      'form',
      { class: 'table-controls', id: 'table-controls' },
      h('details', { class: 'columns' }, h('summary', null, 'Choose columns'), fieldsBox),
      h(
        'div',
        { class: 'field inline' },
        h('label', { for: 'table-where' }, 'Filter'),
        whereInput,
        h('button', { type: 'submit', class: 'secondary small' }, 'Apply'),
      ),
      h('p', { class: 'help', id: 'table-where-help' }, 'FIELD OP VALUE, several joined by ";"; OP one of = != < <= > >=; FIELD a summary key, a swept path, status or index'),
    );
    const tableSlot = h('div', { class: 'table-scroll', id: 'sweep-table-box' });
    const tableError = h('div');
    const csvLink = h('a', { class: 'button secondary', id: 'csv-link', download: `sweep-${id}.csv` }, 'Download CSV');
    const tableSection = h(
      'section',
      { 'aria-labelledby': 'table-h' },
      h('div', { class: 'title-row' }, h('h2', { id: 'table-h' }, 'Results'), csvLink),
      controls,
      tableError,
      tableSlot,
    );

    // --- plot controls ---
    const ySel = h('select', { id: 'plot-y' });
    const xSel = h('select', { id: 'plot-x' }, paths.map((p) => h('option', { value: p }, p)));
    const seriesSel = h('select', { id: 'plot-series' }, h('option', { value: '' }, '(none)'), paths.map((p) => h('option', { value: p }, p)));
    const kindSel = h('select', { id: 'plot-kind' }, h('option', { value: 'lines' }, 'lines'), paths.length === 2 ? h('option', { value: 'map' }, 'heat map') : null);
    if (paths.length > 1) seriesSel.value = paths[1];
    // the server's refusal of a query parameter (/query/y...) is shown next to its select
    const plotSelects = { y: ySel, x: xSel, series: seriesSel, kind: kindSel };
    const plotErrors = {};
    for (const [k, sel] of Object.entries(plotSelects)) {
      plotErrors[k] = h('p', { class: 'field-error', id: `${sel.id}-error`, hidden: true });
      sel.setAttribute('aria-describedby', `${sel.id}-error`);
    }
    const plotField = (k, label) => h('div', { class: 'field inline' }, label, plotSelects[k], plotErrors[k]);
    const plotOut = h('div', { class: 'plot-out', id: 'sweep-plot' });
    const plotForm = h(
      'form',
      { class: 'plot-controls', id: 'plot-controls' },
      plotField('y', h('label', { for: 'plot-y' }, 'y')),
      plotField('x', h('label', { for: 'plot-x' }, 'x')),
      paths.length > 1 ? plotField('series', h('label', { for: 'plot-series', id: 'plot-series-label' }, 'one line per')) : null,
      paths.length === 2 ? plotField('kind', h('label', { for: 'plot-kind' }, 'view')) : null,
      h('button', { type: 'submit', class: 'secondary small' }, 'Plot'),
    );
    const plotSection = h('section', { 'aria-labelledby': 'plot-h' }, h('h2', { id: 'plot-h' }, 'Plot'), plotForm, plotOut);

    el.append(progress, pollError, describe, tableSection, plotSection);

    // --- state ---
    let keys = [];
    let fields = [...DEFAULT_FIELDS];
    let order = 'index';
    let where = '';
    let stopped = false;
    let timer = null;
    let plotKey = '';

    const showProgress = (s) => {
      const finished = FINISHED.reduce((a, k) => a + (s.counts?.[k] ?? 0), 0);
      setChildren(progress, 
        h('h2', { id: 'progress-h' }, 'Progress'),
        h(
          'p',
          { class: 'run-status' },
          s.done ? statusBadge('succeeded').cloneNode(true) : statusBadge('running'),
          ' ',
          progressBar(s.size ? finished / s.size : 0, `progress of sweep ${s.id}`),
          h('span', { class: 'progress-msg', id: 'sweep-finished' }, `${finished} of ${s.size} finished`),
        ),
        h(
          'ul',
          { class: 'counts', id: 'sweep-counts' },
          STATES.filter((k) => (s.counts?.[k] ?? 0) > 0 || ['queued', 'running', 'succeeded', 'failed'].includes(k)).map((k) =>
            h('li', { 'data-state': k }, statusBadge(k), ' ', h('strong', null, String(s.counts?.[k] ?? 0))),
          ),
        ),
      );
      progress.querySelector('.badge').textContent = s.done ? 'done' : 'in progress';
    };

    const setKeys = (ks) => {
      if (!ks.length || keys.length) return;
      keys = ks;
      fields = fields.filter((f) => keys.includes(f));
      if (!fields.length) fields = keys.slice(0, 3);
      setChildren(fieldsBox, 
        h('legend', null, 'Summary columns'),
        h(
          'div',
          { class: 'checks' },
          keys.map((k) => {
            const cid = `col-${k}`;
            const cb = h('input', { type: 'checkbox', id: cid, value: k, checked: fields.includes(k) });
            cb.addEventListener('change', () => {
              fields = [...fieldsBox.querySelectorAll('input:checked')].map((i) => i.value);
              loadTable();
            });
            return h('span', { class: 'check' }, cb, h('label', { for: cid }, labelOf(k)));
          }),
        ),
      );
      const yPrev = ySel.value;
      setChildren(ySel, ...keys.map((k) => h('option', { value: k }, labelOf(k))));
      ySel.value = yPrev && keys.includes(yPrev) ? yPrev : DEFAULT_Y.find((k) => keys.includes(k)) ?? keys[0];
    };

    // summary keys: from a succeeded member
    const findKeys = async () => {
      if (keys.length) return;
      const d = await api.get('/v1/runs', { query: { sweep: id, status: 'succeeded', limit: 1 }, signal: ctx.signal });
      if (!d.runs.length) return;
      const r = await api.get(`/v1/runs/${d.runs[0].id}`, { signal: ctx.signal });
      setKeys(Object.keys(r.summary ?? {}));
      if (keys.length) showPlot();
    };

    const tableQuery = (format) => ({ fields: fields.join(','), order, where, format });

    const loadTable = async () => {
      const q = tableQuery();
      const u = new URL(`/v1/sweeps/${id}/table`, location.origin);
      for (const [k, v] of Object.entries({ ...q, format: 'csv' })) if (v) u.searchParams.set(k, v);
      csvLink.href = u.pathname + u.search;
      try {
        const t = await api.get(`/v1/sweeps/${id}/table`, { query: q, signal: ctx.signal });
        setChildren(tableError);
        whereInput.removeAttribute('aria-invalid');
        renderTable(t);
      } catch (e) {
        if (e.name === 'AbortError') return;
        if (e.status === 400 && where) whereInput.setAttribute('aria-invalid', 'true');
        setChildren(tableError, errorBox(e, 'The table could not be loaded'));
      }
    };

    const renderTable = (t) => {
      const cols = t.columns;
      const headCell = (c) => {
        const sortable = c !== 'run_id';
        const { quantity, unit } = paths.includes(c) ? { quantity: c, unit: '' } : splitUnit(c);
        const dir = order === c ? 'ascending' : order === `-${c}` ? 'descending' : null;
        const label = h('span', null, quantity, unit ? h('span', { class: 'unit' }, ` [${unit}]`) : null);
        return h(
          'th',
          { scope: 'col', 'aria-sort': dir ?? (sortable ? 'none' : null), class: ['index', 'run_id', 'status'].includes(c) ? null : 'num' },
          sortable
            ? h(
                'button',
                {
                  type: 'button',
                  class: 'sort',
                  title: `sort by ${c}`,
                  onclick: () => {
                    order = order === c ? `-${c}` : c;
                    loadTable().then(() => tableSlot.querySelector(`th[aria-sort="${order.startsWith('-') ? 'descending' : 'ascending'}"] button`)?.focus());
                  },
                },
                label,
                h('span', { class: 'sort-mark', 'aria-hidden': 'true' }, dir === 'ascending' ? ' ▲' : dir === 'descending' ? ' ▼' : ''),
              )
            : 'run',
        );
      };
      const cell = (row, c) => {
        const v = row[c];
        if (c === 'run_id') return h('td', null, h('a', { href: `#/runs/${v}` }, `run ${v}`));
        if (c === 'status') return h('td', null, statusBadge(String(v)));
        return h('td', { class: 'num', title: v === null ? 'no value (the run has not succeeded)' : String(v) }, v === null ? '–' : formatNumber(v));
      };
      setChildren(tableSlot, 
        h(
          'table',
          { class: 'data sweep-table', id: 'sweep-table' },
          h('caption', { class: 'visually-hidden' }, `Results of sweep ${id}`),
          h('thead', null, h('tr', null, cols.map(headCell))),
          h(
            'tbody',
            null,
            t.rows.map((r) => h('tr', { 'data-index': String(r.index), 'data-status': r.status }, cols.map((c) => cell(r, c)))),
          ),
        ),
        t.rows.length ? null : h('p', { class: 'empty' }, 'No rows match the filter.'),
      );
    };

    let plotAbort = null;
    let plotUrl = null;
    const showPlot = async () => {
      if (!keys.length) {
        setChildren(plotOut, h('p', { class: 'muted' }, 'The plot appears once a member has succeeded.'));
        return;
      }
      const kind = kindSel.value;
      const u = new URL(`/v1/sweeps/${id}/plot.png`, location.origin);
      u.searchParams.set('y', ySel.value);
      u.searchParams.set('x', xSel.value);
      if (paths.length > 1 && seriesSel.value && seriesSel.value !== xSel.value) u.searchParams.set('series', seriesSel.value);
      if (kind === 'map') u.searchParams.set('kind', 'map');
      u.searchParams.set('width', '1000');
      u.searchParams.set('height', '600');
      const finished = FINISHED.reduce((a, k) => a + (sweep.counts?.[k] ?? 0), 0);
      const key = `${u.search}#${finished}`; // a new image as members finish
      if (key === plotKey) return;
      plotKey = key;
      const what = kind === 'map' ? `heat map of ${labelOf(ySel.value)} over ${xSel.value} and ${seriesSel.value}` : `${labelOf(ySel.value)} against ${xSel.value}${u.searchParams.get('series') ? `, one line per ${seriesSel.value}` : ''}`;
      // fetched (not cached) so that it follows the members, and so that a refusal shows its reason
      const ac = new AbortController();
      plotAbort?.abort();
      plotAbort = ac;
      const signal = AbortSignal.any([ctx.signal, ac.signal]); // no listener left on ctx.signal
      try {
        const res = await api.fetchPlot(u, {
          cache: 'no-store',
          signal,
          onBusy: (sec) => {
            setChildren(plotOut, busyNotice(sec));
            announce(busyText(sec));
          },
        });
        if (!res.ok) {
          const busy = res.status === 503 ? api.retryAfterSeconds(res.headers.get('Retry-After')) : null;
          const p = await api.problemOf(res);
          const detail = p.detail ?? '';
          const fieldProblems = showPlotProblems(p);
          setChildren(plotOut, 
            h(
              'p',
              { class: 'muted', id: 'no-sweep-plot' },
              busy !== null
                ? `No plot: the server is still busy rendering plots; try again in ${busy} s.`
                : res.status === 404 && !detail.includes('sweep')
                  ? 'No plot: this server does not render sweep plots yet (GET /v1/sweeps/{id}/plot.png).'
                  : `No plot: ${detail || res.statusText}${fieldProblems ? ' (see the marked choice above)' : ''}`,
            ),
          );
          return;
        }
        showPlotProblems({});
        const blob = await res.blob();
        if (signal.aborted) return;
        if (plotUrl) URL.revokeObjectURL(plotUrl);
        plotUrl = URL.createObjectURL(blob);
        const img = h('img', { src: plotUrl, alt: `Plot of ${what}, sweep ${id}`, class: 'plot', id: 'sweep-plot-img', decoding: 'async' });
        setChildren(plotOut, 
          h('figure', { class: 'plot-figure' }, img, h('figcaption', null, what, ' · ', h('a', { href: u.pathname + u.search, target: '_blank', rel: 'noopener' }, 'open the image'))),
        );
      } catch (e) {
        if (e.name !== 'AbortError') setChildren(plotOut, h('p', { class: 'notice error' }, `The plot could not be loaded: ${e.message}`));
      }
    };

    // marks the selects that a problem+json names (/query/y...) with its messages; the count marked
    const showPlotProblems = (p) => {
      let n = 0;
      for (const [k, sel] of Object.entries(plotSelects)) {
        const msgs = (p.errors ?? []).filter((x) => x.path === `/query/${k}` || x.path?.startsWith(`/query/${k}/`)).map((x) => x.message);
        const err = plotErrors[k];
        if (msgs.length) {
          n += 1;
          setChildren(err, p.detail ? `${p.detail}: ${msgs.join('; ')}` : msgs.join('; '));
          err.hidden = false;
          sel.setAttribute('aria-invalid', 'true');
        } else {
          setChildren(err);
          err.hidden = true;
          sel.removeAttribute('aria-invalid');
        }
      }
      // the focus stays on the select that was changed: say what is wrong with it
      if (n) announce(Object.values(plotErrors).filter((e) => !e.hidden).map((e) => e.textContent).join('; '));
      return n;
    };

    plotForm.addEventListener('submit', (e) => {
      e.preventDefault();
      plotKey = '';
      showPlot();
    });
    for (const s of [ySel, xSel, seriesSel, kindSel]) s.addEventListener('change', showPlot);
    kindSel.addEventListener('change', () => {
      const l = plotForm.querySelector('#plot-series-label');
      if (l) l.textContent = kindSel.value === 'map' ? 'y axis' : 'one line per';
    });
    controls.addEventListener('submit', (e) => {
      e.preventDefault();
      where = whereInput.value.trim();
      loadTable();
    });

    showProgress(sweep);
    await Promise.all([loadTable(), findKeys().catch(() => {})]);
    showPlot();

    const poll = () => {
      timer = setTimeout(async () => {
        if (stopped) return;
        if (document.visibilityState === 'visible') {
          try {
            const s = await api.get(`/v1/sweeps/${id}`, { signal: ctx.signal });
            setChildren(pollError); // back in contact
            const changed = JSON.stringify(s.counts) !== JSON.stringify(sweep.counts);
            sweep = s;
            if (changed) {
              showProgress(s);
              await Promise.all([loadTable(), findKeys().catch(() => {})]);
              showPlot();
              if (s.done) announce(`sweep ${id} is done`);
            }
          } catch (e) {
            if (e.name === 'AbortError') return;
            if (api.isPermanent(e)) {
              setChildren(pollError, errorBox(e, e.status === 404 ? `Sweep ${id} is gone; updates stopped` : 'The server refused to report on this sweep; updates stopped'));
              return;
            }
            // the table and counts stay as they were: say so
            if (!pollError.childElementCount) setChildren(pollError, errorBox(e, 'Lost contact with the server; the results are not current; retrying'));
          }
        }
        if (!sweep.done) poll();
      }, 2000);
    };
    if (!sweep.done) poll();
    return () => {
      stopped = true;
      clearTimeout(timer);
      if (plotUrl) URL.revokeObjectURL(plotUrl);
    };
  },
};
