// What the server offers, fetched once: strategies and the objective quantities.
import { get, isCoach } from './api.js';
import { el } from './util.js';

// pingpong plan's quantities (README); the OpenAPI enum, when the server lists one, wins.
const FALLBACK_QUANTITIES = [
  'landing_speed', 'landing_vy', 'landing_vz', 'spin', 'spin_x', 'spin_y', 'spin_z', 'spin_xy',
  'max_height', 'net_clearance', 'flight_time', 'sensitivity',
];
export const OPPONENTS = ['beginner', 'intermediate', 'advanced'];
// The named robots (MODEL.md §8) when the server does not list them; matches and drills
// default to the wrist.
export const FALLBACK_ROBOTS = [{ name: 'paper', description: null }, { name: 'wrist', description: null }];
export const DEFAULT_ROBOT = 'wrist';

let strategiesPromise = null;
let quantitiesPromise = null;
let robotsPromise = null;

export function strategies() {
  if (!strategiesPromise) {
    strategiesPromise = get('/api/strategies').then((r) => r.strategies || []);
    strategiesPromise.catch(() => { strategiesPromise = null; });
  }
  return strategiesPromise;
}

export function refreshStrategies() {
  strategiesPromise = null;
  return strategies();
}

function findQuantityEnum(node, depth = 0) {
  if (!node || typeof node !== 'object' || depth > 40) return null;
  if (Array.isArray(node.enum) && node.enum.includes('landing_speed')) return node.enum;
  for (const value of Object.values(node)) {
    const found = findQuantityEnum(value, depth + 1);
    if (found) return found;
  }
  return null;
}

export function quantities() {
  if (!quantitiesPromise) {
    quantitiesPromise = get('/api/openapi.json')
      .then((doc) => findQuantityEnum(doc) || FALLBACK_QUANTITIES)
      .catch(() => FALLBACK_QUANTITIES);
  }
  return quantitiesPromise;
}

// GET /api/robots, read defensively: {"robots": [...]} or a bare list, each entry a name or an
// object with `name`: the robot's description itself ({"name", "wrist": {"yaw": {"limit"}, …}})
// or one under `description`. Any failure or an empty list gives the two named robots, so the
// picker always works.
export function parseRobots(answer) {
  const list = Array.isArray(answer) ? answer : answer && Array.isArray(answer.robots) ? answer.robots : [];
  const out = [];
  for (const item of list) {
    const name = typeof item === 'string' ? item : item && typeof item.name === 'string' ? item.name : '';
    if (!name || out.some((r) => r.name === name)) continue;
    let description = null;
    if (item && typeof item === 'object') {
      description = item.description && typeof item.description === 'object' ? item.description : item;
    }
    out.push({ name, description });
  }
  return out.length ? out : FALLBACK_ROBOTS.map((r) => ({ ...r }));
}

export function robots() {
  if (!robotsPromise) {
    robotsPromise = get('/api/robots').then(parseRobots, () => {
      robotsPromise = null;  // asked again next time; the two named robots meanwhile
      return parseRobots(null);
    });
  }
  return robotsPromise;
}

function degrees(limit) {
  return typeof limit === 'number' && Number.isFinite(limit) ? `±${Math.round((limit * 180) / Math.PI)}°` : null;
}

// One line on what a robot can do, from its description when the server sent one.
export function robotHint(robot) {
  const d = robot && robot.description && typeof robot.description === 'object' ? robot.description : null;
  const w = d && d.wrist && typeof d.wrist === 'object' ? d.wrist : null;
  if (w || (robot && robot.name === 'wrist')) {
    const yaw = degrees(w && w.yaw && w.yaw.limit);
    const pitch = degrees(w && w.pitch && w.pitch.limit);
    const range = yaw || pitch ? ` (yaw ψ ${yaw || '?'}, pitch θ ${pitch || '?'})` : ' (yaw ψ and pitch θ)';
    return `${robot.name}: a wrist tilts the racket's face${range}, so it can aim across the table.`;
  }
  if (robot && robot.name === 'paper') return 'paper: the paper\u2019s robot, the racket\u2019s face fixed facing the opponent (+y).';
  return robot ? `${robot.name}: a robot the server describes.` : '';
}

// A robot <select> (default: the wrist, if offered) with a hint that follows the choice.
export function robotPicker(id, list) {
  const robotsList = list && list.length ? list : FALLBACK_ROBOTS;
  const names = robotsList.map((r) => r.name);
  const value = names.includes(DEFAULT_ROBOT) ? DEFAULT_ROBOT : names[0];
  const [label, sel] = select('Robot', id, names, value);
  coachOnly(sel);
  const hint = el('p', { class: 'muted hint', id: `${id}-hint` });
  const update = () => { hint.textContent = robotHint(robotsList.find((r) => r.name === sel.value)); };
  sel.addEventListener('change', update);
  update();
  return { label, select: sel, hint };
}

// Marks a write control: disabled without a coach token.
export function coachOnly(node) {
  if (!isCoach()) {
    node.disabled = true;
    node.title = 'read-only: no coach token';
    node.classList.add('readonly');
  }
  return node;
}

export function select(label, id, options, value) {
  const s = el('select', { id, name: id });
  for (const o of options) {
    const [v, text] = Array.isArray(o) ? o : [o, o];
    const opt = el('option', { value: v }, text);
    if (String(v) === String(value)) opt.selected = true;
    s.append(opt);
  }
  return [el('label', { for: id }, label), s];
}

// The robot's eyes (MODEL.md §9): the cameras' defaults, as the server's.
export const DEFAULT_CAMERA = { hz: 200, sigma: 0.002, latency: 0.010 };

// A sensing <select> (camera, the default, or state) and the camera's three numbers (SI units,
// as the API: Hz, m, s), disabled in state sensing. value() gives the request's members:
// {sensing} or {sensing, camera: {hz, sigma, latency}} (an empty number is left out, so the
// server's default applies; anything typed is sent as typed, for the server to judge).
export function sensingPicker(prefix) {
  const [label, sel] = select('Sensing', `${prefix}-sensing`,
    [['camera', 'camera (frames and a filter)'], ['state', 'state (read directly)']], 'camera');
  coachOnly(sel);
  const numbers = [
    ['hz', 'Camera rate (Hz)', '1'],
    ['sigma', 'Camera σ (m)', '0.0005'],
    ['latency', 'Camera latency (s)', '0.001'],
  ].map(([key, text, step]) => {
    const id = `${prefix}-camera-${key}`;
    const input = el('input', { id, name: id, type: 'number', step, inputmode: 'decimal', value: String(DEFAULT_CAMERA[key]) });
    coachOnly(input);
    return { key, label: el('label', { for: id }, text), input };
  });
  const update = () => {
    for (const n of numbers) n.input.disabled = sel.value !== 'camera' || !isCoach();
  };
  sel.addEventListener('change', update);
  update();
  return {
    fields: [[label, sel], ...numbers.map((n) => [n.label, n.input])],
    value() {
      const out = { sensing: sel.value };
      if (sel.value !== 'camera') return out;
      const camera = {};
      for (const n of numbers) {
        const text = n.input.value.trim();
        if (text !== '') camera[n.key] = Number(text);
      }
      out.camera = camera;
      return out;
    },
  };
}
