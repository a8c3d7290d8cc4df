// Form model from a JSON Schema (draft 7 subset), without the DOM: unit-tested by
// tests/web/unit.test.mjs; form-view.js renders the model.
//
//   buildModel(root, value)        -> field tree (one node per JSON pointer)
//   assemble(model, raw)           -> {value, errors}: the document from raw input strings
//   validate(root, value)          -> [{path, message}] (type, minimum, maximum, required...)
//   diffPatch(base, edited)        -> {patch, deletes}: RFC 7386 patch, the pointers removed
//
// Supported: $ref to #/definitions (or #/$defs), properties, required, enum, const, type
// (number, integer, boolean, string, object, array), minimum/maximum and the exclusive forms,
// minItems/maxItems, items, additionalProperties, maxLength/minLength, oneOf, anyOf, and the
// tagged union `allOf: [{if: {properties: {type: {const: X}}}, then: {...}}]`.

import { joinPointer, splitPointer } from './format.js';

// ---- schema helpers ----

/** follow $ref (JSON pointer fragment into root); sibling keywords override the target */
export function resolve(root, schema) {
  let s = schema;
  const seen = new Set();
  while (s && typeof s === 'object' && typeof s.$ref === 'string') {
    if (seen.has(s.$ref)) throw new Error(`circular $ref ${s.$ref}`);
    seen.add(s.$ref);
    const target = refTarget(root, s.$ref);
    const { $ref, ...rest } = s;
    s = { ...target, ...rest };
  }
  return s === true ? {} : s;
}

function refTarget(root, ref) {
  if (!ref.startsWith('#')) throw new Error(`only local $ref are supported: ${ref}`);
  let cur = root;
  for (const t of splitPointer(ref.slice(1))) {
    cur = cur?.[t];
    if (cur === undefined) throw new Error(`unresolved $ref ${ref}`);
  }
  return cur;
}

function typeOf(s) {
  if (!s || typeof s !== 'object') return undefined;
  if (Array.isArray(s.type)) return s.type.find((t) => t !== 'null');
  if (s.type) return s.type;
  if (s.properties || s.allOf) return 'object';
  if (s.enum) return 'enum';
  return undefined;
}

/** the tagged-union branches of an object schema: {tag, options: [..], branches: {opt: schema}} */
export function unionOf(root, schema) {
  if (!Array.isArray(schema.allOf)) return null;
  const branches = {};
  let tag = null;
  for (const part0 of schema.allOf) {
    const part = resolve(root, part0);
    const props = part?.if?.properties;
    if (!props || !part.then) return null;
    const keys = Object.keys(props);
    if (keys.length !== 1 || !('const' in props[keys[0]])) return null;
    if (tag && tag !== keys[0]) return null;
    tag = keys[0];
    branches[props[tag].const] = resolve(root, part.then);
  }
  if (!tag) return null;
  const tagSchema = resolve(root, schema.properties?.[tag] ?? {});
  const options = tagSchema.enum ?? Object.keys(branches);
  return { tag, options, branches };
}

/** properties of an object schema for one branch (base properties, then the branch's) */
function branchSchema(root, schema, branch) {
  const props = { ...(schema.properties ?? {}) };
  const required = new Set(schema.required ?? []);
  if (branch) {
    for (const [k, v] of Object.entries(branch.properties ?? {})) {
      if (v === true && props[k]) continue; // "type": true keeps the base definition
      props[k] = v;
    }
    for (const r of branch.required ?? []) required.add(r);
  }
  return {
    properties: props,
    required,
    additionalProperties: branch?.additionalProperties ?? schema.additionalProperties,
    description: branch?.description,
  };
}

// ---- model ----

const SKIP_KEYS = new Set(['preset', 'sources']);

function titleOf(key) {
  return String(key).split('_').join(' ');
}

/**
 * Field tree for `schema` (default: the root) holding `value`.
 * Node: {kind, pointer, key, title, description, required, schema, value, ...}
 * kinds: object, union, number, integer, boolean, enum, string, vector (fixed-length
 * numbers, one input per element), numbers (comma-separated list), number_or_numbers,
 * name_or_numbers (one of the names of an enum, or a comma-separated list),
 * passthrough (not editable here: kept as it is).
 */
export function buildModel(root, value, options = {}) {
  const skip = options.skip ?? SKIP_KEYS;
  return node(root, root, value ?? {}, '', '', true, skip, true);
}

function node(root, schema0, value, pointer, key, required, skip, isRoot = false) {
  const schema = resolve(root, schema0);
  const base = {
    pointer,
    key,
    title: titleOf(key),
    description: schema.description ?? '',
    required,
    schema,
  };
  if (!isRoot && skip.has(key) && pointer.split('/').length === 2)
    return { ...base, kind: 'passthrough', value };

  if (Array.isArray(schema.oneOf) || Array.isArray(schema.anyOf)) {
    const alts = (schema.oneOf ?? schema.anyOf).map((a) => resolve(root, a));
    const num = alts.find((a) => typeOf(a) === 'number' || typeOf(a) === 'integer');
    const arr = alts.find((a) => typeOf(a) === 'array' && isNumeric(resolve(root, a.items ?? {})));
    if (num && arr && alts.length === 2)
      return {
        ...base,
        kind: 'number_or_numbers',
        number: num,
        array: { ...arr, items: resolve(root, arr.items ?? {}) },
        value,
      };
    // a name or a vector (/disturbance/direction: "down" or [x, y, z])
    const names = alts.find((a) => Array.isArray(a.enum) && a.enum.every((x) => typeof x === 'string'));
    if (names && arr && alts.length === 2)
      return { ...base, kind: 'name_or_numbers', options: names.enum, array: { ...arr, items: resolve(root, arr.items ?? {}) }, value };
    return { ...base, kind: 'passthrough', value };
  }
  if (schema.enum) return { ...base, kind: 'enum', options: schema.enum, value };
  const t = typeOf(schema);
  if (t === 'number' || t === 'integer') return { ...base, kind: t, value };
  if (t === 'boolean') return { ...base, kind: 'boolean', value };
  if (t === 'string') return { ...base, kind: 'string', multiline: (schema.maxLength ?? 0) > 400, value };
  if (t === 'array') {
    const items = resolve(root, schema.items ?? {});
    if (isNumeric(items)) {
      const fixed = schema.minItems !== undefined && schema.minItems === schema.maxItems && schema.maxItems <= 4;
      if (fixed) {
        const arr = Array.isArray(value) ? value : [];
        const children = [];
        for (let i = 0; i < schema.maxItems; i++)
          children.push({
            kind: typeOf(items),
            pointer: `${pointer}/${i}`,
            key: String(i),
            title: ['x', 'y', 'z', 'w'][i],
            description: '',
            required: true,
            schema: items,
            value: arr[i],
          });
        return { ...base, kind: 'vector', items, children, value };
      }
      return { ...base, kind: 'numbers', items, value };
    }
    return { ...base, kind: 'passthrough', value };
  }
  if (t === 'object') {
    if (!schema.properties && schema.additionalProperties) return { ...base, kind: 'passthrough', value };
    const obj = value && typeof value === 'object' && !Array.isArray(value) ? value : undefined;
    const union = unionOf(root, schema);
    if (union) {
      const current = obj?.[union.tag];
      const make = (opt) => {
        const v = opt === current ? obj : { [union.tag]: opt };
        return objectChildren(root, branchSchema(root, schema, union.branches[opt]), v, pointer, skip, union.tag);
      };
      const cache = new Map();
      return {
        ...base,
        kind: 'union',
        tag: union.tag,
        tagPointer: joinPointer(pointer, union.tag),
        options: union.options,
        selected: current,
        value: obj,
        branch(opt) {
          if (!cache.has(opt)) cache.set(opt, make(opt));
          return cache.get(opt);
        },
        branchDescription(opt) {
          return union.branches[opt]?.description ?? '';
        },
      };
    }
    const children = objectChildren(root, branchSchema(root, schema, null), obj, pointer, skip, null);
    return { ...base, kind: 'object', children, value: obj };
  }
  return { ...base, kind: 'passthrough', value };
}

function isNumeric(s) {
  const t = typeOf(s);
  return t === 'number' || t === 'integer';
}

function objectChildren(root, bs, obj, pointer, skip, tag) {
  const out = [];
  for (const [k, s] of Object.entries(bs.properties)) {
    if (k === tag) continue;
    out.push(node(root, s === true ? {} : s, obj?.[k], joinPointer(pointer, k), k, bs.required.has(k), skip));
  }
  // values the schema does not describe are kept (and the server judges them)
  if (obj)
    for (const k of Object.keys(obj))
      if (k !== tag && !(k in bs.properties))
        out.push({ kind: 'passthrough', pointer: joinPointer(pointer, k), key: k, title: k, value: obj[k], schema: {} });
  return out;
}

/** every editable leaf of the model (the union tags included), depth first */
export function leaves(model, out = []) {
  switch (model.kind) {
    case 'object':
      model.children.forEach((c) => leaves(c, out));
      break;
    case 'union':
      out.push({ kind: 'enum', pointer: model.tagPointer, options: model.options, value: model.selected });
      if (model.selected !== undefined) model.branch(model.selected).forEach((c) => leaves(c, out));
      break;
    case 'vector':
      model.children.forEach((c) => out.push(c));
      break;
    case 'passthrough':
      break;
    default:
      out.push(model);
  }
  return out;
}

// ---- raw input <-> values ----

/** the text an input shows for a value */
export function toRaw(n, v) {
  if (v === undefined || v === null) return n.kind === 'boolean' ? null : '';
  switch (n.kind) {
    case 'numbers':
      return Array.isArray(v) ? v.join(', ') : String(v);
    case 'number_or_numbers':
    case 'name_or_numbers':
      return Array.isArray(v) ? v.join(', ') : String(v);
    case 'boolean':
      return Boolean(v);
    case 'enum':
      return JSON.stringify(v);
    default:
      return String(v);
  }
}

/**
 * Parse one raw input of leaf n. raw: string ('' = not set), for booleans true/false/null
 * (null: not set), for enums the JSON text of the option ('' = not set).
 * Returns {value} (undefined = not set) or {error}.
 */
export function parseRaw(n, raw) {
  if (n.kind === 'boolean') return { value: raw === null || raw === undefined ? undefined : Boolean(raw) };
  const text = raw === null || raw === undefined ? '' : String(raw).trim();
  if (text === '') return { value: undefined };
  switch (n.kind) {
    case 'number':
    case 'integer': {
      const x = Number(text);
      if (!Number.isFinite(x)) return { error: 'must be a number' };
      return { value: x };
    }
    case 'name_or_numbers':
      // a number or a list: the vector; anything else: a name (the schema checks it)
      if (!/^[-+.\d]/.test(text) && !/[,;]/.test(text)) return { value: text };
      return parseRaw({ kind: 'numbers' }, text);
    case 'numbers':
    case 'number_or_numbers': {
      const parts = text.split(/[,;\s]+/).filter((s) => s !== '');
      const xs = [];
      for (const p of parts) {
        const x = Number(p);
        if (!Number.isFinite(x)) return { error: `"${p}" is not a number` };
        xs.push(x);
      }
      if (n.kind === 'number_or_numbers' && xs.length === 1 && !/[,;]/.test(text)) return { value: xs[0] };
      return { value: xs };
    }
    case 'enum': {
      try {
        return { value: JSON.parse(text) };
      } catch {
        return { value: text };
      }
    }
    default:
      return { value: String(raw) };
  }
}

/**
 * The document from raw inputs. raw: Map or object pointer -> raw (see parseRaw); a pointer
 * missing from raw keeps the model's value. Blank optional members are left out; an object
 * none of whose members is set is left out unless it is required.
 */
export function assemble(model, raw) {
  const get = raw instanceof Map ? (p) => raw.get(p) : (p) => raw[p];
  const has = raw instanceof Map ? (p) => raw.has(p) : (p) => Object.prototype.hasOwnProperty.call(raw, p);
  const errors = [];
  const leaf = (n) => {
    if (!has(n.pointer)) return n.value;
    const r = parseRaw(n, get(n.pointer));
    if (r.error) {
      errors.push({ path: n.pointer, message: r.error });
      return undefined;
    }
    return r.value;
  };
  const walk = (n) => {
    switch (n.kind) {
      case 'passthrough':
        return n.value;
      case 'object':
        return members(n.children, n, {});
      case 'union': {
        let tag = n.selected;
        if (has(n.tagPointer)) {
          const r = parseRaw({ kind: 'enum' }, get(n.tagPointer));
          tag = r.value;
        }
        if (tag === undefined) {
          if (!n.required) return undefined;
          const empty = {};
          unsetRequired.add(empty);
          return empty;
        }
        return members(n.branch(tag), n, { [n.tag]: tag }, true);
      }
      case 'vector': {
        const xs = n.children.map(leaf);
        if (xs.every((x) => x === undefined)) return undefined;
        return xs.map((x) => (x === undefined ? null : x));
      }
      default:
        return leaf(n);
    }
  };
  // objects that hold no set value and are kept only because they are required: they do not
  // make the object around them count as set (an optional section with a required
  // sub-object, /cfd with /cfd/domain, stays out of the document when none of its fields is
  // filled)
  const unsetRequired = new WeakSet();
  const members = (children, n, start, always = false) => {
    const out = start;
    let set = Object.keys(out).length;
    for (const c of children) {
      const v = walk(c);
      if (v === undefined) continue;
      out[c.key] = v;
      if (!(v !== null && typeof v === 'object' && unsetRequired.has(v))) set++;
    }
    if (!always && set === 0 && !n.required && n.pointer !== '') return undefined;
    if (!always && set === 0 && n.pointer !== '') unsetRequired.add(out);
    return out;
  };
  const value = walk(model);
  return { value: value ?? {}, errors };
}

// ---- validation ----

function fmt(x) {
  return typeof x === 'number' ? String(x) : JSON.stringify(x);
}

/** draft-7 subset validation; [{path, message}] with JSON pointers into value */
export function validate(root, value, schema = root, path = '', out = []) {
  const s = resolve(root, schema);
  if (s === false) {
    out.push({ path, message: 'is not allowed here' });
    return out;
  }
  if (!s || typeof s !== 'object') return out;
  if ('const' in s && JSON.stringify(value) !== JSON.stringify(s.const))
    out.push({ path, message: `must be ${fmt(s.const)}` });
  if (s.enum && !s.enum.some((e) => JSON.stringify(e) === JSON.stringify(value)))
    out.push({ path, message: `must be one of ${s.enum.map(fmt).join(', ')}` });
  const t = s.type;
  if (t) {
    const types = Array.isArray(t) ? t : [t];
    if (!types.some((ty) => hasType(value, ty))) {
      out.push({ path, message: typeMessage(types, value) });
      return out;
    }
  }
  if (typeof value === 'number') {
    if (s.minimum !== undefined && value < s.minimum) out.push({ path, message: `must be at least ${s.minimum}` });
    if (s.maximum !== undefined && value > s.maximum) out.push({ path, message: `must be at most ${s.maximum}` });
    if (typeof s.exclusiveMinimum === 'number' && value <= s.exclusiveMinimum)
      out.push({ path, message: `must be greater than ${s.exclusiveMinimum}` });
    if (typeof s.exclusiveMaximum === 'number' && value >= s.exclusiveMaximum)
      out.push({ path, message: `must be less than ${s.exclusiveMaximum}` });
  }
  if (typeof value === 'string') {
    if (s.maxLength !== undefined && [...value].length > s.maxLength)
      out.push({ path, message: `must be at most ${s.maxLength} characters` });
    if (s.minLength !== undefined && [...value].length < s.minLength)
      out.push({ path, message: s.minLength === 1 ? 'must not be empty' : `must be at least ${s.minLength} characters` });
  }
  if (Array.isArray(value)) {
    if (s.minItems !== undefined && value.length < s.minItems)
      out.push({ path, message: `needs at least ${s.minItems} value${s.minItems === 1 ? '' : 's'}` });
    if (s.maxItems !== undefined && value.length > s.maxItems)
      out.push({ path, message: `takes at most ${s.maxItems} value${s.maxItems === 1 ? '' : 's'}` });
    if (s.items && typeof s.items === 'object' && !Array.isArray(s.items))
      value.forEach((v, i) => validate(root, v, s.items, `${path}/${i}`, out));
  }
  if (value && typeof value === 'object' && !Array.isArray(value)) {
    for (const r of s.required ?? [])
      if (!(r in value)) out.push({ path: joinPointer(path, r), message: 'is required' });
    const props = s.properties ?? {};
    for (const [k, v] of Object.entries(value)) {
      const p = joinPointer(path, k);
      if (k in props) validate(root, v, props[k], p, out);
      else if (s.additionalProperties === false) out.push({ path: p, message: `is not a member of ${path || 'the spec'}` });
      else if (s.additionalProperties && typeof s.additionalProperties === 'object')
        validate(root, v, s.additionalProperties, p, out);
    }
  }
  for (const part of s.allOf ?? []) {
    const ps = resolve(root, part);
    if (ps.if !== undefined) {
      const ok = validate(root, value, ps.if, path, []).length === 0;
      if (ok && ps.then !== undefined) validate(root, value, mergeProps(root, s, ps.then), path, out);
      else if (!ok && ps.else !== undefined) validate(root, value, ps.else, path, out);
    } else validate(root, value, ps, path, out);
  }
  if (s.if !== undefined && !s.allOf) {
    const ok = validate(root, value, s.if, path, []).length === 0;
    if (ok && s.then !== undefined) validate(root, value, s.then, path, out);
    if (!ok && s.else !== undefined) validate(root, value, s.else, path, out);
  }
  const alts = s.oneOf ?? s.anyOf;
  if (alts) {
    const results = alts.map((a) => validate(root, value, a, path, []));
    const passing = results.filter((r) => r.length === 0).length;
    if (passing === 0) {
      // the alternative of the value's own type explains it best
      const best = results.reduce((a, b) => (b.length < a.length ? b : a));
      const typed = alts.findIndex((a) => {
        const ty = resolve(root, a).type;
        return ty && (Array.isArray(ty) ? ty : [ty]).some((x) => hasType(value, x));
      });
      out.push(...(typed >= 0 ? results[typed] : best));
    } else if (s.oneOf && passing > 1) out.push({ path, message: 'matches more than one alternative' });
  }
  return out;
}

// a `then` with `"type": true` members and additionalProperties false: the base properties
// count as declared
function mergeProps(root, base, then0) {
  const then = resolve(root, then0);
  if (!then.properties) return then;
  const props = {};
  for (const [k, v] of Object.entries(then.properties)) props[k] = v === true ? (base.properties?.[k] ?? {}) : v;
  return { ...then, properties: props };
}

function hasType(v, t) {
  switch (t) {
    case 'number':
      return typeof v === 'number' && Number.isFinite(v);
    case 'integer':
      return typeof v === 'number' && Number.isInteger(v);
    case 'string':
      return typeof v === 'string';
    case 'boolean':
      return typeof v === 'boolean';
    case 'object':
      return v !== null && typeof v === 'object' && !Array.isArray(v);
    case 'array':
      return Array.isArray(v);
    case 'null':
      return v === null;
    default:
      return true;
  }
}

function typeMessage(types, v) {
  if (types.includes('integer') && typeof v === 'number') return 'must be a whole number';
  if (v === null || v === undefined) return 'is required';
  const names = { number: 'a number', integer: 'a whole number', string: 'text', boolean: 'true or false', object: 'an object', array: 'a list' };
  return `must be ${types.map((t) => names[t] ?? t).join(' or ')}`;
}

// ---- diff ----

/**
 * RFC 7386 merge patch that turns base into edited: members removed are null (deletes lists
 * their pointers). With the service's one rule more: an object whose "type" differs from the
 * base's (a planform or angle program of another kind) replaces it whole, so it is sent whole
 * (replaced lists those pointers).
 */
export function diffPatch(base, edited, path = '', deletes = [], replaced = []) {
  const isObj = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);
  if (!isObj(base) || !isObj(edited)) return { patch: edited, deletes, replaced };
  const patch = {};
  for (const k of Object.keys(base))
    if (!(k in edited)) {
      patch[k] = null;
      deletes.push(joinPointer(path, k));
    }
  for (const [k, v] of Object.entries(edited)) {
    const p = joinPointer(path, k);
    if (!(k in base)) patch[k] = v;
    else if (isObj(base[k]) && isObj(v)) {
      if ('type' in v && 'type' in base[k] && v.type !== base[k].type) {
        patch[k] = v;
        replaced.push(p);
        continue;
      }
      const sub = diffPatch(base[k], v, p, deletes, replaced).patch;
      if (Object.keys(sub).length) patch[k] = sub;
    } else if (JSON.stringify(base[k]) !== JSON.stringify(v)) patch[k] = v;
  }
  return { patch, deletes, replaced };
}

/** the pointer of the field that shows an error at `path` (itself or its nearest ancestor) */
export function fieldForPath(pointers, path) {
  let p = path;
  for (;;) {
    if (pointers.has(p)) return p;
    if (!p) return null;
    p = p.slice(0, p.lastIndexOf('/'));
  }
}

/** numeric fields of a model (for sweeps): [{pointer, kind, value}] */
export function numericFields(model) {
  return leaves(model).filter((n) => n.kind === 'number' || n.kind === 'integer');
}
