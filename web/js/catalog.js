// What the server offers, fetched once: strategies and the objective quantities.
import { get, isCoach } from './api.js';
import { el } from './util.js';

// pingpong plan's quantities (README); the OpenAPI enum, when the server lists one, wins.
const FALLBACK_QUANTITIES = [
  'landing_speed', 'landing_vy', 'landing_vz', 'spin', 'spin_x', 'spin_y', 'spin_z', 'spin_xy',
  'max_height', 'net_clearance', 'flight_time', 'sensitivity',
];
export const OPPONENTS = ['beginner', 'intermediate', 'advanced'];

let strategiesPromise = null;
let quantitiesPromise = null;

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
