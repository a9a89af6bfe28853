// The dashboard's entry: the coach token, the live connection and the hash router.
import { initToken, isCoach } from './api.js';
import { LiveSocket } from './ws.js';
import { createLiveView } from './views/live.js';
import { createHistoryView } from './views/history.js';
import { createMatchView } from './views/match.js';
import { createTrainingView } from './views/training.js';
import { createSettingsView } from './views/settings.js';

initToken();
const coach = isCoach();
document.body.dataset.mode = coach ? 'coach' : 'readonly';
document.getElementById('readonly-banner').hidden = coach;
const auth = document.getElementById('auth-state');
auth.textContent = coach ? 'coach' : 'read-only';
auth.dataset.mode = coach ? 'coach' : 'readonly';

const socket = new LiveSocket();
const wsState = document.getElementById('ws-state');
socket.onState((state, detail) => {
  wsState.dataset.state = state;
  wsState.textContent = { idle: 'not connected', connecting: 'connecting…', reconnecting: 'reconnecting…', open: 'live', closed: 'disconnected' }[state] || state;
  wsState.title = detail || `live connection: ${state}`;
});
socket.connect();

const views = {
  live: createLiveView(document.getElementById('view-live'), socket),
  history: createHistoryView(document.getElementById('view-history')),
  match: createMatchView(document.getElementById('view-match')),
  training: createTrainingView(document.getElementById('view-training')),
  settings: createSettingsView(document.getElementById('view-settings')),
};

function route() {
  const hash = window.location.hash.replace(/^#\/?/, '');
  const [name, ...rest] = hash.split('/');
  const view = views[name] ? name : 'live';
  for (const key of Object.keys(views)) {
    document.getElementById(`view-${key}`).hidden = key !== view;
    if (key !== view && views[key].hide) views[key].hide();  // e.g. a replay stops playing
  }
  for (const a of document.querySelectorAll('nav a')) {
    const active = a.dataset.route === view || (view === 'match' && a.dataset.route === 'history');
    if (active) a.setAttribute('aria-current', 'page');
    else a.removeAttribute('aria-current');
  }
  document.body.dataset.view = view;
  views[view].show(rest.map(decodeURIComponent).join('/'));
}

window.addEventListener('hashchange', route);
route();
