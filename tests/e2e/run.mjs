// End-to-end tests of the coach dashboard: the real `pingpong serve` on a temporary database,
// driven through Debian's Chromium by playwright-core.
//
//   node run.mjs --bin build/bin/pingpong [--artifacts DIR] [--web DIR] [--keep]
//
// Every scenario fails on any console error or warning and any page error. Screenshots go to
// the artefacts folder. The last line is "N passed, N failed". The wrist robot's checks (the
// racket's geometry and pixels, the live view on synthetic events through a mocked /ws, the
// real matches' rackets) are in wrist.mjs; the robot's eyes (camera frames, the filter's track,
// the sensing picker and its errors) in eyes.mjs; the CSV download links in export.mjs; the
// replay of a finished match in replay.mjs; the contract (every answer of an API tour and every WebSocket frame the pages see validated against
// /api/openapi.json and /api/asyncapi.json by ajv) in contract.mjs.
import { spawn } from 'node:child_process';
import { mkdtempSync, mkdirSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { racketUnits, racketPixels, liveSynthetic, postedBody, robotOf, checkMatchRacket } from './wrist.mjs';
import { eyesPixels, eyesSynthetic, eyesRealMatch } from './eyes.mjs';
import { checkStrikesCsv, checkMatchesCsv, checkBallsCsv } from './export.mjs';
import { checkReplay } from './replay.mjs';
import { loadContract, apiTour, recordWebSockets, wsTour, contractVerdict } from './contract.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = parseArgs(process.argv.slice(2));
const BIN = args.bin || process.env.PINGPONG_BIN;
const WEB = path.resolve(args.web || path.join(here, '..', '..', 'web'));
const ARTIFACTS = path.resolve(args.artifacts || path.join(here, 'artifacts'));
const CHROMIUM = args.chromium || process.env.PINGPONG_CHROMIUM || '/usr/bin/chromium';
const TOKEN = 'e2e-coach-token-' + process.pid;
const DESKTOP = { width: 1280, height: 800 };
const TABLET = { width: 820, height: 1180 };

function parseArgs(argv) {
  const out = {};
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (!a.startsWith('--')) continue;
    const key = a.slice(2);
    if (i + 1 < argv.length && !argv[i + 1].startsWith('--')) out[key] = argv[++i];
    else out[key] = true;
  }
  return out;
}

function fail(message) {
  throw new Error(message);
}

function check(condition, message) {
  if (!condition) fail(message);
}

// ---- the server ----

function startServer(dir) {
  return new Promise((resolve, reject) => {
    const db = path.join(dir, 'e2e.db');
    const child = spawn(BIN, ['serve', '--port', '0', '--db', db, '--web', WEB, '--coach-token', TOKEN], {
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    let out = '';
    let log = '';
    const timer = setTimeout(() => {
      child.kill('SIGKILL');
      reject(new Error(`the server printed no dashboard URL within 30 s\nstdout: ${out}\nstderr: ${log}`));
    }, 30000);
    child.stdout.on('data', (chunk) => {
      out += chunk;
      const m = /dashboard: (http:\/\/\S+)/.exec(out);
      if (m) {
        clearTimeout(timer);
        const url = new URL(m[1]);
        resolve({ child, base: url.origin, printedToken: url.searchParams.get('token'), log: () => log });
      }
    });
    child.stderr.on('data', (chunk) => {
      log += chunk;
      if (log.length > 200000) log = log.slice(-100000);
    });
    child.on('error', (err) => { clearTimeout(timer); reject(err); });
    child.on('exit', (code, signal) => {
      clearTimeout(timer);
      reject(new Error(`the server exited (${code ?? signal}) before it served\nstdout: ${out}\nstderr: ${log}`));
    });
  });
}

async function stopServer(server) {
  if (!server || server.child.exitCode !== null) return;
  const exited = new Promise((r) => server.child.once('exit', r));
  server.child.kill('SIGTERM');
  const t = setTimeout(() => server.child.kill('SIGKILL'), 5000);
  await exited;
  clearTimeout(t);
}

// Once loaded (the first scenario), every answer api() gets is checked against the OpenAPI
// document too (contract.mjs).
let contractOfApi = null;

async function api(base, method, p, body, token) {
  const headers = { Accept: 'application/json' };
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  if (token) headers.Authorization = `Bearer ${token}`;
  const res = await fetch(base + p, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  const text = await res.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch { json = null; }
  if (contractOfApi) contractOfApi.checkResponse(method, p, { status: res.status, type: res.headers.get('content-type'), json });
  return { status: res.status, json, text };
}

// ---- the browser ----

// A page that records every console error or warning and every page error.
async function openPage(browser, viewport, problems, label) {
  const context = await browser.newContext({ viewport, deviceScaleFactor: 1 });
  const page = await context.newPage();
  page.setDefaultTimeout(20000);
  page.on('console', (msg) => {
    if (msg.type() === 'error' || msg.type() === 'warning') {
      problems.push(`${label}: console ${msg.type()}: ${msg.text()} (${msg.location().url || ''})`);
    }
  });
  page.on('pageerror', (err) => problems.push(`${label}: page error: ${err.message}`));
  page.on('requestfailed', (req) => {
    // A WebSocket or fetch cut off by the page's own navigation is not a failure.
    const why = req.failure() ? req.failure().errorText : '';
    if (!/ERR_ABORTED/.test(why)) problems.push(`${label}: request failed: ${req.method()} ${req.url()} ${why}`);
  });
  return { context, page };
}

async function noHorizontalScroll(page, where) {
  const { scrollWidth, clientWidth } = await page.evaluate(() => ({
    scrollWidth: document.documentElement.scrollWidth, clientWidth: document.documentElement.clientWidth,
  }));
  check(scrollWidth <= clientWidth + 1, `${where}: horizontal scrolling (${scrollWidth} px of content in ${clientWidth} px)`);
}

async function shot(page, name) {
  const file = path.join(ARTIFACTS, name + '.png');
  await page.screenshot({ path: file, fullPage: true });
  return file;
}

async function waitForAttr(page, selector, attr, predicate, what, timeout = 60000) {
  const handle = await page.waitForFunction(
    ([sel, a, src]) => {
      const node = document.querySelector(sel);
      if (!node) return false;
      const v = node.getAttribute(a);
      // eslint-disable-next-line no-new-func
      return new Function('v', `return (${src})(v)`)(v) ? v : false;
    },
    [selector, attr, predicate.toString()],
    { timeout },
  ).catch(() => null);
  if (!handle) {
    const v = await page.getAttribute(selector, attr).catch(() => null);
    fail(`${what}: timed out (${selector} ${attr} = ${v})`);
  }
  return handle.jsonValue();
}

// The history table in one reading: its page label, its rows' ids and opponents, whether Older
// is disabled. With `until(table, arg)` (run in the page): that reading once it holds, or null
// after `timeout`.
async function historyTable(page, until = null, arg = null, timeout = 20000) {
  const handle = await page.waitForFunction(([src, a]) => {
    const rows = [...document.querySelectorAll('#history-body tr[data-id]')];
    const older = [...document.querySelectorAll('#view-history button')].find((b) => b.textContent.trim() === 'Older →');
    const table = {
      label: (document.querySelector('#history-page')?.textContent || '').trim(),
      ids: rows.map((r) => r.dataset.id),
      opponents: rows.map((r) => (r.cells[3] ? r.cells[3].textContent : null)),
      olderDisabled: older ? older.disabled : null,
    };
    // eslint-disable-next-line no-new-func
    return !src || new Function('tb', 'a', `return (${src})(tb, a)`)(table, a) ? table : false;
  }, [until ? until.toString() : null, arg], { timeout }).catch(() => null);
  return handle ? handle.jsonValue() : null;
}

// ---- the scenarios ----

const results = [];

async function scenario(name, fn) {
  const started = Date.now();
  try {
    await fn();
    results.push({ name, ok: true });
    console.log(`ok   ${name} (${((Date.now() - started) / 1000).toFixed(1)} s)`);
  } catch (err) {
    results.push({ name, ok: false, err });
    console.log(`FAIL ${name}: ${err && err.stack ? err.stack : err}`);
  }
}

async function main() {
  check(BIN, 'no server binary: pass --bin PATH (or set PINGPONG_BIN)');
  check(existsSync(BIN), `the server binary ${BIN} does not exist`);
  check(existsSync(path.join(WEB, 'index.html')), `no dashboard at ${WEB}`);
  check(existsSync(CHROMIUM), `no Chromium at ${CHROMIUM}`);
  mkdirSync(ARTIFACTS, { recursive: true });
  const dir = mkdtempSync(path.join(tmpdir(), 'pingpong-e2e-'));
  let server = null;
  let browser = null;
  const problems = [];
  const screenshots = [];
  const state = { matchId: null };
  try {
    server = await startServer(dir);
    console.log(`server at ${server.base}`);
    check(server.printedToken === TOKEN, `the server printed token ${server.printedToken}, not the one given`);
    browser = await chromium.launch({
      executablePath: CHROMIUM,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });

    await scenario('the OpenAPI and AsyncAPI documents compile in ajv (strict), which rejects broken bodies', async () => {
      state.contract = await loadContract({ check, api, server, TOKEN });
      contractOfApi = state.contract;
    });
    const record = (p, label) => { if (state.contract) recordWebSockets(state.contract, p, label); };

    const coach = await openPage(browser, DESKTOP, problems, 'coach');
    const page = coach.page;
    record(page, 'coach');

    await scenario('open the dashboard with the token: kept for the session, taken out of the address bar', async () => {
      await page.goto(`${server.base}/?token=${TOKEN}#/live`);
      await page.getByRole('status', { name: 'Connection state' }).filter({ hasText: 'live' }).waitFor();
      check(!page.url().includes('token='), `the token is still in the address bar: ${page.url()}`);
      const stored = await page.evaluate(() => sessionStorage.getItem('pingpong.coachToken'));
      check(stored === TOKEN, 'the token is not in sessionStorage');
      check(await page.locator('#readonly-banner').isHidden(), 'the read-only banner shows with a token');
      check((await page.getByLabel('Access mode').textContent()).trim() === 'coach', 'not in coach mode');
    });

    await scenario('the racket from above and from the side: racket.js and TableView.racket in the page', async () => {
      await racketUnits({ check }, page);
      await racketPixels({ check }, page);
    });

    await scenario('the live view on synthetic events: a tilted wrist racket, an old event\'s paper racket, ψ θ in the feed', async () => {
      await liveSynthetic({ check, server, TOKEN, TABLET, problems, screenshots, openPage, waitForAttr, noHorizontalScroll,
        shot: (p, name) => shot(p, name) }, browser);
    });

    await scenario('camera frames and the estimated path with its band: TableView.frames and track in the page', async () => {
      await eyesPixels({ check }, page);
    });

    await scenario('the live view on synthetic events: a camera ball\'s frames and track drawn, none without them', async () => {
      await eyesSynthetic({ check, server, TOKEN, TABLET, problems, screenshots, openPage, waitForAttr,
        shot: (p, name) => shot(p, name) }, browser);
    });

    await scenario('start a fast best-of-1 match: strikes drawn, rally feed rows, the score changes', async () => {
      const live = page.locator('#view-live');
      const start = live.getByRole('button', { name: 'Start match' });
      await start.waitFor();
      check(await start.isEnabled(), 'Start match is disabled for the coach');
      await live.getByLabel('Best of', { exact: true }).selectOption('1');
      await live.getByLabel('Pace', { exact: true }).selectOption('fast');
      await live.getByLabel('Preset', { exact: true }).selectOption('paper');
      await live.getByLabel('Opponent', { exact: true }).selectOption('beginner');
      await live.getByLabel('Seed (optional)', { exact: true }).fill('7');
      const robot = live.getByLabel('Robot', { exact: true });
      check(await robot.inputValue() === 'wrist', `the robot picker defaults to ${await robot.inputValue()}`);
      check(/wrist/.test(await page.locator('#start-robot-hint').textContent()), 'no hint on the wrist robot');
      const before = await page.evaluate(() => [...document.querySelectorAll('#scoreboard .games, #scoreboard .points')].map((n) => n.textContent).join(','));
      const sent = await postedBody(page, '/api/matches', () => start.click());
      check(sent.robot === 'wrist', `the match was started with robot ${sent.robot}`);
      check(sent.sensing === 'camera' && sent.camera && sent.camera.hz === 200, `the match was started with ${JSON.stringify({ sensing: sent.sensing, camera: sent.camera })}`);
      await waitForAttr(page, '#live-top', 'data-strikes', (v) => Number(v) > 0, 'a strike drawn');
      await waitForAttr(page, '#live-top', 'data-drawn-points', (v) => Number(v) > 0, 'points drawn on the table');
      await page.locator('#live-status').filter({ hasText: /finished/ }).waitFor({ timeout: 90000 });
      const rows = await page.locator('#feed-body tr').count();
      check(rows > 0, 'no rows in the rally feed');
      const firstRow = await page.locator('#feed-body tr').first().locator('td').allTextContents();
      check(firstRow.length === 10, `a feed row has ${firstRow.length} cells`);
      check(/^\d+\.\d{3}$/.test(firstRow[2]), `T is not a number: ${firstRow[2]}`);
      check(/\d/.test(firstRow[8]), `plan time is not a number: ${firstRow[8]}`);
      const after = await page.evaluate(() => [...document.querySelectorAll('#scoreboard .games, #scoreboard .points')].map((n) => n.textContent).join(','));
      check(after !== before, `the score did not change (${before} → ${after})`);
      const games = await page.evaluate(() => [...document.querySelectorAll('#scoreboard .games')].map((n) => Number(n.textContent)));
      check(games[0] + games[1] === 1, `a best-of-1 match ended with games ${games}`);
      const title = await page.locator('#live-title').textContent();
      state.matchId = title.replace(/^Match /, '').trim();
      check(state.matchId, 'no match id in the live view');
      const stored = await api(server.base, 'GET', `/api/matches/${encodeURIComponent(state.matchId)}`);
      check(stored.status === 200 && stored.json.status === 'finished', `the match is not finished in the store: ${stored.text.slice(0, 200)}`);
      check(stored.json.best_of === 1 && stored.json.preset === 'paper' && stored.json.seed === 7, 'the match was not started as asked');
      check(robotOf(stored.json.robot) === 'wrist', `the stored match's robot is ${JSON.stringify(stored.json.robot)}`);
      check(await page.getAttribute('#live-info', 'data-robot') === 'wrist', 'the live view does not show the wrist robot');
      await checkMatchRacket({ check, api, server }, page, state.matchId, 'wrist');
      await noHorizontalScroll(page, 'live at 1280×800');
      screenshots.push(await shot(page, 'live-1280x800'));
    });

    await scenario('edit an objective: PUT through the form, shown after a reload', async () => {
      await page.goto(`${server.base}/#/settings`);
      const settings = page.locator('#view-settings');
      const save = settings.getByRole('button', { name: 'Save objectives' });
      await save.waitFor();
      // The editor (its Add objective button) is shown before the stored objectives have come:
      // clicked before they do, their arrival (setValue) would drop the added row. They have come
      // when the "Last changed"/"Never changed" line is written (empty until then: this page's
      // first visit to the settings).
      await page.locator('#objectives-updated').filter({ hasText: /changed/ }).waitFor();
      await settings.getByRole('button', { name: 'Add objective' }).click();
      const n = await page.locator('#view-settings .objective-row').count();
      check(n >= 1, 'no objective row after Add objective');
      await settings.getByLabel(`Objective ${n} quantity`, { exact: true }).selectOption('landing_speed');
      await settings.getByLabel(`Objective ${n} goal`, { exact: true }).selectOption('max');
      await settings.getByLabel(`Objective ${n} weight`, { exact: true }).fill('0.75');
      await save.click();
      await page.locator('#objectives-status').filter({ hasText: /Saved/ }).waitFor();
      const stored = await api(server.base, 'GET', '/api/objectives');
      const last = stored.json.objectives[stored.json.objectives.length - 1];
      check(last && last.quantity === 'landing_speed' && last.goal === 'max' && last.weight === 0.75,
        `the server holds ${JSON.stringify(stored.json.objectives)}`);
      await page.reload();
      await settings.getByRole('button', { name: 'Save objectives' }).waitFor();
      const w = settings.getByLabel(`Objective ${n} weight`, { exact: true });
      await w.waitFor();
      check(await w.inputValue() === '0.75', `after a reload the weight reads ${await w.inputValue()}`);
      check(await settings.getByLabel(`Objective ${n} quantity`, { exact: true }).inputValue() === 'landing_speed', 'quantity lost after a reload');
      // a strategy parameter too, from the form generated from the schema
      const first = page.locator('#params-form input[type=number]').first();
      await first.waitFor();
      const id = await first.getAttribute('id');
      const max = Number(await first.getAttribute('max'));
      const min = Number(await first.getAttribute('min'));
      const value = Number(((min + max) / 2).toFixed(3));
      await first.fill(String(value));
      await page.getByRole('button', { name: 'Save parameters' }).click();
      await page.locator('#view-settings').getByText(/Saved .* parameters/).waitFor();
      const strategy = await page.locator('#settings-strategy').inputValue();
      const s = await api(server.base, 'GET', `/api/strategies/${strategy}`);
      check(s.json.config[id.replace(/^param-/, '')] === value, `the stored config is ${JSON.stringify(s.json.config)}`);
      // a bad value: the server's problem is shown plainly, naming the field
      await first.fill(String(max + 1000));
      await page.getByRole('button', { name: 'Save parameters' }).click();
      const alert = page.locator('#view-settings .problem').filter({ hasText: id.replace(/^param-/, '') });
      await alert.waitFor();
      await noHorizontalScroll(page, 'settings at 1280×800');
      screenshots.push(await shot(page, 'settings-1280x800'));
      // The rejected PUT is an expected 400; Chromium logs every failed fetch.
      for (let i = problems.length - 1; i >= 0; i--) {
        if (/status of 400/.test(problems[i]) && /\/config/.test(problems[i])) problems.splice(i, 1);
      }
    });

    await scenario('a stale save (issue 18): someone else changed the objectives, the page says so and reloads', async () => {
      await page.goto(`${server.base}/#/settings`);
      await page.reload();
      const settings = page.locator('#view-settings');
      const w1 = settings.getByLabel('Objective 1 weight', { exact: true });
      await w1.waitFor();
      const before = await api(server.base, 'GET', '/api/objectives');
      // Another coach saves through the API with the current ETag, after this page has read it.
      const other = await page.evaluate(async () => {
        const auth = { Authorization: 'Bearer ' + sessionStorage.getItem('pingpong.coachToken') };
        const got = await fetch('/api/objectives', { cache: 'no-store' });
        const res = await fetch('/api/objectives', {
          method: 'PUT',
          headers: { ...auth, 'Content-Type': 'application/json', 'If-Match': got.headers.get('ETag') },
          body: JSON.stringify({ objectives: [{ quantity: 'spin_z', goal: 'min', weight: 0.125 }] }),
        });
        return { status: res.status, etag: res.headers.get('ETag'), first: got.headers.get('ETag') };
      });
      check(other.status === 200 && other.etag && other.etag !== other.first, `the other save: ${JSON.stringify(other)}`);
      // This page saves with the ETag it read before: refused, said plainly, reloaded.
      await w1.fill('0.5');
      await settings.getByRole('button', { name: 'Save objectives' }).click();
      await settings.locator('.problem').filter({ hasText: /someone else changed these settings; reloaded/ }).waitFor();
      await page.waitForFunction(() => {
        const q = document.querySelector('#view-settings [aria-label="Objective 1 quantity"]');
        const w = document.querySelector('#view-settings [aria-label="Objective 1 weight"]');
        return q && w && q.value === 'spin_z' && w.value === '0.125' &&
          document.querySelectorAll('#view-settings .objective-row').length === 1;
      });
      check(!(await page.locator('#objectives-status').textContent()).includes('Saved'), 'a refused save says Saved');
      const stored = await api(server.base, 'GET', '/api/objectives');
      check(JSON.stringify(stored.json.objectives) === JSON.stringify([{ quantity: 'spin_z', goal: 'min', weight: 0.125 }]),
        `the other coach's change was overwritten: ${stored.text}`);
      // Saving again now goes through (the page holds the new ETag).
      await settings.getByRole('button', { name: 'Save objectives' }).click();
      await page.locator('#objectives-status').filter({ hasText: /Saved 1 objective/ }).waitFor();
      // Put back what the other scenarios expect; the 412 is an expected failed fetch.
      const restored = await api(server.base, 'PUT', '/api/objectives', { objectives: before.json.objectives }, TOKEN);
      check(restored.status === 200, `restoring the objectives: ${restored.text}`);
      for (let i = problems.length - 1; i >= 0; i--) {
        if (/status of 412/.test(problems[i]) && /\/api\/objectives/.test(problems[i])) problems.splice(i, 1);
      }
    });

    await scenario('open the finished match in history: its rallies and charts render', async () => {
      check(state.matchId, 'no match from the earlier scenario');
      await page.goto(`${server.base}/#/history`);
      const link = page.getByRole('link', { name: `Open match ${state.matchId}`, exact: true });
      await link.waitFor();
      await page.locator('#stats-strategy table').waitFor();
      await page.locator('#stats-rally-lengths canvas').waitFor();
      await noHorizontalScroll(page, 'history at 1280×800');
      screenshots.push(await shot(page, 'history-1280x800'));
      await checkMatchesCsv({ check, api, server }, page);
      // the filters: this match is not among the lost ones if the robot won, and vice versa
      await link.click();
      await waitForAttr(page, '#view-match', 'data-loaded', (v) => v === 'true', 'the match page loads');
      const rallies = Number(await page.getAttribute('#rally-table', 'data-rallies'));
      check(rallies > 0, 'no rallies on the match page');
      check(await page.locator('#rally-body tr').count() === rallies, 'rally rows and count differ');
      const m = await api(server.base, 'GET', `/api/matches/${encodeURIComponent(state.matchId)}`);
      check(rallies === m.json.rallies, `the page shows ${rallies} rallies, the match has ${m.json.rallies}`);
      // each rally with the strategy that played it (issue 18's attribution), as the API says
      const apiRallies = (await api(server.base, 'GET', `/api/matches/${encodeURIComponent(state.matchId)}/rallies?page_size=200`)).json.rallies;
      const rallyHeads = await page.locator('#rally-table thead th').allTextContents();
      const strategyCol = rallyHeads.indexOf('Strategy') + 1;
      check(strategyCol > 0, `no strategy column in the rally table: ${rallyHeads}`);
      const strategyCells = await page.locator(`#rally-body td:nth-child(${strategyCol})`).allTextContents();
      check(JSON.stringify(strategyCells) === JSON.stringify(apiRallies.map((r) => r.strategy)),
        `the rally table's strategies ${strategyCells} are not the API's ${apiRallies.map((r) => r.strategy)}`);
      const tip = await page.locator(`#rally-body td:nth-child(${strategyCol})`).first().getAttribute('title');
      check(/^parameters: .+; coach objectives: .+$/.test(tip || ''), `the strategy cell's tooltip: ${tip}`);
      check(await page.locator('#error-histogram canvas').count() > 0, 'no error histogram');
      check(await page.locator('#rally-length-chart canvas').count() > 0, 'no rally-length chart');
      check(Number(await page.getAttribute('#rally-length-chart', 'data-bars')) > 0, 'the rally-length chart is empty');
      const landed = Number(await page.getAttribute('#match-heatmap', 'data-landings'));
      check(landed > 0 || m.json.robot_strikes === 0, 'no landing on the heat map');
      check(await page.getAttribute('#match-summary', 'data-robot') === 'wrist', 'the match page does not show the wrist robot');
      await checkStrikesCsv({ check, api, server }, page, state.matchId);
      await page.locator('#rally-body button').first().click();
      await page.locator('#strike-table').waitFor();
      const heads = await page.locator('#strike-table thead th').allTextContents();
      const col = heads.indexOf('Racket ψ, θ') + 1;
      check(col > 0, `no racket angles column in the strike table: ${heads}`);
      const angleCells = await page.locator(`#strike-table tbody td:nth-child(${col})`).allTextContents();
      check(angleCells.some((c) => /^ψ −?\d+\.\d°, θ −?\d+\.\d°$/.test(c)), `no ψ, θ in the strike table: ${angleCells}`);
      await noHorizontalScroll(page, 'match page at 1280×800');
      screenshots.push(await shot(page, 'match-1280x800'));
      // the result filter
      await page.goto(`${server.base}/#/history`);
      await page.locator('#view-history').getByLabel('Result').selectOption(m.json.winner === 'robot' ? 'lost' : 'won');
      await page.getByRole('button', { name: 'Apply filters' }).click();
      await page.getByRole('link', { name: `Open match ${state.matchId}`, exact: true }).waitFor({ state: 'detached' });
    });

    await scenario('replay the finished match on its page: pick a rally, play, pause, change the speed', async () => {
      check(state.matchId, 'no match from the earlier scenario');
      await checkReplay({ check, api, server, waitForAttr, shot: (p, name) => shot(p, name) }, page, state.matchId);
    });

    await scenario('program a drill and see its per-ball results', async () => {
      await page.goto(`${server.base}/#/training`);
      // pasted JSON with a bad value: the server's problem is shown, naming the field
      await page.getByText('Drill JSON', { exact: true }).first().click();
      await page.getByLabel('Edit the JSON instead of the form').check();
      const bad = { name: 'bad', balls: [{ placement: [0.3, -0.9], speed: 5, repeat: 0 }] };
      await page.locator('#drill-json').fill(JSON.stringify(bad));
      await page.getByRole('button', { name: 'Start drill' }).click();
      await page.locator('#view-training .problem').filter({ hasText: 'drill.balls[0].repeat' }).waitFor();
      for (let i = problems.length - 1; i >= 0; i--) {
        if (/status of 400/.test(problems[i]) && /training-sessions/.test(problems[i])) problems.splice(i, 1);
      }
      await page.getByLabel('Edit the JSON instead of the form').uncheck();
      await page.getByLabel('Drill name').fill('e2e-drill');
      // one ball kind only, twice
      await page.getByRole('button', { name: 'Remove ball 2' }).click();
      await page.getByLabel('Ball 1 repeat').fill('3');
      const robot = page.locator('#view-training').getByLabel('Robot', { exact: true });
      check(await robot.inputValue() === 'wrist', `the drill's robot picker defaults to ${await robot.inputValue()}`);
      const sent = await postedBody(page, '/api/training-sessions', () => page.getByRole('button', { name: 'Start drill' }).click());
      check(sent.robot === 'wrist', `the drill was started with robot ${sent.robot}`);
      await waitForAttr(page, '#session-summary', 'data-status', (v) => v === 'finished', 'the drill finishes', 90000);
      check(await page.getAttribute('#session-summary', 'data-robot') === 'wrist', 'the session does not show the wrist robot');
      const n = Number(await page.getAttribute('#drill-balls', 'data-balls'));
      check(n === 3, `the drill shows ${n} balls, not 3`);
      await checkBallsCsv({ check, api, server }, page, 3);
      await noHorizontalScroll(page, 'training at 1280×800');
      screenshots.push(await shot(page, 'training-1280x800'));
    });

    await scenario('a real-time match: animated, steered over the WebSocket, stopped', async () => {
      await page.goto(`${server.base}/#/live`);
      const live = page.locator('#view-live');
      const start = live.getByRole('button', { name: 'Start match' });
      await start.waitFor();
      await live.getByLabel('Best of', { exact: true }).selectOption('3');
      await live.getByLabel('Pace', { exact: true }).selectOption('realtime');
      await live.getByLabel('Preset', { exact: true }).selectOption('paper');
      await live.getByLabel('Opponent', { exact: true }).selectOption('intermediate');
      await live.getByLabel('Seed (optional)', { exact: true }).fill('11');
      await live.getByLabel('Robot', { exact: true }).selectOption('paper');
      const sent = await postedBody(page, '/api/matches', () => start.click());
      check(sent.robot === 'paper', `the match was started with robot ${sent.robot}`);
      await page.locator('#live-status').filter({ hasText: 'running' }).waitFor();
      await waitForAttr(page, '#live-top', 'data-animated-frames', (v) => Number(v) > 10, 'the ball animated', 30000);
      screenshots.push(await shot(page, 'live-realtime-1280x800'));
      const steer = page.locator('#view-live section.steer');
      await steer.getByRole('button', { name: 'Add objective' }).click();
      await steer.getByLabel('Match objective 1 weight', { exact: true }).fill('0.3');
      await steer.getByRole('button', { name: 'Apply objectives to this match' }).click();
      await page.locator('#steer-status').filter({ hasText: /applied from rally \d+/ }).waitFor();
      const title = await page.locator('#live-title').textContent();
      const id = title.replace(/^Match /, '').trim();
      check(id !== state.matchId, 'the live view did not follow the new match');
      await waitForAttr(page, '#live-side', 'data-racket', (v) => v !== null, 'the paper robot\'s racket drawn', 30000);
      await live.getByRole('button', { name: 'Stop match' }).click();
      await page.locator('#live-status').filter({ hasText: 'stopped' }).waitFor();
      const m = await api(server.base, 'GET', `/api/matches/${encodeURIComponent(id)}`);
      check(m.json.status === 'stopped' && m.json.pace === 'realtime', `the match is ${m.json.status}, ${m.json.pace}`);
      check(robotOf(m.json.robot) === 'paper', `the stored match's robot is ${JSON.stringify(m.json.robot)}`);
      check(await page.getAttribute('#live-info', 'data-robot') === 'paper', 'the live view does not show the paper robot');
      await checkMatchRacket({ check, api, server }, page, id, 'paper', { stored: false });
    });

    await scenario('history: paging and filters', async () => {
      // five more fast matches, one at a time, so that there are more than five
      for (let i = 0; i < 5; i++) {
        const r = await api(server.base, 'POST', '/api/matches',
          { strategy: 'random', opponent: 'advanced', best_of: 1, pace: 'fast', preset: 'paper', seed: 100 + i }, TOKEN);
        check(r.status === 201, `POST /api/matches answered ${r.status}: ${r.text.slice(0, 200)}`);
        // to its end (about 5 s under ASan): one still running after 30 s was let through
        // before, silently, and played on alongside the next
        let status = 'running';
        for (let t = 0; t < 1200 && status === 'running'; t++) {
          status = (await api(server.base, 'GET', `/api/matches/${r.json.id}`)).json.status;
          if (status === 'running') await new Promise((res) => setTimeout(res, 100));
        }
        check(status === 'finished', `the fast match ${r.json.id} is ${status} after 120 s`);
      }
      await page.goto(`${server.base}/#/history`);
      const history = page.locator('#view-history');
      await history.getByRole('button', { name: 'Clear' }).click();  // the result filter set before
      await history.getByLabel('Per page').selectOption('5');
      await history.getByRole('button', { name: 'Apply filters' }).click();
      // Page 1 as the API pages it, its ids, label and Older read in one evaluation: counting five
      // rows on "page 1" is not enough, for an earlier load's answer (show()'s, with the result
      // filter still set: the five advanced matches if the robot lost them all, no older page)
      // may be drawn first, and read before this Apply's answer replaces it.
      const api1 = (await api(server.base, 'GET', '/api/matches?page_size=5')).json;
      const page1 = { ids: api1.matches.map((m) => String(m.id)), olderDisabled: !api1.next_page_token };
      const first = await historyTable(page, (tb, want) => tb.label === 'page 1' && tb.ids.join() === want.ids.join() &&
        tb.olderDisabled === want.olderDisabled, page1);
      check(first, `page 1 of the history is not the API's ${JSON.stringify(page1)}: ${JSON.stringify(await historyTable(page))}`);
      const older = history.getByRole('button', { name: 'Older →' });
      if (!(await older.isEnabled())) {
        const r = await api(server.base, 'GET', '/api/matches?page_size=5');
        fail(`no older page with 7 matches and 5 per page: the server answers ${r.json.matches.length} matches, next_page_token ${r.json.next_page_token}`);
      }
      await older.click();
      await page.locator('#history-page').filter({ hasText: 'page 2' }).waitFor();
      const second = await page.locator('#history-body tr[data-id]').evaluateAll((rows) => rows.map((r) => r.dataset.id));
      check(second.length === 2, `page 2 has ${second.length} matches, not 2`);
      check(!second.some((id) => first.ids.includes(id)), 'pages 1 and 2 overlap');
      check(await older.isDisabled(), 'an older page after the last');
      await history.getByRole('button', { name: '← Newer' }).click();
      await page.locator('#history-page').filter({ hasText: 'page 1' }).waitFor();
      // the opponent filter
      await history.getByLabel('Opponent').selectOption('advanced');
      await history.getByLabel('Per page').selectOption('20');
      await history.getByRole('button', { name: 'Apply filters' }).click();
      // The filtered table, waited for and read in one evaluation: page 1 before it (five rows, the
      // newest five, the advanced ones) passed the count of five unfiltered; its Older (enabled,
      // two more matches) tells it from the filtered table (all five on a page of 20).
      const advanced = (await api(server.base, 'GET', '/api/matches?page_size=20&opponent=advanced')).json.matches.map((m) => String(m.id));
      check(advanced.length === 5, `the API has ${advanced.length} matches against advanced, not 5`);
      const filtered = await historyTable(page, (tb, want) => tb.ids.join() === want.join() && tb.olderDisabled, advanced);
      check(filtered, `the opponent filter shows ${JSON.stringify(await historyTable(page))}, not the API's ${advanced}`);
      const opponents = filtered.opponents;
      check(opponents.every((o) => o === 'advanced'), `the opponent filter let through ${opponents}`);
      await history.getByLabel('Status').selectOption('stopped');
      await history.getByLabel('Opponent').selectOption('');
      await history.getByRole('button', { name: 'Apply filters' }).click();
      await page.waitForFunction(() => document.querySelectorAll('#history-body tr[data-id]').length === 1);
      // a date range before any match
      await history.getByLabel('Status').selectOption('');
      await history.getByLabel('To').fill('2020-01-01');
      await history.getByRole('button', { name: 'Apply filters' }).click();
      await history.getByText('No matches.').waitFor();
      const today = new Date().toISOString().slice(0, 10);
      await history.getByLabel('From').fill(today);
      await history.getByLabel('To').fill(today);
      await history.getByRole('button', { name: 'Apply filters' }).click();
      await page.waitForFunction(() => document.querySelectorAll('#history-body tr[data-id]').length === 7);
    });

    await scenario('tablet width: no horizontal scrolling on any view', async () => {
      check(state.matchId, 'no match from the earlier scenario');
      const tablet = await openPage(browser, TABLET, problems, 'tablet');
      const p = tablet.page;
      record(p, 'tablet');
      await p.goto(`${server.base}/?token=${TOKEN}#/live`);
      await p.getByRole('status', { name: 'Connection state' }).filter({ hasText: 'live' }).waitFor();
      await noHorizontalScroll(p, 'live at tablet width');
      screenshots.push(await shot(p, 'live-tablet'));
      for (const [route, name] of [['history', 'history'], ['training', 'training'], ['settings', 'settings']]) {
        await p.goto(`${server.base}/#/${route}`);
        await p.waitForLoadState('networkidle');
        await noHorizontalScroll(p, `${name} at tablet width`);
      }
      await p.goto(`${server.base}/#/match/${encodeURIComponent(state.matchId)}`);
      await waitForAttr(p, '#view-match', 'data-loaded', (v) => v === 'true', 'the match page loads');
      await noHorizontalScroll(p, 'match page at tablet width');
      screenshots.push(await shot(p, 'match-tablet'));
      await tablet.context.close();
    });

    // after history's counts (7 matches, 1 stopped): this one adds a stopped match
    await scenario('a camera match from the form: a rate of 0 shows the server\'s error; frames and the estimated path drawn', async () => {
      await eyesRealMatch({ check, api, server, problems, screenshots, waitForAttr, postedBody,
        shot: (p, name) => shot(p, name) }, page);
    });

    await scenario('read-only without a token: banner shown, controls disabled, no write possible', async () => {
      const ro = await openPage(browser, DESKTOP, problems, 'read-only');
      const p = ro.page;
      record(p, 'read-only');
      const writes = [];
      p.on('request', (req) => { if (req.method() !== 'GET' && req.method() !== 'HEAD') writes.push(`${req.method()} ${req.url()}`); });
      await p.goto(`${server.base}/#/live`);
      await p.locator('#readonly-banner').waitFor({ state: 'visible' });
      check(/Read-only/.test(await p.locator('#readonly-banner').textContent()), 'the banner does not say read-only');
      check((await p.getByLabel('Access mode').textContent()).trim() === 'read-only', 'not marked read-only');
      const start = p.locator('#view-live').getByRole('button', { name: 'Start match' });
      await start.waitFor();
      check(await start.isDisabled(), 'Start match is enabled without a token');
      check(await p.locator('#view-live').getByLabel('Best of').isDisabled(), 'the match form is enabled');
      await start.click({ force: true }).catch(() => {});
      await p.goto(`${server.base}/#/settings`);
      const save = p.locator('#view-settings').getByRole('button', { name: 'Save objectives' });
      await save.waitFor();
      check(await save.isDisabled(), 'Save objectives is enabled without a token');
      check(await p.locator('#view-settings').getByRole('button', { name: 'Add objective' }).isDisabled(), 'Add objective is enabled');
      await p.getByRole('button', { name: 'Save parameters' }).waitFor();
      check(await p.getByRole('button', { name: 'Save parameters' }).isDisabled(), 'Save parameters is enabled');
      await save.click({ force: true }).catch(() => {});
      await p.goto(`${server.base}/#/training`);
      const drill = p.getByRole('button', { name: 'Start drill' });
      await drill.waitFor();
      check(await drill.isDisabled(), 'Start drill is enabled without a token');
      // reads still work
      await p.goto(`${server.base}/#/history`);
      await p.getByRole('link', { name: `Open match ${state.matchId}`, exact: true }).waitFor();
      screenshots.push(await shot(p, 'readonly-history'));
      await p.goto(`${server.base}/#/live`);
      await p.locator('#readonly-banner').waitFor({ state: 'visible' });
      screenshots.push(await shot(p, 'readonly-live'));
      check(writes.length === 0, `the read-only page sent writes: ${writes.join(', ')}`);
      // and the server refuses a write without the token
      const r = await api(server.base, 'POST', '/api/matches', { strategy: 'random', opponent: 'beginner', best_of: 1 });
      check(r.status === 401, `POST /api/matches without a token answered ${r.status}`);
      await ro.context.close();
    });

    // After the others (they count matches): the contract's own matches and drill.
    await scenario('API tour: every documented operation, its answers (2xx and problem+json) valid against the OpenAPI document', async () => {
      check(state.contract, 'no contract: the documents did not load');
      state.tour = await apiTour({ check, api, server, TOKEN }, state.contract);
    });
    await scenario('WebSocket: every message type of the AsyncAPI document sent by the server, every frame valid', async () => {
      check(state.contract && state.tour, 'no contract or no API tour');
      await wsTour({ check, api, server, TOKEN }, state.contract, page, state.tour.matchId);
      const v = contractVerdict({ check }, state.contract);
      console.log(`     contract: ${v.operations} operations called, ${v.answers} answers and ${v.frames} WebSocket frames ` +
        `valid, all ${v.messages} message types seen, ${v.schemas} schemas compiled`);
    });

    await scenario('no console errors, warnings or page errors', async () => {
      check(problems.length === 0, problems.join('\n'));
    });
    await coach.context.close();
  } catch (err) {
    results.push({ name: 'set-up', ok: false, err });
    console.log(`FAIL set-up: ${err && err.stack ? err.stack : err}`);
  } finally {
    if (browser) await browser.close().catch(() => {});
    await stopServer(server).catch(() => {});
    if (!args.keep) rmSync(dir, { recursive: true, force: true });
  }
  for (const s of screenshots) console.log(`screenshot: ${s}`);
  const passed = results.filter((r) => r.ok).length;
  const failed = results.length - passed;
  console.log(`${passed} passed, ${failed} failed`);
  process.exitCode = failed === 0 && passed > 0 ? 0 : 1;
}

main();
