// The `analysis` member of a flight-dynamics or pitch-control result (docs/API.md "Flight and
// control results") as readable tables: trim controls and residuals, modes with their
// eigenvalues, stability derivatives, matrices, the pitch model's gains and a fit's gains.
// Anything not shown as a table is in the raw JSON at the end.
import { h } from './dom.js';
import { formatNumber, formatComplex, formatUnitText } from './format.js';

const KINDS = {
  trim: 'Flight dynamics: trim (cycle-averaged loads balanced by the controls)',
  stability: 'Flight dynamics: trim, stability derivatives, system matrices and modes (seed 001)',
  free_flight: 'Flight dynamics: free flight released from trim (seed 001 Fig. 8)',
  linear: 'Pitch control: linear closed-loop model, modes and stability map (seed 003 eq. 20, Fig. 12)',
  delay_map: 'Pitch control with sensory delays: RMS pitch error over the delays (seed 003 Fig. 14)',
  delayed_response: 'Pitch control with sensory delays: response to a disturbance (seed 003 eqs. 21-22)',
  fit: 'Pitch control: gains fitted to a measured trajectory (seed 003 Fig. 11, Table 3)',
  passive: 'Pitch control: passive coefficients measured on the quasi-steady model (seed 003 Fig. 10)',
};

/** a description of an analysis kind */
export function kindText(kind) {
  return KINDS[kind] ?? `Analysis ${kind}`;
}

const num = (v) => (typeof v === 'number' && Number.isFinite(v) ? formatNumber(v) : v === null || v === undefined ? '–' : String(v));
const cell = (v, cls = 'num') => h('td', { class: cls, title: typeof v === 'number' ? String(v) : null }, num(v));

/** a data table: caption (visible, as a heading), headers [{label, unit, num}], rows of cells */
function table(id, caption, headers, rows, extra = {}) {
  return h(
    'div',
    { class: 'table-scroll' },
    h(
      'table',
      { class: 'data analysis-table', id, ...extra },
      h('caption', null, caption),
      h('thead', null, h('tr', null, headers.map((c) => h('th', { scope: 'col', class: c.num ? 'num' : null }, c.label, c.unit ? h('span', { class: 'unit' }, ` [${c.unit}]`) : null)))),
      h('tbody', null, rows),
    ),
  );
}

function facts(id, pairs) {
  const items = pairs.filter(([, v]) => v !== undefined && v !== null && v !== '');
  if (!items.length) return null;
  return h('dl', { class: 'facts analysis-facts', id }, items.flatMap(([k, v, unit]) => [h('dt', null, k), h('dd', null, typeof v === 'number' ? num(v) : v, unit ? h('span', { class: 'unit' }, ` ${unit}`) : null)]));
}

function matrix(id, caption, m, rowNames, colNames) {
  if (!Array.isArray(m) || !m.length) return null;
  return table(
    id,
    caption,
    [{ label: '' }, ...(colNames ?? m[0].map((_, j) => String(j + 1))).map((c) => ({ label: c, num: true }))],
    m.map((row, i) => h('tr', null, h('th', { scope: 'row' }, rowNames?.[i] ?? String(i + 1)), (Array.isArray(row) ? row : []).map((v) => cell(v)))),
    { 'data-matrix': '' },
  );
}

const details = (summary, ...content) => h('details', { class: 'analysis-more' }, h('summary', null, summary), ...content);

// ---- flight dynamics ----

function trimView(t) {
  if (!t || typeof t !== 'object') return null;
  const variables = new Map((t.variables ?? []).map((v) => [v.name, v]));
  // the unknowns in their order, then the controls held fixed
  const all = Object.keys(t.controls ?? {});
  const names = [...(t.variables ?? []).map((v) => `${v.name}_deg`).filter((k) => all.includes(k)), ...all.filter((k) => !variables.has(k.replace(/_deg$/, '')))];
  const rows = names.map((k) => {
    const name = k.replace(/_deg$/, '');
    const v = variables.get(name);
    return h(
      'tr',
      { 'data-control': name },
      h('th', { scope: 'row' }, name.replace(/_/g, ' ')),
      cell(t.controls[k]),
      cell(t.initial?.[k]),
      h('td', null, v ? `${num(v.min_deg)} … ${num(v.max_deg)}` : 'fixed'),
      h('td', null, v ? (v.at_bound ? 'at a bound' : 'inside') : ''),
    );
  });
  const r = t.residuals ?? {};
  return h(
    'div',
    { class: 'analysis-part', id: 'analysis-trim' },
    h('h3', null, 'Trim'),
    h(
      'p',
      { class: t.trimmed ? null : 'notice error', id: 'trim-status' },
      t.trimmed ? `Trimmed in ${num(t.iterations)} iterations (${num(t.cycle_averages)} cycle averages).` : `Not trimmed: ${t.reason || 'no reason given'}`,
    ),
    table('trim-controls', 'Trim controls', [{ label: 'Control' }, { label: 'Trimmed', unit: 'deg', num: true }, { label: 'Initial', unit: 'deg', num: true }, { label: 'Range', unit: 'deg' }, { label: 'Bound' }], rows),
    facts('trim-residuals', [
      ['horizontal force / weight', r.horizontal_force_over_weight],
      ['(vertical force − weight) / weight', r.vertical_force_minus_weight_over_weight],
      ['pitch moment / (weight × wing length)', r.pitch_moment_over_weight_wing_length],
    ]),
  );
}

function flightModes(id, caption, modes) {
  if (!Array.isArray(modes) || !modes.length) return null;
  return table(
    id,
    caption,
    [
      { label: 'Mode' },
      { label: 'Kind' },
      { label: 'Eigenvalue λ', unit: '1/s', num: true },
      { label: 'λ per wingbeat', unit: '1/wingbeat', num: true },
      { label: 'Time to half or double', unit: 's', num: true },
      { label: 'Time to half or double', unit: 'wingbeats', num: true },
      { label: 'Period', unit: 's', num: true },
      { label: 'Damping ratio', num: true },
    ],
    modes.map((m, i) =>
      h(
        'tr',
        { 'data-mode': String(i + 1), 'data-kind': m.kind },
        h('th', { scope: 'row' }, String(i + 1)),
        h('td', null, m.kind),
        h('td', { class: 'num' }, formatComplex(m.eigenvalue_per_s, m.conjugate_pair)),
        h('td', { class: 'num' }, formatComplex(m.eigenvalue_per_cycle, m.conjugate_pair)),
        cell(m.time_to_half_or_double_s),
        cell(m.time_to_half_or_double_cycles),
        cell(m.conjugate_pair ? m.period_s : null),
        cell(m.damping_ratio),
      ),
    ),
  );
}

// the derivatives in the order of seed 001 (forces X, Y, Z then moments; u, w, q or v, p, r)
const ORDER = ['X_u', 'X_w', 'X_q', 'Z_u', 'Z_w', 'Z_q', 'M_u', 'M_w', 'M_q', 'Y_v', 'Y_p', 'Y_r', 'L_v', 'L_p', 'L_r', 'N_v', 'N_p', 'N_r'];
const rank = (k) => (ORDER.includes(k) ? ORDER.indexOf(k) : ORDER.length);

function derivativesTable(id, caption, d) {
  if (!d || typeof d !== 'object') return null;
  return table(
    id,
    caption,
    [{ label: 'Derivative' }, { label: 'Value', num: true }, { label: 'Unit' }, { label: 'Non-dimensional', num: true }],
    Object.entries(d).sort(([a], [b]) => rank(a) - rank(b)).map(([k, v]) => h('tr', { 'data-derivative': k }, h('th', { scope: 'row' }, k), cell(v?.value), h('td', { class: 'unit' }, formatUnitText(v?.unit)), cell(v?.nondimensional))),
  );
}

function planeView(plane, label, p) {
  if (!p || typeof p !== 'object') return null;
  const state = (p.state ?? []).map(String);
  return h(
    'div',
    { class: 'analysis-part', id: `analysis-${plane}` },
    h('h3', null, `${label} dynamics`),
    flightModes(`modes-${plane}`, `${label} modes`, p.modes),
    derivativesTable(`derivatives-${plane}`, `${label} stability derivatives`, p.derivatives),
    details(
      `${label} system matrix A and control matrix B`,
      matrix(`A-${plane}`, `A: d(state)/dt = A state; state ${state.join(', ')}`, p.A, state, state),
      p.B?.matrix ? matrix(`B-${plane}`, `B: state rate per rad of control`, p.B.matrix, state, p.B.controls) : null,
    ),
  );
}

function stabilityView(s) {
  if (!s || typeof s !== 'object') return null;
  const ref = s.reference ?? {};
  const steps = Array.isArray(s.step_study) ? s.step_study : [];
  const names = steps.length ? Object.keys(steps[0].longitudinal ?? {}).sort((a, b) => rank(a) - rank(b)) : [];
  return [
    planeView('longitudinal', 'Longitudinal', s.longitudinal),
    planeView('lateral', 'Lateral', s.lateral),
    details(
      'Reference state and scales',
      facts('stability-reference', [
        ['reference velocity U', ref.velocity_m_s, 'm/s'],
        ['wing length R', ref.wing_length_m, 'm'],
        ['mean chord c', ref.mean_chord_m, 'm'],
        ['air density', ref.air_density_kg_m3, 'kg/m³'],
        ['wingbeat frequency', ref.frequency_hz, 'Hz'],
        ['body angle', ref.theta0_deg, 'deg'],
        ['mass', ref.mass_kg, 'kg'],
        ['axes', s.axes],
        ['non-dimensionalisation', s.nondimensionalisation],
      ]),
    ),
    steps.length
      ? details(
          'Derivative step study (longitudinal)',
          table(
            'step-study',
            'Longitudinal derivatives at each central-difference step (SI)',
            [{ label: 'Step', num: true }, ...names.map((n) => ({ label: n, num: true }))],
            steps.map((r) => h('tr', null, h('th', { scope: 'row', class: 'num' }, num(r.step_fraction)), names.map((n) => cell(r.longitudinal?.[n])))),
          ),
        )
      : null,
  ];
}

function freeFlightView(f) {
  if (!f || typeof f !== 'object') return null;
  return h(
    'div',
    { class: 'analysis-part', id: 'analysis-free-flight' },
    h('h3', null, 'Free flight'),
    facts('free-flight-facts', [
      ['degrees of freedom', f.degrees_of_freedom],
      ['turned over', f.turned_over === undefined ? undefined : f.turned_over ? 'yes' : 'no'],
      ['RK4 steps per wingbeat', f.steps_per_cycle],
      ['note', f.note],
    ]),
  );
}

// ---- pitch control ----

// [key, description, symbol: base, subscript, superscript] (seed 003's notation)
const GAINS = [
  ['X_xdot', 'passive translational damping', ['X', 'ẋ']],
  ['K_xdot_theta', 'pitch torque per velocity (passive)', ['K', 'ẋ', 'θ']],
  ['M_thetadot', 'passive pitch damping', ['M', 'θ̇']],
  ['K_xdot', 'velocity gain (total)', ['K', 'ẋ']],
  ['K_thetadot', 'pitch-rate gain (total)', ['K', 'θ̇']],
  ['K_theta', 'pitch-angle gain', ['K', 'θ']],
  ['K_xdot_active', 'velocity gain, active part', ['K', 'ẋ', 'a']],
  ['K_thetadot_active', 'pitch-rate gain, active part', ['K', 'θ̇', 'a']],
];

const symbol = ([base, sub, sup]) => h('span', { class: 'symbol' }, base, sub ? h('sub', null, sub) : null, sup ? h('sup', null, sup) : null);

function modelView(m) {
  if (!m || typeof m !== 'object') return null;
  const rows = GAINS.filter(([k]) => m[k]).map(([k, label, sym]) =>
    h('tr', { 'data-gain': k }, h('th', { scope: 'row' }, `${label} `, symbol(sym), h('span', { class: 'key' }, k)), cell(m[k].value), h('td', { class: 'unit' }, formatUnitText(m[k].unit)), cell(m[k].plus)),
  );
  const sc = m.scales ?? {};
  return h(
    'div',
    { class: 'analysis-part', id: 'analysis-model' },
    h('h3', null, 'Pitch model (seed 003 eqs. 13-20)'),
    table('model-gains', 'Coefficients and gains', [{ label: 'Coefficient' }, { label: 'Value', num: true }, { label: 'Unit' }, { label: 'Non-dimensional (+)', num: true }], rows),
    facts('model-facts', [
      ['body mass', m.body_mass_kg, 'kg'],
      ['pitch inertia', m.pitch_inertia_kg_m2, 'kg·m²'],
      ['hover pitch angle', m.hover_pitch_deg, 'deg'],
      ['wingbeat frequency', m.frequency_hz, 'Hz'],
      ['velocity scale U', sc.velocity_m_s, 'm/s'],
      ['force scale ρU²Rc', sc.force_N, 'N'],
      ['torque scale ρU²Rc²', sc.torque_N_m, 'N·m'],
    ]),
  );
}

function pitchModes(id, caption, modes) {
  if (!Array.isArray(modes) || !modes.length) return null;
  return table(
    id,
    caption,
    [
      { label: 'Mode' },
      { label: 'Kind' },
      { label: 'Eigenvalue λ', unit: '1/s', num: true },
      { label: 'λ⁺ (per wingbeat)', num: true },
      { label: 'Time to half', unit: 's', num: true },
      { label: 'Time to double', unit: 's', num: true },
      { label: 'Period', unit: 's', num: true },
      { label: 'Period', unit: 'wingbeats', num: true },
    ],
    modes.map((m, i) =>
      h(
        'tr',
        { 'data-mode': String(i + 1), 'data-kind': m.kind },
        h('th', { scope: 'row' }, String(i + 1)),
        h('td', null, m.kind),
        h('td', { class: 'num' }, formatComplex(m.eigenvalue_per_s, m.conjugate_pair)),
        h('td', { class: 'num' }, formatComplex(m.eigenvalue_plus, m.conjugate_pair)),
        cell(m.time_to_half_s),
        cell(m.time_to_double_s),
        cell(m.period_s),
        cell(m.period_cycles),
      ),
    ),
  );
}

function gridText(rows, cols, name) {
  return `${rows.length} × ${cols.length} grid, ${name}`;
}

function controlView(an) {
  const state = (an.state ?? []).map(String);
  const out = [modelView(an.model)];
  if (an.closed_loop_modes || an.open_loop_modes)
    out.push(
      h(
        'div',
        { class: 'analysis-part', id: 'analysis-modes' },
        h('h3', null, 'Modes (seed 003 Table 4)'),
        pitchModes('modes-closed-loop', 'Closed loop (eq. 20 with the gains)', an.closed_loop_modes),
        pitchModes('modes-open-loop', 'Open loop (passive coefficients only)', an.open_loop_modes),
        an.A ? details('System matrix A of eq. 20', matrix('A-pitch', `A: state ${state.join(', ')}`, an.A, state, state)) : null,
      ),
    );
  const sm = an.stability_map;
  if (sm && Array.isArray(sm.K_theta_plus) && Array.isArray(sm.K_thetadot_plus))
    out.push(
      h(
        'div',
        { class: 'analysis-part', id: 'analysis-stability-map' },
        h('h3', null, 'Stability map (seed 003 Fig. 12)'),
        h('p', null, `${gridText(sm.K_theta_plus, sm.K_thetadot_plus, 'K_theta_plus (rows) by K_thetadot_plus (columns)')}, ${num(sm.K_theta_plus[0])} … ${num(sm.K_theta_plus.at(-1))} and ${num(sm.K_thetadot_plus[0])} … ${num(sm.K_thetadot_plus.at(-1))}: the plot stability_map shows the largest real part (1/s) over it.`),
        sm.note ? h('p', { class: 'muted' }, `Note: ${sm.note}.`) : null,
      ),
    );
  const dm = an.delay_map;
  if (dm && Array.isArray(dm.tau_theta_cycles) && Array.isArray(dm.tau_thetadot_cycles)) {
    const cells = (dm.unstable ?? []).flat();
    out.push(
      h(
        'div',
        { class: 'analysis-part', id: 'analysis-delay-map' },
        h('h3', null, 'Delay map (seed 003 Fig. 14)'),
        facts('delay-map-facts', [
          ['grid', gridText(dm.tau_theta_cycles, dm.tau_thetadot_cycles, 'tau_theta (rows) by tau_thetadot (columns)')],
          ['tau_theta', `${num(dm.tau_theta_cycles[0])} … ${num(dm.tau_theta_cycles.at(-1))}`, 'wingbeats'],
          ['tau_thetadot', `${num(dm.tau_thetadot_cycles[0])} … ${num(dm.tau_thetadot_cycles.at(-1))}`, 'wingbeats'],
          ['unstable cells', `${cells.filter((u) => u === 1).length} of ${cells.length}`],
          ['simulated per cell', dm.cycles, 'wingbeats'],
          ['RK4 steps per wingbeat', dm.steps_per_cycle],
        ]),
      ),
    );
  }
  const fit = an.fit;
  if (fit && fit.gains)
    out.push(
      h(
        'div',
        { class: 'analysis-part', id: 'analysis-fit' },
        h('h3', null, 'Fitted gains (seed 003 Table 3)'),
        table(
          'fit-gains',
          'Gains fitted to the trajectory',
          [{ label: 'Gain' }, { label: 'Value', num: true }, { label: '± 95 %', num: true }, { label: 'Unit' }, { label: 'Non-dimensional (+)', num: true }],
          Object.entries(fit.gains).map(([k, g]) => h('tr', { 'data-gain': k }, h('th', { scope: 'row' }, k), cell(g?.value), cell(g?.ci95_half_width), h('td', { class: 'unit' }, formatUnitText(g?.unit)), cell(g?.plus))),
        ),
        facts('fit-facts', [
          ['RMS error of x', fit.rms_x_m, 'm'],
          ['RMS error of θ', typeof fit.rms_theta_rad === 'number' ? fit.rms_theta_rad * (180 / Math.PI) : undefined, 'deg'],
          ['samples', fit.samples],
          ['iterations', fit.iterations],
          ['method', fit.method],
        ]),
      ),
    );
  return out;
}

/**
 * The analysis section's content for a result's `analysis` member (an object with `kind`), or
 * null when there is none.
 */
export function analysisView(an) {
  if (!an || typeof an !== 'object' || typeof an.kind !== 'string') return null;
  const parts = [];
  if (an.trim) parts.push(trimView(an.trim));
  if (an.stability) parts.push(...stabilityView(an.stability));
  if (an.free_flight) parts.push(freeFlightView(an.free_flight));
  if (an.model || an.closed_loop_modes) parts.push(...controlView(an));
  return [
    h('p', { class: 'muted', id: 'analysis-kind', 'data-kind': an.kind }, kindText(an.kind), ' · ', h('code', null, `analysis.kind = "${an.kind}"`)),
    ...parts,
    details('The analysis as JSON', h('pre', { class: 'json', tabindex: '0', 'aria-label': 'the analysis member of the result as JSON' }, JSON.stringify(an, null, 2))),
  ];
}
