// #/sweeps/new?from=RUN_ID (or ?preset=ID): a sweep of one or two numeric values of a run's
// spec, values as a list or start/stop/count, grid (or zip) mode.
import * as api from './api.js';
import { h, setChildren, errorBox, pageHeading, loading, announce } from './dom.js';
import { numericLeaves, mergePatch, clone, parseNumberList, linspace, setPointer, formatNumber, splitUnit, splitPointer } from './format.js';
import { buildModel, numericFields, validate } from './schema-form.js';
import { navigate } from './router.js';

const MAX_PARAMS = 2;

export const page = {
  title: 'New sweep',
  async mount(el, ctx) {
    const from = ctx.query.get('from');
    const presetQ = ctx.query.get('preset');
    el.append(pageHeading('New sweep'), loading());
    let schema, run = null, base, resolved;
    try {
      schema = await api.runSpecSchema();
      if (from) {
        run = await api.get(`/v1/runs/${encodeURIComponent(from)}`, { signal: ctx.signal });
        base = run.spec?.spec && typeof run.spec.spec === 'object' ? run.spec.spec : run.spec;
        if (run.status === 'succeeded') resolved = (await api.get(`/v1/runs/${run.id}/result`, { signal: ctx.signal })).spec;
        else resolved = mergePatch(base.preset ? (await api.preset(base.preset)).resolved : {}, base);
      } else {
        const presets = await api.presets();
        const id = presetQ ?? presets[0]?.id;
        base = { preset: id };
        resolved = (await api.preset(id)).resolved;
      }
    } catch (e) {
      if (e.name === 'AbortError') return;
      el.querySelector('.loading')?.remove();
      el.append(errorBox(e, 'The sweep form could not be prepared'));
      return;
    }
    el.querySelector('.loading')?.remove();

    // numeric values that can be swept: the schema's number fields (set or not) and every
    // numeric element of the resolved spec
    const model = buildModel(schema, resolved);
    const paths = new Map();
    for (const f of numericFields(model)) paths.set(f.pointer, { pointer: f.pointer, value: f.value, integer: f.kind === 'integer' });
    for (const l of numericLeaves(resolved))
      if (!paths.has(l.pointer)) paths.set(l.pointer, { pointer: l.pointer, value: l.value, integer: false });
    const pathList = [...paths.values()];
    const defaultPath = paths.has('/kinematics/frequency_hz') ? '/kinematics/frequency_hz' : pathList[0]?.pointer;

    const lead = h(
      'p',
      { class: 'lead' },
      run ? ['Base: the spec of ', h('a', { href: `#/runs/${run.id}` }, `run ${run.id}`), ' '] : ['Base: the preset ', h('code', null, base.preset), ' '],
      h('code', { class: 'inline-json' }, JSON.stringify(base)),
      '. Each member changes the chosen values of it.',
    );
    const paramsBox = h('div', { id: 'params' });
    const modeSel = h('select', { id: 'sweep-mode', name: 'mode', 'aria-describedby': 'sweep-mode-help' }, h('option', { value: 'grid' }, 'grid: every combination'), h('option', { value: 'zip' }, 'zip: the i-th values together'));
    const timeLimit = h('input', { type: 'number', id: 'sweep-time-limit', min: '1', step: 'any', inputmode: 'decimal', 'aria-describedby': 'sweep-time-limit-help' });
    const addBtn = h('button', { type: 'button', class: 'secondary', id: 'add-param' }, 'Add a second parameter');
    const total = h('p', { class: 'total', id: 'sweep-total', 'aria-live': 'polite' });
    const summary = h('div', { class: 'error-summary', id: 'error-summary', tabindex: '-1', hidden: true });
    const submitBtn = h('button', { type: 'submit', id: 'submit-sweep' }, 'Start sweep');
    const status = h('p', { class: 'form-status', role: 'status' });
    const form = h(
      'form',
      { id: 'sweep-form', novalidate: true },
      summary,
      paramsBox,
      h('p', null, addBtn),
      h(
        'fieldset',
        { class: 'section' },
        h('legend', null, 'Sweep options'),
        h('div', { class: 'field' }, h('label', { for: 'sweep-mode' }, 'Mode'), h('div', { class: 'field-body' }, modeSel, h('p', { class: 'help', id: 'sweep-mode-help' }, 'grid: the last parameter varies fastest; zip needs lists of equal length'))),
        h('div', { class: 'field' }, h('label', { for: 'sweep-time-limit' }, 'time limit', h('span', { class: 'unit' }, ' [s]')), h('div', { class: 'field-body' }, timeLimit, h('p', { class: 'help', id: 'sweep-time-limit-help' }, 'per member; blank: the server’s default'))),
      ),
      total,
      h('div', { class: 'form-actions' }, submitBtn, status),
    );
    el.prepend(h('p', { class: 'crumbs' }, h('a', { href: '#/sweeps' }, 'Sweeps'), ' / new'));
    el.append(lead, form);

    const params = [];
    const addParam = (pointer) => {
      const i = params.length;
      const pre = `param-${i}`;
      const pathSel = h(
        'select',
        { id: `${pre}-path`, 'data-param': String(i), 'aria-describedby': `${pre}-path-help` },
        pathList.map((p) => h('option', { value: p.pointer }, `${p.pointer}  (${p.value === undefined ? 'not set' : formatNumber(p.value)})`)),
      );
      pathSel.value = pointer;
      const kindList = h('input', { type: 'radio', name: `${pre}-kind`, id: `${pre}-kind-list`, value: 'list', checked: true });
      const kindRange = h('input', { type: 'radio', name: `${pre}-kind`, id: `${pre}-kind-range`, value: 'range' });
      const values = h('input', { type: 'text', id: `${pre}-values`, inputmode: 'decimal', spellcheck: 'false', autocomplete: 'off', 'aria-describedby': `${pre}-values-help ${pre}-error` });
      const start = h('input', { type: 'number', id: `${pre}-start`, step: 'any', inputmode: 'decimal' });
      const stop = h('input', { type: 'number', id: `${pre}-stop`, step: 'any', inputmode: 'decimal' });
      const count = h('input', { type: 'number', id: `${pre}-count`, step: '1', min: '1', max: '2000', value: '3', inputmode: 'numeric' });
      const preview = h('p', { class: 'help preview', id: `${pre}-preview`, 'aria-live': 'polite' });
      const err = h('p', { class: 'field-error', id: `${pre}-error`, hidden: true });
      const listBox = h('div', { class: 'field' }, h('label', { for: values.id }, 'Values'), h('div', { class: 'field-body' }, values, h('p', { class: 'help', id: `${pre}-values-help` }, 'numbers separated by commas')));
      const rangeBox = h(
        'div',
        { class: 'range-inputs', hidden: true },
        h('div', { class: 'field compact' }, h('label', { for: start.id }, 'start'), start),
        h('div', { class: 'field compact' }, h('label', { for: stop.id }, 'stop'), stop),
        h('div', { class: 'field compact' }, h('label', { for: count.id }, 'count'), count),
      );
      const removeBtn = i > 0 ? h('button', { type: 'button', class: 'secondary small', onclick: () => removeParam() }, 'Remove this parameter') : null;
      const fs = h(
        'fieldset',
        { class: 'section param', 'data-param': String(i) },
        h('legend', null, `Parameter ${i + 1}`),
        h('div', { class: 'field' }, h('label', { for: pathSel.id }, 'Value to sweep'), h('div', { class: 'field-body' }, pathSel, h('p', { class: 'help', id: `${pre}-path-help` }))),
        h('fieldset', { class: 'group radios' }, h('legend', null, 'Values as'), h('span', { class: 'check' }, kindList, h('label', { for: kindList.id }, 'a list')), h('span', { class: 'check' }, kindRange, h('label', { for: kindRange.id }, 'start, stop, count'))),
        listBox,
        rangeBox,
        preview,
        err,
        removeBtn,
      );
      const p = { fs, pathSel, kindList, kindRange, values, start, stop, count, preview, err, listBox, rangeBox };
      const info = () => paths.get(pathSel.value);
      const suggest = () => {
        const inf = info();
        const v = inf?.value;
        const { unit } = splitUnit(splitPointer(pathSel.value).filter((t) => !/^\d+$/.test(t)).pop() ?? '');
        fs.querySelector(`#${pre}-path-help`).textContent = `${inf?.integer ? 'whole number' : 'number'}${unit ? ` in ${unit}` : ''}; the run has ${v === undefined ? 'no value (the default)' : formatNumber(v)}`;
        if (typeof v === 'number') {
          const vals = inf.integer ? [Math.max(1, Math.round(v / 2)), v, v * 2] : [v * 0.8, v, v * 1.2].map((x) => Number(x.toPrecision(6)));
          values.value = [...new Set(vals)].join(', ');
          start.value = String(vals[0]);
          stop.value = String(vals[vals.length - 1]);
        } else {
          values.value = '';
          start.value = stop.value = '';
        }
        refresh();
      };
      p.read = () => {
        const inf = info();
        if (kindRange.checked) {
          const c = Number(count.value);
          return linspace(Number(start.value === '' ? NaN : start.value), Number(stop.value === '' ? NaN : stop.value), c, inf?.integer);
        }
        const xs = parseNumberList(values.value);
        if (!xs.length) throw new Error('enter at least one value');
        return xs;
      };
      const refresh = () => {
        listBox.hidden = !kindList.checked;
        rangeBox.hidden = kindList.checked;
        try {
          const xs = p.read();
          preview.textContent = `${xs.length} value${xs.length === 1 ? '' : 's'}: ${xs.map((x) => formatNumber(x, 6)).join(', ')}`;
        } catch (e) {
          preview.textContent = e.message;
        }
        updateTotal();
      };
      p.setError = (msg) => {
        setChildren(err, ...(msg ? [].concat(msg).map((m) => h('span', { class: 'msg' }, m)) : []));
        err.hidden = !msg;
        fs.classList.toggle('invalid', Boolean(msg));
        for (const input of [values, start, stop, count]) {
          if (msg) input.setAttribute('aria-invalid', 'true');
          else input.removeAttribute('aria-invalid');
        }
      };
      pathSel.addEventListener('change', suggest);
      for (const x of [kindList, kindRange, values, start, stop, count]) x.addEventListener('input', refresh);
      params.push(p);
      paramsBox.append(fs);
      suggest();
      addBtn.hidden = params.length >= MAX_PARAMS;
      return p;
    };
    const removeParam = () => {
      const p = params.pop();
      p.fs.remove();
      addBtn.hidden = false;
      updateTotal();
      addBtn.focus();
    };
    const updateTotal = () => {
      try {
        const lens = params.map((p) => p.read().length);
        const n = modeSel.value === 'zip' ? (new Set(lens).size === 1 ? lens[0] : NaN) : lens.reduce((a, b) => a * b, 1);
        total.textContent = Number.isNaN(n) ? 'zip needs value lists of equal length' : `${n} run${n === 1 ? '' : 's'} in this sweep`;
      } catch {
        total.textContent = '';
      }
    };
    modeSel.addEventListener('change', updateTotal);
    addBtn.addEventListener('click', () => {
      const used = new Set(params.map((p) => p.pathSel.value));
      const next = ['/simulation/blades', '/kinematics/phi/amplitude_deg', ...pathList.map((p) => p.pointer)].find((x) => paths.has(x) && !used.has(x));
      addParam(next).pathSel.focus();
    });
    addParam(defaultPath);

    form.addEventListener('submit', async (e) => {
      e.preventDefault();
      summary.hidden = true;
      setChildren(summary);
      let bad = null;
      const parameters = [];
      params.forEach((p, i) => {
        p.setError(null);
        try {
          const values = p.read();
          // each value checked with the schema, in the resolved spec
          const problems = [];
          for (const v of values) {
            const errs = validate(schema, setPointer(resolved, p.pathSel.value, v)).filter((x) => x.path === p.pathSel.value);
            if (errs.length) problems.push(`${formatNumber(v, 6)}: ${errs[0].message}`);
          }
          if (problems.length) throw new Error(problems.join('; '));
          parameters.push({ path: p.pathSel.value, values });
        } catch (err) {
          p.setError(err.message);
          bad ??= p;
        }
      });
      if (new Set(parameters.map((x) => x.path)).size !== parameters.length && !bad) {
        params[1].setError('choose two different values to sweep');
        bad = params[1];
      }
      if (bad) {
        status.textContent = 'Please correct the marked parameter.';
        (bad.kindList.checked ? bad.values : bad.start).focus();
        return;
      }
      const body = { base: clone(base), parameters, mode: modeSel.value };
      if (timeLimit.value !== '') body.time_limit_s = Number(timeLimit.value);
      submitBtn.disabled = true;
      status.textContent = 'Submitting…';
      try {
        const s = await api.post('/v1/sweeps', body, { signal: ctx.signal });
        announce(`sweep ${s.id} submitted`);
        navigate(`#/sweeps/${s.id}`);
      } catch (err) {
        if (err.name === 'AbortError') return;
        status.textContent = '';
        const general = [];
        for (const x of err.errors ?? []) {
          const m = /^\/parameters\/(\d+)/.exec(x.path ?? '');
          if (m && params[Number(m[1])]) params[Number(m[1])].setError(x.message);
          else general.push(x);
        }
        setChildren(summary, errorBox({ message: err.message, errors: general }, err.status === 422 ? 'The server refused the sweep' : 'The sweep could not be submitted'));
        summary.hidden = false;
        summary.focus();
      } finally {
        submitBtn.disabled = false;
      }
    });
  },
};

