// #/runs/ID: status and progress (long poll with ?wait=25 and If-None-Match), the spec, the
// summary with units, the plots, downloads, cancel, and "create sweep from this run".
import * as api from './api.js';
import { h, setChildren, announce, statusBadge, progressBar, errorBox, pageHeading, loading, busyNotice } from './dom.js';
import { splitUnit, formatNumber, timeAgo, duration } from './format.js';
import { href } from './router.js';
import { analysisView } from './analysis.js';

const TERMINAL = new Set(['succeeded', 'failed', 'cancelled', 'timed_out']);
const WAIT_S = 25;
const KEY_RESULTS = ['vertical_force_mean_N', 'vertical_force_over_weight', 'total_power_mean_W', 'total_power_W_per_kg_body', 'efficiency_N_per_W', 'reynolds_number'];
// flight-dynamics and pitch-control runs (docs/API.md "Flight and control results"): their
// headline values instead; a summary with any of FLIGHT_MARKS is one of theirs
const FLIGHT_KEY_RESULTS = [
  'trim_stroke_amplitude_deg', 'longitudinal_max_real_per_s', 'longitudinal_unstable_modes', 'lateral_max_real_per_s',
  'free_flight_max_pitch_change_deg', 'free_flight_final_u_m_s',
  'closed_loop_max_real_per_s', 'closed_loop_stable', 'open_loop_max_real_per_s', 'min_stabilising_K_thetadot_plus_without_K_theta',
  'delay_tolerance_tau_theta_cycles', 'delay_tolerance_tau_thetadot_cycles', 'rms_pitch_error_deg',
  'K_theta_fit_plus', 'K_thetadot_active_fit_plus', 'K_xdot_fit_plus',
  'X_xdot_plus', 'K_xdot_theta_plus', 'M_thetadot_plus',
];
const FLIGHT_MARKS = ['trim_iterations', 'closed_loop_max_real_per_s', 'X_xdot_N_s_per_m'];

export const page = {
  title: (ctx) => `Run ${ctx.params.id}`,
  async mount(el, ctx) {
    const id = ctx.params.id;
    const heading = pageHeading(`Run ${id}`);
    // not a live region: it is rebuilt on every progress step; announce() reports state changes
    const statusEl = h('div', { class: 'run-status', id: 'run-status' });
    const actions = h('div', { class: 'actions' });
    const errorSlot = h('div', { id: 'run-error' });
    const facts = h('dl', { class: 'facts' });
    const summarySlot = h('section', { 'aria-labelledby': 'summary-h', id: 'summary' });
    const analysisSlot = h('section', { 'aria-labelledby': 'analysis-h', id: 'analysis' });
    const plotsSlot = h('section', { 'aria-labelledby': 'plots-h', id: 'plots' });
    const filesSlot = h('section', { 'aria-labelledby': 'files-h', id: 'downloads' });
    const specSlot = h('section', { 'aria-labelledby': 'spec-h', id: 'spec' });
    el.append(
      h('p', { class: 'crumbs' }, h('a', { href: '#/runs' }, 'Runs'), ' / ', `run ${id}`),
      heading,
      statusEl,
      actions,
      errorSlot,
      facts,
      summarySlot,
      analysisSlot,
      plotsSlot,
      filesSlot,
      specSlot,
    );

    let etag = null;
    let run = null;
    let stopped = false;
    let finishedShown = false;

    const show = (r) => {
      const prev = run;
      run = r;
      document.title = `Run ${r.id} (${r.status}) · wingbeat`;
      setChildren(statusEl, 
        statusBadge(r.status),
        r.cancel_requested && !TERMINAL.has(r.status) ? h('span', { class: 'muted' }, ' cancel requested') : null,
        ' ',
        progressBar(r.progress?.fraction ?? 0, `progress of run ${r.id}`),
        r.progress?.message ? h('span', { class: 'progress-msg', id: 'progress-msg' }, r.progress.message) : null,
      );
      if (prev && prev.status !== r.status) announce(`run ${r.id} is ${r.status.replace('_', ' ')}`);

      setChildren(actions, 
        !TERMINAL.has(r.status)
          ? h('button', { type: 'button', id: 'cancel', class: 'danger', disabled: r.cancel_requested, onclick: cancel }, r.cancel_requested ? 'Cancelling…' : 'Cancel run')
          : null,
        h('a', { class: 'button secondary', id: 'make-sweep', href: href('/sweeps/new', { from: r.id }) }, 'Create sweep from this run'),
        h('a', { class: 'button secondary', href: href('/new', { from: r.id }) }, 'Edit as new run'),
      );

      setChildren(errorSlot, runError(r));

      setChildren(facts, 
        ...fact('Preset', r.preset ? h('a', { href: href('/new', { preset: r.preset }) }, r.preset) : 'custom spec'),
        ...fact('Kind', r.kind),
        ...(r.sweep ? fact('Sweep', h('a', { href: `#/sweeps/${r.sweep.id}` }, `sweep ${r.sweep.id}, member ${r.sweep.index}`)) : []),
        ...(r.parameters ? fact('Parameters', Object.entries(r.parameters).map(([k, v]) => h('code', { class: 'param' }, `${k} = ${v}`))) : []),
        ...fact('Created', h('time', { datetime: r.created_at, title: r.created_at }, timeAgo(r.created_at))),
        ...(r.finished_at ? fact('Ran for', duration(r.started_at, r.finished_at)) : []),
        ...fact('Attempt', `${r.attempt}${r.retries ? ` (${r.retries} retries)` : ''}`),
        ...fact('Work', `${formatNumber(r.work_blade_element_evaluations_max)} blade-element evaluations at most`),
        ...fact('Time limit', `${formatNumber(r.time_limit_s)} s`),
      );

      if (!prev || JSON.stringify(prev.spec) !== JSON.stringify(r.spec)) showSpec(r);
      if (r.status === 'succeeded' && !finishedShown) {
        finishedShown = true;
        showSummary(r.summary ?? {});
        showAnalysis();
        showOutputs(r);
      } else if (!finishedShown) {
        setChildren(summarySlot);
        setChildren(analysisSlot);
        setChildren(plotsSlot);
        setChildren(filesSlot);
      }
    };

    // the lean result document (no time series), fetched once: the analysis and the resolved spec
    let resultDoc = null;
    const result = () => (resultDoc ??= api.get(`/v1/runs/${id}/result`, { signal: ctx.signal }).catch((e) => {
      resultDoc = null;
      throw e;
    }));

    // flight and control runs: trim, modes, derivatives, gains from the result's `analysis`
    const showAnalysis = async () => {
      let res;
      try {
        res = await result();
      } catch (e) {
        if (e.name === 'AbortError' || stopped) return;
        setChildren(analysisSlot, h('h2', { id: 'analysis-h' }, 'Analysis'), errorBox(e, 'The result could not be loaded'));
        return;
      }
      if (stopped) return;
      const view = analysisView(res?.analysis);
      if (!view) return; // a quasi-steady run: nothing beyond its summary
      setChildren(analysisSlot, h('h2', { id: 'analysis-h' }, 'Analysis'), ...view);
    };

    const showSpec = (r) => {
      const pre = h('pre', { class: 'json', tabindex: '0', 'aria-label': 'run spec as JSON' }, JSON.stringify(r.spec, null, 2));
      const resolved = h('div');
      const details = h(
        'details',
        { class: 'spec' },
        h('summary', null, 'Spec as submitted'),
        pre,
        h('button', { type: 'button', class: 'secondary small', onclick: () => copy(JSON.stringify(r.spec, null, 2)) }, 'Copy JSON'),
      );
      const full = h('details', { class: 'spec', id: 'resolved-spec' }, h('summary', null, 'Resolved spec (preset merged)'), resolved);
      full.addEventListener('toggle', async () => {
        if (!full.open || resolved.childElementCount) return;
        resolved.append(loading());
        try {
          const res = await result();
          setChildren(resolved, h('pre', { class: 'json', tabindex: '0' }, JSON.stringify(res.spec ?? res.resolved_spec ?? res, null, 2)));
        } catch (e) {
          setChildren(resolved, h('p', { class: 'muted' }, e.status === 409 ? 'The resolved spec is in the result, once the run has succeeded.' : e.message));
        }
      });
      setChildren(specSlot, h('h2', { id: 'spec-h' }, 'Spec'), details, full);
    };

    const showSummary = (summary) => {
      const keys = Object.keys(summary);
      if (!keys.length) return;
      const filter = h('input', { type: 'search', id: 'summary-filter', placeholder: 'e.g. force', autocomplete: 'off' });
      const rowOf = (k) => {
        const { quantity, unit } = splitUnit(k);
        const v = summary[k];
        return h(
          'tr',
          { 'data-key': k },
          h('th', { scope: 'row' }, quantity, h('span', { class: 'key' }, k)),
          h('td', { class: 'num', title: String(v) }, typeof v === 'number' ? formatNumber(v) : JSON.stringify(v)),
          h('td', { class: 'unit' }, unit),
        );
      };
      const table = (ks, caption, tid) =>
        h(
          'table',
          { class: 'data summary', id: tid },
          h('caption', { class: 'visually-hidden' }, caption),
          h('thead', null, h('tr', null, h('th', { scope: 'col' }, 'Quantity'), h('th', { scope: 'col', class: 'num' }, 'Value'), h('th', { scope: 'col' }, 'Unit'))),
          h('tbody', null, ks.map(rowOf)),
        );
      const flight = FLIGHT_MARKS.some((k) => k in summary);
      const key = (flight ? FLIGHT_KEY_RESULTS : KEY_RESULTS).filter((k) => k in summary);
      const half = Math.ceil(keys.length / 2);
      const all = h(
        'div',
        { class: 'summary-cols', id: 'summary-table' },
        table(keys.slice(0, half), `Summary of run ${id}, part 1 of 2`, 'summary-table-1'),
        table(keys.slice(half), `Summary of run ${id}, part 2 of 2`, 'summary-table-2'),
      );
      filter.addEventListener('input', () => {
        const q = filter.value.trim().toLowerCase();
        for (const tr of all.querySelectorAll('tbody tr')) tr.hidden = q !== '' && !`${tr.textContent}`.toLowerCase().includes(q);
      });
      setChildren(
        summarySlot,
        h('h2', { id: 'summary-h' }, 'Summary'),
        h(
          'p',
          { class: 'muted', id: 'summary-note' },
          flight
            ? 'Results of the flight-dynamics or pitch-control analysis, SI units in the key names (eigenvalues in 1/s, ⁺ values non-dimensional as in seed 003); the tables are under Analysis.'
            : 'Cycle means over the last cycle, SI units (docs/MODEL.md).',
        ),
        key.length
          ? h(
              'dl',
              { class: 'key-results', id: 'key-results' },
              key.map((k) => {
                const { quantity, unit } = splitUnit(k);
                return h('div', null, h('dt', null, quantity), h('dd', { title: String(summary[k]) }, formatNumber(summary[k]), unit ? h('span', { class: 'unit' }, ` ${unit}`) : null));
              }),
            )
          : null,
        h('details', { class: 'all-summary', open: true }, h('summary', null, `All ${keys.length} quantities`),
          h('div', { class: 'field inline' }, h('label', { for: 'summary-filter' }, 'Filter quantities'), filter),
          all),
      );
    };

    const showOutputs = async (r) => {
      setChildren(plotsSlot, h('h2', { id: 'plots-h' }, 'Plots'), loading('Loading plots…'));
      setChildren(filesSlot, h('h2', { id: 'files-h' }, 'Downloads'), loading());
      const [arts, plots] = await Promise.all([
        api.getOptional(`/v1/runs/${id}/artifacts`, { signal: ctx.signal }).catch((e) => ({ error: e })),
        api.getOptional(`/v1/runs/${id}/plots`, { signal: ctx.signal }).catch((e) => ({ error: e })),
      ]);
      if (stopped) return;
      // downloads
      const list = arts?.artifacts ?? [];
      setChildren(filesSlot, 
        h('h2', { id: 'files-h' }, 'Downloads'),
        arts?.error
          ? errorBox(arts.error, 'The artifacts could not be listed')
          : list.length
            ? h(
                'ul',
                { class: 'files' },
                list.map((a) =>
                  h(
                    'li',
                    null,
                    h('a', { href: a.href, download: a.name, 'data-artifact': a.name }, a.name),
                    h('span', { class: 'muted' }, ` ${a.media_type}, ${formatBytes(a.size)}`),
                  ),
                ),
              )
            : h('p', { class: 'muted' }, 'This run has no artifacts.'),
      );
      // plots: the plots endpoint, else the PNG artifacts
      let figures = [];
      if (plots && !plots.error && Array.isArray(plots.plots))
        figures = plots.plots.map((p) => ({ name: p.name, title: p.title ?? p.name, src: p.artifact ?? p.href }));
      else
        figures = list
          .filter((a) => a.media_type === 'image/png')
          .map((a) => {
            const name = a.name.replace(/^plot_/, '').replace(/\.png$/, '');
            return { name, title: a.name, src: a.href };
          });
      const content = [h('h2', { id: 'plots-h' }, 'Plots')];
      if (!figures.length) {
        content.push(
          h(
            'p',
            { class: 'muted', id: 'no-plots' },
            plots === null && !list.some((a) => a.media_type === 'image/png')
              ? 'No plots: this server does not render plots yet (GET /v1/runs/{id}/plots is missing), or the run was submitted with output.plots off.'
              : 'This run has no plots.',
          ),
        );
      } else {
        const grid = h('div', { class: 'plots' });
        for (const f of figures) grid.append(figure(f, id));
        content.push(grid);
        if (plots && Array.isArray(plots.plots) && plots.plots.length) content.push(customPlot(plots, id, ctx.signal));
      }
      setChildren(plotsSlot, ...content);
    };

    const cancel = async () => {
      const btn = actions.querySelector('#cancel');
      if (btn) {
        btn.disabled = true;
        btn.textContent = 'Cancelling…';
      }
      try {
        const r = await api.post(`/v1/runs/${id}/cancel`, undefined, { signal: ctx.signal });
        announce(r.status === 'cancelled' ? `run ${id} cancelled` : `cancel of run ${id} requested`);
        show(r);
      } catch (e) {
        if (e.name === 'AbortError') return;
        setChildren(errorSlot, errorBox(e, 'The run could not be cancelled'));
        if (btn) btn.disabled = false;
      }
    };

    // first load, then long polls until the run is finished
    el.append(loading());
    try {
      const r = await api.request('GET', `/v1/runs/${id}`, { signal: ctx.signal });
      etag = r.etag;
      el.querySelector('.loading')?.remove();
      show(r.data);
    } catch (e) {
      if (e.name === 'AbortError') return;
      el.querySelector('.loading')?.remove();
      el.append(errorBox(e, e.status === 404 ? `There is no run ${id}` : 'The run could not be loaded'));
      return;
    }

    const poll = async () => {
      let failures = 0;
      while (!stopped && run && !TERMINAL.has(run.status)) {
        const t0 = performance.now();
        try {
          const r = await api.request('GET', `/v1/runs/${id}`, {
            query: { wait: WAIT_S },
            headers: etag ? { 'If-None-Match': etag } : {},
            signal: ctx.signal,
          });
          if (failures) {
            // back in contact (a 304 too): the "Lost contact" box gives way to the run's own error
            failures = 0;
            setChildren(errorSlot, runError(run));
          }
          if (r.status !== 304) {
            etag = r.etag;
            show(r.data);
          }
          // the server answers at once when too many long polls wait: do not spin
          if (performance.now() - t0 < 500) await api.sleep(1000, ctx.signal);
        } catch (e) {
          if (e.name === 'AbortError') return;
          if (api.isPermanent(e)) {
            // 404, 401, 403...: asking again will not help
            setChildren(errorSlot, errorBox(e, e.status === 404 ? `Run ${id} is gone; updates stopped` : 'The server refused to report on this run; updates stopped'));
            return;
          }
          failures += 1;
          setChildren(errorSlot, errorBox(e, 'Lost contact with the server; retrying'));
          await api.sleep(Math.min(30000, 1000 * 2 ** failures), ctx.signal).catch(() => {});
        }
      }
    };
    poll();
    return () => {
      stopped = true;
    };
  },
};

// the run's own error (failed, timed out, cancelled, waiting to retry), or null
function runError(r) {
  if (!r?.error) return null;
  return h(
    'div',
    { class: r.status === 'cancelled' ? 'notice' : 'notice error', role: r.status === 'failed' || r.status === 'timed_out' ? 'alert' : null },
    h('strong', null, r.status === 'cancelled' ? 'Cancelled' : r.status === 'retry_wait' ? 'Waiting to retry' : 'Failed'),
    `: ${r.error.message} `,
    h('code', null, r.error.code),
  );
}

function fact(term, ...desc) {
  return [h('dt', null, term), h('dd', null, ...desc)];
}

function figure(f, runId) {
  const img = h('img', {
    src: f.src,
    alt: `${f.title} of run ${runId}`,
    loading: 'lazy',
    decoding: 'async',
    class: 'plot',
    'data-plot': f.name,
    width: '1200',
    height: '800',
  });
  const fig = h('figure', { class: 'plot-figure' }, h('a', { href: f.src, target: '_blank', rel: 'noopener', title: 'open the full-size image' }, img), h('figcaption', null, f.title));
  img.addEventListener('error', () => {
    setChildren(fig, h('p', { class: 'notice error' }, `The plot "${f.title}" could not be loaded.`));
  });
  return fig;
}

// a plot rendered with options: quantities (of one unit), cycles, size
function customPlot(plots, runId, signal) {
  const sel = h('select', { id: 'cp-name' }, plots.plots.map((p) => h('option', { value: p.name }, p.title ?? p.name)));
  const cycles = h('input', { id: 'cp-cycles', type: 'number', min: '1', max: '20', step: '1', value: '2', inputmode: 'numeric' });
  const width = h('input', { id: 'cp-width', type: 'number', min: '200', max: '4000', step: '50', value: '1200' });
  const height = h('input', { id: 'cp-height', type: 'number', min: '150', max: '4000', step: '50', value: '800' });
  // quantities: [{name, unit}] (or plain names); the server plots one unit at a time
  const quantities = (plots.quantities ?? []).map((q) => (typeof q === 'string' ? { name: q, unit: splitUnit(q).unit } : q));
  const byUnit = new Map();
  for (const q of quantities) {
    const u = q.unit || '(no unit)';
    if (!byUnit.has(u)) byUnit.set(u, []);
    byUnit.get(u).push(q);
  }
  const qBox = h(
    'fieldset',
    { class: 'quantities', 'aria-describedby': 'cp-q-help' },
    h('legend', null, 'Quantities'),
    h('p', { class: 'help', id: 'cp-q-help' }, 'Curves of one unit; none chosen: the plot’s own.'),
    [...byUnit].map(([unit, qs]) =>
      h(
        'div',
        { class: 'unit-group', 'data-unit': unit },
        h('span', { class: 'unit-name' }, unit),
        qs.map((q) => {
          const id = `cp-q-${q.name}`;
          return h('span', { class: 'check' }, h('input', { type: 'checkbox', id, value: q.name, 'data-unit': unit }), h('label', { for: id }, q.name));
        }),
      ),
    ),
  );
  // one unit: choosing a quantity disables those of the other units
  qBox.addEventListener('change', () => {
    const on = qBox.querySelector('input:checked');
    for (const i of qBox.querySelectorAll('input')) i.disabled = Boolean(on) && i.dataset.unit !== on.dataset.unit;
  });
  const out = h('div', { class: 'custom-plot-out', id: 'custom-plot-out', 'aria-live': 'polite' });
  const form = h(
    'form',
    { class: 'custom-plot', id: 'custom-plot' },
    h('div', { class: 'field inline' }, h('label', { for: 'cp-name' }, 'Plot'), sel),
    h('div', { class: 'field inline' }, h('label', { for: 'cp-cycles' }, 'Cycles'), cycles),
    h('div', { class: 'field inline' }, h('label', { for: 'cp-width' }, 'Width [px]'), width),
    h('div', { class: 'field inline' }, h('label', { for: 'cp-height' }, 'Height [px]'), height),
    quantities.length ? qBox : null,
    h('button', { type: 'submit' }, 'Render'),
  );
  let url = null; // the object URL of the image shown, revoked when replaced or the page is left
  let inflight = null; // the render asked for last; a new submit aborts it
  const revoke = () => {
    if (url) URL.revokeObjectURL(url);
    url = null;
  };
  signal.addEventListener('abort', revoke, { once: true });
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    const q = [...qBox.querySelectorAll('input:checked')].map((i) => i.value);
    const u = new URL(`/v1/runs/${runId}/plots/${encodeURIComponent(sel.value)}.png`, location.origin);
    u.searchParams.set('width', width.value || '1200');
    u.searchParams.set('height', height.value || '800');
    u.searchParams.set('cycles', cycles.value || '1');
    if (q.length) u.searchParams.set('quantities', q.join(','));
    const title = plots.plots.find((p) => p.name === sel.value)?.title ?? sel.value;
    setChildren(out, loading('Rendering…'));
    revoke(); // its image has just left the page
    inflight?.abort();
    const ac = new AbortController();
    inflight = ac;
    const both = AbortSignal.any([signal, ac.signal]);
    try {
      // out is a polite live region: the busy notice is read out from there
      const res = await api.fetchPlot(u, { signal: both, onBusy: (s) => setChildren(out, busyNotice(s)) });
      if (!res.ok) {
        const busy = res.status === 503 ? api.retryAfterSeconds(res.headers.get('Retry-After')) : null;
        const p = await api.problemOf(res);
        const msgs = (p.errors ?? []).map((x) => `${x.path}: ${x.message}`);
        const text =
          busy !== null
            ? `The server is still busy rendering plots; try again in ${busy} s.`
            : `The plot could not be rendered: ${p.detail ?? res.statusText}${msgs.length ? ` (${msgs.join('; ')})` : ''}`;
        setChildren(out, h('p', { class: 'notice error', role: 'alert' }, text));
        return;
      }
      const blob = await res.blob();
      if (both.aborted) return;
      url = URL.createObjectURL(blob);
      const caption = `${title}${q.length ? ` (${q.join(', ')})` : ''}, ${cycles.value} cycle${cycles.value === '1' ? '' : 's'}`;
      setChildren(
        out,
        h(
          'figure',
          { class: 'plot-figure' },
          h('img', { src: url, alt: `${caption} of run ${runId}`, class: 'plot-custom', id: 'custom-plot-img' }),
          h('figcaption', null, caption, ' · ', h('a', { href: u.pathname + u.search, target: '_blank', rel: 'noopener' }, 'open the image')),
        ),
      );
    } catch (err) {
      if (err.name !== 'AbortError') setChildren(out, h('p', { class: 'notice error' }, `The plot could not be loaded: ${err.message}`));
    } finally {
      if (inflight === ac) inflight = null;
    }
  });
  return h('details', { class: 'custom', id: 'custom-plot-box' }, h('summary', null, 'Render a plot with options'), form, out);
}

function formatBytes(n) {
  if (!Number.isFinite(n)) return '';
  if (n < 1024) return `${n} B`;
  if (n < 1024 * 1024) return `${(n / 1024).toFixed(1)} KiB`;
  return `${(n / 1024 / 1024).toFixed(1)} MiB`;
}

async function copy(text) {
  try {
    await navigator.clipboard.writeText(text);
    announce('copied');
  } catch {
    announce('copy is not available here');
  }
}
