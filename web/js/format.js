// Pure formatting helpers (no DOM): unit suffixes of key names, numbers, ages, JSON pointers.
// Unit-tested by tests/web/unit.test.mjs.

// unit symbols as they appear in key names, and how they are written
const UNIT_SYMBOLS = {
  W: 'W', N: 'N', J: 'J', m: 'm', s: 's', kg: 'kg', g: 'g', Pa: 'Pa', rad: 'rad',
  deg: 'deg', hz: 'Hz', Hz: 'Hz', m2: 'm²', m3: 'm³', cycle: 'cycle', K: 'K', V: 'V',
  wingbeats: 'wingbeats', cycles: 'wingbeats', Nm: 'N·m',
};
// words that qualify the last unit of a "per" unit: _W_per_kg_body -> W/kg body
const QUALIFIERS = new Set(['body', 'muscle', 'wing', 'wings']);

/**
 * Split a key that carries its unit in its name into a quantity and a unit.
 *   vertical_force_mean_N      -> {quantity: 'vertical force mean', unit: 'N'}
 *   total_power_W_per_kg_body  -> {quantity: 'total power', unit: 'W/kg body'}
 *   tip_velocity_mean_m_s      -> {quantity: 'tip velocity mean', unit: 'm/s'}
 *   inertial_pitch_moment_mean_N_m -> unit 'N·m';  air_density_kg_m3 -> 'kg/m³'
 *   steps_per_cycle, r1_over_R, aspect_ratio -> no unit
 *   closed_loop_max_real_per_s -> {quantity: 'closed loop max real', unit: '1/s'} (a rate)
 *   X_u_plus -> {quantity: 'X u⁺', unit: ''} (seed 003's non-dimensional '+' values)
 * The quantity keeps at least one word; "x_per_cycle" after a non-unit word is a count.
 */
export function splitUnit(key) {
  const tokens = String(key).split('_');
  if (tokens.length >= 2 && tokens[tokens.length - 1] === 'plus')
    return { quantity: `${tokens.slice(0, -1).join(' ')}⁺`, unit: '' };
  const isUnit = (t) => Object.prototype.hasOwnProperty.call(UNIT_SYMBOLS, t);
  let end = tokens.length;
  let qualifier = '';
  if (end >= 4 && QUALIFIERS.has(tokens[end - 1]) && isUnit(tokens[end - 2])) {
    qualifier = tokens[end - 1];
    end -= 1;
  }
  let start = end;
  // the quantity keeps at least its first word
  while (start > 1 && (isUnit(tokens[start - 1]) || (tokens[start - 1] === 'per' && start < end))) start -= 1;
  while (start < end && tokens[start] === 'per') start += 1;
  const group = tokens.slice(start, end);
  // something per second is a rate, whatever it counts: eigenvalues (real_per_s) in 1/s
  // "_cycles" is a duration in wingbeats after a name of two words (tau_theta_cycles); after
  // one word it stays a count (max_cycles, disturbance_cycles)
  if (group.length === 1 && group[0] === 'cycles' && start < 2) return noUnit(key);
  if (!qualifier && group.length === 1 && group[0] === 's' && tokens[start - 1] === 'per' && start >= 2)
    return { quantity: tokens.slice(0, start - 1).join(' '), unit: '1/s' };
  if (
    group.length === 0 ||
    tokens[start - 1] === 'per' || // steps_per_cycle: a count, not a unit
    group[group.length - 1] === 'per' ||
    (qualifier && !group.includes('per'))
  )
    return noUnit(key);
  return {
    quantity: tokens.slice(0, start).join(' '),
    unit: formatUnit(group) + (qualifier ? ` ${qualifier}` : ''),
  };
}

function noUnit(key) {
  return { quantity: String(key).split('_').join(' '), unit: '' };
}

function formatUnit(tokens) {
  // numerator and denominators separated by 'per'; a run of units without 'per':
  // N m -> N·m; kg m3 (density) -> kg/m³; m s (speed) -> m/s; m2 s -> m²/s; rad s -> rad/s
  const groups = [[]];
  for (const t of tokens) {
    if (t === 'per') groups.push([]);
    else groups[groups.length - 1].push(t);
  }
  const parts = groups.map(formatRun);
  return parts.join('/');
}

function formatRun(run) {
  const sym = run.map((t) => UNIT_SYMBOLS[t]);
  if (run.length === 2) {
    const [a, b] = run;
    // m_s, m2_s, rad_s, deg_s: rates; N_s (an impulse) stays N·s
    if (b === 's' && ['m', 'm2', 'm3', 'rad', 'deg'].includes(a)) return `${sym[0]}/s`;
    if (b === 'm3' && (a === 'kg' || a === 'J')) return `${sym[0]}/m³`; // densities: kg/m³, J/m³ (strain energy)
    if (a === 'kg' && b === 'm2') return 'kg·m²';
    if (a === 'W' && b === 'kg') return 'W/kg'; // a specific power (..._W_kg)
  }
  return sym.join('·');
}

/** A key as a readable label: "vertical force mean [N]" */
export function labelOf(key) {
  const { quantity, unit } = splitUnit(key);
  return unit ? `${quantity} [${unit}]` : quantity;
}

/** Numbers with 4 significant digits; exponent form outside 1e-3..1e6; integers as they are. */
export function formatNumber(x, digits = 4) {
  if (x === null || x === undefined) return '';
  if (typeof x !== 'number') return String(x);
  if (!Number.isFinite(x)) return String(x);
  if (Number.isInteger(x) && Math.abs(x) < 1e15) return String(x);
  const a = Math.abs(x);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) {
    const [m, e] = x.toExponential(digits - 1).split('e');
    return `${trimZeros(m)}e${e.replace('+', '')}`;
  }
  return trimZeros(x.toPrecision(digits));
}

/**
 * A complex number [re, im] (the result documents' form): "-8.572 ± 14.82i" for a conjugate
 * pair, "-16.01" when real, "1.2 + 3.4i" otherwise; '' for anything else.
 */
export function formatComplex(z, pair = false, digits = 4) {
  if (!Array.isArray(z) || z.length !== 2 || typeof z[0] !== 'number' || typeof z[1] !== 'number') return '';
  const [re, im] = z;
  if (im === 0) return formatNumber(re, digits);
  const mag = formatNumber(Math.abs(im), digits);
  return `${formatNumber(re, digits)} ${pair ? '±' : im < 0 ? '−' : '+'} ${mag}i`;
}

/** a unit as the engine writes it ("N m/rad", "N s") the way the front end shows units: N·m/rad */
export function formatUnitText(u) {
  return typeof u === 'string' ? u.trim().split(/\s+/).join('·') : '';
}

function trimZeros(s) {
  return s.includes('.') ? s.replace(/\.?0+$/, '') : s;
}

/** "just now", "42 s ago", "3 min ago", "2 h ago", "5 d ago" */
export function timeAgo(iso, now = Date.now()) {
  if (!iso) return '';
  const t = Date.parse(iso);
  if (Number.isNaN(t)) return '';
  const s = Math.round((now - t) / 1000);
  if (s < 5) return 'just now';
  if (s < 60) return `${s} s ago`;
  const m = Math.floor(s / 60);
  if (m < 60) return `${m} min ago`;
  const h = Math.floor(m / 60);
  if (h < 48) return `${h} h ago`;
  return `${Math.floor(h / 24)} d ago`;
}

/** Duration between two ISO times, "1.2 s", "3 min 4 s" */
export function duration(fromIso, toIso) {
  if (!fromIso || !toIso) return '';
  const ms = Date.parse(toIso) - Date.parse(fromIso);
  if (!Number.isFinite(ms) || ms < 0) return '';
  if (ms < 1000) return `${ms} ms`;
  if (ms < 60000) return `${(ms / 1000).toFixed(1)} s`;
  return `${Math.floor(ms / 60000)} min ${Math.round((ms % 60000) / 1000)} s`;
}

// ---- JSON pointers (RFC 6901) ----
export function escapeToken(t) {
  return String(t).replace(/~/g, '~0').replace(/\//g, '~1');
}
export function unescapeToken(t) {
  return t.replace(/~1/g, '/').replace(/~0/g, '~');
}
export function joinPointer(base, token) {
  return `${base}/${escapeToken(token)}`;
}
export function splitPointer(p) {
  if (!p) return [];
  return p.split('/').slice(1).map(unescapeToken);
}
export function getPointer(obj, p) {
  let cur = obj;
  for (const t of splitPointer(p)) {
    if (cur === null || typeof cur !== 'object') return undefined;
    cur = Array.isArray(cur) ? cur[Number(t)] : cur[t];
  }
  return cur;
}
/** parent pointers from the pointer itself up to (excluding) the root */
export function pointerAncestors(p) {
  const out = [];
  let cur = p;
  while (cur) {
    out.push(cur);
    cur = cur.slice(0, cur.lastIndexOf('/'));
  }
  return out;
}

/** RFC 7386 merge patch applied to a copy of target */
export function mergePatch(target, patch) {
  if (patch === null || typeof patch !== 'object' || Array.isArray(patch)) return clone(patch);
  const out = target && typeof target === 'object' && !Array.isArray(target) ? clone(target) : {};
  for (const [k, v] of Object.entries(patch)) {
    if (v === null) delete out[k];
    else out[k] = mergePatch(out[k], v);
  }
  return out;
}

export function clone(v) {
  return v === undefined ? undefined : JSON.parse(JSON.stringify(v));
}

/** numeric leaves of a document: [{pointer, value}] (array elements included) */
export function numericLeaves(doc, base = '') {
  const out = [];
  const walk = (v, p) => {
    if (typeof v === 'number') out.push({ pointer: p, value: v });
    else if (Array.isArray(v)) v.forEach((x, i) => walk(x, `${p}/${i}`));
    else if (v && typeof v === 'object') for (const [k, x] of Object.entries(v)) walk(x, joinPointer(p, k));
  };
  walk(doc, base);
  return out;
}

/** "1, 2.5, 3e-3" -> numbers; throws Error with a message on junk */
export function parseNumberList(text) {
  const parts = String(text).split(/[,;\s]+/).filter((s) => s !== '');
  return parts.map((s) => {
    const x = Number(s);
    if (!Number.isFinite(x)) throw new Error(`"${s}" is not a number`);
    return x;
  });
}

/** count evenly spaced values from start to stop inclusive */
export function linspace(start, stop, count, integer = false) {
  if (!Number.isFinite(start) || !Number.isFinite(stop)) throw new Error('start and stop must be numbers');
  if (!Number.isInteger(count) || count < 1) throw new Error('count must be a whole number of at least 1');
  if (count > 2000) throw new Error('count must be at most 2000');
  const out = [];
  for (let i = 0; i < count; i++) {
    let x = count === 1 ? start : start + ((stop - start) * i) / (count - 1);
    x = integer ? Math.round(x) : Number(x.toPrecision(12));
    if (!out.includes(x)) out.push(x);
  }
  return out;
}

/** a copy of doc with the value at pointer p set (objects created on the way; array slots by index) */
export function setPointer(doc, p, value) {
  const out = clone(doc) ?? {};
  const tokens = splitPointer(p);
  if (!tokens.length) return clone(value);
  let cur = out;
  tokens.forEach((t, i) => {
    const last = i === tokens.length - 1;
    const key = Array.isArray(cur) ? Number(t) : t;
    if (last) cur[key] = value;
    else {
      if (cur[key] === null || typeof cur[key] !== 'object') cur[key] = /^\d+$/.test(tokens[i + 1]) ? [] : {};
      cur = cur[key];
    }
  });
  return out;
}
