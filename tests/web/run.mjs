#!/usr/bin/env node
// Browser tests of the wingbeat front end (web/) against the real server, in Debian's
// chromium through playwright-core (no browser download).
//
//   node tests/web/run.mjs SERVER CLI WEBDIR
//   WB_SERVER_PATH=... WB_CLI_PATH=... WB_WEB_DIR=... node tests/web/run.mjs
//
// Options (environment): WB_CHROMIUM (default /usr/bin/chromium), WB_WEB_ONLY=a,b (run only
// these scenarios), WB_WEB_KEEP=1 (keep the temporary directory), WB_WEB_SKIP_UNIT=1.
// Runs the unit tests (node --test unit.test.mjs) first, then the scenarios; exit code 0
// only when everything passed. On a failure the page's screenshot is saved in the
// temporary directory, whose path is printed.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '..', '..');
const [argServer, argCli, argWeb] = process.argv.slice(2);
const SERVER = argServer ?? process.env.WB_SERVER_PATH ?? path.join(repo, 'build/release/server/wingbeat-server');
const CLI = argCli ?? process.env.WB_CLI_PATH ?? path.join(repo, 'build/release/engine/wingbeat');
const WEB = path.resolve(argWeb ?? process.env.WB_WEB_DIR ?? path.join(repo, 'web'));
const CHROMIUM = process.env.WB_CHROMIUM ?? '/usr/bin/chromium';
const ONLY = process.env.WB_WEB_ONLY ? new Set(process.env.WB_WEB_ONLY.split(',')) : null;
const T0 = Date.now();
const WATCHDOG_S = 170;

for (const [what, p] of [['server', SERVER], ['engine', CLI], ['chromium', CHROMIUM]])
  if (!fs.existsSync(p)) fail0(`the ${what} binary ${p} does not exist`);
if (!fs.existsSync(path.join(WEB, 'index.html'))) fail0(`${WEB} has no index.html`);

let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch {
  fail0('playwright-core is not installed: run `npm ci --prefix tests/web`');
}

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'wingbeat-web-'));
const dataDir = path.join(tmp, 'data');
const profileDir = path.join(tmp, 'chromium-profile');
fs.mkdirSync(dataDir);
fs.mkdirSync(profileDir);
const serverLog = path.join(tmp, 'server.log');
console.log(`wingbeat web tests: server ${SERVER}\n  engine ${CLI}\n  web ${WEB}\n  temporary directory ${tmp}`);

const results = [];
let server = null;
let context = null;
let failed = false;

const watchdog = setTimeout(() => {
  console.error(`\nFAIL: the web tests took longer than ${WATCHDOG_S} s; stopping`);
  cleanup().finally(() => process.exit(1));
}, WATCHDOG_S * 1000);

try {
  if (!process.env.WB_WEB_SKIP_UNIT && want('unit')) await unitTests();
  const base = await startServer();
  context = await chromium.launchPersistentContext(profileDir, {
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport: { width: 1280, height: 900 },
  });
  const shared = { base };
  const serverHasPlots = async () => {
    const r = await fetch(`${base}/v1/runs/${shared.runA ?? 1}/plots`);
    return r.status !== 404 || !(await r.text()).includes('no resource');
  };
  shared.serverHasPlots = serverHasPlots;

  await scenario('a', 'submit a run from the new-run form, see it succeed and its plots load', scenarioA, shared);
  await scenario('b', 'invalid values: the client-side and the server-side error next to the field', scenarioB, shared);
  await scenario('c', 'a sweep of one parameter from a run: the table fills with succeeded rows', scenarioC, shared);
  await scenario('d', 'runs list updates without reload, filters, pages; cancel; presets list sources', scenarioD, shared);
  await scenario('e', 'polls stop on 4xx and recover; a busy plot renderer; a refused y; object URLs freed', scenarioE, shared);
  await scenario('f', 'flexible-wing runs: hinge, disturbance and bending presets, their form sections, plots and units', scenarioF, shared);
  await scenario('g', 'flight and control runs: pitch control from the form, its analysis tables, eigenvalue plot and units; a stability run', scenarioG, shared);
} catch (e) {
  failed = true;
  console.error(`\nFAIL: ${e.message}`);
  if (fs.existsSync(serverLog)) console.error(`server log: ${serverLog}`);
} finally {
  await cleanup();
}

const pass = results.filter((r) => r.ok).length;
console.log(`\n${pass} of ${results.length} passed in ${((Date.now() - T0) / 1000).toFixed(1)} s`);
for (const r of results) console.log(`  ${r.ok ? 'ok  ' : 'FAIL'} ${r.id} ${r.title} (${(r.ms / 1000).toFixed(1)} s)${r.ok ? '' : `\n       ${r.error.split('\n').join('\n       ')}`}`);
if (failed || results.some((r) => !r.ok)) {
  console.log(`\nscreenshots and logs: ${tmp}`);
  process.exit(1);
}
if (!process.env.WB_WEB_KEEP) fs.rmSync(tmp, { recursive: true, force: true });
process.exit(0);

// ---------------------------------------------------------------------------------------

function fail0(msg) {
  console.error(`wingbeat web tests: ${msg}`);
  process.exit(1);
}

function want(id) {
  return !ONLY || ONLY.has(id);
}

async function cleanup() {
  clearTimeout(watchdog);
  try {
    await context?.close();
  } catch {}
  context = null;
  if (server && server.exitCode === null) {
    server.kill('SIGTERM');
    const exited = await Promise.race([new Promise((r) => server.once('exit', () => r(true))), sleep(8000).then(() => false)]);
    if (!exited) server.kill('SIGKILL');
  }
  server = null;
}

function sleep(ms) {
  return new Promise((r) => setTimeout(r, ms));
}

async function unitTests() {
  const t = Date.now();
  const out = [];
  const code = await new Promise((resolve) => {
    const p = spawn(process.execPath, ['--test', path.join(here, 'unit.test.mjs')], {
      env: { ...process.env, WB_WEB_DIR: WEB },
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    p.stdout.on('data', (d) => out.push(d));
    p.stderr.on('data', (d) => out.push(d));
    p.on('exit', resolve);
  });
  const text = Buffer.concat(out).toString();
  const ok = code === 0;
  const summary = (text.match(/^# (pass|fail) \d+$/gm) ?? []).join(', ');
  results.push({ id: 'unit', title: `node --test unit.test.mjs (${summary})`, ok, ms: Date.now() - t, error: ok ? '' : text.split('\n').filter((l) => /not ok|Error|expected|actual/.test(l)).slice(0, 20).join('\n') });
  console.log(`${ok ? 'ok  ' : 'FAIL'} unit tests (${summary})`);
}

async function startServer() {
  const log = fs.openSync(serverLog, 'w');
  server = spawn(SERVER, ['--listen', '127.0.0.1:0', '--data', dataDir, '--web', WEB, '--engine', CLI, '--workers', '2', '--heartbeat', '0.5'], {
    stdio: ['ignore', 'pipe', log],
  });
  return new Promise((resolve, reject) => {
    let buf = '';
    const timer = setTimeout(() => reject(new Error(`the server did not say "listening on" within 15 s; its log: ${serverLog}`)), 15000);
    server.on('error', (e) => reject(new Error(`cannot start the server: ${e.message}`)));
    server.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`the server exited (${code}) before listening; its log: ${serverLog}\n${fs.readFileSync(serverLog, 'utf8').slice(-2000)}`));
    });
    server.stdout.on('data', (d) => {
      buf += d.toString();
      fs.appendFileSync(serverLog, d);
      const m = /listening on (?:https?:\/\/)?([\w.:[\]-]+?):(\d+)\b/.exec(buf);
      if (m) {
        clearTimeout(timer);
        server.stdout.removeAllListeners('data');
        server.stdout.on('data', (x) => fs.appendFileSync(serverLog, x));
        server.removeAllListeners('exit');
        const base = `http://${m[1]}:${m[2]}`;
        console.log(`  server at ${base}`);
        resolve(base);
      }
    });
  });
}

/** run one scenario in a fresh page; screenshot on failure */
async function scenario(id, title, fn, shared) {
  if (!want(id)) return;
  const t = Date.now();
  const page = await context.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('console', (m) => {
    if (m.type() === 'error' && !/Failed to load resource/.test(m.text())) pageErrors.push(`console: ${m.text()}`);
  });
  page.setDefaultTimeout(10000);
  let error = null;
  try {
    await fn(page, shared, (what) => (step.current = what));
    if (pageErrors.length) throw new Error(`errors in the page: ${pageErrors.join('; ')}`);
  } catch (e) {
    error = e;
  }
  const ms = Date.now() - t;
  if (error) {
    const shot = path.join(tmp, `fail-${id}.png`);
    try {
      await page.screenshot({ path: shot, fullPage: true });
    } catch {}
    const msg = `${step.current ? `[${step.current}] ` : ''}${error.message.split('\n').slice(0, 6).join('\n')}\nURL ${page.url()}\nscreenshot ${shot}`;
    results.push({ id, title, ok: false, ms, error: msg });
    console.log(`FAIL ${id} ${title}\n     ${msg.split('\n').join('\n     ')}`);
  } else {
    results.push({ id, title, ok: true, ms });
    console.log(`ok   ${id} ${title} (${(ms / 1000).toFixed(1)} s)`);
  }
  step.current = '';
  await page.close().catch(() => {});
}
function step(what) {
  step.current = what;
}

function check(cond, message) {
  if (!cond) throw new Error(message);
}

async function api(base, method, p, body) {
  const r = await fetch(base + p, {
    method,
    headers: body === undefined ? {} : { 'Content-Type': 'application/json' },
    body: body === undefined ? (method === 'POST' ? '' : undefined) : JSON.stringify(body),
  });
  const text = await r.text();
  let data = null;
  try {
    data = JSON.parse(text);
  } catch {}
  return { status: r.status, data, text };
}

function byId(page, id) {
  return page.locator(`[id="${id}"]`);
}
function field(page, pointer) {
  return page.locator(`[data-pointer="${pointer}"]`);
}

async function expectText(locator, re, what, timeout = 10000) {
  try {
    await locator.first().waitFor({ state: 'visible', timeout });
  } catch {
    throw new Error(`${what}: nothing visible`);
  }
  const t0 = Date.now();
  let text = '';
  while (Date.now() - t0 < timeout) {
    text = (await locator.first().textContent()) ?? '';
    if (re.test(text)) return text;
    await sleep(100);
  }
  throw new Error(`${what}: expected ${re}, found "${text.trim().slice(0, 300)}"`);
}

// an input's value, polled until it matches (a form fills its sections from the preset
// asynchronously; under load the field can exist a moment before its value)
async function expectValue(locator, re, what, timeout = 10000) {
  const t0 = Date.now();
  let value = '';
  while (Date.now() - t0 < timeout) {
    value = (await locator.count()) ? await locator.first().inputValue() : '';
    if (re.test(value)) return value;
    await sleep(100);
  }
  throw new Error(`${what}: expected ${re}, shows "${value}"`);
}

async function openForm(page, base, presetId) {
  await page.goto(`${base}/#/new`);
  await page.locator('#preset').waitFor();
  await page.selectOption('#preset', presetId);
  await field(page, '/simulation/blades').waitFor();
  // the form has the preset's values
  await expectText(page.locator('#preset-help'), /\S/, 'the preset description');
}

// --- a: submit from the form, detail page reaches succeeded, summary, downloads, plots ---
async function scenarioA(page, shared, step) {
  const { base } = shared;
  step('open the new-run form');
  await openForm(page, base, 'blowfly-lehmann');
  const steps = await field(page, '/simulation/steps_per_cycle').inputValue();
  check(steps === '400', `steps_per_cycle should show the preset's 400, shows "${steps}"`);
  step('fill blades and steps');
  await field(page, '/simulation/blades').fill('5');
  await field(page, '/simulation/steps_per_cycle').fill('80');
  const posted = [];
  page.on('request', (r) => {
    if (r.method() === 'POST' && /\/v1\/(runs|validate)$/.test(new URL(r.url()).pathname)) posted.push({ path: new URL(r.url()).pathname, body: r.postDataJSON() });
  });
  step('submit');
  await page.click('#submit');
  await page.waitForURL(/#\/runs\/\d+$/, { timeout: 10000 }).catch(async () => {
    const s = await page.locator('#error-summary').textContent().catch(() => '');
    throw new Error(`the form did not go to the run page; error summary: ${s}`);
  });
  const runId = Number(/#\/runs\/(\d+)$/.exec(page.url())[1]);
  shared.runA = runId;
  const submit = posted.find((p) => p.path === '/v1/runs');
  check(submit, 'no POST /v1/runs was sent');
  check(
    JSON.stringify(submit.body) === JSON.stringify({ preset: 'blowfly-lehmann', simulation: { blades: 5, steps_per_cycle: 80 } }),
    `the body should hold only the changes on top of the preset, was ${JSON.stringify(submit.body)}`,
  );
  step('the run succeeds on the detail page');
  await expectText(page.locator('#run-status .badge'), /succeeded/, 'the run status', 20000);
  await expectText(page.locator('h1'), new RegExp(`Run ${runId}`), 'the heading');
  step('the summary with units');
  const row = page.locator('#summary-table tr[data-key="vertical_force_mean_N"]');
  await expectText(row.locator('th'), /vertical force mean/, 'the quantity of vertical_force_mean_N');
  await expectText(row.locator('td.unit'), /^N$/, 'the unit of vertical_force_mean_N');
  await expectText(page.locator('#summary-table tr[data-key="total_power_W_per_kg_body"] td.unit'), /^W\/kg body$/, 'the unit of total_power_W_per_kg_body');
  step('downloads');
  for (const name of ['result.json', 'timeseries.csv']) {
    const href = await page.locator(`#downloads a[data-artifact="${name}"]`).getAttribute('href', { timeout: 5000 }).catch(() => null);
    check(href === `/v1/runs/${runId}/artifacts/${name}`, `the download link of ${name} should be /v1/runs/${runId}/artifacts/${name}, is ${href}`);
  }
  check((await page.locator('#cancel').count()) === 0, 'a succeeded run should have no Cancel button');
  check((await page.locator('#make-sweep').getAttribute('href')) === `#/sweeps/new?from=${runId}`, 'the "Create sweep from this run" link');
  step('the spec is shown (collapsible)');
  await page.locator('#spec details summary').first().click();
  await expectText(page.locator('#spec pre.json').first(), /"steps_per_cycle": 80/, 'the spec JSON');
  step('the plots load');
  const plots = page.locator('#plots img.plot');
  await page.locator('#plots img.plot, #no-plots, #plots .notice').first().waitFor({ timeout: 10000 });
  if ((await plots.count()) === 0) {
    const note = await page.locator('#plots').textContent().catch(() => '');
    throw new Error(`no plot images on the run page (needs GET /v1/runs/{id}/plots or PNG artifacts on the server); the page says: ${note.trim()}`);
  }
  const n = await plots.count();
  await page.waitForFunction(() => [...document.querySelectorAll('#plots img.plot')].every((i) => i.complete), null, { timeout: 15000 });
  const sizes = await plots.evaluateAll((imgs) => imgs.map((i) => ({ src: i.getAttribute('src'), w: i.naturalWidth, alt: i.alt })));
  for (const s of sizes) {
    check(s.w > 0, `the plot ${s.src} did not load (naturalWidth 0)`);
    check(s.alt && s.alt.length > 5, `the plot ${s.src} has no alt text`);
  }
  check(n >= 4, `the four standard plots, found ${n}`);
  step('a plot rendered with options');
  await page.locator('#custom-plot-box > summary').click();
  await page.fill('#cp-cycles', '2');
  await page.fill('#cp-width', '800');
  await page.fill('#cp-height', '500');
  const qs = page.locator('#custom-plot .quantities input[value="phi_deg"]');
  if (await qs.count()) {
    await qs.check();
    await page.locator('#custom-plot .quantities input[value="eta_deg"]').check();
    check(await page.locator('#custom-plot .quantities input[value="force_z_N"]').isDisabled(), 'quantities of another unit should be disabled');
  }
  await page.locator('#custom-plot button[type="submit"]').click();
  await page.waitForFunction(() => {
    const i = document.querySelector('#custom-plot-img');
    return i && i.complete && i.naturalWidth > 0;
  }, null, { timeout: 15000 }).catch(async () => {
    throw new Error(`the plot with options did not load: ${(await page.locator('#custom-plot-out').textContent()).trim()}`);
  });
  const w = await page.locator('#custom-plot-img').evaluate((i) => i.naturalWidth);
  check(w === 800, `the plot with options should be 800 px wide, is ${w}`);
}

// --- b: client-side error, then a physics error from the server, next to their fields ---
async function scenarioB(page, shared, step) {
  const { base } = shared;
  step('open the form');
  await openForm(page, base, 'blowfly-lehmann');
  step('every control has a label');
  const unlabelled = await page.evaluate(() =>
    [...document.querySelectorAll('#main input, #main select, #main textarea')]
      .filter((e) => e.type !== 'hidden' && !(e.labels && e.labels.length) && !e.getAttribute('aria-label') && !e.getAttribute('aria-labelledby'))
      .map((e) => e.id || e.name),
  );
  check(unlabelled.length === 0, `controls without a label: ${unlabelled.join(', ')}`);
  const before = (await api(base, 'GET', '/v1/runs?limit=500')).data.runs.length;
  const posts = [];
  page.on('request', (r) => {
    if (r.method() === 'POST') posts.push(new URL(r.url()).pathname);
  });

  step('blades = 0: the client-side check');
  await field(page, '/simulation/blades').fill('0');
  await page.click('#submit');
  const err = byId(page, 'f/simulation/blades-error');
  await expectText(err, /at least 1/, 'the error next to blades');
  const blades = field(page, '/simulation/blades');
  check((await blades.getAttribute('aria-invalid')) === 'true', 'blades should be aria-invalid');
  check(((await blades.getAttribute('aria-describedby')) ?? '').split(/\s+/).includes('f/simulation/blades-error'), 'blades should be described by its error');
  await expectText(page.locator('#error-summary'), /1 problem in the form/, 'the error summary');
  check(posts.length === 0, `nothing should reach the server for a client-side error; sent ${posts.join(', ')}`);

  step('a value the server refuses (reversal shorter than 8 steps)');
  await blades.fill('5');
  await field(page, '/simulation/steps_per_cycle').fill('64');
  await page.click('#submit');
  const serr = byId(page, 'f/kinematics/phi/reversal_cycle-error');
  await expectText(serr, /fewer than 8/, 'the server error next to /kinematics/phi/reversal_cycle');
  check((await field(page, '/kinematics/phi/reversal_cycle').getAttribute('aria-invalid')) === 'true', 'reversal_cycle should be aria-invalid');
  check((await blades.getAttribute('aria-invalid')) === null, 'blades should no longer be invalid');
  check(!(await err.isVisible()), 'the old blades error should be gone');
  await expectText(page.locator('#error-summary'), /found by the server/, 'the error summary of the server');
  check(/#\/new/.test(page.url()), 'the page should stay on the form');
  check(posts.some((p) => p === '/v1/validate' || p === '/v1/runs'), 'the spec should have been sent to the server');
  const after = (await api(base, 'GET', '/v1/runs?limit=500')).data.runs.length;
  check(after === before, `no run should have been created (${before} before, ${after} after)`);

  step('the Check button reports a valid spec');
  await field(page, '/simulation/steps_per_cycle').fill('80');
  await page.click('#check');
  await expectText(page.locator('#form-status'), /valid/, 'the check result');
  check((await field(page, '/kinematics/phi/reversal_cycle').getAttribute('aria-invalid')) === null, 'the server error should be cleared after a good check');
}

// --- c: a sweep from the run of a ---
async function scenarioC(page, shared, step) {
  const { base } = shared;
  let runId = shared.runA;
  if (!runId) {
    const r = await api(base, 'POST', '/v1/runs', { preset: 'blowfly-lehmann', simulation: { blades: 5, steps_per_cycle: 80 } });
    runId = r.data.id;
  }
  step('the run page links to a new sweep');
  await page.goto(`${base}/#/runs/${runId}`);
  await page.click('#make-sweep');
  await page.waitForURL(new RegExp(`#/sweeps/new\\?from=${runId}$`));
  step('choose the parameter and the values');
  await page.locator('#param-0-path').waitFor();
  await page.selectOption('#param-0-path', '/kinematics/frequency_hz');
  await page.fill('#param-0-values', '100, 150, 200');
  await expectText(page.locator('#param-0-preview'), /3 values: 100, 150, 200/, 'the values preview');
  await expectText(page.locator('#sweep-total'), /3 runs/, 'the member count');
  step('a start/stop/count range gives the same values');
  await page.check('#param-0-kind-range');
  await page.fill('#param-0-start', '100');
  await page.fill('#param-0-stop', '200');
  await page.fill('#param-0-count', '3');
  await expectText(page.locator('#param-0-preview'), /3 values: 100, 150, 200/, 'the range preview');
  const posted = [];
  page.on('request', (r) => {
    if (r.method() === 'POST' && new URL(r.url()).pathname === '/v1/sweeps') posted.push(r.postDataJSON());
  });
  step('submit the sweep');
  await page.click('#submit-sweep');
  await page.waitForURL(/#\/sweeps\/\d+$/).catch(async () => {
    throw new Error(`the sweep was not created: ${await page.locator('#error-summary').textContent().catch(() => '')}`);
  });
  const sweepId = Number(/#\/sweeps\/(\d+)$/.exec(page.url())[1]);
  shared.sweepC = sweepId;
  check(posted.length === 1, 'one POST /v1/sweeps');
  const body = posted[0];
  check(body.mode === 'grid', `grid mode, was ${body.mode}`);
  check(JSON.stringify(body.parameters) === JSON.stringify([{ path: '/kinematics/frequency_hz', values: [100, 150, 200] }]), `parameters ${JSON.stringify(body.parameters)}`);
  check(JSON.stringify(body.base) === JSON.stringify({ preset: 'blowfly-lehmann', simulation: { blades: 5, steps_per_cycle: 80 } }), `the base should be the run's spec, was ${JSON.stringify(body.base)}`);
  step('the table fills with succeeded rows');
  await page.waitForFunction(() => document.querySelectorAll('#sweep-table tbody tr[data-status="succeeded"]').length === 3, null, { timeout: 25000 }).catch(async () => {
    const t = await page.locator('#sweep-table-box').textContent().catch(() => '');
    throw new Error(`the sweep table should show 3 succeeded rows; it shows: ${t.trim().slice(0, 400)}`);
  });
  await expectText(page.locator('#sweep-counts li[data-state="succeeded"] strong'), /^3$/, 'the succeeded count');
  const heads = await page.locator('#sweep-table thead th').allTextContents();
  check(heads.some((h) => /\/kinematics\/frequency_hz/.test(h)), `the swept path is a column: ${heads.join(' | ')}`);
  check(heads.some((h) => /vertical force mean/.test(h) && /\[N\]/.test(h)), `the summary column has its unit: ${heads.join(' | ')}`);
  const freqs = await page.locator('#sweep-table tbody tr td:nth-child(4)').allTextContents();
  check(JSON.stringify(freqs) === JSON.stringify(['100', '150', '200']), `frequencies in the table: ${freqs.join(', ')}`);
  const csv = await page.locator('#csv-link').getAttribute('href');
  check(/format=csv/.test(csv ?? ''), `the CSV link ${csv}`);
  step('sort by a column');
  await page.locator('#sweep-table thead th button', { hasText: 'frequency' }).click();
  await page.locator('#sweep-table thead th[aria-sort="ascending"]').waitFor({ timeout: 5000 });
  await page.locator('#sweep-table thead th button', { hasText: 'frequency' }).click();
  await page.locator('#sweep-table thead th[aria-sort="descending"]').waitFor({ timeout: 5000 });
  await page.waitForFunction(() => [...document.querySelectorAll('#sweep-table tbody tr td:nth-child(4)')].map((t) => t.textContent).join(',') === '200,150,100', null, { timeout: 5000 }).catch(() => {
    throw new Error('sorting by the frequency (descending) did not reorder the table');
  });
  step('the sweep plot (when the server renders plots)');
  if (await shared.serverHasPlots()) {
    await page.locator('#sweep-plot img').waitFor({ timeout: 10000 }).catch(async () => {
      throw new Error(`no sweep plot image; the page says: ${(await page.locator('#sweep-plot').textContent()).trim()}`);
    });
    await page.waitForFunction(() => {
      const i = document.querySelector('#sweep-plot img');
      return i && i.complete && i.naturalWidth > 0;
    }, null, { timeout: 10000 }).catch(() => {
      throw new Error('the sweep plot did not load');
    });
  }
  step('the sweeps list shows it');
  await page.click('nav a[href="#/sweeps"]');
  await expectText(page.locator(`#sweeps-table tr[data-sweep-id="${sweepId}"]`), /3 of 3 finished/, 'the sweep in the list');
}

// --- d: live runs list, filters, paging, cancel, presets ---
async function scenarioD(page, shared, step) {
  const { base } = shared;
  const long = { preset: 'blowfly-lehmann', simulation: { blades: 1000, steps_per_cycle: 10000, cycles: 5 } };
  const started = [];
  try {
    // a run to list in case a and c did not run
    await api(base, 'POST', '/v1/runs', { preset: 'blowfly-lehmann', simulation: { blades: 5, steps_per_cycle: 80 } });
    step('the runs list shows the runs');
    await page.goto(`${base}/#/runs`);
    await page.locator('#runs-table tbody tr').first().waitFor();
    const all = (await api(base, 'GET', '/v1/runs?limit=50')).data.runs;
    await page.waitForFunction((n) => document.querySelectorAll('#runs-table tbody tr').length === n, all.length, { timeout: 5000 }).catch(async () => {
      throw new Error(`the list should show ${all.length} runs, shows ${await page.locator('#runs-table tbody tr').count()}`);
    });
    const firstId = await page.locator('#runs-table tbody tr').first().getAttribute('data-run-id');
    check(Number(firstId) === all[0].id, `newest first: the first row is run ${firstId}, should be ${all[0].id}`);
    await expectText(page.locator('#runs-table tbody tr').first().locator('td.age'), /ago|just now/, 'the age column');
    await page.evaluate(() => (window.__noReload = 'still here'));

    step('a new run appears and changes status without a reload');
    const r = await api(base, 'POST', '/v1/runs', long);
    check(r.status === 202, `POST /v1/runs of the long run: ${r.status} ${r.text}`);
    started.push(r.data.id);
    const row = page.locator(`#runs-table tbody tr[data-run-id="${r.data.id}"]`);
    await row.waitFor({ timeout: 6000 }).catch(() => {
      throw new Error(`run ${r.data.id} did not appear in the list without a reload`);
    });
    const s1 = await row.getAttribute('data-status');
    check(['queued', 'running'].includes(s1), `the long run should be queued or running, is ${s1}`);
    await page.waitForFunction((id) => document.querySelector(`#runs-table tr[data-run-id="${id}"]`)?.getAttribute('data-status') === 'running', r.data.id, { timeout: 8000 }).catch(() => {
      throw new Error('the long run did not show "running"');
    });
    const c = await api(base, 'POST', `/v1/runs/${r.data.id}/cancel`);
    check([200, 202].includes(c.status), `cancel: ${c.status} ${c.text}`);
    await page.waitForFunction((id) => document.querySelector(`#runs-table tr[data-run-id="${id}"]`)?.getAttribute('data-status') === 'cancelled', r.data.id, { timeout: 10000 }).catch(() => {
      throw new Error('the cancelled run did not show "cancelled" in the list');
    });
    await expectText(row.locator('.badge'), /cancelled/, 'the status badge');
    check((await page.evaluate(() => window.__noReload)) === 'still here', 'the page was reloaded');

    step('filter by status');
    await page.selectOption('#filter-status', 'cancelled');
    await page.waitForFunction(() => {
      const rows = [...document.querySelectorAll('#runs-table tbody tr')];
      return rows.length > 0 && rows.every((r) => r.getAttribute('data-status') === 'cancelled');
    }, null, { timeout: 5000 }).catch(() => {
      throw new Error('the status filter did not leave only cancelled runs');
    });
    check(/status=cancelled/.test(page.url()), `the filter is in the URL: ${page.url()}`);
    await page.selectOption('#filter-status', '');
    step('filter by preset');
    await page.selectOption('#filter-preset', 'hawkmoth-forward');
    await page.locator('#runs-table').waitFor({ state: 'hidden', timeout: 5000 }).catch(() => {
      throw new Error('no run is of hawkmoth-forward: the table should give way to the empty message');
    });
    await expectText(page.locator('.empty'), /No runs match/, 'the empty message');
    await page.selectOption('#filter-preset', '');

    step('paging with next_cursor');
    await page.goto(`${base}/#/runs?limit=2`);
    await page.waitForFunction(() => document.querySelectorAll('#runs-table tbody tr').length === 2, null, { timeout: 5000 });
    const page1 = await page.locator('#runs-table tbody tr').evaluateAll((rs) => rs.map((r) => r.getAttribute('data-run-id')));
    check(await page.locator('#page-next').isEnabled(), 'Next should be enabled');
    check(await page.locator('#page-first').isDisabled(), 'First should be disabled on the first page');
    await page.click('#page-next');
    await page.waitForFunction((ids) => {
      const now = [...document.querySelectorAll('#runs-table tbody tr')].map((r) => r.getAttribute('data-run-id'));
      return now.length > 0 && !now.some((id) => ids.includes(id));
    }, page1, { timeout: 5000 }).catch(() => {
      throw new Error('Next did not show the next page');
    });
    const page2 = await page.locator('#runs-table tbody tr').evaluateAll((rs) => rs.map((r) => Number(r.getAttribute('data-run-id'))));
    check(Math.max(...page2) < Math.min(...page1.map(Number)), `page 2 (${page2}) should hold older runs than page 1 (${page1})`);
    await expectText(page.locator('#page-no'), /page 2/, 'the page number');
    await page.click('#page-first');
    await page.waitForFunction((ids) => [...document.querySelectorAll('#runs-table tbody tr')].map((r) => r.getAttribute('data-run-id')).join() === ids.join(), page1, { timeout: 5000 }).catch(() => {
      throw new Error('First did not go back to the first page');
    });

    step('the Cancel button of a running run');
    const r2 = await api(base, 'POST', '/v1/runs', long);
    started.push(r2.data.id);
    await page.goto(`${base}/#/runs/${r2.data.id}`);
    await expectText(page.locator('#run-status .badge'), /queued|running/, 'the long run status');
    await page.locator('#cancel').click();
    await expectText(page.locator('#run-status .badge'), /cancelled/, 'the run status after Cancel', 12000);
    check((await page.locator('#cancel').count()) === 0, 'no Cancel button once cancelled');
    await expectText(page.locator('#run-error'), /cancel/i, 'the cancellation note');
    await expectText(page.locator('#live'), /cancel/, 'the announcement of the cancellation');

    step('the presets page lists descriptions and sources');
    await page.click('nav a[href="#/presets"]');
    const presets = (await api(base, 'GET', '/v1/presets')).data.presets;
    await page.locator('article.preset').first().waitFor();
    check((await page.locator('article.preset').count()) === presets.length, `one card per preset (${presets.length})`);
    const card = page.locator('article[data-preset="blowfly-lehmann"]');
    await expectText(card, /Seed 002: nine equal blades/, 'the description');
    await card.locator('details.sources summary').click();
    await expectText(card.locator('.sources-table'), /seed 002 Wing kinematics: body mass 59\.1 mg/, 'a source of blowfly-lehmann');
    await expectText(card.locator('.sources-table'), /\/insect\/body\/mass_kg/, 'the pointer of a source');
    step('"New run from this preset"');
    await page.locator('a[data-new-run="hawkmoth-hover-pitch"]').click();
    await page.waitForURL(/#\/new\?preset=hawkmoth-hover-pitch$/);
    await field(page, '/simulation/steps_per_cycle').waitFor();
    check((await page.locator('#preset').inputValue()) === 'hawkmoth-hover-pitch', 'the form has the preset selected');
  } finally {
    for (const id of started) await api(base, 'POST', `/v1/runs/${id}/cancel`).catch(() => {});
  }
}

// --- e: the error paths, with some answers of the server replaced (page.route) ---
async function scenarioE(page, shared, step) {
  const { base } = shared;
  const problem = (status, detail, extra = {}) => ({
    status,
    contentType: 'application/problem+json',
    body: JSON.stringify({ title: `HTTP ${status}`, status, detail, ...extra }),
    headers: extra.headers ?? {},
  });

  step('a run that goes away: the long poll recovers from a 500 (also by a 304), stops on a 404');
  const fake = 990001;
  const now = new Date().toISOString();
  const fakeRun = {
    id: fake, status: 'running', kind: 'run', preset: 'blowfly-lehmann', spec: { preset: 'blowfly-lehmann' },
    progress: { fraction: 0.25, message: 'cycle 1 of 4' }, created_at: now, started_at: now, attempt: 1, retries: 0,
    cancel_requested: false, work_blade_element_evaluations_max: 1000, time_limit_s: 60,
  };
  let polls = 0;
  let release;
  const gate = new Promise((r) => (release = r));
  await page.route((u) => u.pathname === `/v1/runs/${fake}`, async (route) => {
    if (!new URL(route.request().url()).searchParams.has('wait'))
      return route.fulfill({ status: 200, contentType: 'application/json', headers: { ETag: '"v1"' }, body: JSON.stringify(fakeRun) });
    polls += 1;
    if (polls === 1) return route.fulfill(problem(500, 'a mocked failure'));
    if (polls === 2) return route.fulfill({ status: 304, headers: { ETag: '"v1"' } });
    await gate;
    return route.fulfill(problem(404, `there is no run ${fake}`));
  });
  await page.goto(`${base}/#/runs/${fake}`);
  await expectText(page.locator('#run-status .badge'), /running/, 'the mocked run status');
  check((await page.locator('#run-status').getAttribute('aria-live')) === null, '#run-status should not be a live region (announce() reports state changes)');
  await expectText(page.locator('#run-error'), /Lost contact/, 'the lost-contact box after a 500');
  await page.waitForFunction(() => !/Lost contact/.test(document.querySelector('#run-error')?.textContent ?? ''), null, { timeout: 6000 }).catch(() => {
    throw new Error('the lost-contact box stayed after a 304');
  });
  release();
  await expectText(page.locator('#run-error'), /is gone; updates stopped/, 'the box after a 404');
  const after404 = polls;
  await sleep(2600); // a retry would come after 2 s
  check(polls === after404, `no poll after a 404: ${polls - after404} more`);
  await page.unroute((u) => u.pathname === `/v1/runs/${fake}`);

  step('a succeeded run to plot');
  let runId = shared.runA;
  if (!runId) {
    const r = await api(base, 'POST', '/v1/runs', { preset: 'blowfly-lehmann', simulation: { blades: 5, steps_per_cycle: 80 } });
    runId = r.data.id;
    for (let i = 0; i < 200 && (await api(base, 'GET', `/v1/runs/${runId}`)).data.status !== 'succeeded'; i++) await sleep(100);
  }
  if (!(await shared.serverHasPlots())) return;

  step('a plot with options while the renderer is busy: the notice, then one retry');
  let busyAnswers = 1;
  const plotPng = (u) => /^\/v1\/runs\/\d+\/plots\/[^/]+\.png$/.test(u.pathname) && u.searchParams.has('width');
  await page.route(plotPng, (route) => {
    if (busyAnswers-- > 0) return route.fulfill(problem(503, 'the plot renderer is busy', { headers: { 'Retry-After': '1' } }));
    return route.continue();
  });
  await page.goto(`${base}/#/runs/${runId}`);
  await page.locator('#custom-plot-box > summary').click();
  await page.fill('#cp-width', '800');
  await page.locator('#custom-plot button[type="submit"]').click();
  await expectText(page.locator('#custom-plot-out'), /busy rendering plots; retrying in 1 s/, 'the busy notice');
  await page.waitForFunction(() => {
    const i = document.querySelector('#custom-plot-img');
    return i && i.complete && i.naturalWidth === 800;
  }, null, { timeout: 15000 }).catch(async () => {
    throw new Error(`the plot did not load after the retry: ${(await page.locator('#custom-plot-out').textContent()).trim()}`);
  });
  busyAnswers = 2;
  await page.locator('#custom-plot button[type="submit"]').click();
  await expectText(page.locator('#custom-plot-out'), /still busy rendering plots; try again in 1 s/, 'the notice after a second 503');
  busyAnswers = 0;
  await page.locator('#custom-plot button[type="submit"]').click();
  await page.locator('#custom-plot-img').waitFor();
  const blobUrl = await page.locator('#custom-plot-img').getAttribute('src');
  check(/^blob:/.test(blobUrl ?? ''), `the plot is an object URL: ${blobUrl}`);
  await page.unroute(plotPng);
  step('leaving the page frees the object URL');
  await page.click('nav a[href="#/runs"]');
  await page.locator('#runs-table').waitFor();
  const alive = await page.evaluate((u) => fetch(u).then(() => true, () => false), blobUrl);
  check(!alive, `the object URL ${blobUrl} is still alive after leaving the run page`);

  step('a finished sweep');
  let sweepId = shared.sweepC;
  if (!sweepId) {
    const r = await api(base, 'POST', '/v1/sweeps', { base: { preset: 'blowfly-lehmann', simulation: { blades: 5, steps_per_cycle: 80 } }, mode: 'grid', parameters: [{ path: '/kinematics/frequency_hz', values: [100, 150] }] });
    check(r.status === 201 || r.status === 202, `POST /v1/sweeps: ${r.status} ${r.text}`);
    sweepId = r.data.id;
  }
  for (let i = 0; i < 300 && !(await api(base, 'GET', `/v1/sweeps/${sweepId}`)).data.done; i++) await sleep(100);

  step('the sweep poll fails once: a notice, cleared when the server answers again');
  let sweepGets = 0;
  const sweepPath = (u) => u.pathname === `/v1/sweeps/${sweepId}`;
  await page.route(sweepPath, async (route) => {
    sweepGets += 1;
    if (sweepGets === 2) return route.fulfill(problem(502, 'a mocked gateway failure'));
    const res = await route.fetch();
    const s = await res.json();
    if (sweepGets === 1) s.done = false; // so that the page polls
    return route.fulfill({ response: res, body: JSON.stringify(s) });
  });
  let plotBusy = 1;
  const sweepPng = (u) => u.pathname === `/v1/sweeps/${sweepId}/plot.png`;
  await page.route(sweepPng, (route) => {
    if (plotBusy-- > 0) return route.fulfill(problem(503, 'the plot renderer is busy', { headers: { 'Retry-After': '1' } }));
    return route.continue();
  });
  await page.goto(`${base}/#/sweeps/${sweepId}`);
  step('the sweep plot while the renderer is busy');
  await expectText(page.locator('#sweep-plot'), /busy rendering plots; retrying in 1 s/, 'the busy notice of the sweep plot');
  await page.waitForFunction(() => {
    const i = document.querySelector('#sweep-plot-img');
    return i && i.complete && i.naturalWidth > 0;
  }, null, { timeout: 15000 }).catch(async () => {
    throw new Error(`the sweep plot did not load after the retry: ${(await page.locator('#sweep-plot').textContent()).trim()}`);
  });
  step('the poll error box');
  await expectText(page.locator('#sweep-poll-error'), /Lost contact/, 'the sweep poll error', 6000);
  await page.waitForFunction(() => document.querySelector('#sweep-poll-error')?.childElementCount === 0, null, { timeout: 6000 }).catch(() => {
    throw new Error('the sweep poll error stayed after the server answered again');
  });
  await page.unroute(sweepPath);
  await page.unroute(sweepPng);

  step('a y that is not a summary value: the server refuses it, shown next to the y select');
  await page.evaluate(() => {
    const o = document.createElement('option');
    o.value = 'no_such_summary_value_N';
    o.textContent = 'no such summary value [N]';
    document.querySelector('#plot-y').append(o);
  });
  const goodY = await page.locator('#plot-y').inputValue();
  const plotAnswer = page.waitForResponse((r) => new URL(r.url()).pathname === `/v1/sweeps/${sweepId}/plot.png`);
  await page.selectOption('#plot-y', 'no_such_summary_value_N');
  const answer = await plotAnswer;
  const body = await answer.json().catch(() => ({}));
  check(answer.status() === 400, `the server should refuse the y with 400, answered ${answer.status()} ${JSON.stringify(body)}`);
  const yErr = page.locator('#plot-y-error');
  await expectText(yErr, /\S/, 'the error next to the y select');
  const yMsg = (body.errors ?? []).find((e) => e.path === '/query/y')?.message;
  check(yMsg, `the problem names /query/y: ${JSON.stringify(body)}`);
  check((await yErr.textContent()).includes(yMsg), `the y error should hold "${yMsg}": ${await yErr.textContent()}`);
  check((await page.locator('#plot-y').getAttribute('aria-invalid')) === 'true', 'the y select should be aria-invalid');
  check(((await page.locator('#plot-y').getAttribute('aria-describedby')) ?? '').split(/\s+/).includes('plot-y-error'), 'the y select should be described by its error');
  await page.selectOption('#plot-y', goodY);
  await page.locator('#sweep-plot-img').waitFor();
  check(!(await yErr.isVisible()), 'the y error should be gone with a good y');
  check((await page.locator('#plot-y').getAttribute('aria-invalid')) === null, 'the y select should no longer be invalid');
}

// --- f: the flexible-wing run kinds (hinge, disturbance, bending) through the UI ---
async function scenarioF(page, shared, step) {
  const { base } = shared;
  const small = { steps_per_cycle: 100, blades: 8 };
  step('a blowfly-bending run through the API, to run while the form is filled');
  const bend = await api(base, 'POST', '/v1/runs', { preset: 'blowfly-bending', simulation: small });
  check(bend.status === 202, `POST /v1/runs of blowfly-bending: ${bend.status} ${bend.text}`);

  step('the presets page lists hawkmoth-hinge and blowfly-bending');
  await page.goto(`${base}/#/presets`);
  await page.locator('article.preset').first().waitFor();
  await expectText(page.locator('article[data-preset="hawkmoth-hinge"] h2'), /feathering hinge/, 'the card of hawkmoth-hinge');
  await expectText(page.locator('article[data-preset="blowfly-bending"] h2'), /spanwise bending/i, 'the card of blowfly-bending');
  await expectText(page.locator('article[data-preset="hawkmoth-disturbance"]'), /Extends hawkmoth-hinge/, 'what hawkmoth-disturbance extends');

  step('"New run from this preset" of hawkmoth-disturbance');
  await page.locator('a[data-new-run="hawkmoth-disturbance"]').click();
  await page.waitForURL(/#\/new\?preset=hawkmoth-disturbance$/);
  await field(page, '/simulation/blades').waitFor();
  check((await page.locator('#preset').inputValue()) === 'hawkmoth-disturbance', 'the form has hawkmoth-disturbance selected');
  step('the hinge and disturbance sections hold the preset values');
  for (const s of ['hinge', 'disturbance'])
    check(await page.locator(`#section-${s}`).isVisible(), `the ${s} section is not shown`);
  const shown = {
    '/hinge/model': [await field(page, '/hinge/model').inputValue(), '"torsional_spring"'],
    '/hinge/stiffness_factor': [await field(page, '/hinge/stiffness_factor').inputValue(), '1'],
    '/disturbance/magnitude_wing_weights': [await field(page, '/disturbance/magnitude_wing_weights').inputValue(), '150'],
    '/disturbance/start_phase_cycle': [await field(page, '/disturbance/start_phase_cycle').inputValue(), '0.25'],
  };
  for (const [p, [got, want]] of Object.entries(shown)) check(got === want, `${p} should show ${want}, shows "${got}"`);
  const dir = field(page, '/disturbance/direction');
  check((await dir.count()) === 1, 'the oneOf /disturbance/direction (a name or a vector) has no field');
  check((await dir.inputValue()) === 'down', `/disturbance/direction should show "down", shows "${await dir.inputValue()}"`);
  await expectText(byId(page, 'f/disturbance/direction-help'), /down.*backward.*x, y, z/, 'the help of the direction');

  step('a direction the schema refuses, then a vector, then back to a name');
  await dir.fill('sideways');
  await dir.dispatchEvent('change');
  await expectText(byId(page, 'f/disturbance/direction-error'), /one of "down"/, 'the error next to the direction');
  await dir.fill('0, 0, -1');
  await dir.dispatchEvent('change');
  await page.waitForFunction(() => document.querySelector('[data-pointer="/disturbance/direction"]')?.getAttribute('aria-invalid') === null, null, { timeout: 3000 }).catch(() => {
    throw new Error('the vector direction 0, 0, -1 should be valid');
  });
  await page.locator('details.request > summary').click();
  await expectText(page.locator('#request-body'), /"direction": \[\s*0,\s*0,\s*-1\s*\]/, 'the vector in the request body');
  await dir.fill('down');
  await dir.dispatchEvent('change');

  step('small overrides, Check, submit');
  await field(page, '/simulation/steps_per_cycle').fill(String(small.steps_per_cycle));
  await field(page, '/simulation/blades').fill(String(small.blades));
  await page.click('#check');
  await expectText(page.locator('#form-status'), /valid/, 'the check result');
  const posted = [];
  page.on('request', (r) => {
    if (r.method() === 'POST' && new URL(r.url()).pathname === '/v1/runs') posted.push(r.postDataJSON());
  });
  await page.click('#submit');
  await page.waitForURL(/#\/runs\/\d+$/, { timeout: 10000 }).catch(async () => {
    throw new Error(`the form did not go to the run page; error summary: ${await page.locator('#error-summary').textContent().catch(() => '')}`);
  });
  check(
    posted.length === 1 && JSON.stringify(posted[0]) === JSON.stringify({ preset: 'hawkmoth-disturbance', simulation: { blades: 8, steps_per_cycle: 100 } }),
    `the body should hold only the two changes on top of the preset, was ${JSON.stringify(posted)}`,
  );

  step('the disturbance run succeeds');
  await expectText(page.locator('#run-status .badge'), /succeeded/, 'the run status', 20000);
  step('the summary with units');
  const units = {
    disturbance_recovery_wingbeats: 'wingbeats',
    disturbance_impulse_per_wing_N_s: 'N·s',
    feathering_amplitude_deg: 'deg',
    hinge_stiffness_N_m_per_rad: 'N·m/rad',
  };
  for (const [k, u] of Object.entries(units)) {
    const row = page.locator(`#summary-table tr[data-key="${k}"]`);
    await expectText(row.locator('td.unit'), new RegExp(`^${u}$`), `the unit of ${k}`);
    await expectText(row.locator('td.num'), /^-?\d/, `the value of ${k}`);
  }
  await expectText(page.locator('#summary-table tr[data-key="disturbance_recovery_wingbeats"] th'), /^disturbance recovery/, 'the quantity of disturbance_recovery_wingbeats');
  step('the recovery and feathering plots load');
  await loadedPlots(page, ['recovery', 'feathering', 'hinge', 'disturbed_force']);

  step('the blowfly-bending run: its spanwise_moment plot');
  await page.goto(`${base}/#/runs/${bend.data.id}`);
  await expectText(page.locator('#run-status .badge'), /succeeded/, 'the bending run status', 20000);
  await loadedPlots(page, ['spanwise_moment', 'bending_moment']);
  await expectText(page.locator('#summary-table tr[data-key="bending_max_sed_J_m3"] td.unit'), /^J\/m³$/, 'the unit of bending_max_sed_J_m3 (an energy density)');
  await expectText(page.locator('#summary-table tr[data-key="bending_peak_root_moment_down_N_m"] td.unit'), /^N·m$/, 'the unit of bending_peak_root_moment_down_N_m');
  step('the resolved spec of the bending run, from its result (which carries tables.spanwise_profiles)');
  const result = await api(base, 'GET', `/v1/runs/${bend.data.id}/result`);
  const sp = result.data?.tables?.spanwise_profiles;
  check(sp?.rows > 0 && Object.keys(sp.columns ?? {}).length > 0, `the result of a bending run has tables.spanwise_profiles: ${Object.keys(result.data?.tables ?? {}).join(', ') || 'no tables'}`);
  await page.locator('#resolved-spec > summary').click();
  await expectText(page.locator('#resolved-spec pre.json'), /"bending": \{[\s\S]*"profile_bins": 10/, 'the resolved spec with its bending member');
}

// --- g: flight-dynamics and pitch-control runs (docs/API.md "Flight and control results") ---
async function scenarioG(page, shared, step) {
  const { base } = shared;
  step('a hover stability run through the API, to run while the form is filled');
  const stab = await api(base, 'POST', '/v1/runs', { preset: 'hawkmoth-hover-stability', flight: { samples_per_cycle: 64, step_study: [0.02] } });
  check(stab.status === 202, `POST /v1/runs of hawkmoth-hover-stability: ${stab.status} ${stab.text}`);

  step('the new-run form of hawkmoth-pitch-control has its control section');
  await openForm(page, base, 'hawkmoth-pitch-control');
  check(await page.locator('#section-control').isVisible(), 'the control section is not shown');
  await expectValue(field(page, '/control/analysis'), /linear/, '/control/analysis of hawkmoth-pitch-control');
  const posted = [];
  page.on('request', (r) => {
    if (r.method() === 'POST' && new URL(r.url()).pathname === '/v1/runs') posted.push(r.postDataJSON());
  });
  step('submit');
  await page.click('#submit');
  await page.waitForURL(/#\/runs\/\d+$/, { timeout: 10000 }).catch(async () => {
    throw new Error(`the form did not go to the run page; error summary: ${await page.locator('#error-summary').textContent().catch(() => '')}`);
  });
  check(posted.length === 1 && JSON.stringify(posted[0]) === JSON.stringify({ preset: 'hawkmoth-pitch-control' }), `the body should be the preset alone, was ${JSON.stringify(posted)}`);
  await expectText(page.locator('#run-status .badge'), /succeeded/, 'the run status', 20000);

  step('the summary: the flight note, key results and units');
  await expectText(page.locator('#summary-note'), /pitch-control analysis/, 'the note of a control summary');
  await expectText(page.locator('#key-results'), /closed loop max real/, 'the key results');
  const units = {
    closed_loop_max_real_per_s: '1/s',
    open_loop_mode1_imag_per_s: '1/s',
    most_stable_K_theta_plus: '',
  };
  for (const [k, u] of Object.entries(units)) {
    const row = page.locator(`#summary-table tr[data-key="${k}"]`);
    await expectText(row.locator('td.num'), /^-?\d/, `the value of ${k}`);
    const shown = ((await row.locator('td.unit').textContent()) ?? '').trim();
    check(shown === u, `the unit of ${k} should be "${u}", is "${shown}"`);
  }
  await expectText(page.locator('#summary-table tr[data-key="closed_loop_max_real_per_s"] td.num'), /^-8\.5/, 'closed_loop_max_real_per_s (seed 003 Table 4: -8.60)');
  await expectText(page.locator('#summary-table tr[data-key="most_stable_K_theta_plus"] th'), /most stable K theta⁺/, 'a + value as the quantity');

  step('the analysis: modes with their eigenvalues in 1/s, gains with units');
  await expectText(page.locator('#analysis-kind'), /Pitch control: linear/, 'the analysis kind');
  const closed = page.locator('#modes-closed-loop');
  await expectText(closed.locator('caption'), /Closed loop/, 'the closed-loop modes table');
  await expectText(closed.locator('thead'), /Eigenvalue λ \[1\/s\]/, 'the eigenvalue column with its unit');
  check((await closed.locator('tbody tr').count()) === 3, `3 closed-loop modes (seed 003 Table 4), found ${await closed.locator('tbody tr').count()}`);
  await expectText(closed.locator('tr[data-kind="stable oscillation"] td.num').first(), /^-8\.5\d* ± 14\.8/, 'the oscillatory mode -8.6 ± 14.8i');
  check((await page.locator('#modes-open-loop tr[data-kind="unstable oscillation"]').count()) === 1, 'the open loop has its unstable oscillation');
  const kTheta = page.locator('#model-gains tr[data-gain="K_theta"]');
  await expectText(kTheta.locator('td.unit'), /^N·m\/rad$/, 'the unit of K_theta');
  await expectText(kTheta.locator('td.num').last(), /^0\.85/, 'K_theta+ (seed 003: 0.9)');
  await expectText(page.locator('#analysis-stability-map'), /11 × 11|31 × 31/, 'the stability map grid');

  step('the eigenvalue and stability-map plots load');
  await loadedPlots(page, ['eigenvalues', 'stability_map']);
  await expectText(page.locator('#plots figure:has(img[data-plot="eigenvalues"]) figcaption'), /seed 003/, 'the eigenvalue plot caption');

  step('the stability run: trim, derivatives with units, modes, pole loci');
  await page.goto(`${base}/#/runs/${stab.data.id}`);
  await expectText(page.locator('#run-status .badge'), /succeeded/, 'the stability run status', 20000);
  await expectText(page.locator('#trim-status'), /^Trimmed in \d+ iterations/, 'the trim status');
  check((await page.locator('#trim-controls tr[data-control="stroke_amplitude"] td.num').count()) === 2, 'the trimmed and initial stroke amplitude');
  await expectText(page.locator('#derivatives-longitudinal tr[data-derivative="X_u"] td.unit'), /^N·s\/m$/, 'the unit of X_u');
  await expectText(page.locator('#derivatives-longitudinal tr[data-derivative="M_q"] td.unit'), /^N·m·s\/rad$/, 'the unit of M_q');
  await expectText(page.locator('#modes-longitudinal thead'), /\[1\/s\]/, 'the longitudinal modes with 1/s');
  check((await page.locator('#modes-lateral tbody tr').count()) >= 3, 'the lateral modes');
  await expectText(page.locator('#summary-table tr[data-key="X_u_N_s_per_m"] td.unit'), /^N·s\/m$/, 'the summary unit of X_u_N_s_per_m');
  await expectText(page.locator('#summary-table tr[data-key="longitudinal_max_real_per_s"] td.unit'), /^1\/s$/, 'the summary unit of longitudinal_max_real_per_s');
  await loadedPlots(page, ['eigenvalues', 'pole_loci']);
  check((await page.locator('#plots img.plot[data-plot="kinematics"]').count()) === 0, 'a stability run has no kinematics plot');

  step('a quasi-steady run has no analysis section');
  if (shared.runA) {
    await page.goto(`${base}/#/runs/${shared.runA}`);
    await expectText(page.locator('#run-status .badge'), /succeeded/, 'the quasi-steady run status');
    await page.locator('#plots img.plot, #no-plots').first().waitFor();
    check((await page.locator('#analysis h2').count()) === 0, 'the quasi-steady run shows an analysis section');
    await expectText(page.locator('#summary-note'), /Cycle means/, 'the quasi-steady summary note');
  }
}

/** the named plots of the run page are images that loaded (lazy ones scrolled to) */
async function loadedPlots(page, names) {
  await page.locator('#plots img.plot, #no-plots, #plots .notice').first().waitFor({ timeout: 10000 });
  for (const name of names) {
    const img = page.locator(`#plots img.plot[data-plot="${name}"]`);
    if ((await img.count()) === 0) {
      const all = await page.locator('#plots img.plot').evaluateAll((is) => is.map((i) => i.dataset.plot));
      throw new Error(`no plot "${name}" on the run page; it has ${all.join(', ') || 'none'}: ${(await page.locator('#plots').textContent()).trim().slice(0, 200)}`);
    }
    await img.scrollIntoViewIfNeeded();
    // loaded, or replaced by the page's "could not be loaded" notice
    await page.waitForFunction((n) => {
      const i = document.querySelector(`#plots img.plot[data-plot="${n}"]`);
      return !i || (i.complete && i.naturalWidth > 0);
    }, name, { timeout: 10000 }).catch(() => {});
    const w = await img.evaluate((i) => i.naturalWidth, null, { timeout: 1000 }).catch(() => 0);
    const alt = w > 0 ? await img.getAttribute('alt') : '';
    check(w > 0, `the plot "${name}" did not load (naturalWidth 0)`);
    check(alt && alt.length > 5, `the plot "${name}" has no alt text`);
  }
}
