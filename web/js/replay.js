// The replay of a stored match (GET /api/matches/{id}/events, docs/api.md "Replay"): a rally's
// envelopes fed, in seq order, to a table scene (scene.js) on a clock of their own, at the pace
// the server sent them to live watchers of a realtime match, times a speed; play, pause, a
// rally picked, then the next rallies in turn.

// The pause between two rallies [ms] (the server's rally_pause).
export const RALLY_PAUSE_MS = 1000;

// How long the server's pacer waits after an event [ms] (docs/server-ws.md): after
// ball_incoming the flight's lead_time (the toss's flight for a serve), after a struck ball's
// strike_executed its flight; nothing after the others.
export function pauseAfter(ev) {
  const p = (ev && ev.payload) || {};
  const last = Array.isArray(p.times) && p.times.length ? p.times[p.times.length - 1] : 0;
  let s = 0;
  if (ev.type === 'ball_incoming') s = p.serve && last > 0 ? last : p.lead_time;
  else if (ev.type === 'strike_executed' && p.hit) s = last;
  return Number.isFinite(s) && s > 0 ? s * 1000 : 0;
}

// When each event is shown [ms from the first], and when the rally's last wait is over.
export function timeline(events) {
  const at = [];
  let t = 0;
  for (const ev of events) {
    at.push(t);
    t += pauseAfter(ev);
  }
  return { at, end: t };
}

// Plays rallies on `scene`. `load(rally)` answers the rally's events (a promise);
// `prepare(rally)` resets the scene for it (the match, the earlier landings); `onChange(player)`
// is told of every change (state, rally, events shown, speed); `onError(e)` of a rally that
// could not be loaded while playing on. `rallies`: how many there are.
export class ReplayPlayer {
  constructor(scene, { load, prepare, onChange = () => {}, onError = () => {} }) {
    this.scene = scene;
    this.load = load;
    this.prepare = prepare;
    this.onChange = onChange;
    this.onError = onError;
    this.rallies = 0;
    this.rally = null;
    this.events = [];
    this.times = { at: [], end: 0 };
    this.shown = 0;        // events applied
    this.clock = 0;        // ms into the rally's timeline
    this.speed = 1;
    this.state = 'idle';   // idle | loading | paused | playing | ended
    this.wall = null;      // the page's time at the last tick
    this.frame = null;
    this.token = 0;        // the latest pick (a slower load of an earlier one is dropped)
  }

  // The clock the scene animates on.
  now() { return this.clock; }

  // Loads `rally` and shows its first events; plays on when `play` (or when playing already).
  async pick(rally, { play = this.state === 'playing' } = {}) {
    const token = ++this.token;
    this.stopTicking();
    this.state = 'loading';
    this.onChange(this);
    let events;
    try {
      events = await this.load(rally);
    } catch (e) {
      if (token === this.token) {
        this.state = 'paused';
        this.onChange(this);
      }
      throw e;
    }
    if (token !== this.token) return;
    this.rally = rally;
    this.events = events;
    this.times = timeline(events);
    this.shown = 0;
    this.clock = 0;
    this.prepare(rally);
    this.advance();
    this.state = play && events.length ? 'playing' : 'paused';
    if (this.state === 'playing') this.startTicking();
    this.onChange(this);
    this.scene.requestDraw();
  }

  play() {
    if (this.state === 'loading' || this.rally === null) return;
    if (this.state === 'ended' || this.done()) {
      this.pick(this.rally, { play: true }).catch((e) => this.onError(e));
      return;
    }
    this.state = 'playing';
    this.startTicking();
    this.onChange(this);
  }

  pause() {
    if (this.state !== 'playing') return;
    this.state = 'paused';
    this.stopTicking();
    this.onChange(this);
  }

  setSpeed(speed) {
    if (!(speed > 0)) return;
    this.speed = speed;
    this.onChange(this);
  }

  // Every event and the rally's pause shown.
  done() { return this.shown >= this.events.length && this.clock >= this.times.end + RALLY_PAUSE_MS; }

  // Applies the events whose time has come, through the scene (animated: their flights run on
  // the replay's clock).
  advance() {
    let applied = false;
    while (this.shown < this.events.length && this.times.at[this.shown] <= this.clock) {
      this.scene.apply(this.events[this.shown], { animate: true });
      this.shown++;
      applied = true;
    }
    if (applied) this.scene.requestDraw();
    return applied;
  }

  startTicking() {
    this.wall = performance.now();
    if (this.frame === null) this.frame = requestAnimationFrame((t) => this.tick(t));
  }

  stopTicking() {
    if (this.frame !== null) cancelAnimationFrame(this.frame);
    this.frame = null;
    this.wall = null;
  }

  tick(wallNow) {
    this.frame = null;
    if (this.state !== 'playing') return;
    const dt = Math.max(0, wallNow - (this.wall ?? wallNow));
    this.wall = wallNow;
    this.clock += dt * this.speed;
    if (this.advance()) this.onChange(this);
    if (this.done()) {
      if (this.rally + 1 < this.rallies) {
        this.pick(this.rally + 1, { play: true }).catch((e) => this.onError(e));
      } else {
        this.state = 'ended';
        this.onChange(this);
      }
      return;
    }
    this.frame = requestAnimationFrame((t) => this.tick(t));
  }
}
