// The table scene of a match: what its events (the /ws envelopes, docs/api.md) put on the table
// from above and from the side, to scale: each incoming ball, planned strike point, the racket's
// face, predicted and actual outgoing flight, target, landing and bounces, animated at the
// ball's pace when asked. The live view feeds it the /ws messages as they come, the match page's
// replay the stored ones (GET /api/matches/{id}/events): one code path for both.
import { el } from './util.js';
import { TableView, COLORS } from './tableview.js';
import { racketOf, robotName } from './racket.js';

// What the scene's colours mean, as a list.
export function sceneLegend(label = 'Legend') {
  return el('ul', { class: 'legend', 'aria-label': label },
    ...[['incoming', 'incoming ball'], ['predicted', 'predicted outgoing'], ['outgoing', 'actual outgoing'],
      ['target', 'target ✕'], ['contact', 'strike point ○'], ['racket', 'racket face, normal →'], ['landing', 'landing ●'], ['old', 'earlier landings'], ['incoming', 'bounces ○'],
      ['frame', 'camera frames ·'], ['track', 'estimated path (filter)'], ['band', '±2σ of the estimate']]
      .map(([k, t]) => el('li', {}, el('span', { class: 'swatch', style: `background:${COLORS[k]}` }), t)));
}

function countGames(games) {
  let r = 0;
  let o = 0;
  for (const g of games) {
    if (g[0] > g[1]) r++;
    else if (g[1] > g[0]) o++;
  }
  return [r, o];
}

function key(rally, strike) { return `${rally}:${strike}`; }

// `now()`: the clock the animations run on, in ms (the live view's is the page's; a replay's
// runs at its speed and stops when it is paused).
export function createTableScene(topCanvas, sideCanvas, { now = () => performance.now() } = {}) {
  const top = new TableView(topCanvas, 'top');
  const side = new TableView(sideCanvas, 'side');
  let st = freshState();
  let drawQueued = false;
  let animatedFrames = 0;
  top.onResize = side.onResize = () => requestDraw();

  function freshState() {
    return {
      match: null, status: null, pace: 'fast', games: [0, 0], score: [0, 0], server: null,
      rally: null, strikes: new Map(), landings: [], counts: { incoming: 0, planned: 0, executed: 0, points: 0 },
      anims: [], over: false, bounces: [], lastPoint: null,
      lastRacket: {},  // per view, the racket drawn last in this match (kept across rallies)
    };
  }

  function strikeOf(p) {
    const k = key(p.rally, p.strike);
    if (!st.strikes.has(k)) st.strikes.set(k, { rally: p.rally, strike: p.strike });
    return st.strikes.get(k);
  }

  function applyMatch(m) {
    st.match = m;
    st.status = m.status;
    st.pace = m.pace || 'fast';
    if (Array.isArray(m.games)) st.games = countGames(m.games);
    if (Array.isArray(m.score)) st.score = m.score;
    st.over = m.status && m.status !== 'running';
  }

  // One event into the scene's state; `animate`: its flights are drawn at the ball's pace from
  // now on. Answers the strike it is about (ball_incoming, strike_planned, strike_executed).
  function apply(ev, { animate = false } = {}) {
    const p = ev.payload || {};
    const t = now();
    switch (ev.type) {
      case 'match_started':
        applyMatch(p);
        return null;
      case 'rally_started':
        st.rally = p.rally;
        st.server = p.server;
        if (p.score) st.score = p.score;
        if (p.games) st.games = p.games;
        for (const k of [...st.strikes.keys()]) if (st.strikes.get(k).rally !== p.rally) st.strikes.delete(k);
        st.bounces = [];
        st.anims = [];
        return null;
      case 'ball_incoming': {
        const s = strikeOf(p);
        s.incoming = p;
        st.counts.incoming++;
        if (animate) st.anims.push({ times: p.times, positions: p.positions, wall: t });
        return s;
      }
      case 'strike_planned': {
        const s = strikeOf(p);
        s.planned = p;
        st.counts.planned++;
        return s;
      }
      case 'strike_executed': {
        const s = strikeOf(p);
        s.executed = p;
        st.counts.executed++;
        if (p.landing) st.landings.push(p.landing);
        if (animate && Array.isArray(p.times)) st.anims.push({ times: p.times, positions: p.positions, wall: t });
        return s;
      }
      case 'ball_landed':
        // every bounce of the rally, the robot's serves too (they have no strike_executed)
        if (Array.isArray(p.position)) st.bounces.push(p);
        return null;
      case 'point':
        st.counts.points++;
        if (p.score) st.score = p.score;
        if (p.games) st.games = p.games;
        st.lastPoint = p;
        return null;
      case 'game_over':
        if (p.games) st.games = p.games;
        return null;
      case 'match_over':
        applyMatch(p);
        st.over = true;
        st.server = null;
        return null;
      default:
        return null;
    }
  }

  // The racket's angles of a strike: as executed when the event has them, else as planned.
  function strikeAngles(s) {
    const ex = s.executed && Array.isArray(s.executed.racket_angles) ? s.executed.racket_angles : null;
    return ex || (s.planned ? s.planned.racket_angles : null);
  }

  // Where and how the racket met (or is to meet) the ball: the executed contact and normal when
  // there are, else the planned ones; the paper's +ŷ for events without the racket's fields.
  function racketFor(s) {
    const ex = s.executed || null;
    const pl = s.planned || null;
    const point = (ex && ex.contact_point) || (pl && pl.contact_point);
    if (!Array.isArray(point)) return null;
    let r = racketOf(ex);
    if (r.source === 'paper') r = racketOf(pl);
    return { point, ...r };
  }

  function requestDraw() {
    if (drawQueued) return;
    drawQueued = true;
    requestAnimationFrame(draw);
  }

  // The points of a sampled path that the ball has reached, for an animation started at `wall`.
  function reveal(times, positions, anim, t) {
    if (!anim || !Array.isArray(times) || !times.length) return { points: positions || [], ball: null };
    const at = times[0] + (t - anim.wall) / 1000;
    let i = 0;
    while (i < times.length && times[i] <= at) i++;
    const points = positions.slice(0, Math.max(1, i));
    let ball = null;
    if (i < times.length) {
      const a = positions[Math.max(0, i - 1)];
      const b = positions[i];
      const ta = times[Math.max(0, i - 1)];
      const f = times[i] > ta ? (at - ta) / (times[i] - ta) : 0;
      ball = a.map((v, j) => v + (b[j] - v) * Math.max(0, Math.min(1, f)));
      points.push(ball);
    }
    return { points, ball, done: i >= times.length };
  }

  function draw() {
    drawQueued = false;
    const t = now();
    let drawn = 0;
    let animating = false;
    let rackets = 0;
    let frames = 0;
    let tracked = 0;
    let widest = 0;
    for (const view of [top, side]) {
      view.begin();
      for (const p of st.landings) view.dot(p, COLORS.old, 2.5);
      let ball = null;
      for (const s of st.strikes.values()) {
        if (s.incoming) {
          const anim = st.anims.find((a) => a.positions === s.incoming.positions);
          // what the robot saw: its camera's frames and its filter's estimate with ±2σ, as far as
          // the ball has got (all of it once it has arrived)
          const seenBy = anim && Array.isArray(s.incoming.times) && s.incoming.times.length
            ? s.incoming.times[0] + (t - anim.wall) / 1000 : Infinity;
          const upTo = (list) => (Array.isArray(list) ? list.filter((q) => q && q.t <= seenBy) : []);
          const tr = view.track(upTo(s.incoming.track));  // under the true path
          const r = reveal(s.incoming.times, s.incoming.positions, anim, t);
          view.path(r.points, COLORS.incoming);
          const nf = view.frames(upTo(s.incoming.frames));  // over it
          if (view === top) {
            frames += nf;
            tracked += tr.points;
            widest = Math.max(widest, tr.widest);
          }
          if (view === top) drawn += r.points.length;
          if (r.ball) { ball = r.ball; animating = true; }
          if (anim && !r.done) continue;  // the rest once the ball has arrived
        }
        const pl = s.planned;
        if (pl) {
          if (Array.isArray(pl.predicted_path)) {
            view.path(pl.predicted_path, COLORS.predicted, { dash: [6, 4] });
            if (view === top) drawn += pl.predicted_path.length;
          }
          if (pl.target) view.cross(pl.target, COLORS.target);
        }
        const r = racketFor(s);
        if (r) {
          const g = view.racket(r.point, r.normal);
          if (view === top) rackets++;
          st.lastRacket[view.kind] = { rally: s.rally, strike: s.strike, source: r.source, normal: r.normal.map((v) => Math.round(v * 1e6) / 1e6), angles: r.angles, ...g };
        }
        if (pl && pl.contact_point) view.dot(pl.contact_point, COLORS.contact, 6, { ring: true });
        const ex = s.executed;
        if (ex) {
          const anim = st.anims.find((a) => a.positions === ex.positions);
          const r = reveal(ex.times, ex.positions, anim, t);
          view.path(r.points, COLORS.outgoing);
          if (view === top) drawn += r.points.length;
          if (r.ball) { ball = r.ball; animating = true; }
          if ((!anim || r.done) && ex.landing) view.dot(ex.landing, COLORS.landing, 5);
        }
      }
      // the bounces once the ball has got there (the server reports a bounce before the flight)
      if (!ball) for (const b of st.bounces) view.dot(b.position, b.struck_by === 'robot' ? COLORS.landing : COLORS.incoming, 4, { ring: true });
      if (ball) view.dot(ball, COLORS.ball, 5);
    }
    topCanvas.dataset.drawnPoints = String(drawn);
    topCanvas.dataset.strikes = String(st.counts.executed);
    topCanvas.dataset.incoming = String(st.counts.incoming);
    topCanvas.dataset.landings = String(st.landings.length);
    topCanvas.dataset.animating = animating ? 'true' : 'false';
    topCanvas.dataset.rackets = String(rackets);
    topCanvas.dataset.frames = String(frames);
    topCanvas.dataset.track = String(tracked);
    topCanvas.dataset.bandWidest = String(Math.round(widest * 1e6) / 1e6);
    const robot = st.match ? robotName(st.match.robot) : null;
    // the racket drawn last in this match, what it was drawn from and where (for the tests)
    for (const [canvas, kind] of [[topCanvas, 'top'], [sideCanvas, 'side']]) {
      if (st.lastRacket[kind]) canvas.dataset.racket = JSON.stringify({ robot, ...st.lastRacket[kind] });
      else delete canvas.dataset.racket;
    }
    if (animating) {
      animatedFrames++;
      topCanvas.dataset.animatedFrames = String(animatedFrames);
      requestDraw();
    }
  }

  return {
    get state() { return st; },
    reset() { st = freshState(); },
    applyMatch,
    apply,
    strikeAngles,
    requestDraw,
    resize() {
      top.resize();
      side.resize();
    },
  };
}
