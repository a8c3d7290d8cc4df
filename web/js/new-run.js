// #/new?preset=ID | #/new?from=RUN_ID: a run spec form generated from the JSON Schema, filled
// with a preset's resolved spec. Submits what differs from the preset on top of
// {"preset": id}; checks with the schema in the browser, then with POST /v1/validate, and
// shows every problem next to its field.
import * as api from './api.js';
import { h, setChildren, announce, errorBox, pageHeading, loading } from './dom.js';
import { formatNumber, mergePatch, clone } from './format.js';
import { buildModel, assemble, validate, diffPatch } from './schema-form.js';
import { renderForm } from './form-view.js';
import { navigate, href } from './router.js';

const NO_PRESET = '';

export const page = {
  title: 'New run',
  async mount(el, ctx) {
    const fromRun = ctx.query.get('from');
    let presetId = ctx.query.get('preset') ?? '';
    el.append(pageHeading('New run'), loading());

    let schema, presets, run = null;
    try {
      [schema, presets, run] = await Promise.all([
        api.runSpecSchema(),
        api.presets(),
        fromRun ? api.get(`/v1/runs/${encodeURIComponent(fromRun)}`, { signal: ctx.signal }) : null,
      ]);
    } catch (e) {
      if (e.name === 'AbortError') return;
      el.querySelector('.loading')?.remove();
      el.append(errorBox(e, 'The form could not be prepared'));
      return;
    }
    el.querySelector('.loading')?.remove();
    let runSpec = null;
    if (run) {
      runSpec = run.spec?.spec && typeof run.spec.spec === 'object' ? run.spec.spec : run.spec;
      presetId = runSpec?.preset ?? NO_PRESET;
    } else if (!presetId && presets.length) presetId = presets.some((p) => p.id === 'blowfly-lehmann') ? 'blowfly-lehmann' : presets[0].id;

    // --- preset chooser ---
    const presetSel = h(
      'select',
      { id: 'preset', name: 'preset', 'aria-describedby': 'preset-help' },
      h('option', { value: NO_PRESET }, '(none: a complete spec)'),
      presets.map((p) => h('option', { value: p.id }, `${p.id}: ${p.name}`)),
    );
    presetSel.value = presetId;
    const presetHelp = h('p', { class: 'help', id: 'preset-help' });
    const intro = h(
      'p',
      { class: 'lead' },
      run
        ? ['Starting from ', h('a', { href: `#/runs/${run.id}` }, `run ${run.id}`), '. ']
        : null,
      'The form holds the preset’s resolved spec; only what you change is sent, on top of the preset.',
    );

    // --- the form ---
    const summary = h('div', { class: 'error-summary', id: 'error-summary', tabindex: '-1', hidden: true });
    const status = h('p', { class: 'form-status', id: 'form-status', role: 'status', 'aria-live': 'polite' });
    const fieldsBox = h('div', { id: 'spec-fields' });
    const timeLimit = h('input', { type: 'number', id: 'opt-time_limit_s', name: '/time_limit_s', 'data-option': '/time_limit_s', min: '1', step: 'any', inputmode: 'decimal', 'aria-describedby': 'opt-time_limit_s-help opt-time_limit_s-error' });
    const priority = h('input', { type: 'number', id: 'opt-priority', name: '/priority', 'data-option': '/priority', min: '-100', max: '100', step: '1', inputmode: 'numeric', 'aria-describedby': 'opt-priority-help opt-priority-error' });
    const optionField = (input, label, help) =>
      h(
        'div',
        { class: 'field', 'data-option-field': input.getAttribute('data-option') },
        h('label', { for: input.id }, label),
        h('div', { class: 'field-body' }, input, h('p', { class: 'help', id: `${input.id}-help` }, help), h('p', { class: 'field-error', id: `${input.id}-error`, hidden: true })),
      );
    const bodyPre = h('pre', { class: 'json', id: 'request-body', tabindex: '0' });
    const bodyNote = h('p', { class: 'help', id: 'request-note' });
    const checkBtn = h('button', { type: 'button', class: 'secondary', id: 'check' }, 'Check');
    const submitBtn = h('button', { type: 'submit', id: 'submit' }, 'Start run');
    const form = h(
      'form',
      { id: 'run-form', novalidate: true, 'aria-describedby': 'form-status' },
      summary,
      fieldsBox,
      h(
        'fieldset',
        { class: 'section', id: 'section-options' },
        h('legend', null, 'Run options'),
        optionField(timeLimit, h('span', null, 'time limit', h('span', { class: 'unit' }, ' [s]')), 'wall-clock limit of one attempt; blank: the server’s default'),
        optionField(priority, 'priority', '-100 … 100, higher is claimed first; blank: 0'),
      ),
      h('details', { class: 'request' }, h('summary', null, 'Request body'), bodyNote, bodyPre),
      h('div', { class: 'form-actions' }, submitBtn, checkBtn, status),
    );
    const sectionNav = h('nav', { class: 'section-nav', 'aria-label': 'Form sections' });
    el.append(
      intro,
      h('div', { class: 'field' }, h('label', { for: 'preset' }, 'Preset'), h('div', { class: 'field-body' }, presetSel, presetHelp)),
      sectionNav,
      form,
    );

    let view = null;
    let model = null;
    let base = null; // the preset's resolved spec (null without a preset)
    let idemKey = null;
    let idemBody = '';

    const load = async (id, values) => {
      setChildren(fieldsBox, loading('Loading the preset…'));
      summary.hidden = true;
      status.textContent = '';
      try {
        base = id ? clone((await api.preset(id)).resolved) : null;
      } catch (e) {
        setChildren(fieldsBox, errorBox(e, `The preset ${id} could not be loaded`));
        return;
      }
      const p = presets.find((x) => x.id === id);
      presetHelp.textContent = p ? p.description : 'No preset: the form starts empty and the spec must be complete.';
      const doc = values ?? clone(base) ?? {};
      if (id) doc.preset = id;
      else delete doc.preset;
      model = buildModel(schema, doc);
      view = renderForm(model, { onChange: onFieldChange });
      setChildren(fieldsBox, view.element);
      setChildren(sectionNav, 
        h('span', { class: 'muted' }, 'Sections: '),
        ...[...view.element.querySelectorAll('fieldset.section')].concat(form.querySelector('#section-options')).map((fs) =>
          h('a', { href: '#', onclick: (e) => { e.preventDefault(); fs.scrollIntoView(); fs.querySelector('input,select,textarea')?.focus(); } }, fs.querySelector('legend').textContent),
        ),
      );
      updateBody();
    };

    // the document in the form, and the body that would be sent
    const current = () => {
      const { value, errors } = assemble(model, view.readRaw());
      if (presetSel.value) value.preset = presetSel.value;
      else delete value.preset;
      return { value, parseErrors: errors };
    };

    const buildBody = (value) => {
      let spec;
      let note = '';
      if (base) {
        const { patch, deletes, replaced } = diffPatch(base, value);
        spec = { preset: presetSel.value, ...patch };
        const parts = [];
        if (Object.keys(patch).length) parts.push('Only the changes are sent, on top of the preset.');
        else parts.push('No changes: the preset as it is.');
        if (replaced.length) parts.push(`Of another type, sent whole: ${replaced.join(', ')}.`);
        if (deletes.length) parts.push(`Left blank, so removed from the preset (null): ${deletes.slice(0, 4).join(', ')}${deletes.length > 4 ? ', …' : ''}.`);
        note = parts.join(' ');
      } else {
        spec = clone(value);
        note = 'The whole spec is sent.';
      }
      const opts = {};
      if (timeLimit.value !== '') opts.time_limit_s = Number(timeLimit.value);
      if (priority.value !== '') opts.priority = Number(priority.value);
      const envelope = Object.keys(opts).length > 0;
      return { body: envelope ? { spec, ...opts } : spec, envelope, note };
    };

    let bodyTimer = null;
    const updateBody = () => {
      clearTimeout(bodyTimer);
      bodyTimer = setTimeout(() => {
        if (!view) return;
        const { value } = current();
        const { body, note } = buildBody(value);
        bodyPre.textContent = JSON.stringify(body, null, 2);
        bodyNote.textContent = note;
      }, 150);
    };
    form.addEventListener('input', updateBody);
    form.addEventListener('change', updateBody);

    // one field's client-side check, as soon as it changes
    function onFieldChange(pointer) {
      if (!view) return;
      const { value, parseErrors } = current();
      const errs = [...parseErrors, ...validate(schema, value)];
      const only = new Set([pointer]);
      view.clearErrors(only);
      view.setErrors(errs, { only });
    }

    const clearAll = () => {
      view?.clearErrors();
      for (const input of [timeLimit, priority]) setOptionError(input, null);
      summary.hidden = true;
      setChildren(summary);
    };

    const setOptionError = (input, message) => {
      const err = form.querySelector(`#${input.id}-error`);
      if (message) {
        err.textContent = message;
        err.hidden = false;
        input.setAttribute('aria-invalid', 'true');
        input.closest('.field').classList.add('invalid');
      } else {
        err.textContent = '';
        err.hidden = true;
        input.removeAttribute('aria-invalid');
        input.closest('.field').classList.remove('invalid');
      }
    };

    /** show errors ([{path, message}] with pointers into the spec, or into the envelope) */
    const showErrors = (errors, { envelope = false, source = 'browser', detail = '' } = {}) => {
      const specErrors = [];
      const other = [];
      for (const e of errors) {
        let p = e.path ?? '';
        if (envelope) {
          if (p === '/spec' || p.startsWith('/spec/')) p = p.slice(5);
          else if (p === '/time_limit_s' || p === '/priority') {
            setOptionError(p === '/priority' ? priority : timeLimit, e.message);
            other.push({ ...e, field: p === '/priority' ? priority.id : timeLimit.id });
            continue;
          }
        }
        specErrors.push({ ...e, path: p });
      }
      const unmatched = view.setErrors(specErrors);
      const items = [];
      for (const e of [...specErrors, ...other]) {
        const matched = !unmatched.includes(e);
        const text = `${e.path || '(the spec)'}: ${e.message}`;
        items.push(
          h(
            'li',
            null,
            matched
              ? h('a', { href: '#', onclick: (ev) => { ev.preventDefault(); if (e.field) form.querySelector(`#${e.field}`).focus(); else view.focusField(e.path); } }, text)
              : text,
          ),
        );
      }
      setChildren(summary, 
        h('h2', null, `${errors.length} problem${errors.length === 1 ? '' : 's'} ${source === 'server' ? 'found by the server' : 'in the form'}`),
        detail ? h('p', null, detail) : null,
        h('ul', null, items),
      );
      summary.hidden = false;
      summary.focus();
    };

    const check = async ({ submit }) => {
      clearAll();
      const { value, parseErrors } = current();
      const clientErrors = [...parseErrors, ...validate(schema, value)];
      if (timeLimit.value !== '' && !(Number(timeLimit.value) > 0)) clientErrors.push({ path: '', message: 'the time limit must be greater than 0', option: timeLimit });
      if (priority.value !== '' && !(Number.isInteger(Number(priority.value)) && Math.abs(Number(priority.value)) <= 100))
        clientErrors.push({ path: '', message: 'the priority must be a whole number from -100 to 100', option: priority });
      for (const e of clientErrors.filter((e) => e.option)) setOptionError(e.option, e.message);
      const specErrors = clientErrors.filter((e) => !e.option);
      if (clientErrors.length) {
        status.textContent = `${clientErrors.length} problem${clientErrors.length === 1 ? '' : 's'}: see the marked fields.`;
        if (specErrors.length) showErrors(specErrors);
        else form.querySelector('[aria-invalid="true"]')?.focus();
        return;
      }
      const { body, envelope } = buildBody(value);
      status.textContent = 'Checking with the server…';
      submitBtn.disabled = checkBtn.disabled = true;
      try {
        let estimate = null;
        try {
          const v = await api.post('/v1/validate', body, { signal: ctx.signal });
          estimate = v?.work_blade_element_evaluations_max;
        } catch (e) {
          if (e.name === 'AbortError') throw e;
          if (!(e instanceof api.ApiError) || e.status !== 404) throw e; // no /v1/validate yet: the submit checks
        }
        if (!submit) {
          status.textContent = `The spec is valid${estimate ? `: at most ${formatNumber(estimate)} blade-element evaluations` : ' (the schema in the browser; this server has no /v1/validate)'}.`;
          announce(status.textContent);
          return;
        }
        status.textContent = 'Submitting…';
        const text = JSON.stringify(body);
        if (!idemKey || idemBody !== text) {
          idemKey = crypto.randomUUID ? crypto.randomUUID() : `${Date.now()}-${Math.random()}`;
          idemBody = text;
        }
        const res = await api.request('POST', '/v1/runs', { body, headers: { 'Idempotency-Key': idemKey }, signal: ctx.signal });
        announce(`run ${res.data.id} submitted`);
        navigate(`#/runs/${res.data.id}`);
      } catch (e) {
        if (e.name === 'AbortError') return;
        if (e instanceof api.ApiError && e.status === 422 && e.errors.length) {
          status.textContent = 'The server refused the spec: see the marked fields.';
          showErrors(e.errors, { envelope, source: 'server', detail: e.detail });
        } else {
          status.textContent = '';
          setChildren(summary, errorBox(e, e.status === 429 ? 'The queue is full; try again later' : 'The run could not be submitted'));
          summary.hidden = false;
          summary.focus();
        }
      } finally {
        submitBtn.disabled = checkBtn.disabled = false;
      }
    };

    form.addEventListener('submit', (e) => {
      e.preventDefault();
      check({ submit: true });
    });
    checkBtn.addEventListener('click', () => check({ submit: false }));
    presetSel.addEventListener('change', () => {
      history.replaceState(null, '', href('/new', { preset: presetSel.value }));
      load(presetSel.value);
    });

    // from a run: the preset with the run's spec merged over it
    let initial;
    if (runSpec) {
      try {
        const b = presetId ? (await api.preset(presetId)).resolved : {};
        initial = mergePatch(b, runSpec);
      } catch {
        initial = clone(runSpec);
      }
    }
    await load(presetSel.value, initial);
    return () => clearTimeout(bodyTimer);
  },
};

