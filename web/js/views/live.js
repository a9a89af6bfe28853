// Live match: the table from above and from the side, the scoreboard, the rally feed, and the
// controls to start, stop and steer a match.
import { el, clear, num, vec, mm } from '../util.js';
import { get, post, isCoach, problemBox, showProblem } from '../api.js';
import { strategies, quantities, robots, robotPicker, sensingPicker, coachOnly, select, OPPONENTS } from '../catalog.js';
import { objectivesEditor } from '../objectives.js';
import { createTableScene, sceneLegend } from '../scene.js';
import { anglesText, robotName } from '../racket.js';

const FEED_ROWS = 300;

export function createLiveView(root, socket) {
  // ---- layout ----
  const topCanvas = el('canvas', { id: 'live-top', role: 'img', 'aria-label': 'Table from above' });
  const sideCanvas = el('canvas', { id: 'live-side', role: 'img', 'aria-label': 'Table from the side' });
  const legend = sceneLegend();
  const matchTitle = el('h2', { id: 'live-title' }, 'No match followed');
  const matchInfo = el('p', { class: 'muted', id: 'live-info' }, 'Start a match, or wait for one to start.');
  const liveErr = problemBox();

  const sb = {
    robotGames: el('span', { class: 'games', 'aria-label': 'Robot games' }, '0'),
    oppGames: el('span', { class: 'games', 'aria-label': 'Opponent games' }, '0'),
    robotPoints: el('span', { class: 'points', 'aria-label': 'Robot points' }, '0'),
    oppPoints: el('span', { class: 'points', 'aria-label': 'Opponent points' }, '0'),
    robotServe: el('span', { class: 'serve', 'aria-label': 'Robot serves', hidden: true }, '● serve'),
    oppServe: el('span', { class: 'serve', 'aria-label': 'Opponent serves', hidden: true }, '● serve'),
    status: el('span', { class: 'pill', id: 'live-status' }, '—'),
    rally: el('span', { id: 'live-rally' }, '—'),
  };
  const scoreboard = el('section', { class: 'card scoreboard', id: 'scoreboard', 'aria-label': 'Scoreboard' },
    el('table', {},
      el('thead', {}, el('tr', {}, el('th', {}, ''), el('th', {}, 'Games'), el('th', {}, 'Points'), el('th', {}, ''))),
      el('tbody', {},
        el('tr', {}, el('th', { scope: 'row' }, 'Robot'), el('td', {}, sb.robotGames), el('td', {}, sb.robotPoints), el('td', {}, sb.robotServe)),
        el('tr', {}, el('th', { scope: 'row' }, 'Opponent'), el('td', {}, sb.oppGames), el('td', {}, sb.oppPoints), el('td', {}, sb.oppServe)))),
    el('p', { class: 'muted' }, 'Status ', sb.status, ' · rally ', sb.rally));

  const feedBody = el('tbody', { id: 'feed-body' });
  const feed = el('section', { class: 'card feed', 'aria-label': 'Rally feed' },
    el('h3', {}, 'Rally feed'),
    el('div', { class: 'scroll' },
      el('table', { class: 'data', id: 'rally-feed' },
        el('thead', {}, el('tr', {},
          ...['Rally', 'Strike', 'T (s)', 'Racket v (m/s)', 'Racket ψ, θ', 'Predicted landing (m)', 'World landing (m)',
            'Error (mm)', 'Plan time (ms)', 'Result'].map((h) => el('th', { scope: 'col' }, h)))),
        feedBody)));

  // controls
  const startErr = problemBox();
  const form = el('form', { id: 'start-form', class: 'grid-form', 'aria-label': 'Start a match', novalidate: true });
  const startBtn = coachOnly(el('button', { type: 'submit' }, 'Start match'));
  const stopBtn = coachOnly(el('button', { type: 'button', class: 'danger', disabled: true }, 'Stop match'));
  const steerErr = problemBox();
  const steerMsg = el('p', { class: 'ok', role: 'status', id: 'steer-status' });
  const steerObjectivesHost = el('div');
  const steerStrategyHost = el('div', { class: 'grid-form' });
  const applyObjectivesBtn = coachOnly(el('button', { type: 'button' }, 'Apply objectives to this match'));
  const applyStrategyBtn = coachOnly(el('button', { type: 'button' }, 'Switch strategy'));
  const changes = el('ul', { class: 'changes', 'aria-label': 'Changes applied' });

  const controls = el('section', { class: 'card controls', 'aria-label': 'Match controls' },
    el('h3', {}, 'Start a match'),
    form, startErr,
    el('div', { class: 'row' }, stopBtn));
  const steer = el('section', { class: 'card steer', 'aria-label': 'Steer the running match' },
    el('h3', {}, 'Steer the running match'),
    el('p', { class: 'muted' }, 'Applied from the next rally.'),
    steerObjectivesHost, el('div', { class: 'row' }, applyObjectivesBtn),
    steerStrategyHost, el('div', { class: 'row' }, applyStrategyBtn),
    steerMsg, steerErr, changes);

  root.append(
    el('div', { class: 'live-grid' },
      el('div', { class: 'live-main' },
        el('div', { class: 'card' }, matchTitle, matchInfo, liveErr,
          el('div', { class: 'canvas-host' }, topCanvas),
          el('div', { class: 'canvas-host' }, sideCanvas),
          legend),
        feed),
      scoreboard, controls, steer));

  const scene = createTableScene(topCanvas, sideCanvas);
  const requestDraw = () => scene.requestDraw();

  // ---- the followed match ----
  const logs = new Map();     // match id → events (seq order)
  const lastSeq = new Map();  // match id → last seq applied
  let followed = null;
  let awaiting = null;        // the id of a match we just started
  let st = scene.state;       // the followed match's state (scene.js)
  let feedKeys = new Map();   // "rally:strike" → its row in the feed

  function key(rally, strike) { return `${rally}:${strike}`; }

  function follow(id, match) {
    if (followed === id) {
      if (match && !st.match) applyMatch(match);  // the events may be ahead of this answer
      return;
    }
    followed = id;
    scene.reset();
    st = scene.state;
    feedKeys = new Map();
    clear(feedBody);
    clear(changes);
    steerMsg.textContent = '';
    if (match) applyMatch(match);
    socket.subscribe(id);
    for (const ev of logs.get(id) || []) apply(ev);
    render();
  }

  function applyMatch(m) { scene.applyMatch(m); }

  function onEvent(msg) {
    if (msg.type === 'error') {
      if (msg.payload) showProblem(liveErr, { problem: msg.payload });
      return;
    }
    if (msg.match === undefined || msg.match === null) return;
    const id = msg.match;
    if (typeof msg.seq !== 'number') {
      // a match that is over answers a subscription with its stored summary, without seq
      if (msg.type === 'match_over' && id === followed && msg.payload) {
        applyMatch(msg.payload);
        st.over = true;
        st.server = null;
        render();
      }
      return;
    }
    const seen = lastSeq.has(id) ? lastSeq.get(id) : -1;
    if (msg.seq <= seen) return;  // a duplicate (subscribed to the match and to all)
    lastSeq.set(id, msg.seq);
    if (id === followed && seen >= 0 && msg.seq > seen + 1) resync(id);  // missed events (a reconnect)
    if (!logs.has(id)) {
      logs.set(id, []);
      while (logs.size > 4) {
        const oldest = logs.keys().next().value;
        if (oldest === followed) break;
        logs.delete(oldest);
      }
    }
    const log = logs.get(id);
    if (log.length < 20000) log.push(msg);
    if (id === followed) {
      apply(msg);
      render();
    } else if (msg.type === 'match_started' && (awaiting === id || followed === null || (st.over && awaiting === null))) {
      follow(id, msg.payload);
    }
  }

  // After a gap in the events, the stored summary gives the score back.
  async function resync(id) {
    try {
      const m = await get(`/api/matches/${encodeURIComponent(id)}`);
      if (followed !== id) return;
      const rally = st.rally;
      applyMatch(m);
      st.rally = rally;
      render();
    } catch (err) {
      showProblem(liveErr, err);
    }
  }


  // An event of the followed match: into the scene (animated at the ball's pace for a realtime
  // match in play), then the feed and the list of changes.
  function apply(ev) {
    const p = ev.payload || {};
    const s = scene.apply(ev, { animate: st.pace === 'realtime' && !st.over });
    switch (ev.type) {
      case 'strike_planned':
      case 'strike_executed':
        feedRow(s);
        break;
      case 'objectives_changed':
      case 'strategy_changed': {
        const what = ev.type === 'objectives_changed'
          ? `objectives: ${(p.objectives || []).map((o) => `${o.goal} ${o.quantity} × ${o.weight}`).join(', ') || 'none'}`
          : `strategy: ${p.strategy}`;
        changes.prepend(el('li', {}, `from rally ${p.from_rally}: ${what}`));
        break;
      }
      default:
        break;
    }
  }

  function feedRow(s) {
    const k = key(s.rally, s.strike);
    const pl = s.planned || {};
    const ex = s.executed;
    const result = !ex ? (pl.feasible === false ? `infeasible${pl.reason ? ': ' + pl.reason : ''}` : pl.serve ? 'served' : 'planned')
      : ex.miss ? `missed (${ex.miss})` : ex.hit_net ? 'net' : ex.on_opponent_half ? 'on table' : ex.hit ? 'out' : 'no hit';
    const cells = [
      String(s.rally), String(s.strike) + (pl.serve ? ' (serve)' : ''),
      num(pl.time, 3), vec(pl.racket_velocity, 2), anglesText(scene.strikeAngles(s)), vec(pl.predicted_landing, 3),
      ex ? vec(ex.landing, 3) : '—', ex ? mm(ex.error) : '—',
      pl.plan_time !== undefined ? num(pl.plan_time * 1000, 1) : '—', result,
    ];
    let tr = feedKeys.get(k);
    if (!tr) {
      tr = el('tr', { dataset: { rally: s.rally, strike: s.strike } });
      feedKeys.set(k, tr);
      feedBody.prepend(tr);
      while (feedBody.rows.length > FEED_ROWS) {
        const last = feedBody.rows[feedBody.rows.length - 1];
        feedKeys.delete(key(last.dataset.rally, last.dataset.strike));
        last.remove();
      }
    }
    tr.replaceChildren(...cells.map((c) => el('td', {}, c)));
    tr.className = ex ? (ex.on_opponent_half ? 'good' : 'bad') : '';
  }

  // The racket's angles of a strike: as executed when the event has them, else as planned.

  function render() {
    sb.robotGames.textContent = String(st.games[0]);
    sb.oppGames.textContent = String(st.games[1]);
    sb.robotPoints.textContent = String(st.score[0]);
    sb.oppPoints.textContent = String(st.score[1]);
    sb.robotServe.hidden = st.server !== 'robot';
    sb.oppServe.hidden = st.server !== 'opponent';
    sb.status.textContent = st.status || '—';
    sb.status.dataset.status = st.status || '';
    sb.rally.textContent = st.rally === null ? '—' : String(st.rally);
    const m = st.match;
    if (followed !== null) {
      matchTitle.textContent = `Match ${followed}`;
      const robot = m ? robotName(m.robot) : null;
      matchInfo.dataset.robot = robot || '';
      matchInfo.dataset.sensing = (m && m.sensing) || '';
      matchInfo.replaceChildren(
        m ? el('strong', { class: 'robot-name' }, robot ? `${robot} robot` : 'paper robot (not recorded)') : '',
        m ? `: ${m.strategy} vs ${typeof m.opponent === 'string' ? m.opponent : 'custom opponent'}, best of ${m.best_of}, ${m.pace}, ${m.preset} preset, seed ${m.seed}` : '',
        m && m.sensing ? `, ${sensingText(m)}` : '',
        m && m.winner ? ` — winner: ${m.winner}` : '',
        ' · ', el('a', { href: `#/match/${encodeURIComponent(followed)}` }, 'match page'));
    }
    const running = st.status === 'running';
    stopBtn.disabled = !isCoach() || !running;
    applyObjectivesBtn.disabled = !isCoach() || !running;
    applyStrategyBtn.disabled = !isCoach() || !running;
    root.dataset.points = String(st.counts.points);
    requestDraw();
  }

  // "camera 200 Hz, σ 2 mm, 10 ms" or "state sensing".
  function sensingText(m) {
    const c = m.camera;
    if (m.sensing !== 'camera' || !c) return `${m.sensing} sensing`;
    return `camera ${num(c.hz, 0)} Hz, σ ${num(c.sigma * 1000, 1)} mm, ${num(c.latency * 1000, 0)} ms`;
  }

  // ---- controls ----
  let objectivesEd = null;
  let strategySelect = null;
  let sensing = null;

  async function buildControls() {
    try {
      const [list, qs, robotList] = await Promise.all([strategies(), quantities(), robots()]);
      const names = list.map((s) => s.name);
      clear(form);
      const picker = robotPicker('start-robot', robotList);
      sensing = sensingPicker('start');
      const fields = [
        [picker.label, picker.select],
        select('Strategy', 'start-strategy', names, names[0]),
        select('Opponent', 'start-opponent', OPPONENTS, 'intermediate'),
        select('Best of', 'start-best-of', ['1', '3', '5', '7'], '5'),
        select('Pace', 'start-pace', [['fast', 'fast (as fast as it plays)'], ['realtime', 'real time']], 'fast'),
        select('Preset', 'start-preset', ['default', 'paper'], 'default'),
        [el('label', { for: 'start-seed' }, 'Seed (optional)'),
          el('input', { id: 'start-seed', name: 'seed', type: 'number', min: '0', step: '1', inputmode: 'numeric' })],
        ...sensing.fields,
      ];
      for (const [label, input] of fields) {
        coachOnly(input);
        form.append(el('div', { class: 'field' }, label, input));
      }
      form.append(picker.hint, el('div', { class: 'row' }, startBtn));
      objectivesEd = objectivesEditor(qs, { label: 'Match objective' });
      steerObjectivesHost.replaceChildren(el('h4', {}, 'Objectives'), objectivesEd.element);
      try {
        const cur = await get('/api/objectives');
        objectivesEd.setValue(cur.objectives);
      } catch {
        objectivesEd.setValue([]);
      }
      const [l, s] = select('Strategy for the next rallies', 'steer-strategy', names, names[0]);
      strategySelect = coachOnly(s);
      steerStrategyHost.replaceChildren(el('div', { class: 'field' }, l, s));
      render();
    } catch (err) {
      showProblem(startErr, err);
    }
  }

  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    showProblem(startErr, null);
    const body = {
      robot: form.querySelector('#start-robot').value,
      strategy: form.querySelector('#start-strategy').value,
      opponent: form.querySelector('#start-opponent').value,
      best_of: Number(form.querySelector('#start-best-of').value),
      pace: form.querySelector('#start-pace').value,
      preset: form.querySelector('#start-preset').value,
      ...(sensing ? sensing.value() : {}),
    };
    const seed = form.querySelector('#start-seed').value.trim();
    if (seed !== '') body.seed = Number(seed);
    startBtn.disabled = true;
    try {
      const m = await post('/api/matches', body);
      awaiting = m.id;
      follow(m.id, m);
    } catch (err) {
      showProblem(startErr, err);
    } finally {
      startBtn.disabled = !isCoach();
    }
  });

  stopBtn.addEventListener('click', async () => {
    showProblem(startErr, null);
    if (followed === null) return;
    try {
      const m = await post(`/api/matches/${encodeURIComponent(followed)}/stop`);
      applyMatch(m);
      render();
    } catch (err) {
      showProblem(startErr, err);
    }
  });

  applyObjectivesBtn.addEventListener('click', async () => {
    showProblem(steerErr, null);
    steerMsg.textContent = '';
    try {
      const ack = await socket.requestAck('set_objectives', followed, { objectives: objectivesEd.getValue() });
      steerMsg.textContent = `Objectives accepted: applied from rally ${ack.from_rally}.`;
    } catch (p) {
      showProblem(steerErr, { problem: p });
    }
  });

  applyStrategyBtn.addEventListener('click', async () => {
    showProblem(steerErr, null);
    steerMsg.textContent = '';
    try {
      const ack = await socket.requestAck('set_strategy', followed, { strategy: strategySelect.value });
      steerMsg.textContent = `Strategy ${strategySelect.value} accepted: applied from rally ${ack.from_rally}.`;
    } catch (p) {
      showProblem(steerErr, { problem: p });
    }
  });

  socket.onEvent(onEvent);
  socket.subscribe('all');

  async function findRunning() {
    try {
      const r = await get('/api/matches', { status: 'running', page_size: 1 });
      let m = r.matches && r.matches[0];
      if (!m) {
        // none running: the latest match's final score, until a new one starts
        const latest = await get('/api/matches', { page_size: 1 });
        m = latest.matches && latest.matches[0];
      }
      if (m && followed === null) follow(m.id, m);
    } catch (err) {
      showProblem(liveErr, err);
    }
  }

  let built = false;
  return {
    show() {
      if (!built) {
        built = true;
        buildControls();
        findRunning();
      }
      scene.resize();
      render();
    },
  };
}
