// The contract (issue 18): the server's answers and WebSocket messages checked against its own
// documents, /api/openapi.json (OpenAPI 3.1) and /api/asyncapi.json (AsyncAPI 3.0), with a real
// JSON Schema 2020-12 validator (ajv, strict). Three parts:
//   - loadContract: both documents fetched, every component schema and every operation's
//     request and response schema compiled (strict mode: an unknown keyword or a type clash in
//     a schema is an error), and a self-check that the validator rejects broken bodies;
//   - apiTour: every documented operation called, its successes and a few errors (400, 401,
//     403, 404, 409, 412 problem+json), each answer validated against the schema documented
//     for its status; and every operation of the document must have been called;
//   - a WebSocket recorder for the pages (every frame they send and receive validated against
//     the AsyncAPI message of its "type") and wsTour, a socket of its own in the coach's page
//     that makes the server send every message the AsyncAPI document names.
// A failure names the operation (or the message), the instance location and the schema's
// message. Each function takes `t`, the runner's helpers: { check, api, server, TOKEN }.
import Ajv2020 from 'ajv/dist/2020.js';
import addFormats from 'ajv-formats';

const OPENAPI_ID = 'https://pingpong.invalid/api/openapi.json';
const ASYNCAPI_ID = 'https://pingpong.invalid/api/asyncapi.json';

// "#/components/schemas/X" of the document `id` → an absolute reference.
function absolute(id, ref) {
  return ref.startsWith('#') ? id + ref : ref;
}

function describe(errors) {
  return (errors || []).slice(0, 8).map((e) =>
    `at ${e.instancePath || '(root)'}: ${e.message}${e.params && e.params.additionalProperty ? ` "${e.params.additionalProperty}"` : ''}` +
    `${e.params && e.params.allowedValues ? ` ${JSON.stringify(e.params.allowedValues)}` : ''} (schema ${e.schemaPath})`).join('; ');
}

export async function loadContract(t) {
  const openapi = await t.api(t.server.base, 'GET', '/api/openapi.json');
  const asyncapi = await t.api(t.server.base, 'GET', '/api/asyncapi.json');
  t.check(openapi.status === 200 && openapi.json && openapi.json.openapi === '3.1.0', `GET /api/openapi.json: ${openapi.status}`);
  t.check(asyncapi.status === 200 && asyncapi.json && asyncapi.json.asyncapi === '3.0.0', `GET /api/asyncapi.json: ${asyncapi.status}`);
  // Strict, but for strictRequired: it cannot see that a PlanAnswer's then / else require members
  // of the schema they apply to (contract_test checks every "required" names a property).
  const ajv = new Ajv2020({ strict: true, strictRequired: false, allErrors: true, allowUnionTypes: true });
  addFormats(ajv);
  // The documents' components are the schemas' home: "#/components/schemas/X" resolves in them.
  ajv.addKeyword({ keyword: 'components', schemaType: 'object' });
  ajv.addSchema({ $id: OPENAPI_ID, components: { schemas: openapi.json.components.schemas } });
  ajv.addSchema({ $id: ASYNCAPI_ID, components: { schemas: asyncapi.json.components.schemas } });
  const compiled = new Map();
  const validator = (id, schema, where) => {
    const key = id + JSON.stringify(schema);
    if (!compiled.has(key)) {
      const s = schema.$ref ? { $ref: absolute(id, schema.$ref) } : schema;
      try {
        compiled.set(key, ajv.compile(s));
      } catch (err) {
        throw new Error(`${where}: the schema does not compile: ${err.message}`);
      }
    }
    return compiled.get(key);
  };
  // (c) every component of both documents, every operation's schemas, every message's payload
  let schemas = 0;
  for (const [id, doc] of [[OPENAPI_ID, openapi.json], [ASYNCAPI_ID, asyncapi.json]]) {
    for (const name of Object.keys(doc.components.schemas)) {
      validator(id, { $ref: `#/components/schemas/${name}` }, `${id} #/components/schemas/${name}`);
      schemas++;
    }
  }
  for (const [p, item] of Object.entries(openapi.json.paths)) {
    for (const [method, op] of Object.entries(item)) {
      const where = `${method.toUpperCase()} ${p}`;
      for (const param of op.parameters || []) validator(OPENAPI_ID, param.schema, `${where} parameter ${param.name}`);
      const body = op.requestBody && op.requestBody.content['application/json'];
      if (body) validator(OPENAPI_ID, body.schema, `${where} request body`);
      for (const [status, res] of Object.entries(op.responses)) {
        for (const media of Object.values(res.content || {})) validator(OPENAPI_ID, media.schema, `${where} ${status}`);
      }
    }
  }
  const messages = new Map();  // "type" → { name, validate, direction }
  const received = new Set(asyncapi.json.operations.sendServerMessage.messages.map((m) => m.$ref.split('/').pop()));
  for (const [name, message] of Object.entries(asyncapi.json.components.messages)) {
    const validate = validator(ASYNCAPI_ID, message.payload, `AsyncAPI message ${name}`);
    messages.set(name, { name, validate, fromServer: received.has(name) });
  }

  const contract = {
    openapi: openapi.json,
    asyncapi: asyncapi.json,
    schemas,
    called: new Set(),   // "get /api/health", … : the operations the tour has called
    seen: new Set(),     // the WebSocket message types validated
    failures: [],        // every validation failure, to be reported at the end
    answers: 0,          // HTTP answers validated
    frames: 0,           // WebSocket frames validated
    // The operation of a concrete path: "/api/matches/12/rallies" → "/api/matches/{id}/rallies".
    operation(method, target) {
      const path = target.split('?')[0];
      for (const [pattern, item] of Object.entries(this.openapi.paths)) {
        const re = new RegExp('^' + pattern.replace(/\{[^}]+\}/g, '[^/]+').replace(/\./g, '\\.') + '$');
        if (re.test(path) && item[method.toLowerCase()]) return { pattern, op: item[method.toLowerCase()] };
      }
      return null;
    },
    // The error text when `body` (with `status`, `type`) is not what the document says the
    // operation answers, or null.
    responseProblem(method, target, status, type, body) {
      const found = this.operation(method, target);
      if (!found) return `${method} ${target}: no such operation in the OpenAPI document`;
      const where = `${method} ${found.pattern} → ${status}`;
      const res = found.op.responses[String(status)] || (status >= 500 ? found.op.responses.default : null);
      if (!res) return `${where}: the status is not documented (documented: ${Object.keys(found.op.responses).join(', ')})`;
      if (!res.content) return body === null || body === undefined ? null : `${where}: a body where none is documented`;
      const media = (type || '').split(';')[0].trim();
      if (!res.content[media]) return `${where}: content type ${type} is not documented (${Object.keys(res.content).join(', ')})`;
      if (media === 'text/csv') return null;
      const validate = validator(OPENAPI_ID, res.content[media].schema, where);
      return validate(body) ? null : `${where}: ${describe(validate.errors)}`;
    },
    // Validates one answer; records a failure. Returns true when valid.
    checkResponse(method, target, res) {
      const found = this.operation(method, target);
      if (found) this.called.add(`${method.toLowerCase()} ${found.pattern}`);
      const problem = this.responseProblem(method, target, res.status, res.type, res.json);
      this.answers++;
      if (problem) this.failures.push(problem);
      return !problem;
    },
    // The error text when a WebSocket message is not its AsyncAPI message, or null.
    messageProblem(text, direction) {
      let msg;
      try { msg = JSON.parse(text); } catch { return `a ${direction} WebSocket frame that is not JSON: ${text.slice(0, 80)}`; }
      const m = msg && messages.get(msg.type);
      if (!m) return `a ${direction} WebSocket message of undocumented type ${JSON.stringify(msg && msg.type)}`;
      if (m.fromServer !== (direction === 'received')) return `the ${direction} message ${msg.type} goes the other way in the AsyncAPI document`;
      return m.validate(msg) ? null : `WebSocket ${direction} ${msg.type}: ${describe(m.validate.errors)}`;
    },
    checkMessage(text, direction, where) {
      const problem = this.messageProblem(text, direction);
      this.frames++;
      if (problem) this.failures.push(`${where}: ${problem}`);
      else this.seen.add(JSON.parse(text).type);
      return !problem;
    },
  };
  selfCheck(t, contract);
  return contract;
}

// The validator is not a rubber stamp: deliberately wrong bodies fail, with the location.
function selfCheck(t, c) {
  const strike = {
    index: 0, serve: false, incoming: { observed: null, truth: null, lead_time: 0.5 }, target: [0, 0.8],
    objectives: [], feasible: true, reason: null, time: 0.1, racket_velocity: [0, 1, 0], racket_angles: [0, 0],
    predicted_landing: [0, 0.8], world_landing: null, error: null, predicted_error: 0.01, cost: 0.1,
    evaluations: 10, plan_time: 0.001, replanned: false, frames: 0, plans: 1, estimate_error: null,
    hit: true, miss: null, on_opponent_half: true,
  };
  const rally = { index: 0, game: 0, server: 'robot', winner: 'robot', reason: 'net', detail: '', score: [1, 0],
    strategy: 'random', params: { margin: 0.1 }, objectives: null, strikes: [strike] };
  const good = { rallies: [rally], next_page_token: null };
  const rallies = (body) => c.responseProblem('GET', '/api/matches/1/rallies', 200, 'application/json', body);
  t.check(rallies(good) === null, `self-check: a good rally list fails: ${rallies(good)}`);
  const clone = () => JSON.parse(JSON.stringify(good));
  const cases = [
    ['a string for a boolean', (b) => { b.rallies[0].strikes[0].hit = 'true'; }, '/rallies/0/strikes/0/hit'],
    ['"miss": "none"', (b) => { b.rallies[0].strikes[0].miss = 'none'; }, '/rallies/0/strikes/0/miss'],
    ['a member missing', (b) => { delete b.rallies[0].winner; }, '/rallies/0'],
    ['an undocumented member', (b) => { b.rallies[0].extra = 1; }, '/rallies/0'],
    ['a short vector', (b) => { b.rallies[0].strikes[0].target = [0]; }, '/rallies/0/strikes/0/target'],
  ];
  for (const [what, spoil, at] of cases) {
    const b = clone();
    spoil(b);
    const problem = rallies(b);
    t.check(problem !== null && problem.includes(`at ${at}`), `self-check: ${what} is not caught at ${at}: ${problem}`);
  }
  const bad = c.messageProblem(JSON.stringify({ type: 'point', match: 1, seq: -1, payload: {} }), 'received');
  t.check(bad && bad.includes('/seq'), `self-check: a point event with seq -1 passes: ${bad}`);
  t.check(c.messageProblem('{"type": "subscribe", "match": 0}', 'sent'), 'self-check: subscribe to match 0 passes');
}

// ---- (a) the API tour ----

async function call(t, c, method, target, { body, token, headers, expect } = {}) {
  const h = { Accept: 'application/json', ...(headers || {}) };
  if (body !== undefined) h['Content-Type'] = 'application/json';
  if (token) h.Authorization = `Bearer ${token}`;
  const res = await fetch(t.server.base + target, {
    method, headers: h, body: body === undefined ? undefined : (typeof body === 'string' ? body : JSON.stringify(body)),
  });
  const text = await res.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch { json = null; }
  const out = { status: res.status, type: res.headers.get('content-type'), json, text, etag: res.headers.get('etag') };
  if (expect !== undefined) {
    t.check(out.status === expect, `${method} ${target}: ${out.status}, not ${expect}: ${text.slice(0, 300)}`);
  }
  c.checkResponse(method, target, out);
  return out;
}

async function untilOver(t, c, target) {
  for (let i = 0; i < 600; i++) {
    const r = await call(t, c, 'GET', target, { expect: 200 });
    if (r.json.status !== 'running') return r.json;
    await new Promise((res) => setTimeout(res, 100));
  }
  throw new Error(`${target} still running after 60 s`);
}

export async function apiTour(t, c) {
  const T = t.TOKEN;
  const ball = { position: [0.0, -0.5, 0.2], velocity: [0.0, -4.0, 1.0], spin: [0, 0, 0] };
  await call(t, c, 'GET', '/api/health', { expect: 200 });
  await call(t, c, 'GET', '/api/health?x=1', { expect: 400 });
  await call(t, c, 'GET', '/api/openapi.json', { expect: 200 });
  await call(t, c, 'GET', '/api/asyncapi.json', { expect: 200 });
  // plan: feasible with the robot's motion, with the world's compensation, infeasible, errors
  const plan = await call(t, c, 'POST', '/api/plan', { expect: 200,
    body: { ball, target: [0, 0.8], racket: { position: [0, -1.2, 0.3] }, objectives: [{ quantity: 'spin', weight: 1 }] } });
  t.check(plan.json.feasible && plan.json.motion, 'the plan with a racket state has no motion');
  await call(t, c, 'POST', '/api/plan', { expect: 200, body: { ball, target: [0, 0.8], compensate: true, robot: 'wrist' } });
  const fast = await call(t, c, 'POST', '/api/plan', { expect: 200,
    body: { ball: { position: [0, -0.5, 0.2], velocity: [0, 40, 1] }, target: [0, 0.8], racket: { position: [0, -1.2, 0.3] } } });
  t.check(fast.json.feasible === false && fast.json.reason, 'the fast ball is planned feasible');
  await call(t, c, 'POST', '/api/plan', { expect: 200,
    body: { ball, target: [0, 0.8], robot: { base: 'paper', max_velocity: [0.1, 0.1, 0.1] }, racket: { position: [0, -1.2, 0.3] } } });
  const badPlan = await call(t, c, 'POST', '/api/plan', { expect: 400, body: { ball: { position: [0, 0], velocity: [0, 1, 0] }, target: [0, 1] } });
  t.check(badPlan.json.field === 'ball.position', `the bad plan's field is ${badPlan.json.field}`);
  await call(t, c, 'POST', '/api/plan', { expect: 400, body: '{not json' });
  await call(t, c, 'POST', '/api/plan', { expect: 403,
    body: { ball, target: [0, 0.8], planner: { swarm: 1000, iterations: 1000 } } });
  // simulate
  await call(t, c, 'POST', '/api/simulate', { expect: 200, body: { ball: { position: [0, -0.5, 0.3], velocity: [0, 3, 1] }, duration: 1 } });
  await call(t, c, 'POST', '/api/simulate', { expect: 200,
    body: { ball: { position: [0, -0.5, 0.3], velocity: [0, 3, 1] }, model: 'world', world: { integrator: 'rk4', step: 0.001 }, times: [0, 0.1, 0.5] } });
  await call(t, c, 'POST', '/api/simulate', { expect: 400, body: { ball: { position: [0, -0.5, 0.3], velocity: [0, 3, 1] }, duration: -1 } });
  // robots, strategies, objectives (ETag, If-Match, If-None-Match)
  await call(t, c, 'GET', '/api/robots', { expect: 200 });
  await call(t, c, 'GET', '/api/strategies', { expect: 200 });
  const strategy = await call(t, c, 'GET', '/api/strategies/random', { expect: 200 });
  await call(t, c, 'GET', '/api/strategies/no-such-strategy', { expect: 404 });
  await call(t, c, 'GET', '/api/strategies/random', { expect: 304, headers: { 'If-None-Match': strategy.etag } });
  const config = { params: strategy.json.config };
  await call(t, c, 'PUT', '/api/strategies/random/config', { expect: 401, body: config });
  await call(t, c, 'PUT', '/api/strategies/random/config', { expect: 403, body: config, token: 'wrong-token-wrong-token' });
  await call(t, c, 'PUT', '/api/strategies/random/config', { expect: 200, body: config, token: T, headers: { 'If-Match': strategy.etag } });
  await call(t, c, 'PUT', '/api/strategies/random/config', { expect: 400, body: { params: { bogus: 1 } }, token: T });
  await call(t, c, 'PUT', '/api/strategies/no-such-strategy/config', { expect: 404, body: config, token: T });
  const objectives = await call(t, c, 'GET', '/api/objectives', { expect: 200 });
  await call(t, c, 'PUT', '/api/objectives', { expect: 200, token: T, headers: { 'If-Match': objectives.etag },
    body: { objectives: objectives.json.objectives } });
  await call(t, c, 'PUT', '/api/objectives', { expect: 412, token: T, headers: { 'If-Match': '"0000000000000000"' },
    body: { objectives: [] } });
  await call(t, c, 'PUT', '/api/objectives', { expect: 400, token: T, body: { objectives: [{ quantity: 'speed', weight: 1 }] } });
  // a fast match, to its end; a realtime one, stopped
  const started = await call(t, c, 'POST', '/api/matches', { expect: 201, token: T,
    body: { strategy: 'corner', opponent: 'intermediate', best_of: 1, seed: 7, sensing: 'camera' } });
  const id = started.json.id;
  await call(t, c, 'POST', '/api/matches', { expect: 401, body: { strategy: 'corner', opponent: 'beginner' } });
  await call(t, c, 'POST', '/api/matches', { expect: 400, token: T, body: { strategy: 'corner', opponent: 'beginner', best_of: 4 } });
  await call(t, c, 'POST', '/api/matches', { expect: 400, token: T, body: { strategy: 'nope', opponent: 'beginner' } });
  await untilOver(t, c, `/api/matches/${id}`);
  await call(t, c, 'GET', `/api/matches/${id}`, { expect: 200 });
  await call(t, c, 'GET', '/api/matches/999999', { expect: 404 });
  await call(t, c, 'GET', '/api/matches/abc', { expect: 404 });
  await call(t, c, 'GET', '/api/matches', { expect: 200 });
  await call(t, c, 'GET', '/api/matches?page_size=1&status=finished&strategy=corner', { expect: 200 });
  await call(t, c, 'GET', '/api/matches?status=bogus', { expect: 400 });
  const csv = await call(t, c, 'GET', '/api/matches?format=csv', { expect: 200 });
  t.check(/^text\/csv/.test(csv.type), `the matches CSV is ${csv.type}`);
  await call(t, c, 'GET', '/api/matches', { expect: 406, headers: { Accept: 'image/png' } });
  const rallies = await call(t, c, 'GET', `/api/matches/${id}/rallies?page_size=200`, { expect: 200 });
  t.check(rallies.json.rallies.length > 0, 'the finished match has no rallies');
  await call(t, c, 'GET', `/api/matches/${id}/rallies?page_size=0`, { expect: 400 });
  await call(t, c, 'GET', '/api/matches/999999/rallies', { expect: 404 });
  await call(t, c, 'GET', `/api/matches/${id}/strikes?page_size=5`, { expect: 200 });
  await call(t, c, 'GET', `/api/matches/${id}/strikes?format=csv`, { expect: 200 });
  await call(t, c, 'GET', `/api/matches/${id}/strikes?format=csv&page_size=5`, { expect: 400 });
  const events = await call(t, c, 'GET', `/api/matches/${id}/events?page_size=200`, { expect: 200 });
  t.check(events.json.events.length > 0, 'the finished match has no stored events');
  await call(t, c, 'GET', `/api/matches/${id}/events?rally=0`, { expect: 200 });
  await call(t, c, 'GET', `/api/matches/${id}/events?page_token=%zz`, { expect: 400 });
  await call(t, c, 'GET', '/api/matches/999999/events', { expect: 404 });
  await call(t, c, 'POST', `/api/matches/${id}/stop`, { expect: 409, token: T });
  await call(t, c, 'POST', '/api/matches/999999/stop', { expect: 404, token: T });
  const realtime = await call(t, c, 'POST', '/api/matches', { expect: 201, token: T,
    body: { strategy: 'random', opponent: 'beginner', best_of: 1, pace: 'realtime', sensing: 'state', robot: 'paper' } });
  await call(t, c, 'POST', `/api/matches/${realtime.json.id}/stop`, { expect: 200, token: T });
  // a drill, to its end
  const drill = { name: 'contract', balls: [{ placement: [0.1, -0.6], speed: 6, spin: 'topspin', repeat: 3 }] };
  const session = await call(t, c, 'POST', '/api/training-sessions', { expect: 201, token: T,
    body: { drill, strategy: 'random', seed: 5, preset: 'paper' } });
  await call(t, c, 'POST', '/api/training-sessions', { expect: 400, token: T, body: { drill: { balls: [] }, strategy: 'random' } });
  await untilOver(t, c, `/api/training-sessions/${session.json.id}`);
  await call(t, c, 'GET', '/api/training-sessions', { expect: 200 });
  await call(t, c, 'GET', '/api/training-sessions?page_token=%zz', { expect: 400 });
  await call(t, c, 'GET', '/api/training-sessions/999999', { expect: 404 });
  await call(t, c, 'GET', `/api/training-sessions/${session.json.id}/balls`, { expect: 200 });
  await call(t, c, 'GET', '/api/training-sessions/999999/balls', { expect: 404 });
  // statistics
  await call(t, c, 'GET', '/api/stats', { expect: 200 });
  await call(t, c, 'GET', '/api/stats?by=strategy', { expect: 200 });
  await call(t, c, 'GET', '/api/stats?by=weather', { expect: 400 });
  // every request body is closed as documented: an unknown member is a 400 naming it
  const bodies = {
    '/api/plan': { ball, target: [0, 0.8] },
    '/api/simulate': { ball },
    '/api/strategies/random/config': { params: {} },
    '/api/objectives': { objectives: [] },
    '/api/matches': { strategy: 'random', opponent: 'beginner' },
    '/api/training-sessions': { drill, strategy: 'random' },
  };
  for (const [p, item] of Object.entries(c.openapi.paths)) {
    for (const [method, op] of Object.entries(item)) {
      if (!op.requestBody) continue;
      const target = p.replace('{name}', 'random');
      t.check(bodies[target], `no body to try for ${method.toUpperCase()} ${p}`);
      const r = await call(t, c, method.toUpperCase(), target, { expect: 400, token: T, body: { ...bodies[target], bogus_member: 1 } });
      t.check(r.json.field === 'bogus_member', `${method.toUpperCase()} ${p} with an unknown member: field ${r.json.field}`);
    }
  }
  return { matchId: id };
}

// ---- (b) the WebSocket ----

// wsTour's messages sent on purpose against the protocol: they must fail validation instead.
function deliberatelyBad(text) {
  return BAD_MESSAGES.includes(text) || text.includes('"weight":-1');
}

// Records and validates every frame of `page`'s WebSockets (the dashboard's and wsTour's), and
// every answer of the API the page fetches.
export function recordWebSockets(c, page, label) {
  page.on('response', async (res) => {
    const url = new URL(res.url());
    if (!url.pathname.startsWith('/api/')) return;
    const method = res.request().method();
    let text = '';
    try { text = await res.text(); } catch { return; }  // gone with a navigation: nothing to check
    let json = null;
    try { json = text ? JSON.parse(text) : null; } catch { json = null; }
    const out = { status: res.status(), type: res.headers()['content-type'] || '', json };
    if (method === 'HEAD' || out.status === 304) return;
    const problem = c.responseProblem(method, url.pathname + url.search, out.status, out.type, json);
    c.answers++;
    if (problem) c.failures.push(`${label} page: ${problem}`);
  });
  page.on('websocket', (ws) => {
    ws.on('framereceived', (f) => c.checkMessage(String(f.payload), 'received', `${label} ${ws.url()}`));
    ws.on('framesent', (f) => {
      const text = String(f.payload);
      if (deliberatelyBad(text)) {
        const problem = c.messageProblem(text, 'sent');
        if (!problem) c.failures.push(`${label}: the deliberately bad ${text} passes the AsyncAPI document`);
      } else {
        c.checkMessage(text, 'sent', `${label} ${ws.url()}`);
      }
    });
  });
}

// The messages wsTour sends against the protocol (each answered with an error frame).
export const BAD_MESSAGES = [
  '{"type": "subscribe", "match": 0}',
  '{"type": "dance", "match": 1}',
  '{"type": "subscribe", "match": "all", "colour": "red"}',
];

// In the coach's page (recorded by recordWebSockets): a socket of its own that subscribes to
// a finished match (its stored match_over, no seq) and to a realtime match it steers (ack,
// objectives_changed, strategy_changed), sends bad messages (error), unsubscribes; the match is
// then stopped (match_over). Every message type of the AsyncAPI document must have been seen.
export async function wsTour(t, c, page, finishedId) {
  const T = t.TOKEN;
  const live = await call(t, c, 'POST', '/api/matches', { expect: 201, token: T,
    body: { strategy: 'random', opponent: 'beginner', best_of: 3, pace: 'realtime', sensing: 'camera', seed: 3 } });
  const liveId = live.json.id;
  const got = await page.evaluate(async ({ url, token, finishedId, liveId, bad }) => {
    const ws = new WebSocket(url);
    const frames = [];
    const waiters = [];
    ws.onmessage = (e) => {
      const m = JSON.parse(e.data);
      frames.push(m);
      for (const w of waiters.splice(0)) w();
    };
    const until = async (pred, ms = 20000) => {
      const end = Date.now() + ms;
      while (!frames.some(pred)) {
        if (Date.now() > end) throw new Error('timed out; got ' + frames.map((f) => f.type).join(','));
        await new Promise((r) => { waiters.push(r); setTimeout(r, 200); });
      }
    };
    await new Promise((r, j) => { ws.onopen = r; ws.onerror = j; });
    ws.send(JSON.stringify({ type: 'subscribe', match: finishedId, token }));
    await until((m) => m.type === 'match_over' && m.match === finishedId);
    ws.send(JSON.stringify({ type: 'subscribe', match: liveId }));
    await until((m) => m.type === 'ball_incoming' && m.match === liveId);
    ws.send(JSON.stringify({ type: 'set_objectives', match: liveId, payload: { objectives: [{ quantity: 'spin', goal: 'max', weight: 0.2 }] } }));
    ws.send(JSON.stringify({ type: 'set_strategy', match: liveId, payload: { strategy: 'corner' } }));
    await until((m) => m.type === 'strategy_changed');
    await until((m) => m.type === 'objectives_changed');
    for (const text of bad) ws.send(text);
    ws.send(JSON.stringify({ type: 'set_objectives', match: liveId, payload: { objectives: [{ quantity: 'spin', weight: -1 }] } }));
    await until(() => frames.filter((m) => m.type === 'error').length >= bad.length + 1);
    ws.send(JSON.stringify({ type: 'unsubscribe', match: finishedId }));
    await until((m) => m.type === 'unsubscribed');
    return { types: frames.map((m) => m.type), errors: frames.filter((m) => m.type === 'error').map((m) => m.payload) };
  }, { url: t.server.base.replace(/^http/, 'ws') + '/ws', token: T, finishedId, liveId, bad: BAD_MESSAGES });
  t.check(got.errors.some((e) => e.field === 'payload.objectives[0].weight'), `no error naming the weight: ${JSON.stringify(got.errors)}`);
  for (const type of ['subscribed', 'match_over', 'ack', 'objectives_changed', 'strategy_changed', 'error', 'unsubscribed']) {
    t.check(got.types.includes(type), `the socket got no ${type}: ${[...new Set(got.types)].join(', ')}`);
  }
  await call(t, c, 'POST', `/api/matches/${liveId}/stop`, { expect: 200, token: T });
  await new Promise((r) => setTimeout(r, 500));  // its match_over, validated as it comes
  return got;
}

// The end: every operation called, every message seen, no failure.
export function contractVerdict(t, c) {
  const operations = [];
  for (const [p, item] of Object.entries(c.openapi.paths)) for (const m of Object.keys(item)) operations.push(`${m} ${p}`);
  const uncalled = operations.filter((o) => !c.called.has(o));
  const unseen = Object.keys(c.asyncapi.components.messages).filter((m) => !c.seen.has(m));
  t.check(c.failures.length === 0, `${c.failures.length} answers or messages break the documents:\n` +
    [...new Set(c.failures)].slice(0, 30).join('\n'));
  t.check(uncalled.length === 0, `operations the tour never called: ${uncalled.join(', ')}`);
  t.check(unseen.length === 0, `WebSocket messages never seen: ${unseen.join(', ')}`);
  return { operations: operations.length, messages: c.seen.size, schemas: c.schemas, answers: c.answers, frames: c.frames };
}
