// The WebSocket to /ws: subscribes, reconnects with backoff, and reports its state.
import { token } from './api.js';

export class LiveSocket {
  constructor() {
    this.ws = null;
    this.state = 'idle';
    this.subscriptions = new Set();  // match ids or 'all'
    this.listeners = new Set();
    this.stateListeners = new Set();
    this.pending = [];  // coach requests awaiting their ack or error, oldest first
    this.retry = 0;
    this.timer = null;
    this.coach = false;
  }

  url() {
    const proto = window.location.protocol === 'https:' ? 'wss:' : 'ws:';
    return `${proto}//${window.location.host}/ws`;
  }

  connect() {
    if (this.ws && (this.ws.readyState === WebSocket.OPEN || this.ws.readyState === WebSocket.CONNECTING)) return;
    this.setState(this.retry ? 'reconnecting' : 'connecting');
    const ws = new WebSocket(this.url());
    this.ws = ws;
    ws.addEventListener('open', () => {
      this.retry = 0;
      this.setState('open');
      for (const match of this.subscriptions) this.sendSubscribe(match);
    });
    ws.addEventListener('message', (ev) => {
      let msg;
      try {
        msg = JSON.parse(ev.data);
      } catch {
        return;
      }
      this.onMessage(msg);
    });
    ws.addEventListener('close', (ev) => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.coach = false;
      for (const p of this.pending.splice(0)) p.reject({ title: 'Disconnected', detail: 'the connection closed before the server answered' });
      this.scheduleReconnect(ev.code);
    });
    ws.addEventListener('error', () => { /* the close event follows */ });
  }

  scheduleReconnect(code) {
    const delay = Math.min(10000, 500 * 2 ** this.retry) * (0.75 + Math.random() * 0.5);
    this.retry += 1;
    this.setState('closed', `closed${code ? ' (' + code + ')' : ''}; retrying in ${(delay / 1000).toFixed(1)} s`);
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.connect(), delay);
  }

  setState(state, detail = '') {
    this.state = state;
    for (const fn of this.stateListeners) fn(state, detail);
  }

  onState(fn) { this.stateListeners.add(fn); fn(this.state, ''); }
  onEvent(fn) { this.listeners.add(fn); }

  send(msg) {
    if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return false;
    this.ws.send(JSON.stringify(msg));
    return true;
  }

  sendSubscribe(match) {
    const msg = { type: 'subscribe', match };
    if (token()) msg.token = token();
    this.send(msg);
  }

  subscribe(match) {
    if (this.subscriptions.has(match)) return;
    this.subscriptions.add(match);
    this.sendSubscribe(match);
  }

  unsubscribe(match) {
    if (!this.subscriptions.delete(match)) return;
    this.send({ type: 'unsubscribe', match });
  }

  // A coach request (set_objectives, set_strategy): resolves with the ack's payload.
  requestAck(type, match, payload) {
    return new Promise((resolve, reject) => {
      if (!this.send({ type, match, payload })) {
        reject({ title: 'Not connected', detail: 'the live connection is not open; try again in a moment' });
        return;
      }
      this.pending.push({ type, match, resolve, reject });
      setTimeout(() => {
        const i = this.pending.findIndex((p) => p.resolve === resolve);
        if (i >= 0) {
          this.pending.splice(i, 1);
          reject({ title: 'No answer', detail: `the server did not acknowledge ${type} within 10 s` });
        }
      }, 10000);
    });
  }

  onMessage(msg) {
    if (msg.type === 'subscribed' && msg.payload) {
      this.coach = this.coach || Boolean(msg.payload.coach);
    } else if (msg.type === 'ack' && msg.payload) {
      const i = this.pending.findIndex((p) => p.type === msg.payload.request);
      if (i >= 0) this.pending.splice(i, 1)[0].resolve(msg.payload);
    } else if (msg.type === 'error' && this.pending.length) {
      this.pending.shift().reject(msg.payload || { title: 'Error' });
    }
    for (const fn of this.listeners) fn(msg);
  }
}
