// Renders a schema-form model (schema-form.js) as labelled inputs. Every input carries its
// JSON pointer: name=pointer, data-pointer=pointer, id="f" + pointer; its help text and its
// error message are tied to it with aria-describedby.
import { h } from './dom.js';
import { splitUnit } from './format.js';
import { toRaw, fieldForPath } from './schema-form.js';

export const fieldId = (pointer) => `f${pointer}`;

/**
 * renderForm(model) -> {element, readRaw(), setErrors(errors) -> unmatched, clearErrors(),
 * focusField(pointer), pointers()}
 * options.onChange(pointer): called after an input changes.
 */
export function renderForm(model, options = {}) {
  const element = h('div', { class: 'schema-form' });
  const sections = [];
  const general = [];
  for (const c of model.children ?? []) {
    if (c.kind === 'passthrough') continue;
    if (c.kind === 'object' || c.kind === 'union') sections.push(c);
    else general.push(c);
  }
  if (general.length)
    element.append(
      h(
        'fieldset',
        { class: 'section', id: 'section-general' },
        h('legend', null, 'General'),
        general.map((c) => renderNode(c, options)),
      ),
    );
  // the values changed most often first
  const first = options.first ?? ['simulation', 'output'];
  const rank = (n) => (first.includes(n.key) ? first.indexOf(n.key) : first.length);
  sections.sort((a, b) => rank(a) - rank(b));
  const general_ = element.firstChild;
  for (const s of sections) {
    const sec = renderNode(s, { ...options, top: true });
    if (rank(s) < first.length && general_) element.insertBefore(sec, general_);
    else element.append(sec);
  }

  const inputs = () => [...element.querySelectorAll('[data-pointer]')];

  const readRaw = () => {
    const raw = new Map();
    for (const el of inputs()) {
      const p = el.getAttribute('data-pointer');
      if (el.type === 'checkbox') raw.set(p, el.indeterminate ? null : el.checked);
      else if (el.type === 'number' && el.validity.badInput) raw.set(p, '\u0000bad');
      else raw.set(p, el.value);
    }
    return raw;
  };

  const pointers = () => new Set(inputs().map((el) => el.getAttribute('data-pointer')));

  const clearErrors = (only) => {
    for (const f of element.querySelectorAll('.field.invalid, fieldset.invalid')) {
      const p = f.getAttribute('data-field');
      if (only && !only.has(p)) continue;
      f.classList.remove('invalid');
      const err = f.querySelector(':scope > .field-error, :scope > .field-body > .field-error');
      if (err) {
        err.replaceChildren();
        err.hidden = true;
      }
      for (const i of f.querySelectorAll('[aria-invalid]')) if (i.closest('[data-field]') === f) i.removeAttribute('aria-invalid');
    }
  };

  /** show errors next to their fields; answers the errors that have no field */
  const setErrors = (errors, { only } = {}) => {
    const ps = pointers();
    const unmatched = [];
    for (const e of errors) {
      const target = fieldForPath(ps, e.path ?? '');
      if (!target || (only && !only.has(target))) {
        if (!only) unmatched.push(e);
        continue;
      }
      const input = element.querySelector(`[data-pointer="${cssEscape(target)}"]`);
      const field = input?.closest('[data-field]');
      if (!field) {
        unmatched.push(e);
        continue;
      }
      field.classList.add('invalid');
      input.setAttribute('aria-invalid', 'true');
      openAncestors(input);
      const err = field.querySelector('.field-error');
      const where = e.path && e.path !== target ? `${e.path.slice(target.length + 1).replace(/\//g, ' / ')}: ` : '';
      const line = h('span', { class: 'msg' }, where + e.message);
      if (![...err.children].some((c) => c.textContent === line.textContent)) err.append(line);
      err.hidden = false;
    }
    return unmatched;
  };

  const focusField = (pointer) => {
    const target = fieldForPath(pointers(), pointer);
    const input = target && element.querySelector(`[data-pointer="${cssEscape(target)}"]`);
    if (input) {
      openAncestors(input);
      input.focus();
      input.scrollIntoView({ block: 'center' });
      return true;
    }
    return false;
  };

  return { element, readRaw, setErrors, clearErrors, focusField, pointers };
}

function openAncestors(el) {
  for (let d = el.closest('details'); d; d = d.parentElement?.closest('details')) d.open = true;
}

function cssEscape(s) {
  return typeof CSS !== 'undefined' && CSS.escape ? CSS.escape(s) : s.replace(/["\\]/g, '\\$&');
}

function labelText(n) {
  const { quantity, unit } = splitUnit(n.key);
  return { text: quantity || n.title, unit };
}

function rangeHint(s) {
  const lo = s.minimum !== undefined ? `≥ ${s.minimum}` : s.exclusiveMinimum !== undefined ? `> ${s.exclusiveMinimum}` : '';
  const hi = s.maximum !== undefined ? `≤ ${s.maximum}` : s.exclusiveMaximum !== undefined ? `< ${s.exclusiveMaximum}` : '';
  return [lo, hi].filter(Boolean).join(', ');
}

function renderNode(n, options) {
  switch (n.kind) {
    case 'object': {
      const fs = fieldset(n, n.children.map((c) => renderNode(c, { ...options, top: false })), options);
      if (options.top || n.required || n.value !== undefined) return fs;
      // an optional group that is not set: folded away
      return h('details', { class: 'optional' }, h('summary', null, labelText(n).text, h('span', { class: 'muted' }, ' (optional, not set)')), fs);
    }
    case 'union':
      return unionFieldset(n, options);
    case 'vector':
      return vectorFieldset(n, options);
    case 'passthrough':
      return null;
    default:
      return leafField(n, options);
  }
}

function fieldset(n, children, options) {
  const { text, unit } = labelText(n);
  const desc = n.description ? h('p', { class: 'help' }, n.description) : null;
  return h(
    'fieldset',
    { class: options.top ? 'section' : 'group', id: options.top ? `section-${n.key}` : null, 'data-group': n.pointer },
    h('legend', null, text, unit ? h('span', { class: 'unit' }, ` [${unit}]`) : null),
    desc,
    children.filter(Boolean),
  );
}

function unionFieldset(n, options) {
  const branchBox = h('div', { class: 'branch' });
  const id = fieldId(n.tagPointer);
  const select = h(
    'select',
    { id, name: n.tagPointer, 'data-pointer': n.tagPointer, 'aria-describedby': `${id}-help ${id}-error` },
    n.selected === undefined ? h('option', { value: '' }, '(choose)') : null,
    n.options.map((o) => h('option', { value: JSON.stringify(o) }, String(o))),
  );
  if (n.selected !== undefined) select.value = JSON.stringify(n.selected);
  const help = h('p', { class: 'help', id: `${id}-help` });
  const showBranch = () => {
    const opt = select.value ? JSON.parse(select.value) : undefined;
    help.textContent = opt !== undefined ? n.branchDescription(opt) : '';
    branchBox.replaceChildren(...(opt === undefined ? [] : n.branch(opt).map((c) => renderNode(c, { ...options, top: false })).filter(Boolean)));
  };
  select.addEventListener('change', () => {
    showBranch();
    options.onChange?.(n.tagPointer);
  });
  showBranch();
  const tagField = h(
    'div',
    { class: 'field', 'data-field': n.tagPointer },
    h('label', { for: id }, n.tag),
    h('div', { class: 'field-body' }, select, help, h('p', { class: 'field-error', id: `${id}-error`, hidden: true })),
  );
  return fieldset(n, [tagField, branchBox], options);
}

function vectorFieldset(n, options) {
  const { text, unit } = labelText(n);
  const gid = fieldId(n.pointer);
  const inputs = n.children.map((c) => {
    const id = fieldId(c.pointer);
    const input = numberInput(c, id, options);
    input.setAttribute('aria-describedby', `${gid}-help ${id}-error`);
    return h(
      'div',
      { class: 'field compact', 'data-field': c.pointer },
      h('label', { for: id }, c.title),
      input,
      h('p', { class: 'field-error', id: `${id}-error`, hidden: true }),
    );
  });
  const help = [n.description, rangeHint(n.items)].filter(Boolean).join(' · ');
  return h(
    'fieldset',
    { class: 'group vector', 'data-group': n.pointer },
    h('legend', null, text, unit ? h('span', { class: 'unit' }, ` [${unit}]`) : null),
    h('div', { class: 'vector-inputs' }, inputs),
    h('p', { class: 'help', id: `${gid}-help` }, help),
  );
}

function numberInput(n, id, options) {
  const s = n.schema ?? {};
  const v = toRaw(n, n.value);
  const input = h('input', {
    type: 'number',
    id,
    name: n.pointer,
    'data-pointer': n.pointer,
    inputmode: n.kind === 'integer' ? 'numeric' : 'decimal',
    step: n.kind === 'integer' ? '1' : 'any',
    min: s.minimum ?? s.exclusiveMinimum,
    max: s.maximum ?? s.exclusiveMaximum,
    value: v,
    autocomplete: 'off',
  });
  input.addEventListener('change', () => options.onChange?.(n.pointer));
  return input;
}

function leafField(n, options) {
  const id = fieldId(n.pointer);
  const { text, unit } = labelText(n);
  const s = n.schema ?? {};
  let control;
  let datalist = null;
  const hints = [];
  switch (n.kind) {
    case 'number':
    case 'integer':
      control = numberInput(n, id, options);
      hints.push(rangeHint(s));
      if (n.kind === 'integer') hints.push('whole number');
      break;
    case 'boolean': {
      control = h('input', { type: 'checkbox', id, name: n.pointer, 'data-pointer': n.pointer, checked: n.value === true });
      if (n.value === undefined) {
        control.indeterminate = true;
        hints.push(s.default !== undefined ? `not set: the default (${s.default}) applies` : 'not set: the default applies');
      }
      control.addEventListener('change', () => options.onChange?.(n.pointer));
      break;
    }
    case 'enum': {
      control = h(
        'select',
        { id, name: n.pointer, 'data-pointer': n.pointer },
        !n.required || n.value === undefined ? h('option', { value: '' }, '(not set)') : null,
        n.options.map((o) => h('option', { value: JSON.stringify(o) }, String(o))),
      );
      control.value = n.value === undefined ? '' : JSON.stringify(n.value);
      control.addEventListener('change', () => options.onChange?.(n.pointer));
      break;
    }
    case 'numbers':
    case 'number_or_numbers': {
      control = h('input', {
        type: 'text',
        id,
        name: n.pointer,
        'data-pointer': n.pointer,
        inputmode: 'decimal',
        spellcheck: 'false',
        autocomplete: 'off',
        value: toRaw(n, n.value),
        class: 'list',
      });
      hints.push(n.kind === 'numbers' ? 'numbers separated by commas' : 'one number, or one per blade separated by commas');
      const items = n.kind === 'numbers' ? n.items : n.number;
      hints.push(rangeHint(items ?? {}));
      control.addEventListener('change', () => options.onChange?.(n.pointer));
      break;
    }
    case 'name_or_numbers': {
      const listId = `${id}-names`;
      control = h('input', { type: 'text', id, name: n.pointer, 'data-pointer': n.pointer, list: listId, spellcheck: 'false', autocomplete: 'off', value: toRaw(n, n.value) });
      const a = n.array ?? {};
      const fixed = a.minItems !== undefined && a.minItems === a.maxItems && a.maxItems <= 4;
      hints.push(`one of ${n.options.join(', ')}, or ${fixed ? `a vector ${['x', 'y', 'z', 'w'].slice(0, a.maxItems).join(', ')}` : 'numbers'} separated by commas`);
      datalist = h('datalist', { id: listId }, n.options.map((o) => h('option', { value: o })));
      control.addEventListener('change', () => options.onChange?.(n.pointer));
      break;
    }
    default: {
      const attrs = { id, name: n.pointer, 'data-pointer': n.pointer, maxlength: s.maxLength, autocomplete: 'off' };
      control = n.multiline ? h('textarea', { ...attrs, rows: '3' }) : h('input', { ...attrs, type: 'text' });
      control.value = n.value ?? '';
      control.addEventListener('change', () => options.onChange?.(n.pointer));
    }
  }
  const helpText = [n.description, ...hints.filter(Boolean)].filter(Boolean).join(' · ');
  control.setAttribute('aria-describedby', `${id}-help ${id}-error`);
  if (n.required) control.setAttribute('aria-required', 'true');
  const label = h(
    'label',
    { for: id },
    text,
    unit ? h('span', { class: 'unit' }, ` [${unit}]`) : null,
    n.required ? h('span', { class: 'req', 'aria-hidden': 'true', title: 'required' }, ' *') : null,
  );
  const body = h(
    'div',
    { class: 'field-body' },
    control,
    datalist,
    h('p', { class: 'help', id: `${id}-help` }, helpText),
    h('p', { class: 'field-error', id: `${id}-error`, hidden: true }),
  );
  return h('div', { class: n.kind === 'boolean' ? 'field check-field' : 'field', 'data-field': n.pointer }, label, body);
}
