// The e2e check of the replay (issue 18, docs/api.md "Replay"): on a finished match's page, the
// stored events (GET /api/matches/{id}/events) replayed on the live view's tables: a rally
// picked, played, paused (nothing more is shown while paused), its speed changed, the ball
// animated and the racket drawn, then the next rally in turn. `t`: the runner's helpers
// (as in wrist.mjs): { check, api, server, waitForAttr, shot }.

// Every event of one rally, through the API's pages.
async function rallyEvents(t, matchId, rally) {
  const out = [];
  let token = null;
  for (let i = 0; i < 50; i++) {
    const q = `rally=${rally}&page_size=200${token ? `&page_token=${encodeURIComponent(token)}` : ''}`;
    const r = await t.api(t.server.base, 'GET', `/api/matches/${encodeURIComponent(matchId)}/events?${q}`);
    t.check(r.status === 200, `events of rally ${rally}: status ${r.status}`);
    out.push(...r.json.events);
    token = r.json.next_page_token;
    if (!token) break;
  }
  return out;
}

const attr = (page, name) => page.getAttribute('#replay', name);

// A predicate for waitForAttr, which runs its source in the page: the values written into it.
// eslint-disable-next-line no-new-func
const predicate = (body, value) => new Function(`return (v) => ${body.replace('$', JSON.stringify(value))}`)();

export async function checkReplay(t, page, matchId) {
  const id = encodeURIComponent(matchId);
  const rallies = (await t.api(t.server.base, 'GET', `/api/matches/${id}/rallies?page_size=200`)).json.rallies;
  t.check(rallies.length >= 2, `the match has ${rallies.length} rallies, the replay test wants 2`);
  const pick = rallies[1].index;
  const events = await rallyEvents(t, matchId, pick);
  t.check(events.length >= 4 && events[0].type === 'rally_started', `rally ${pick}: ${events.length} events, first ${events[0] && events[0].type}`);
  t.check(events.every((e, i) => i === 0 || e.seq === events[i - 1].seq + 1), `rally ${pick}: seq with gaps`);
  t.check(events.every((e) => e.match === Number(matchId)), 'an event of another match');

  await page.goto(`${t.server.base}/#/match/${id}`);
  // the replay's clock: the server's pacing (after ball_incoming its lead_time, or the toss's
  // flight for a serve; after a struck ball its flight), from 0, never backwards
  const tl = await page.evaluate(async (evs) => (await import('/js/replay.js')).timeline(evs), events);
  t.check(tl.at.length === events.length && tl.at[0] === 0 && tl.at.every((v, i) => i === 0 || v >= tl.at[i - 1]),
    `the replay's timeline: ${tl.at}`);
  const k = events.findIndex((e) => e.type === 'ball_incoming');
  t.check(k >= 0, `rally ${pick} has no ball_incoming`);
  const b = events[k].payload;
  const wait = 1000 * (b.serve ? b.times[b.times.length - 1] : b.lead_time);
  t.check(k + 1 < events.length && Math.abs(tl.at[k + 1] - tl.at[k] - wait) < 1e-6,
    `the replay waits ${tl.at[k + 1] - tl.at[k]} ms after ball_incoming, the server ${wait} ms`);
  await t.waitForAttr(page, '#view-match', 'data-loaded', (v) => v === 'true', 'the match page loads');
  await t.waitForAttr(page, '#replay', 'data-state', (v) => v === 'paused', 'the replay loads its first rally');
  t.check(await page.locator('#replay-rally option').count() === rallies.length, 'the rally picker does not list every rally');

  // pick a rally: its events at time 0 are shown, nothing plays
  await page.locator('#replay-rally').selectOption(String(pick));
  await t.waitForAttr(page, '#replay', 'data-rally', predicate('v === $', String(pick)), 'the picked rally loads');
  await t.waitForAttr(page, '#replay', 'data-state', (v) => v === 'paused', 'the picked rally waits for play');
  t.check(Number(await attr(page, 'data-events')) === events.length, `the replay has ${await attr(page, 'data-events')} events of rally ${pick}, the API ${events.length}`);
  const first = Number(await attr(page, 'data-shown'));
  t.check(first >= 1 && first < events.length, `${first} events shown before play`);

  // slow: the ball is seen in flight
  await page.locator('#replay-speed').selectOption('0.5');
  await t.waitForAttr(page, '#replay', 'data-speed', (v) => v === '0.5', 'the speed 0.5×');
  await page.locator('#replay-play').click();
  // The state and the button's label, read together (one onChange writes both): read apart, the
  // rally's end (the next one loading, "Play") could come between them.
  const playing = await page.waitForFunction(() => {
    const state = document.querySelector('#replay')?.dataset.state;
    return state === 'playing' ? { state, label: document.querySelector('#replay-play').textContent } : false;
  }, null, { timeout: 20000 }).then((h) => h.jsonValue(), () => null);
  t.check(playing, `the replay plays: timed out (data-state = ${await attr(page, 'data-state')})`);
  t.check(playing.label === 'Pause', `the play button offers ${playing.label}, not Pause`);
  await t.waitForAttr(page, '#replay-top', 'data-animated-frames', (v) => Number(v) > 5, 'the replayed ball animated', 20000);
  await t.waitForAttr(page, '#replay', 'data-shown', (v) => Number(v) > 2, 'the replay shows more events', 20000);

  // pause: nothing more is shown
  await page.locator('#replay-play').click();
  await t.waitForAttr(page, '#replay', 'data-state', (v) => v === 'paused', 'the replay pauses');
  const paused = await attr(page, 'data-shown');
  await page.waitForTimeout(1500);
  t.check(await attr(page, 'data-shown') === paused && await attr(page, 'data-state') === 'paused', 'events shown while paused');
  t.check(Number(await page.getAttribute('#replay-top', 'data-drawn-points')) > 0, 'nothing drawn on the replay table');
  t.check(Number(await page.getAttribute('#replay-top', 'data-incoming')) > 0, 'no incoming ball drawn');
  if (t.shot) await t.shot(page, 'match-replay-paused-1280x800');

  // fast: to the end of the rally, the strikes and rackets drawn, then the next rally plays
  await page.locator('#replay-speed').selectOption('4');
  await t.waitForAttr(page, '#replay', 'data-speed', (v) => v === '4', 'the speed 4×');
  await page.locator('#replay-play').click();
  await t.waitForAttr(page, '#replay', 'data-rally', predicate('Number(v) > $', pick), 'the next rally follows', 30000);
  await t.waitForAttr(page, '#replay-side', 'data-racket', (v) => v !== null, 'a racket drawn in the replay', 30000);
  const status = await page.locator('#replay-status').textContent();
  t.check(/Rally \d+ · event \d+ of \d+ · 4× · games \d+[–-]\d+, points \d+[–-]\d+/.test(status), `the replay's status: ${status}`);
  await page.locator('#replay-play').click();
  await t.waitForAttr(page, '#replay', 'data-state', (v) => v === 'paused', 'the replay pauses again');
}
