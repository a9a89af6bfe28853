// Training: program a drill (a form that builds the Drill JSON, or pasted JSON), start it, and
// watch its per-ball results come in.
import { el, clear, when, mm, pct, vec, num } from '../util.js';
import { get, post, isCoach, problemBox, showProblem, csvUrl, csvLink } from '../api.js';
import { strategies, robots, robotPicker, sensingPicker, coachOnly, select } from '../catalog.js';
import { TableView, COLORS } from '../tableview.js';
import { robotName } from '../racket.js';

const SPINS = ['topspin', 'backspin', 'sidespin', 'flat'];
const POLL_MS = 500;

function defaultBalls() {
  return [
    { placement: [0.35, -0.9], placement_spread: 0.05, speed: 5.5, speed_spread: 0.3, spin: 'topspin', spin_amount: 30, spin_spread: 5, interval: 1.5, repeat: 5 },
    { placement: [-0.35, -0.9], placement_spread: 0.05, speed: 5.0, speed_spread: 0, spin: 'backspin', spin_amount: 40, spin_spread: 0, interval: 1.5, repeat: 5 },
  ];
}

export function createTrainingView(root) {
  const err = problemBox();
  const form = el('form', { id: 'drill-form', 'aria-label': 'Drill program', novalidate: true });
  const ballsHost = el('div', { class: 'balls' });
  const jsonArea = el('textarea', { id: 'drill-json', rows: 12, spellcheck: 'false' });
  const useJson = el('input', { type: 'checkbox', id: 'drill-use-json' });
  const startBtn = coachOnly(el('button', { type: 'submit' }, 'Start drill'));
  const sessionHost = el('div', { id: 'session' });
  const ballsBody = el('tbody', { id: 'drill-balls-body' });
  const mapCanvas = el('canvas', { id: 'drill-map', role: 'img', 'aria-label': 'Drill landing map' });
  const listBody = el('tbody', { id: 'sessions-body' });
  const listErr = problemBox();

  const name = coachOnly(el('input', { id: 'drill-name', value: 'forehand-backhand' }));
  const feeder = ['x', 'y', 'z'].map((a, i) => coachOnly(el('input', { id: `drill-feeder-${a}`, type: 'number', step: 'any', value: String([0, 1.6, 0.3][i]), 'aria-label': `Feeder ${a} (m)` })));
  const seed = coachOnly(el('input', { id: 'drill-seed', type: 'number', min: '0', step: '1' }));
  const strategyHost = el('div', { class: 'field' });
  const robotHost = el('div', { class: 'field' });
  const robotHintHost = el('p', { class: 'muted hint' });
  const sensing = sensingPicker('drill');
  const [presetLabel, preset] = select('Preset', 'drill-preset', ['default', 'paper'], 'default');
  coachOnly(preset);
  coachOnly(useJson);
  coachOnly(jsonArea);

  let balls = defaultBalls();

  function ballRow(b, i) {
    const n = i + 1;
    const field = (key, label, value, attrs = {}) => {
      const input = coachOnly(el('input', { type: 'number', step: 'any', value: String(value ?? ''), 'aria-label': `Ball ${n} ${label}`, ...attrs }));
      input.addEventListener('input', () => {
        const v = input.value.trim() === '' ? undefined : Number(input.value);
        if (key === 'px') b.placement[0] = v;
        else if (key === 'py') b.placement[1] = v;
        else b[key] = v;
        syncJson();
      });
      return el('label', { class: 'mini' }, el('span', {}, label), input);
    };
    const spin = coachOnly(el('select', { 'aria-label': `Ball ${n} spin` }, ...SPINS.map((s) => el('option', { value: s, selected: s === b.spin }, s))));
    spin.addEventListener('change', () => { b.spin = spin.value; syncJson(); });
    const rm = coachOnly(el('button', { type: 'button', class: 'icon', 'aria-label': `Remove ball ${n}` }, '✕'));
    rm.addEventListener('click', () => { balls.splice(i, 1); renderBalls(); });
    return el('fieldset', { class: 'ball' }, el('legend', {}, `Ball ${n}`),
      field('px', 'placement x (m)', b.placement[0]), field('py', 'placement y (m)', b.placement[1]),
      field('placement_spread', 'spread (m)', b.placement_spread, { min: '0' }),
      field('speed', 'speed (m/s)', b.speed, { min: '0' }), field('speed_spread', 'speed spread', b.speed_spread, { min: '0' }),
      el('label', { class: 'mini' }, el('span', {}, 'spin'), spin),
      field('spin_amount', 'spin (rad/s)', b.spin_amount, { min: '0' }), field('spin_spread', 'spin spread', b.spin_spread, { min: '0' }),
      field('interval', 'interval (s)', b.interval, { min: '0.5', max: '60' }), field('repeat', 'repeat', b.repeat, { min: '1', max: '1000', step: '1' }),
      rm);
  }

  function renderBalls() {
    clear(ballsHost);
    balls.forEach((b, i) => ballsHost.append(ballRow(b, i)));
    syncJson();
  }

  function drillFromForm() {
    const drill = {
      name: name.value,
      feeder: feeder.map((f) => (f.value.trim() === '' ? undefined : Number(f.value))),
      balls: balls.map((b) => {
        const o = {};
        for (const [k, v] of Object.entries(b)) if (v !== undefined && !(typeof v === 'number' && Number.isNaN(v))) o[k] = v;
        return o;
      }),
    };
    return drill;
  }

  function syncJson() {
    if (!useJson.checked) jsonArea.value = JSON.stringify(drillFromForm(), null, 2);
  }

  const addBall = coachOnly(el('button', { type: 'button', class: 'secondary' }, 'Add ball'));
  addBall.addEventListener('click', () => {
    balls.push({ placement: [0, -0.8], placement_spread: 0, speed: 5, speed_spread: 0, spin: 'flat', spin_amount: 10, spin_spread: 0, interval: 1.5, repeat: 1 });
    renderBalls();
  });
  name.addEventListener('input', syncJson);
  feeder.forEach((f) => f.addEventListener('input', syncJson));
  useJson.addEventListener('change', () => {
    jsonArea.readOnly = !useJson.checked;
    syncJson();
  });
  jsonArea.readOnly = true;

  form.append(
    el('div', { class: 'grid-form' },
      el('div', { class: 'field' }, el('label', { for: 'drill-name' }, 'Drill name'), name),
      el('div', { class: 'field wide' }, el('span', { class: 'label' }, 'Feeder position x, y, z (m)'), el('div', { class: 'row tight' }, ...feeder)),
      robotHost,
      strategyHost,
      el('div', { class: 'field' }, presetLabel, preset),
      el('div', { class: 'field' }, el('label', { for: 'drill-seed' }, 'Seed (optional)'), seed),
      ...sensing.fields.map(([label, input]) => el('div', { class: 'field' }, label, input)),
      robotHintHost),
    el('h3', {}, 'Balls'), ballsHost, el('div', { class: 'row' }, addBall),
    el('details', {}, el('summary', {}, 'Drill JSON'),
      el('div', { class: 'row' }, useJson, el('label', { for: 'drill-use-json' }, 'Edit the JSON instead of the form')),
      el('label', { for: 'drill-json', class: 'label' }, 'Drill JSON'), jsonArea),
    el('div', { class: 'row' }, startBtn), err);

  root.append(
    el('section', { class: 'card', 'aria-label': 'Program a drill' }, el('h2', {}, 'Program a drill'), form),
    el('section', { class: 'card', 'aria-label': 'Drill results' }, el('h2', {}, 'Results'), sessionHost,
      el('div', { class: 'two-col' },
        el('div', { class: 'canvas-host' }, mapCanvas),
        el('div', { class: 'scroll' }, el('table', { class: 'data', id: 'drill-balls' },
          el('thead', {}, el('tr', {}, ...['#', 'Aim (m)', 'Speed', 'Feasible', 'Hit', 'Returned', 'Target (m)', 'Landing (m)', 'Error (mm)'].map((h) => el('th', { scope: 'col' }, h)))),
          ballsBody)))),
    el('section', { class: 'card', 'aria-label': 'Training sessions' }, el('h2', {}, 'Sessions'), listErr,
      el('div', { class: 'scroll' }, el('table', { class: 'data' },
        el('thead', {}, el('tr', {}, ...['Started', 'Status', 'Drill', 'Robot', 'Strategy', 'Fed', 'Returned', 'Return rate', 'Mean error (mm)', ''].map((h) => el('th', { scope: 'col' }, h)))),
        listBody))));

  const map = new TableView(mapCanvas, 'top');
  let landings = [];
  let mapCounts = null;
  map.onResize = () => drawMap();
  function drawMap() {
    map.begin();
    if (mapCounts) map.heat(mapCounts);
    for (const p of landings) map.dot(p, COLORS.landing, 3);
  }

  let pollTimer = null;
  let sessionId = null;

  function renderSession(s) {
    const drillName = typeof s.drill === 'string' ? s.drill : s.drill && s.drill.name;
    const robot = robotName(s.robot);
    sessionHost.replaceChildren(el('p', { id: 'session-summary', dataset: { status: s.status, robot: robot || '' } },
      `Session ${s.id} (${drillName || 'drill'}, ${robot ? robot + ' robot' : 'paper robot (not recorded)'}, ${s.strategy}, seed ${s.seed}): ${s.status} — `,
      `fed ${s.fed ?? 0}, returned ${s.returned ?? 0} (${pct(s.return_rate)}), error mean ${mm(s.mean_error)} mm, `,
      `median ${mm(s.median_error)} mm, p90 ${mm(s.p90_error)} mm`,
      s.sensing ? `; ${s.sensing} sensing` : '',
      s.median_estimate_error ? `, estimate error at the strike ${mm(s.median_estimate_error.position)} mm, ${num(s.median_estimate_error.velocity, 3)} m/s` : ''));
    if (s.status !== 'running') {  // the balls are stored when the session ends
      const link = csvLink('session-balls-csv', 'Download balls (CSV)');
      link.href = csvUrl(`/api/training-sessions/${encodeURIComponent(s.id)}/balls`);
      sessionHost.append(el('p', {}, link));
    }
    clear(ballsBody);
    for (const b of s.balls || []) {
      ballsBody.append(el('tr', {},
        el('td', {}, String(b.index)), el('td', {}, vec(b.aim && b.aim.bounce_point, 2)), el('td', {}, num(b.aim && b.aim.speed, 2)),
        el('td', {}, b.feasible ? 'yes' : `no${b.reason ? ': ' + b.reason : ''}`), el('td', {}, b.hit ? 'yes' : 'no'),
        el('td', {}, b.returned ? 'yes' : 'no'), el('td', {}, vec(b.target, 3)), el('td', {}, vec(b.landing, 3)), el('td', {}, mm(b.error))));
    }
    ballsBody.parentElement.dataset.balls = String((s.balls || []).length);
    landings = (s.balls || []).map((b) => b.landing).filter(Boolean);
    mapCounts = s.landing_map || null;
    drawMap();
  }

  async function poll() {
    clearTimeout(pollTimer);
    if (sessionId === null) return;
    try {
      const s = await get(`/api/training-sessions/${encodeURIComponent(sessionId)}`);
      renderSession(s);
      if (s.status === 'running') pollTimer = setTimeout(poll, POLL_MS);
      else loadList();
    } catch (e) {
      showProblem(err, e);
    }
  }

  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    showProblem(err, null);
    let drill;
    if (useJson.checked) {
      try {
        drill = JSON.parse(jsonArea.value);
      } catch (e) {
        showProblem(err, { problem: { title: 'Bad drill JSON', detail: e.message, field: 'drill' } });
        return;
      }
    } else {
      drill = drillFromForm();
    }
    const robotSelect = robotHost.querySelector('select');
    const body = { drill, robot: robotSelect ? robotSelect.value : 'wrist', strategy: strategyHost.querySelector('select').value, preset: preset.value, ...sensing.value() };
    if (seed.value.trim() !== '') body.seed = Number(seed.value);
    try {
      const s = await post('/api/training-sessions', body);
      sessionId = s.id;
      renderSession(s);
      poll();
      loadList();
    } catch (e) {
      showProblem(err, e);
    }
  });

  async function loadList() {
    showProblem(listErr, null);
    try {
      const r = await get('/api/training-sessions', { page_size: 20 });
      clear(listBody);
      for (const s of r.training_sessions || []) {
        const open = el('button', { type: 'button', class: 'link', 'aria-label': `Show session ${s.id}` }, 'show');
        open.addEventListener('click', () => { sessionId = s.id; poll(); });
        const drillName = typeof s.drill === 'string' ? s.drill : s.drill && s.drill.name;
        listBody.append(el('tr', {}, el('td', {}, when(s.started_at)), el('td', {}, s.status), el('td', {}, drillName || '—'),
          el('td', {}, robotName(s.robot) || '—'), el('td', {}, s.strategy), el('td', {}, String(s.fed ?? '—')), el('td', {}, String(s.returned ?? '—')),
          el('td', {}, pct(s.return_rate)), el('td', {}, mm(s.mean_error)), el('td', {}, open)));
      }
      if (!listBody.rows.length) listBody.append(el('tr', {}, el('td', { colspan: 10, class: 'muted' }, 'No sessions yet.')));
    } catch (e) {
      showProblem(listErr, e);
    }
  }

  let built = false;
  return {
    async show() {
      map.resize();
      drawMap();
      if (!built) {
        built = true;
        renderBalls();
        robots().then((list) => {
          const picker = robotPicker('drill-robot', list);
          robotHost.replaceChildren(picker.label, picker.select);
          robotHintHost.replaceWith(picker.hint);
        });
        try {
          const list = await strategies();
          const [l, s] = select('Strategy', 'drill-strategy', list.map((x) => x.name), list[0]?.name);
          coachOnly(s);
          strategyHost.replaceChildren(l, s);
        } catch (e) {
          showProblem(err, e);
        }
      }
      startBtn.disabled = !isCoach();
      loadList();
    },
  };
}
