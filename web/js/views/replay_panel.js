// The match page's replay (docs/api.md "Replay"): the stored events of a rally, then of the next
// ones, drawn on the live view's tables (scene.js) with play, pause, a speed and a rally picker.
import { el, score } from '../util.js';
import { get, problemBox, showProblem } from '../api.js';
import { createTableScene, sceneLegend } from '../scene.js';
import { ReplayPlayer } from '../replay.js';

const MAX_EVENT_PAGES = 50;
const SPEEDS = ['0.5', '1', '2', '4'];

export function createReplayPanel() {
  const err = problemBox();
  const topCanvas = el('canvas', { id: 'replay-top', role: 'img', 'aria-label': 'Replay: the table from above' });
  const sideCanvas = el('canvas', { id: 'replay-side', role: 'img', 'aria-label': 'Replay: the table from the side' });
  const playBtn = el('button', { type: 'button', id: 'replay-play', disabled: true }, 'Play');
  const rallySelect = el('select', { id: 'replay-rally', disabled: true });
  const speedSelect = el('select', { id: 'replay-speed' },
    ...SPEEDS.map((s) => el('option', { value: s, selected: s === '1' }, `${s}×`)));
  const status = el('p', { class: 'muted', id: 'replay-status', role: 'status' }, 'No replay loaded.');
  const element = el('section', { class: 'card', id: 'replay', 'aria-label': 'Replay' },
    el('h3', {}, 'Replay'),
    el('div', { class: 'row' },
      playBtn,
      el('label', { for: 'replay-rally' }, 'Rally'), rallySelect,
      el('label', { for: 'replay-speed' }, 'Speed'), speedSelect),
    status, err,
    el('div', { class: 'canvas-host' }, topCanvas),
    el('div', { class: 'canvas-host' }, sideCanvas),
    sceneLegend('Replay legend'));

  let player = null;
  const scene = createTableScene(topCanvas, sideCanvas, { now: () => (player ? player.now() : 0) });
  let match = null;
  let rallies = [];
  let cache = new Map();  // rally → promise of its events

  function eventsOf(rally) {
    if (!cache.has(rally)) {
      const id = match.id;
      cache.set(rally, (async () => {
        const out = [];
        let token = null;
        for (let i = 0; i < MAX_EVENT_PAGES; i++) {
          const r = await get(`/api/matches/${encodeURIComponent(id)}/events`, { rally, page_size: 200, page_token: token });
          out.push(...(r.events || []));
          token = r.next_page_token;
          if (!token) break;
        }
        return out;
      })());
      cache.get(rally).catch(() => cache.delete(rally));
    }
    return cache.get(rally);
  }

  // The scene at the start of `rally`: the match, and the landings of the rallies before it.
  function prepare(rally) {
    scene.reset();
    scene.applyMatch(match);
    scene.state.landings = rallies.filter((r) => r.index < rally)
      .flatMap((r) => (r.strikes || []).map((s) => s.world_landing).filter(Boolean));
    if (rally + 1 < rallies.length) eventsOf(rally + 1).catch(() => {});  // the next, ahead
  }

  function onChange(p) {
    element.dataset.state = p.state;
    element.dataset.rally = p.rally === null ? '' : String(p.rally);
    element.dataset.shown = String(p.shown);
    element.dataset.events = String(p.events.length);
    element.dataset.speed = String(p.speed);
    playBtn.textContent = p.state === 'playing' ? 'Pause' : 'Play';
    playBtn.disabled = p.state === 'loading' || p.rally === null || !p.events.length;
    if (p.rally !== null && rallySelect.value !== String(p.rally)) rallySelect.value = String(p.rally);
    const st = scene.state;
    if (p.rally !== null && !p.events.length) {
      status.textContent = `No events stored for rally ${p.rally} (matches played before replays were kept have none).`;
    } else if (p.rally !== null) {
      status.textContent = `Rally ${p.rally} · event ${p.shown} of ${p.events.length} · ${p.speed}× · ` +
        `games ${score(st.games)}, points ${score(st.score)}${p.state === 'ended' ? ' · end of the match' : ''}`;
    }
  }

  player = new ReplayPlayer(scene, { load: eventsOf, prepare, onChange, onError: (e) => showProblem(err, e) });

  playBtn.addEventListener('click', () => {
    if (player.state === 'playing') player.pause();
    else player.play();
  });
  speedSelect.addEventListener('change', () => player.setSpeed(Number(speedSelect.value)));
  rallySelect.addEventListener('change', () => {
    showProblem(err, null);
    player.pick(Number(rallySelect.value)).catch((e) => showProblem(err, e));
  });

  return {
    element,
    // A match and its rallies (GET …/rallies): the picker lists them, rally 0 is loaded.
    async show(m, list) {
      player.pause();
      match = m;
      rallies = list;
      cache = new Map();
      player.rallies = list.length;
      showProblem(err, null);
      rallySelect.replaceChildren(...list.map((r) => el('option', { value: String(r.index) },
        `Rally ${r.index} (game ${r.game + 1}, ${r.winner}, ${score(r.score)})`)));
      rallySelect.disabled = !list.length;
      scene.resize();
      if (!list.length) {
        status.textContent = 'No rallies to replay.';
        return;
      }
      try {
        await player.pick(list[0].index, { play: false });
      } catch (e) {
        showProblem(err, e);
      }
    },
    // Leaving the match: stop playing.
    hide() {
      player.pause();
    },
  };
}
