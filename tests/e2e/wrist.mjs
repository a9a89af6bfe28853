// The e2e checks of the wrist robot's dashboard part (MODEL.md §8, issue 15): the racket's
// geometry (web/js/racket.js) and its drawing (TableView.racket) in the page, the live view on
// synthetic events (a mocked /ws), and helpers for the scenarios against the real server that
// run.mjs runs. Each function takes `t`, the runner's helpers: { check, fail, shot, openPage,
// waitForAttr, server, problems, screenshots, TOKEN, TABLET }.

const DEG = Math.PI / 180;

export function normal(psi, theta) {
  return [Math.sin(psi) * Math.cos(theta), Math.cos(psi) * Math.cos(theta), Math.sin(theta)];
}

const close = (a, b, eps = 1e-6) => Math.abs(a - b) <= eps;

// A drawn racket (the data-racket of a live canvas, or TableView.racket's answer) against the
// normal it was drawn with: a segment of 2 × 7.5 cm through `centre` (when given),
// perpendicular to the normal's projection on the view's plane.
export function checkSegment(t, kind, g, n, what, centre = null) {
  const [a, b] = g.world;
  const d = [b[0] - a[0], b[1] - a[1]];
  const len = Math.hypot(d[0], d[1]);
  t.check(close(len, 0.15, 1e-5), `${what}: the ${kind} segment is ${len} m long, not 0.15 m`);
  const p = kind === 'top' ? [n[0], n[1]] : [n[1], n[2]];
  const dot = (d[0] * p[0] + d[1] * p[1]) / (len * Math.hypot(p[0], p[1]));
  t.check(Math.abs(dot) < 1e-5, `${what}: the ${kind} segment is not perpendicular to the normal (cos ${dot})`);
  if (centre) {
    const c = kind === 'top' ? [centre[0], centre[1]] : [centre[1], centre[2]];
    t.check(close((a[0] + b[0]) / 2, c[0], 1e-5) && close((a[1] + b[1]) / 2, c[1], 1e-5),
      `${what}: the ${kind} segment is centred at ${[(a[0] + b[0]) / 2, (a[1] + b[1]) / 2]}, not at ${c}`);
  }
}

// racket.js and catalog.js's robot list, imported into the page.
export async function racketUnits(t, page) {
  const r = await page.evaluate(async () => {
    const m = await import('/js/racket.js');
    const cat = await import('/js/catalog.js');
    const c = [0.1, -1.3, 0.25];
    const d30 = Math.PI / 6;
    return {
      radius: m.RACKET_RADIUS,
      paper: m.racketOf({}),
      paperOld: m.racketOf({ racket_angles: null, racket_normal: 'x' }),
      fromAngles: m.racketOf({ racket_angles: [0.3, -0.2] }),
      fromNormal: m.racketOf({ racket_normal: [0, 2, 0], racket_angles: [0, 0] }),
      badLength: m.racketOf({ racket_normal: [0, 1], racket_angles: [0.1] }),
      paperTop: m.racketSegment(c, [0, 1, 0], 'top'),
      paperSide: m.racketSegment(c, [0, 1, 0], 'side'),
      yawTop: m.racketSegment(c, m.normalFromAngles(d30, 0), 'top'),
      yawSide: m.racketSegment(c, m.normalFromAngles(d30, 0), 'side'),
      pitchTop: m.racketSegment(c, m.normalFromAngles(0, d30), 'top'),
      pitchSide: m.racketSegment(c, m.normalFromAngles(0, d30), 'side'),
      both: m.normalFromAngles(0.4, -0.3),
      back: m.anglesFromNormal(m.normalFromAngles(0.4, -0.3)),
      text: m.anglesText([d30, -0.1]),
      textZero: m.anglesText([0, -1e-9]),
      textNone: m.anglesText(undefined),
      names: [m.robotName('wrist'), m.robotName({ name: 'paper', wrist: null }), m.robotName(null), m.robotName({})],
      robots404: cat.parseRobots(null).map((x) => x.name),
      robotsShaped: cat.parseRobots({ robots: [{ name: 'paper', description: {} }, { name: 'wrist', description: { wrist: { yaw: { limit: 0.5236 } } } }, 'paper', 7] }),
      robotsBare: cat.parseRobots(['wrist', { name: 'custom' }]).map((x) => x.name),
      robotsFlat: cat.parseRobots({ robots: [{ name: 'paper', base: 'paper' }, { name: 'wrist', base: 'wrist', wrist: { yaw: { limit: 0.5236 }, pitch: { limit: 0.4363 } } }],
        defaults: { match: 'wrist' } }).map((x) => cat.robotHint(x)),
      hint: cat.robotHint({ name: 'wrist', description: { wrist: { yaw: { limit: 0.5236 }, pitch: { limit: 0.3491 } } } }),
    };
  });
  const { check } = t;
  check(r.radius === 0.075, `the racket radius is ${r.radius}`);
  for (const [k, v] of [['paper', r.paper], ['paperOld', r.paperOld], ['badLength', r.badLength]]) {
    check(v.source === 'paper' && v.normal.join() === '0,1,0' && v.angles === null, `${k}: ${JSON.stringify(v)} is not the paper's racket`);
  }
  const n = normal(0.3, -0.2);
  check(r.fromAngles.source === 'angles' && r.fromAngles.normal.every((v, i) => close(v, n[i])), `racket_angles [0.3, −0.2] gave ${JSON.stringify(r.fromAngles)}`);
  check(r.fromNormal.source === 'normal' && r.fromNormal.normal.join() === '0,1,0', `racket_normal [0, 2, 0] gave ${JSON.stringify(r.fromNormal)}`);
  // the paper's face: across the table from above (along x), upright from the side (along z)
  const near = (p, q) => p.every((v, i) => close(v, q[i]));
  check(near(r.paperTop.a, [0.025, -1.3, 0.25]) && near(r.paperTop.b, [0.175, -1.3, 0.25]), `paper from above: ${JSON.stringify(r.paperTop)}`);
  check(near(r.paperSide.a, [0.1, -1.3, 0.325]) && near(r.paperSide.b, [0.1, -1.3, 0.175]), `paper from the side: ${JSON.stringify(r.paperSide)}`);
  check(near(r.paperTop.tip, [0.1, -1.18, 0.25]), `paper's normal arrow: ${JSON.stringify(r.paperTop.tip)}`);
  // a 30° yaw turns the segment from above by 30° about z and leaves the side view upright
  const ang = (s, i, j) => Math.atan2(s.b[j] - s.a[j], s.b[i] - s.a[i]);
  const yawTurn = Math.abs(Math.atan(Math.tan(ang(r.yawTop, 0, 1))));
  check(close(yawTurn, 30 * DEG), `a 30° yaw turns the face by ${yawTurn / DEG}° from above`);
  check(close(r.yawSide.a[1], r.yawSide.b[1]) && close(Math.abs(r.yawSide.a[2] - r.yawSide.b[2]), 0.15), `a yaw tilted the face from the side: ${JSON.stringify(r.yawSide)}`);
  // a 30° pitch tilts it from the side by 30° from upright, its top end back towards −y, and
  // leaves the view from above along x
  const top = r.pitchSide.a[2] > r.pitchSide.b[2] ? r.pitchSide.a : r.pitchSide.b;
  const bottom = top === r.pitchSide.a ? r.pitchSide.b : r.pitchSide.a;
  const lean = Math.atan2(bottom[1] - top[1], top[2] - bottom[2]);
  check(close(lean, 30 * DEG), `a 30° pitch leans the face by ${lean / DEG}° from upright (top end to −y positive)`);
  check(close(r.pitchTop.a[1], r.pitchTop.b[1]) && close(Math.abs(r.pitchTop.a[0] - r.pitchTop.b[0]), 0.15), `a pitch turned the face from above: ${JSON.stringify(r.pitchTop)}`);
  check(close(r.pitchSide.tip[2] - 0.25, 0.12 * Math.sin(30 * DEG)), `the pitched normal arrow does not point up: ${JSON.stringify(r.pitchSide.tip)}`);
  const nb = normal(0.4, -0.3);
  check(r.both.every((v, i) => close(v, nb[i], 1e-12)) && close(r.back[0], 0.4, 1e-12) && close(r.back[1], -0.3, 1e-12),
    `n(0.4, −0.3) = ${r.both}, back to ${r.back}`);
  for (const [s, kind] of [[r.yawTop, 'top'], [r.yawSide, 'side'], [r.pitchTop, 'top'], [r.pitchSide, 'side']]) {
    const plane = (p) => (kind === 'top' ? [p[0], p[1]] : [p[1], p[2]]);
    const nn = [s.tip[0] - s.centre[0], s.tip[1] - s.centre[1], s.tip[2] - s.centre[2]].map((v) => v / 0.12);
    checkSegment(t, kind, { world: [plane(s.a), plane(s.b)] }, nn, 'racket.js', s.centre);
  }
  check(r.text === 'ψ 30.0°, θ −5.7°', `anglesText: ${r.text}`);
  check(r.textZero === 'ψ 0.0°, θ 0.0°' && r.textNone === '—', `anglesText of zeros / none: ${r.textZero} / ${r.textNone}`);
  check(JSON.stringify(r.names) === JSON.stringify(['wrist', 'paper', null, null]), `robotName: ${JSON.stringify(r.names)}`);
  check(r.robots404.join() === 'paper,wrist', `without /api/robots the picker offers ${r.robots404}`);
  check(r.robotsShaped.map((x) => x.name).join() === 'paper,wrist' && r.robotsShaped[1].description.wrist.yaw.limit === 0.5236,
    `parseRobots of the documented shape: ${JSON.stringify(r.robotsShaped)}`);
  check(r.robotsBare.join() === 'wrist,custom', `parseRobots of a bare list: ${r.robotsBare}`);
  check(/^paper:/.test(r.robotsFlat[0]) && /yaw ψ ±30°, pitch θ ±25°/.test(r.robotsFlat[1]), `the hints of flat descriptions: ${JSON.stringify(r.robotsFlat)}`);
  check(/±30°/.test(r.hint) && /±20°/.test(r.hint), `the wrist's hint does not give its limits: ${r.hint}`);
}

// TableView.racket on a canvas of its own: racket-coloured pixels along the segment it reports,
// none where the paper's face would be, for a yawed face from above and a pitched one from the
// side.
export async function racketPixels(t, page) {
  const r = await page.evaluate(async () => {
    const { TableView, COLORS } = await import('/js/tableview.js');
    const m = await import('/js/racket.js');
    const host = document.createElement('div');
    host.style.width = '700px';
    document.body.append(host);
    const hex = COLORS.racket;
    const want = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
    const out = {};
    for (const [kind, n] of [['top', m.normalFromAngles(0.5236, 0)], ['side', m.normalFromAngles(0, 0.5236)]]) {
      const canvas = document.createElement('canvas');
      host.append(canvas);
      const view = new TableView(canvas, kind);
      view.begin();
      const c = [0.3, -1.2, 0.2];
      const g = view.racket(c, n);
      const dpr = canvas.width / view.cssW;
      const img = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);  // one read-back
      const isRacket = (x, y) => {
        const i = 4 * (Math.round(y * dpr) * canvas.width + Math.round(x * dpr));
        const px = img.data.slice(i, i + 3);
        return Math.abs(px[0] - want[0]) + Math.abs(px[1] - want[1]) + Math.abs(px[2] - want[2]) < 30;
      };
      const [a, b] = g.px;
      const along = [0.1, 0.3, 0.7, 0.9].map((f) => isRacket(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])));
      // where the paper's face would end (upright from the side, along x from above)
      const paper = view.px(m.racketSegment(c, [0, 1, 0], kind).a);
      const mid = view.px(c);
      const paperAt = isRacket(mid[0] + 0.8 * (paper[0] - mid[0]), mid[1] + 0.8 * (paper[1] - mid[1]));
      const tip = view.px(m.racketSegment(c, n, kind).tip);
      const tipAt = isRacket(mid[0] + 0.7 * (tip[0] - mid[0]), mid[1] + 0.7 * (tip[1] - mid[1]));
      out[kind] = { g, along, paperAt, tipAt, pxPerM: view.scale };
    }
    host.remove();
    return out;
  });
  for (const kind of ['top', 'side']) {
    const { g, along, paperAt, tipAt, pxPerM } = r[kind];
    const lenPx = Math.hypot(g.px[1][0] - g.px[0][0], g.px[1][1] - g.px[0][1]);
    t.check(Math.abs(lenPx - 0.15 * pxPerM) < 0.5, `${kind}: the drawn face is ${lenPx} px, not 15 cm at ${pxPerM} px/m`);
    t.check(along.every(Boolean), `${kind}: the face is not drawn along its segment (${along})`);
    t.check(!paperAt, `${kind}: racket colour where the untilted face would be`);
    t.check(tipAt, `${kind}: no normal arrow drawn`);
  }
}

// The live view on synthetic events: a mocked /ws and a mocked "running match" list; the rest
// of the API is the real server's. A wrist strike with angles, then one without (an old
// event): the first drawn tilted, the second as the paper's.
export async function liveSynthetic(t, browser) {
  const { check, server, TOKEN, TABLET } = t;
  const label = 'synthetic';
  const { context, page } = await t.openPage(browser, TABLET, t.problems, label);
  const id = 990001;
  const match = { id, status: 'running', robot: { name: 'wrist' }, strategy: 'random', opponent: 'intermediate', best_of: 1,
    pace: 'fast', preset: 'default', seed: 5, games: [], score: [0, 0] };
  const a1 = [0.40, 0.25];
  const c1 = [0.25, -1.25, 0.22];
  const c2 = [-0.35, -1.3, 0.18];
  const line = (p, q, k = 12) => Array.from({ length: k + 1 }, (_, i) => p.map((v, j) => v + ((q[j] - v) * i) / k));
  const events = [
    ['match_started', match],
    ['rally_started', { rally: 0, server: 'opponent', score: [0, 0], games: [0, 0] }],
    ['ball_incoming', { rally: 0, strike: 0, serve: false, lead_time: 0.3, times: line([0], [0.5]).map((x) => x[0]), positions: line([0.1, 1.2, 0.3], c1) }],
    ['strike_planned', { rally: 0, strike: 0, serve: false, target: [0.55, 0.9], objectives: [], feasible: true, reason: null, time: 0.5,
      racket_velocity: [0.4, 1.8, 0.6], contact_point: c1, predicted_landing: [0.55, 0.9], predicted_path: line(c1, [0.55, 0.9, 0]),
      cost: 0.01, evaluations: 500, plan_time: 0.0009, replanned: false, racket_angles: [0.39, 0.26], racket_normal: normal(0.39, 0.26) }],
    ['strike_executed', { rally: 0, strike: 0, hit: true, miss: null, contact_time: 0.5, contact_point: c1, landed: true, hit_net: false,
      landing: [0.54, 0.91], on_opponent_half: true, target: [0.55, 0.9], error: 0.014, times: [0, 0.4], positions: [c1, [0.54, 0.91, 0]],
      racket_angles: a1, racket_normal: normal(...a1) }],
    ['strike_planned', { rally: 0, strike: 1, serve: false, target: [-0.4, 0.8], objectives: [], feasible: true, reason: null, time: 0.45,
      racket_velocity: [0, 2, 0.5], contact_point: c2, predicted_landing: [-0.3, 0.8], predicted_path: line(c2, [-0.3, 0.8, 0]),
      cost: 0.02, evaluations: 500, plan_time: 0.001, replanned: false }],
  ];
  let socket = null;
  const send = (seq) => socket.send(JSON.stringify({ type: events[seq][0], match: id, seq, payload: events[seq][1] }));
  await page.routeWebSocket(/\/ws$/, (ws) => {
    ws.onMessage((raw) => {
      const msg = JSON.parse(String(raw));
      if (msg.type !== 'subscribe') return;
      ws.send(JSON.stringify({ type: 'subscribed', payload: { match: msg.match, coach: true } }));
      if (msg.match !== id) return;
      socket = ws;
      for (let seq = 0; seq < 5; seq++) send(seq);  // up to the wrist strike's execution
    });
  });
  await page.route((url) => url.pathname === '/api/matches', (route) => {
    if (route.request().method() !== 'GET') return route.continue();
    return route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify({ matches: [match], next_page_token: null }) });
  });
  // the picker without /api/robots (a server before the wrist): paper and wrist, wrist chosen
  await page.route((url) => url.pathname === '/api/robots', (route) => route.fulfill({ status: 404, contentType: 'application/problem+json',
    body: JSON.stringify({ title: 'Not Found', status: 404 }) }));
  await page.goto(`${server.base}/?token=${TOKEN}#/live`);
  const picker = page.locator('#view-live').getByLabel('Robot', { exact: true });
  await picker.waitFor();
  const options = await picker.locator('option').evaluateAll((os) => os.map((o) => o.value));
  check(options.join() === 'paper,wrist', `without /api/robots the picker offers ${options}`);
  check(await picker.inputValue() === 'wrist', `the picker defaults to ${await picker.inputValue()}`);
  await t.waitForAttr(page, '#live-top', 'data-rackets', (v) => Number(v) === 1, 'the wrist strike\'s racket drawn', 20000);
  const n1 = normal(...a1);
  for (const kind of ['top', 'side']) {
    const g = JSON.parse(await page.getAttribute(`#live-${kind}`, 'data-racket'));
    check(g.robot === 'wrist' && g.strike === 0 && g.source === 'normal' && g.normal.every((v, i) => close(v, n1[i])) &&
      close(g.angles[0], a1[0]) && close(g.angles[1], a1[1]), `the wrist strike drew ${JSON.stringify(g)}`);
    checkSegment(t, kind, g, n1, 'the wrist strike', c1);
    // and the live canvas has the racket's colour along it
    const along = await page.evaluate(async ([sel, px]) => {
      const hex = (await import('/js/tableview.js')).COLORS.racket;
      const want = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
      const canvas = document.querySelector(sel);
      const dpr = canvas.width / canvas.clientWidth;
      const img = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);  // one read-back
      return [0.1, 0.2, 0.8, 0.9].map((f) => {
        const x = px[0][0] + f * (px[1][0] - px[0][0]);
        const y = px[0][1] + f * (px[1][1] - px[0][1]);
        const i = 4 * (Math.round(y * dpr) * canvas.width + Math.round(x * dpr));
        const d = img.data.slice(i, i + 3);
        return Math.abs(d[0] - want[0]) + Math.abs(d[1] - want[1]) + Math.abs(d[2] - want[2]) < 30;
      });
    }, [`#live-${kind}`, g.px]);
    check(along.every(Boolean), `the live ${kind} view has no racket along ${JSON.stringify(g.px)}: ${along}`);
  }
  t.screenshots.push(await t.shot(page, 'live-racket-wrist-tablet'));
  send(5);  // a strike planned without the racket's fields, as in a match recorded before the wrist
  await t.waitForAttr(page, '#live-top', 'data-rackets', (v) => Number(v) === 2, 'the second racket drawn', 20000);
  const info = page.locator('#live-info');
  check(await info.getAttribute('data-robot') === 'wrist' && /wrist robot/.test(await info.textContent()), `the live view shows ${await info.textContent()}`);
  // the last one drawn: the strike without racket fields, drawn as the paper's
  for (const kind of ['top', 'side']) {
    const g = JSON.parse(await page.getAttribute(`#live-${kind}`, 'data-racket'));
    check(g.strike === 1 && g.source === 'paper' && g.normal.join() === '0,1,0', `the old-style strike drew ${JSON.stringify(g)}`);
    checkSegment(t, kind, g, [0, 1, 0], 'the old-style strike', c2);
  }
  const cells = async (strike) => page.locator(`#feed-body tr[data-strike="${strike}"] td`).allTextContents();
  const row0 = await cells(0);
  const row1 = await cells(1);
  check(row0.length === 10 && row0[4] === 'ψ 22.9°, θ 14.3°', `the wrist strike's feed row: ${JSON.stringify(row0)}`);
  check(row1[4] === '—', `the old-style strike's angles read ${row1[4]}`);
  t.screenshots.push(await t.shot(page, 'live-racket-tablet'));
  await t.noHorizontalScroll(page, 'live with rackets at tablet width');
  await context.close();
  // the 404 of /api/robots is this scenario's own; Chromium logs every failed fetch
  for (let i = t.problems.length - 1; i >= 0; i--) {
    if (t.problems[i].startsWith(`${label}:`) && /status of 404/.test(t.problems[i])) t.problems.splice(i, 1);
  }
}

// The JSON body of the POST to `pathname` that `action` makes the page send.
export async function postedBody(page, pathname, action) {
  const request = page.waitForRequest((r) => r.method() === 'POST' && new URL(r.url()).pathname === pathname);
  await action();
  return JSON.parse((await request).postData() || 'null');
}

export function robotOf(value) {
  if (typeof value === 'string') return value;
  return value && typeof value === 'object' ? value.name : undefined;
}

// After a real match with `robot` followed in the live view: the racket drawn last was drawn
// from the events' own racket fields, with the normal of its angles, to scale; the paper's is
// +ŷ; the stored strikes have their angles (for the wrist some tilted, for the paper none); the
// rally feed shows ψ, θ. A match stopped early may have no stored rally: `stored: false`.
export async function checkMatchRacket(t, page, matchId, robot, { stored = true } = {}) {
  const { check } = t;
  for (const kind of ['top', 'side']) {
    const raw = await page.getAttribute(`#live-${kind}`, 'data-racket');
    check(raw, `no racket drawn in the ${kind} view of the ${robot} match`);
    const g = JSON.parse(raw);
    check(g.robot === robot, `the ${robot} match's racket says robot ${g.robot}`);
    check(g.source !== 'paper' && Array.isArray(g.angles), `the ${robot} match's events carry no racket_normal or racket_angles: ${raw}`);
    const n = normal(g.angles[0], g.angles[1]);
    check(g.normal.every((v, i) => close(v, n[i], 1e-5)), `the drawn normal ${g.normal} is not n(${g.angles})`);
    if (robot === 'paper') check(close(g.normal[1], 1) && close(g.angles[0], 0) && close(g.angles[1], 0), `the paper robot's racket is tilted: ${raw}`);
    checkSegment(t, kind, g, n, `the ${robot} match`);
  }
  const r = await t.api(t.server.base, 'GET', `/api/matches/${encodeURIComponent(matchId)}/rallies?page_size=200`);
  check(r.status === 200, `the rallies of match ${matchId}: ${r.status}`);
  const strikes = (r.json.rallies || []).flatMap((x) => x.strikes || []).filter((s) => s.feasible);
  if (stored) check(strikes.length > 0, `match ${matchId} has no feasible strike`);
  check(strikes.every((s) => Array.isArray(s.racket_angles) && s.racket_angles.length === 2), `stored strikes without racket_angles in match ${matchId}`);
  const tilted = strikes.filter((s) => Math.abs(s.racket_angles[0]) > 1e-4 || Math.abs(s.racket_angles[1]) > 1e-4).length;
  if (robot === 'paper') check(tilted === 0, `${tilted} of the paper robot's strikes are tilted`);
  else if (strikes.length) check(tilted > 0, `none of the ${strikes.length} wrist strikes of match ${matchId} is tilted`);
  const cells = await page.locator('#feed-body tr td:nth-child(5)').allTextContents();
  check(cells.some((c) => /^ψ −?\d+\.\d°, θ −?\d+\.\d°$/.test(c)), `no ψ, θ in the rally feed: ${cells.slice(0, 5)}`);
}
