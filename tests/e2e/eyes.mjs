// The e2e checks of the robot's eyes on the dashboard (MODEL.md §9, issue 16): the camera's
// frames and the ball filter's estimated path with its ±2σ band drawn by TableView (in the page,
// and in the live view on synthetic events), and, against the real server, a camera match
// started from the form (frames and track drawn, the stored match's camera) and a bad camera
// rate refused with the server's error. Each function takes `t`, the runner's helpers (as in
// wrist.mjs): { check, api, server, openPage, waitForAttr, problems, screenshots, shot, TOKEN,
// TABLET }.

// Pixels of a canvas near the colour `hex` ('#rrggbb'), at CSS points `pts`.
async function coloured(page, selector, hex, pts, tolerance = 40) {
  return page.evaluate(([sel, h, points, tol]) => {
    const want = [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
    const canvas = document.querySelector(sel);
    const dpr = canvas.width / canvas.clientWidth;
    const img = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    return points.map(([x, y]) => {
      const i = 4 * (Math.round(y * dpr) * canvas.width + Math.round(x * dpr));
      const d = img.data.slice(i, i + 3);
      return Math.abs(d[0] - want[0]) + Math.abs(d[1] - want[1]) + Math.abs(d[2] - want[2]) < tol;
    });
  }, [selector, hex, pts, tolerance]);
}

// TableView.frames and TableView.track on a canvas of their own: a dot of the frame colour at
// each frame, the track's colour along the path, the band's tint within 2σ of it and not beyond.
export async function eyesPixels(t, page) {
  const r = await page.evaluate(async () => {
    const { TableView, COLORS } = await import('/js/tableview.js');
    const host = document.createElement('div');
    host.style.width = '700px';
    document.body.append(host);
    const canvas = document.createElement('canvas');
    host.append(canvas);
    const view = new TableView(canvas, 'top');
    view.begin();
    const frames = [0, 1, 2, 3, 4].map((k) => ({ t: k * 0.005, p: [0.3, 1.0 - 0.3 * k, 0.2] }));
    const track = [0, 1, 2, 3, 4].map((k) => ({ t: k * 0.005, p: [-0.3, 1.0 - 0.3 * k, 0.2], sd: [0.02, 0.02, 0.02] }));
    const nf = view.frames(frames);
    const tr = view.track(track);
    const px = (p) => view.px(p);
    const out = {
      nf, tr, scale: view.scale, colors: { frame: COLORS.frame, track: COLORS.track },
      framePx: frames.map((f) => px(f.p)),
      // between two track points, on the path; 1.5σ across it (inside the band); 4σ (outside)
      pathPx: [px([-0.3, 0.85, 0.2]), px([-0.3, 0.55, 0.2])],
      inside: px([-0.3 + 0.03, 0.7, 0.2]),
      outside: px([-0.3 + 0.08, 0.7, 0.2]),
      nothing: [view.frames(null), view.track(undefined).points, view.frames([{ t: 0 }, null])],
    };
    const img = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height);
    const dpr = canvas.width / view.cssW;
    const at = ([x, y]) => Array.from(img.data.slice(4 * (Math.round(y * dpr) * canvas.width + Math.round(x * dpr)), 4 * (Math.round(y * dpr) * canvas.width + Math.round(x * dpr)) + 3));
    out.insideRgb = at(out.inside);
    out.outsideRgb = at(out.outside);
    out.framesRgb = out.framePx.map(at);
    out.pathRgb = out.pathPx.map(at);
    host.remove();
    return out;
  });
  const { check } = t;
  const hex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
  const near = (rgb, h, tol = 40) => Math.abs(rgb[0] - hex(h)[0]) + Math.abs(rgb[1] - hex(h)[1]) + Math.abs(rgb[2] - hex(h)[2]) < tol;
  check(r.nf === 5 && r.tr.points === 5, `TableView drew ${r.nf} frames and ${r.tr.points} track points, not 5 and 5`);
  check(Math.abs(r.tr.widest - 0.04) < 1e-12, `the band's half-width is ${r.tr.widest} m, not 2σ = 0.04 m`);
  check(r.framesRgb.every((rgb) => near(rgb, r.colors.frame)), `a frame is not drawn in the frame colour: ${JSON.stringify(r.framesRgb)}`);
  check(r.pathRgb.every((rgb) => near(rgb, r.colors.track)), `the estimated path is not drawn between its points: ${JSON.stringify(r.pathRgb)}`);
  check(JSON.stringify(r.insideRgb) !== JSON.stringify(r.outsideRgb), `the band does not tint 1.5σ from the path (${r.insideRgb} vs ${r.outsideRgb} at 4σ)`);
  check(r.insideRgb[0] > r.outsideRgb[0] && r.insideRgb[2] >= r.outsideRgb[2], `the band's tint at 1.5σ is not the band's: ${r.insideRgb} vs ${r.outsideRgb}`);
  check(JSON.stringify(r.nothing) === JSON.stringify([0, 0, 0]), `bad frames or tracks were drawn: ${JSON.stringify(r.nothing)}`);
}

// The live view on synthetic events (a mocked /ws): a camera ball's frames and track drawn, the
// counts in the canvas's data attributes, the legend; then a state-sensed ball draws none.
export async function eyesSynthetic(t, browser) {
  const { check, server, TOKEN, TABLET } = t;
  const { context, page } = await t.openPage(browser, TABLET, t.problems, 'eyes-synthetic');
  const id = 990002;
  const match = { id, status: 'running', robot: { name: 'wrist' }, strategy: 'corner', opponent: 'beginner', best_of: 1,
    pace: 'fast', preset: 'default', seed: 3, games: [], score: [0, 0], sensing: 'camera', camera: { hz: 200, sigma: 0.002, latency: 0.01 } };
  const n = 40;
  const frames = Array.from({ length: n }, (_, k) => ({ t: k * 0.005, p: [0.2 - 0.004 * k, 1.3 - 0.06 * k, 0.25 + 0.002 * k] }));
  const track = frames.map((f, k) => ({ t: f.t, p: f.p.map((v) => v + 0.001), sd: [0.02 / (k + 1), 0.03 / (k + 1), 0.01 / (k + 1)] }));
  const positions = frames.map((f) => f.p);
  const events = [
    ['match_started', match],
    ['rally_started', { rally: 0, server: 'opponent', score: [0, 0], games: [0, 0] }],
    ['ball_incoming', { rally: 0, strike: 0, serve: false, lead_time: 0.2, times: frames.map((f) => f.t), positions, frames, track,
      observed_bounce_time: 0.21 }],
    ['rally_started', { rally: 1, server: 'opponent', score: [1, 0], games: [0, 0] }],
    ['ball_incoming', { rally: 1, strike: 0, serve: false, lead_time: 0.2, times: frames.map((f) => f.t), positions, frames: [], track: [] }],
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
      for (let seq = 0; seq < 3; seq++) send(seq);
    });
  });
  await page.route((url) => url.pathname === '/api/matches', (route) => {
    if (route.request().method() !== 'GET') return route.continue();
    return route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify({ matches: [match], next_page_token: null }) });
  });
  await page.goto(`${server.base}/?token=${TOKEN}#/live`);
  await t.waitForAttr(page, '#live-top', 'data-frames', (v) => Number(v) === 40, 'the 40 camera frames drawn', 20000);
  check(await page.getAttribute('#live-top', 'data-track') === '40', `the track drew ${await page.getAttribute('#live-top', 'data-track')} points`);
  const widest = Number(await page.getAttribute('#live-top', 'data-band-widest'));
  check(Math.abs(widest - 0.06) < 1e-9, `the widest band is ${widest} m, not 2 × 0.03 m`);
  const legend = await page.locator('#view-live .legend li').allTextContents();
  for (const want of ['camera frames', 'estimated path', '±2σ']) {
    check(legend.some((l) => l.includes(want)), `the legend has no "${want}": ${legend}`);
  }
  check(/camera 200 Hz/.test(await page.locator('#live-info').textContent()), `the live view does not say the match is camera-sensed: ${await page.locator('#live-info').textContent()}`);
  // The frame colour at a frame's place in the top view (a frame off the incoming path's line).
  const spot = await page.evaluate(async (p) => {
    const canvas = document.querySelector('#live-top');
    // the same mapping as TableView.px for the top view at this canvas's size
    const w = canvas.clientWidth;
    const scale = w / 3.7;
    return [(p[1] + 1.85) * scale, (p[0] + 1.0) * scale];
  }, frames[5].p);
  const { COLORS } = await page.evaluate(async () => ({ COLORS: (await import('/js/tableview.js')).COLORS }));
  const hits = await coloured(page, '#live-top', COLORS.frame, [spot], 60);
  check(hits[0], `no frame dot drawn at ${spot}`);
  t.screenshots.push(await t.shot(page, 'live-camera-frames-tablet'));
  send(3);
  send(4);  // the next rally's ball, seen without frames: nothing of the eyes drawn
  await t.waitForAttr(page, '#live-top', 'data-incoming', (v) => Number(v) === 2, 'the second ball', 20000);
  await t.waitForAttr(page, '#live-top', 'data-frames', (v) => Number(v) === 0, 'no frames for a ball without them', 20000);
  check(await page.getAttribute('#live-top', 'data-track') === '0', 'a track drawn for a ball without one');
  await context.close();
}

// Against the real server: the live view's sensing picker defaults to cameras at 200 Hz; a rate of
// 0 is refused with the server's problem (field camera.hz) and starts nothing; a real-time camera
// match at 100 Hz draws its frames and track, and is stored with its camera; then stopped.
export async function eyesRealMatch(t, page) {
  const { check, api, server } = t;
  await page.goto(`${server.base}/#/live`);
  const live = page.locator('#view-live');
  const start = live.getByRole('button', { name: 'Start match' });
  await start.waitFor();
  const sensing = live.getByLabel('Sensing', { exact: true });
  const hz = live.getByLabel('Camera rate (Hz)', { exact: true });
  check(await sensing.inputValue() === 'camera', `the sensing picker defaults to ${await sensing.inputValue()}`);
  check(await hz.inputValue() === '200', `the camera rate defaults to ${await hz.inputValue()}`);
  check(await live.getByLabel('Camera σ (m)', { exact: true }).inputValue() === '0.002', 'the camera σ is not 0.002 m');
  check(await live.getByLabel('Camera latency (s)', { exact: true }).inputValue() === '0.01', 'the camera latency is not 0.01 s');
  await sensing.selectOption('state');
  check(await hz.isDisabled(), 'the camera rate is editable with state sensing');
  await sensing.selectOption('camera');
  check(await hz.isEnabled(), 'the camera rate is disabled with camera sensing');
  const before = (await api(server.base, 'GET', '/api/matches?page_size=200')).json.matches.length;
  await live.getByLabel('Best of', { exact: true }).selectOption('1');
  await live.getByLabel('Pace', { exact: true }).selectOption('realtime');
  await live.getByLabel('Preset', { exact: true }).selectOption('paper');
  await live.getByLabel('Opponent', { exact: true }).selectOption('beginner');
  await live.getByLabel('Seed (optional)', { exact: true }).fill('21');
  await hz.fill('0');
  const bad = await t.postedBody(page, '/api/matches', () => start.click());
  check(bad.sensing === 'camera' && bad.camera && bad.camera.hz === 0, `the form sent ${JSON.stringify(bad)}`);
  const problem = live.locator('.controls .problem');
  await problem.filter({ hasText: 'camera.hz' }).waitFor();
  check(await problem.locator('.problem-field code').textContent() === 'camera.hz', `the problem names ${await problem.locator('.problem-field code').textContent()}`);
  check(/400/.test(await problem.textContent()), `the problem is not a 400: ${await problem.textContent()}`);
  const after = (await api(server.base, 'GET', '/api/matches?page_size=200')).json.matches.length;
  check(after === before, `a match was started with a camera rate of 0 (${before} → ${after})`);
  for (let i = t.problems.length - 1; i >= 0; i--) {
    if (/status of 400/.test(t.problems[i]) && /\/api\/matches/.test(t.problems[i])) t.problems.splice(i, 1);
  }

  await hz.fill('100');
  const sent = await t.postedBody(page, '/api/matches', () => start.click());
  check(sent.camera.hz === 100 && sent.camera.sigma === 0.002 && sent.camera.latency === 0.01, `the form sent ${JSON.stringify(sent)}`);
  check(await problem.isHidden(), 'the earlier problem still shows');
  await page.locator('#live-status').filter({ hasText: 'running' }).waitFor();
  // "running" is written as the view follows the new match, whose first drawing comes at the next
  // animation frame: until then the canvas's data-frames, data-track and data-band-widest are
  // still the last drawing of the match followed before (the real-time camera match, stopped
  // with its frames and track drawn), which would pass the waits below for this one.
  await page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))));
  await t.waitForAttr(page, '#live-top', 'data-frames', (v) => Number(v) > 5, 'a camera ball\'s frames drawn', 60000);
  // The track's length and its band's width are read in one evaluation, of one drawing: read
  // apart, the next ball's first drawing (no track yet, a width of 0) can come between them.
  const drawn = await page.waitForFunction(() => {
    const node = document.querySelector('#live-top');
    const points = Number(node && node.getAttribute('data-track'));
    return points > 5 ? { points, widest: Number(node.getAttribute('data-band-widest')) } : false;
  }, null, { timeout: 60000 }).then((h) => h.jsonValue(), () => null);
  check(drawn, `the estimated path drawn: timed out (data-track = ${await page.getAttribute('#live-top', 'data-track')})`);
  const { widest } = drawn;
  check(widest > 0 && widest < 0.5, `the band's widest half-width is ${widest} m`);
  check(await page.getAttribute('#live-info', 'data-sensing') === 'camera', 'the live view does not say camera sensing');
  t.screenshots.push(await t.shot(page, 'live-camera-match-1280x800'));
  const title = await page.locator('#live-title').textContent();
  const id = title.replace(/^Match /, '').trim();
  const m = await api(server.base, 'GET', `/api/matches/${encodeURIComponent(id)}`);
  check(m.json.sensing === 'camera' && m.json.camera && m.json.camera.hz === 100, `the stored match: ${JSON.stringify({ sensing: m.json.sensing, camera: m.json.camera })}`);
  await live.getByRole('button', { name: 'Stop match' }).click();
  await page.locator('#live-status').filter({ hasText: 'stopped' }).waitFor();
  return id;
}
