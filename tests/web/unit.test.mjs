// Unit tests of the front end's pure modules (no browser): node --test tests/web/unit.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const webDir = process.env.WB_WEB_DIR ?? path.join(here, '..', '..', 'web');
const fmt = await import(path.join(webDir, 'js', 'format.js'));
const sf = await import(path.join(webDir, 'js', 'schema-form.js'));
const api = await import(path.join(webDir, 'js', 'api.js'));

test('splitUnit: the unit suffix of summary keys', () => {
  const cases = {
    vertical_force_mean_N: ['vertical force mean', 'N'],
    total_power_W_per_kg_body: ['total power', 'W/kg body'],
    aero_power_W_per_kg_muscle: ['aero power', 'W/kg muscle'],
    elastic_storage_W_per_kg: ['elastic storage', 'W/kg'],
    tip_velocity_mean_m_s: ['tip velocity mean', 'm/s'],
    stroke_amplitude_deg: ['stroke amplitude', 'deg'],
    frequency_hz: ['frequency', 'Hz'],
    inertial_pitch_moment_mean_N_m: ['inertial pitch moment mean', 'N·m'],
    efficiency_N_per_W: ['efficiency', 'N/W'],
    elastic_storage_J_per_cycle: ['elastic storage', 'J/cycle'],
    air_density_kg_m3: ['air density', 'kg/m³'],
    air_viscosity_m2_s: ['air viscosity', 'm²/s'],
    pitch_inertia_kg_m2: ['pitch inertia', 'kg·m²'],
    wing_area_m2: ['wing area', 'm²'],
    body_pitch_rate_rad_s: ['body pitch rate', 'rad/s'],
    peak_vertical_inertial_force_A4_N: ['peak vertical inertial force A4', 'N'],
    weight_N: ['weight', 'N'],
    reversal_cycle: ['reversal', 'cycle'],
    time_limit_s: ['time limit', 's'],
    eta_rate_deg_s: ['eta rate', 'deg/s'],
    disturbance_impulse_per_wing_N_s: ['disturbance impulse per wing', 'N·s'],
    disturbance_angular_impulse_N_m_s: ['disturbance angular impulse', 'N·m·s'],
    bending_max_sed_J_m3: ['bending max sed', 'J/m³'],
    disturbance_recovery_wingbeats: ['disturbance recovery', 'wingbeats'],
    hinge_stiffness_N_m_per_rad: ['hinge stiffness', 'N·m/rad'],
    // no unit
    steps_per_cycle: ['steps per cycle', ''],
    r1_over_R: ['r1 over R', ''],
    aspect_ratio: ['aspect ratio', ''],
    vertical_force_over_weight: ['vertical force over weight', ''],
    reynolds_number: ['reynolds number', ''],
    cycles: ['cycles', ''],
    K: ['K', ''],
    m: ['m', ''],
  };
  for (const [key, [quantity, unit]] of Object.entries(cases))
    assert.deepEqual(fmt.splitUnit(key), { quantity, unit }, key);
  assert.equal(fmt.labelOf('vertical_force_mean_N'), 'vertical force mean [N]');
  assert.equal(fmt.labelOf('aspect_ratio'), 'aspect ratio');
});

test('formatNumber, timeAgo, linspace, number lists', () => {
  assert.equal(fmt.formatNumber(0.0005252749839486487), '5.253e-4');
  assert.equal(fmt.formatNumber(150), '150');
  assert.equal(fmt.formatNumber(5.6944899817940176), '5.694');
  assert.equal(fmt.formatNumber(0.25), '0.25');
  assert.equal(fmt.formatNumber(-12345678.9), '-1.235e7');
  assert.equal(fmt.formatNumber(2000), '2000');
  assert.equal(fmt.formatNumber(null), '');
  const now = Date.parse('2026-01-01T12:00:00Z');
  assert.equal(fmt.timeAgo('2026-01-01T11:57:00Z', now), '3 min ago');
  assert.equal(fmt.timeAgo('2026-01-01T11:59:58Z', now), 'just now');
  assert.equal(fmt.timeAgo('2026-01-01T11:59:30Z', now), '30 s ago');
  assert.equal(fmt.timeAgo('2026-01-01T09:00:00Z', now), '3 h ago');
  assert.deepEqual(fmt.linspace(100, 200, 3), [100, 150, 200]);
  assert.deepEqual(fmt.linspace(1, 10, 4, true), [1, 4, 7, 10]);
  assert.deepEqual(fmt.linspace(0.1, 0.3, 3), [0.1, 0.2, 0.3]);
  assert.throws(() => fmt.linspace(1, 2, 0));
  assert.deepEqual(fmt.parseNumberList('1, 2.5;3e-3  4'), [1, 2.5, 0.003, 4]);
  assert.throws(() => fmt.parseNumberList('1, x'), /"x" is not a number/);
});

test('JSON pointers and merge patch', () => {
  const doc = { a: { 'b/c': [1, 2, { d: 3 }] } };
  assert.equal(fmt.getPointer(doc, '/a/b~1c/2/d'), 3);
  assert.equal(fmt.joinPointer('/a', 'b/c'), '/a/b~1c');
  assert.deepEqual(fmt.splitPointer('/a/b~1c/m~0n'), ['a', 'b/c', 'm~n']);
  assert.deepEqual(fmt.pointerAncestors('/a/b/3'), ['/a/b/3', '/a/b', '/a']);
  assert.deepEqual(fmt.mergePatch({ a: 1, b: { c: 2, d: 3 } }, { b: { c: null, e: 4 }, f: [1] }), { a: 1, b: { d: 3, e: 4 }, f: [1] });
  assert.deepEqual(fmt.setPointer({ a: { b: [1, 2] } }, '/a/b/1', 5), { a: { b: [1, 5] } });
  assert.deepEqual(fmt.setPointer({}, '/simulation/blades', 5), { simulation: { blades: 5 } });
  assert.deepEqual(
    fmt.numericLeaves({ x: 1, y: { z: [2, 3] }, s: 'no' }).map((l) => l.pointer),
    ['/x', '/y/z/0', '/y/z/1'],
  );
});

// a small schema with the shapes of the run spec: $ref, a tagged union (allOf if/then),
// oneOf number | numbers, fixed-length vectors, enums, booleans, optional objects
const schema = {
  $schema: 'http://json-schema.org/draft-07/schema#',
  type: 'object',
  additionalProperties: false,
  properties: {
    preset: { type: 'string' },
    sources: { type: 'object', additionalProperties: { type: 'string' } },
    name: { type: 'string', maxLength: 10 },
    simulation: {
      type: 'object',
      additionalProperties: false,
      properties: {
        blades: { type: 'integer', minimum: 1, maximum: 2000, description: 'blade count' },
        steps_per_cycle: { type: 'integer', minimum: 8 },
      },
    },
    body: {
      type: 'object',
      additionalProperties: false,
      properties: {
        mass_kg: { type: 'number', exclusiveMinimum: 0 },
        hinge_m: { $ref: '#/definitions/vec3' },
        flag: { type: 'boolean' },
        mode: { enum: ['a', 'b'] },
        extra: {
          type: 'object',
          additionalProperties: false,
          required: ['amplitude_deg'],
          properties: { amplitude_deg: { type: 'number', minimum: -90, maximum: 90 }, sign: { enum: [1, -1] } },
        },
      },
    },
    planform: { $ref: '#/definitions/planform' },
  },
  definitions: {
    vec3: { type: 'array', items: { type: 'number', minimum: -10, maximum: 10 }, minItems: 3, maxItems: 3 },
    numbers: { type: 'array', items: { type: 'number' }, minItems: 1 },
    planform: {
      type: 'object',
      required: ['type'],
      properties: { type: { enum: ['table', 'elliptic'] } },
      allOf: [
        {
          if: { properties: { type: { const: 'table' } } },
          then: {
            additionalProperties: false,
            required: ['r_m', 'axis'],
            properties: {
              type: true,
              r_m: { $ref: '#/definitions/numbers' },
              axis: { oneOf: [{ type: 'number', minimum: 0, maximum: 1 }, { $ref: '#/definitions/numbers' }] },
            },
          },
        },
        {
          if: { properties: { type: { const: 'elliptic' } } },
          then: {
            additionalProperties: false,
            required: ['mean_chord_m'],
            properties: { type: true, mean_chord_m: { type: 'number', exclusiveMinimum: 0 } },
          },
        },
      ],
    },
  },
};

const preset = {
  preset: 'p1',
  sources: { '/body/mass_kg': 'a paper' },
  name: 'fly',
  simulation: { steps_per_cycle: 400 },
  body: { mass_kg: 1e-4, hinge_m: [0, -0.0015, 0], flag: true, mode: 'a' },
  planform: { type: 'table', r_m: [0.001, 0.002], axis: 0.25 },
};

const rawOf = (model) => {
  const raw = new Map();
  for (const l of sf.leaves(model)) raw.set(l.pointer, sf.toRaw(l, l.value));
  return raw;
};

test('buildModel: one field per JSON pointer, with the right kinds', () => {
  const m = sf.buildModel(schema, preset);
  const kinds = Object.fromEntries(sf.leaves(m).map((l) => [l.pointer, l.kind]));
  assert.deepEqual(kinds, {
    '/name': 'string',
    '/simulation/blades': 'integer',
    '/simulation/steps_per_cycle': 'integer',
    '/body/mass_kg': 'number',
    '/body/hinge_m/0': 'number',
    '/body/hinge_m/1': 'number',
    '/body/hinge_m/2': 'number',
    '/body/flag': 'boolean',
    '/body/mode': 'enum',
    '/body/extra/amplitude_deg': 'number',
    '/body/extra/sign': 'enum',
    '/planform/type': 'enum',
    '/planform/r_m': 'numbers',
    '/planform/axis': 'number_or_numbers',
  });
  const blades = sf.leaves(m).find((l) => l.pointer === '/simulation/blades');
  assert.equal(blades.description, 'blade count');
  assert.equal(blades.schema.minimum, 1);
  assert.equal(blades.value, undefined);
  // preset and sources are kept, not edited
  assert.equal(m.children.find((c) => c.key === 'sources').kind, 'passthrough');
});

test('assemble: the unchanged form gives the document back; the patch is empty', () => {
  const m = sf.buildModel(schema, preset);
  const { value, errors } = sf.assemble(m, rawOf(m));
  assert.deepEqual(errors, []);
  assert.deepEqual(value, preset);
  assert.deepEqual(sf.diffPatch(preset, value), { patch: {}, deletes: [], replaced: [] });
  assert.deepEqual(sf.validate(schema, value), []);
});

test('assemble + diffPatch: only the changes', () => {
  const m = sf.buildModel(schema, preset);
  const raw = rawOf(m);
  raw.set('/simulation/blades', '5');
  raw.set('/body/hinge_m/1', '-0.002');
  raw.set('/planform/axis', '0.1, 0.2');
  raw.set('/body/flag', false);
  const { value, errors } = sf.assemble(m, raw);
  assert.deepEqual(errors, []);
  assert.deepEqual(sf.diffPatch(preset, value), {
    patch: { simulation: { blades: 5 }, body: { hinge_m: [0, -0.002, 0], flag: false }, planform: { axis: [0.1, 0.2] } },
    deletes: [],
    replaced: [],
  });
});

test('assemble: blank fields are left out, deletions are reported, junk is an error', () => {
  const m = sf.buildModel(schema, preset);
  const raw = rawOf(m);
  raw.set('/simulation/steps_per_cycle', '');
  raw.set('/body/mass_kg', 'abc');
  const { value, errors } = sf.assemble(m, raw);
  assert.deepEqual(errors, [{ path: '/body/mass_kg', message: 'must be a number' }]);
  assert.equal(value.simulation, undefined);
  const { patch, deletes } = sf.diffPatch(preset, value);
  assert.deepEqual(deletes.sort(), ['/body/mass_kg', '/simulation']);
  assert.equal(patch.simulation, null);
  assert.equal(patch.body.mass_kg, null);
  // an optional object none of whose members is set stays out; a partly set one is checked
  assert.equal(value.body.extra, undefined);
  raw.set('/body/mass_kg', '1e-4');
  raw.set('/body/extra/sign', '-1');
  const v2 = sf.assemble(m, raw).value;
  assert.deepEqual(v2.body.extra, { sign: -1 });
  assert.deepEqual(sf.validate(schema, v2), [{ path: '/body/extra/amplitude_deg', message: 'is required' }]);
});

test('union: another branch starts empty and is checked with its own members', () => {
  const m = sf.buildModel(schema, preset);
  const union = m.children.find((c) => c.key === 'planform');
  assert.equal(union.kind, 'union');
  assert.deepEqual(union.options, ['table', 'elliptic']);
  assert.deepEqual(union.branch('elliptic').map((c) => c.pointer), ['/planform/mean_chord_m']);
  const raw = rawOf(m);
  raw.set('/planform/type', JSON.stringify('elliptic'));
  const { value } = sf.assemble(m, raw);
  assert.deepEqual(value.planform, { type: 'elliptic' });
  assert.deepEqual(sf.validate(schema, value), [{ path: '/planform/mean_chord_m', message: 'is required' }]);
  raw.set('/planform/mean_chord_m', '0.003');
  const v2 = sf.assemble(m, raw).value;
  assert.deepEqual(sf.validate(schema, v2), []);
  // another type replaces the object whole (the service's rule), so no nulls are needed
  assert.deepEqual(sf.diffPatch(preset, v2), { patch: { planform: { type: 'elliptic', mean_chord_m: 0.003 } }, deletes: [], replaced: ['/planform'] });
});

test('validate: type, minimum, maximum, exclusive bounds, required, enum, items, unknown members', () => {
  const bad = {
    ...preset,
    name: 'a name that is too long',
    simulation: { blades: 0, steps_per_cycle: 8.5 },
    body: { mass_kg: 0, hinge_m: [0, 11], mode: 'c', oops: 1 },
    planform: { type: 'table', r_m: [], axis: 2 },
  };
  const errs = sf.validate(schema, bad);
  const by = Object.fromEntries(errs.map((e) => [e.path, e.message]));
  assert.equal(by['/name'], 'must be at most 10 characters');
  assert.equal(by['/simulation/blades'], 'must be at least 1');
  assert.equal(by['/simulation/steps_per_cycle'], 'must be a whole number');
  assert.equal(by['/body/mass_kg'], 'must be greater than 0');
  assert.equal(by['/body/hinge_m'], 'needs at least 3 values');
  assert.equal(by['/body/hinge_m/1'], 'must be at most 10');
  assert.equal(by['/body/mode'], 'must be one of "a", "b"');
  assert.match(by['/body/oops'], /is not a member/);
  assert.equal(by['/planform/r_m'], 'needs at least 1 value');
  assert.equal(by['/planform/axis'], 'must be at most 1');
});

test('fieldForPath: an error inside an array goes to the array field', () => {
  const ps = new Set(['/planform/r_m', '/simulation/blades']);
  assert.equal(sf.fieldForPath(ps, '/planform/r_m/3'), '/planform/r_m');
  assert.equal(sf.fieldForPath(ps, '/simulation/blades'), '/simulation/blades');
  assert.equal(sf.fieldForPath(ps, '/kinematics'), null);
});

// the real run spec schema and presets, when the repository has them
const repo = path.join(here, '..', '..');
const realSchema = path.join(repo, 'schemas', 'run_spec.schema.json');
test('the repository run spec schema: every preset round-trips through the form model', { skip: !fs.existsSync(realSchema) }, () => {
  const root = JSON.parse(fs.readFileSync(realSchema, 'utf8'));
  const dir = path.join(repo, 'engine', 'study', 'presets');
  const files = fs.existsSync(dir) ? fs.readdirSync(dir).filter((f) => f.endsWith('.json')) : [];
  for (const f of files) {
    const doc = JSON.parse(fs.readFileSync(path.join(dir, f), 'utf8'));
    if (doc.extends) continue; // an alias: the server resolves it
    const m = sf.buildModel(root, doc);
    const { value, errors } = sf.assemble(m, rawOf(m));
    assert.deepEqual(errors, [], f);
    assert.deepEqual(sf.diffPatch(doc, value), { patch: {}, deletes: [], replaced: [] }, f);
    assert.deepEqual(sf.validate(root, doc), [], f);
  }
  const m = sf.buildModel(root, {});
  const ps = new Set(sf.leaves(m).map((l) => l.pointer));
  for (const p of ['/simulation/blades', '/simulation/steps_per_cycle', '/kinematics/frequency_hz', '/insect/body/hinge_right_m/1'])
    assert.ok(ps.has(p), p);
  assert.deepEqual(sf.validate(root, { simulation: { blades: 0 } }), [{ path: '/simulation/blades', message: 'must be at least 1' }]);
});

test('the repository run spec schema: /disturbance/direction, a name or a vector', { skip: !fs.existsSync(realSchema) }, () => {
  const root = JSON.parse(fs.readFileSync(realSchema, 'utf8'));
  const m = sf.buildModel(root, { disturbance: { direction: 'down' } });
  const dir = sf.leaves(m).find((l) => l.pointer === '/disturbance/direction');
  assert.ok(dir, 'the direction is a field');
  assert.equal(dir.kind, 'name_or_numbers');
  assert.deepEqual(dir.options, ['down', 'up', 'forward', 'backward']);
  assert.equal(sf.toRaw(dir, 'down'), 'down');
  assert.equal(sf.toRaw(dir, [0, 0, -1]), '0, 0, -1');
  assert.deepEqual(sf.parseRaw(dir, ' up '), { value: 'up' });
  assert.deepEqual(sf.parseRaw(dir, '0, 0.5, -1'), { value: [0, 0.5, -1] });
  assert.deepEqual(sf.parseRaw(dir, '-1'), { value: [-1] });
  assert.deepEqual(sf.parseRaw(dir, '0, x, 1'), { error: '"x" is not a number' });
  assert.deepEqual(sf.parseRaw(dir, ''), { value: undefined });
  const at = (raw) => sf.assemble(m, new Map([['/disturbance/direction', raw]])).value.disturbance;
  assert.deepEqual(at('1, 0, 0'), { direction: [1, 0, 0] });
  assert.deepEqual(at('down'), { direction: 'down' });
  assert.deepEqual(sf.validate(root, { disturbance: { direction: [1, 0, 0] } }), []);
  assert.deepEqual(sf.validate(root, { disturbance: { direction: 'sideways' } }), [
    { path: '/disturbance/direction', message: 'must be one of "down", "up", "forward", "backward"' },
  ]);
  assert.deepEqual(sf.validate(root, { disturbance: { direction: [1, 0] } }), [{ path: '/disturbance/direction', message: 'needs at least 3 values' }]);
});

test('api: permanent refusals, Retry-After, abortable sleep', async () => {
  for (const st of [400, 401, 403, 404, 409, 410]) assert.equal(api.isPermanent(new api.ApiError(st, 't')), true, String(st));
  for (const st of [0, 429, 500, 502, 503]) assert.equal(api.isPermanent(new api.ApiError(st, 't')), false, String(st));
  assert.equal(api.isPermanent(new Error('x')), false);
  const now = Date.parse('2026-01-01T12:00:00Z');
  assert.equal(api.retryAfterSeconds('5'), 5);
  assert.equal(api.retryAfterSeconds(' 30 '), 30);
  assert.equal(api.retryAfterSeconds('0'), 1, 'at least a second');
  assert.equal(api.retryAfterSeconds('3600'), 60, 'at most max');
  assert.equal(api.retryAfterSeconds('3600', { max: 120 }), 120);
  assert.equal(api.retryAfterSeconds('Thu, 01 Jan 2026 12:00:07 GMT', { now }), 7);
  assert.equal(api.retryAfterSeconds('Thu, 01 Jan 2026 11:00:00 GMT', { now }), 1, 'a date in the past');
  for (const v of [null, undefined, '', 'soon', '-3', '1.5']) assert.equal(api.retryAfterSeconds(v), null, String(v));
  await api.sleep(5);
  const ac = new AbortController();
  const p = api.sleep(10000, ac.signal);
  ac.abort();
  await assert.rejects(p, { name: 'AbortError' });
  await assert.rejects(api.sleep(10, ac.signal), { name: 'AbortError' }, 'an aborted signal rejects at once');
});
