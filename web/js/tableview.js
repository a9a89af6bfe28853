// The table drawn to scale on a canvas, from above (y along, x across) or from the side
// (y along, z up). MODEL.md §1: origin at the table's centre, 2.74 m × 1.525 m, net 0.1525 m
// high at y = 0 over |x| ≤ 0.9125; the robot at −y (left), the opponent at +y (right).
import { racketSegment, inPlane } from './racket.js';

export const TABLE = {
  length: 2.74, width: 1.525, netHeight: 0.1525, netHalfSpan: 0.9125, floor: -0.76,
};

const HALF_L = TABLE.length / 2;
const HALF_W = TABLE.width / 2;

// The world window each view shows [m].
const WINDOWS = {
  top: { h: [-1.85, 1.85], v: [-1.0, 1.0] },   // horizontal: y; vertical: x (+x down)
  side: { h: [-1.85, 1.85], v: [-0.25, 0.9] },    // horizontal: y; vertical: z (up)
};

export const COLORS = {
  table: '#1d5c8c', line: '#f4f7fb', net: '#e9eef3', floor: '#5b6470',
  incoming: '#f39c12', predicted: '#6ab0ff', outgoing: '#2ecc71', target: '#ff5a5f',
  landing: '#ffe066', contact: '#ffffff', ball: '#fff7e0', old: 'rgba(255,224,102,0.55)',
  racket: '#e056fd', frame: '#9be7ff', track: '#c792ea', band: 'rgba(199,146,234,0.22)',
};

export class TableView {
  constructor(canvas, kind) {
    this.canvas = canvas;
    this.kind = kind;
    this.win = WINDOWS[kind];
    this.ctx = canvas.getContext('2d');
    this.cssW = 0;
    this.cssH = 0;
    this.onResize = null;
    const ro = new ResizeObserver(() => this.resize());
    ro.observe(canvas.parentElement || canvas);
    this.resize();
  }

  aspect() {
    return (this.win.v[1] - this.win.v[0]) / (this.win.h[1] - this.win.h[0]);
  }

  resize() {
    const parent = this.canvas.parentElement;
    const maxW = Number(this.canvas.dataset.maxWidth) || 760;
    const w = Math.max(200, Math.min(maxW, Math.floor(parent ? parent.clientWidth : 600)));
    const h = Math.round(w * this.aspect());
    if (w === this.cssW && h === this.cssH && this.dpr === window.devicePixelRatio) return;
    this.cssW = w;
    this.cssH = h;
    this.dpr = window.devicePixelRatio || 1;
    this.canvas.style.width = w + 'px';
    this.canvas.style.height = h + 'px';
    this.canvas.width = Math.round(w * this.dpr);
    this.canvas.height = Math.round(h * this.dpr);
    this.scale = w / (this.win.h[1] - this.win.h[0]);  // px per metre, the same on both axes
    if (this.onResize) this.onResize();
  }

  // World point [x, y, z] (or [x, y]) → canvas px (CSS pixels).
  px(p) {
    const y = p[1];
    const hx = (y - this.win.h[0]) * this.scale;
    let vy;
    if (this.kind === 'top') vy = (p[0] - this.win.v[0]) * this.scale;  // +x down
    else vy = (this.win.v[1] - (p[2] ?? 0)) * this.scale;
    return [hx, vy];
  }

  begin() {
    const c = this.ctx;
    c.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    c.clearRect(0, 0, this.cssW, this.cssH);
    c.fillStyle = '#0e1620';
    c.fillRect(0, 0, this.cssW, this.cssH);
    if (this.kind === 'top') this.drawTop();
    else this.drawSide();
  }

  drawTop() {
    const c = this.ctx;
    const [x0, y0] = this.px([-HALF_W, -HALF_L]);
    const [x1, y1] = this.px([HALF_W, HALF_L]);
    c.fillStyle = COLORS.table;
    c.fillRect(x0, y0, x1 - x0, y1 - y0);
    c.strokeStyle = COLORS.line;
    c.lineWidth = 2;
    c.strokeRect(x0, y0, x1 - x0, y1 - y0);
    // centre line (doubles), along y at x = 0
    c.lineWidth = 1;
    this.line([[0, -HALF_L], [0, HALF_L]], COLORS.line);
    // the net, across x at y = 0, wider than the table
    c.lineWidth = 3;
    this.line([[-TABLE.netHalfSpan, 0], [TABLE.netHalfSpan, 0]], COLORS.net);
    this.labels('robot (−y)', 'opponent (+y)', '+x ↓');
  }

  drawSide() {
    const c = this.ctx;
    // floor hint at the bottom edge (the floor itself is 0.76 m below, outside the window)
    c.fillStyle = '#111b26';
    c.fillRect(0, this.px([0, 0, -0.12])[1], this.cssW, this.cssH);
    const [a, zt] = this.px([0, -HALF_L, 0]);
    const [b] = this.px([0, HALF_L, 0]);
    const thick = Math.max(3, 0.03 * this.scale);
    c.fillStyle = COLORS.table;
    c.fillRect(a, zt, b - a, thick);
    c.strokeStyle = COLORS.line;
    c.lineWidth = 1;
    c.strokeRect(a, zt, b - a, thick);
    // legs
    c.fillStyle = COLORS.floor;
    for (const y of [-HALF_L + 0.25, HALF_L - 0.25]) {
      const [lx, ly] = this.px([0, y, 0]);
      c.fillRect(lx - 2, ly + thick, 4, this.cssH - ly);
    }
    // net
    c.lineWidth = 3;
    this.line([[0, 0, 0], [0, 0, TABLE.netHeight]], COLORS.net);
    this.labels('robot (−y)', 'opponent (+y)', 'z ↑');
  }

  labels(left, right, axis) {
    const c = this.ctx;
    c.fillStyle = 'rgba(230,236,242,0.75)';
    c.font = '12px system-ui, sans-serif';
    c.textBaseline = 'top';
    c.textAlign = 'left';
    c.fillText(left, 6, 4);
    c.textAlign = 'right';
    c.fillText(right, this.cssW - 6, 4);
    c.textAlign = 'left';
    c.textBaseline = 'bottom';
    c.fillText(axis, 6, this.cssH - 4);
    // 1 m scale bar
    const y = this.cssH - 8;
    const x = this.cssW - 10 - this.scale;
    c.strokeStyle = 'rgba(230,236,242,0.75)';
    c.lineWidth = 2;
    c.beginPath();
    c.moveTo(x, y);
    c.lineTo(x + this.scale, y);
    c.stroke();
    c.textAlign = 'center';
    c.fillText('1 m', x + this.scale / 2, y - 3);
  }

  line(points, color, { dash = null, width = null } = {}) {
    if (!points || points.length < 2) return;
    const c = this.ctx;
    c.save();
    c.strokeStyle = color;
    if (width) c.lineWidth = width;
    if (dash) c.setLineDash(dash);
    c.beginPath();
    points.forEach((p, i) => {
      const [h, v] = this.px(this.kind === 'top' && p.length === 2 ? [p[0], p[1]] : p);
      if (i === 0) c.moveTo(h, v);
      else c.lineTo(h, v);
    });
    c.stroke();
    c.restore();
  }

  path(points, color, opts = {}) {
    this.line(points, color, { width: 2, ...opts });
  }

  dot(p, color, r = 4, { ring = false } = {}) {
    if (!p) return;
    const c = this.ctx;
    const [h, v] = this.px(p.length === 2 ? [p[0], p[1], 0] : p);
    c.beginPath();
    c.arc(h, v, r, 0, Math.PI * 2);
    if (ring) {
      c.strokeStyle = color;
      c.lineWidth = 2;
      c.stroke();
    } else {
      c.fillStyle = color;
      c.fill();
    }
  }

  cross(p, color, r = 6) {
    if (!p) return;
    const c = this.ctx;
    const [h, v] = this.px(p.length === 2 ? [p[0], p[1], 0] : p);
    c.save();
    c.strokeStyle = color;
    c.lineWidth = 2;
    c.beginPath();
    c.moveTo(h - r, v - r);
    c.lineTo(h + r, v + r);
    c.moveTo(h + r, v - r);
    c.lineTo(h - r, v + r);
    c.stroke();
    c.restore();
  }

  // The racket's face through `centre` with unit `normal` (racket.js): the disc's silhouette in
  // this view, to scale, and a short arrow along the normal's projection. Returns what it drew,
  // in world coordinates of the view's plane and in CSS pixels.
  racket(centre, normal, color = COLORS.racket) {
    if (!Array.isArray(centre)) return null;
    const seg = racketSegment(centre, normal, this.kind);
    const [a, b, c0, tip] = [seg.a, seg.b, seg.centre, seg.tip].map((p) => this.px(p));
    const c = this.ctx;
    c.save();
    c.lineCap = 'round';
    c.strokeStyle = color;
    c.fillStyle = color;
    c.lineWidth = 4;
    c.beginPath();
    c.moveTo(a[0], a[1]);
    c.lineTo(b[0], b[1]);
    c.stroke();
    const dx = tip[0] - c0[0];
    const dy = tip[1] - c0[1];
    const len = Math.hypot(dx, dy);
    if (len >= 4) {
      c.lineWidth = 1.5;
      c.beginPath();
      c.moveTo(c0[0], c0[1]);
      c.lineTo(tip[0], tip[1]);
      c.stroke();
      const ux = dx / len;
      const uy = dy / len;
      const head = Math.min(7, len * 0.5);
      c.beginPath();
      c.moveTo(tip[0], tip[1]);
      c.lineTo(tip[0] - head * ux - head * 0.5 * uy, tip[1] - head * uy + head * 0.5 * ux);
      c.lineTo(tip[0] - head * ux + head * 0.5 * uy, tip[1] - head * uy - head * 0.5 * ux);
      c.closePath();
      c.fill();
    }
    c.restore();
    const round = (p) => p.map((v) => Math.round(v * 1e6) / 1e6);
    return {
      world: [inPlane(seg.a, this.kind), inPlane(seg.b, this.kind)].map(round),
      tip: round(inPlane(seg.tip, this.kind)),
      px: [a, b].map((p) => p.map((v) => Math.round(v * 10) / 10)),
    };
  }

  // The camera's frames ({t, p: [x, y, z]}, MODEL.md §9) as small dots. Returns how many.
  frames(frames, color = COLORS.frame) {
    if (!Array.isArray(frames)) return 0;
    let n = 0;
    for (const f of frames) {
      if (!f || !Array.isArray(f.p)) continue;
      this.dot(f.p, color, 1.6);
      n++;
    }
    return n;
  }

  // The ball filter's track ({t, p, sd: [sx, sy, sz]}): a band of ±k·sd ellipses (the
  // uncertainty of the estimated position, in this view's two axes) under the estimated path.
  // Returns how many points it drew and the largest band half-width it drew [m].
  track(track, { k = 2, color = COLORS.track, band = COLORS.band } = {}) {
    if (!Array.isArray(track)) return { points: 0, widest: 0 };
    const pts = track.filter((q) => q && Array.isArray(q.p) && Array.isArray(q.sd));
    const c = this.ctx;
    let widest = 0;
    c.save();
    c.fillStyle = band;
    for (const q of pts) {
      // top: horizontal y, vertical x; side: horizontal y, vertical z
      const rh = Math.max(0, k * q.sd[1]);
      const rv = Math.max(0, k * (this.kind === 'top' ? q.sd[0] : q.sd[2]));
      widest = Math.max(widest, rh, rv);
      const [h, v] = this.px(q.p);
      c.beginPath();
      c.ellipse(h, v, Math.max(1, rh * this.scale), Math.max(1, rv * this.scale), 0, 0, Math.PI * 2);
      c.fill();
    }
    c.restore();
    this.line(pts.map((q) => q.p), color, { width: 1.5 });
    return { points: pts.length, widest };
  }

  // A heat map over a region of the table: counts[row][col], rows along y from y[0], columns
  // along x from x[0]. Only for the top view.
  heat(counts, { x = [-HALF_W, HALF_W], y = [0, HALF_L] } = {}) {
    if (this.kind !== 'top' || !Array.isArray(counts) || !counts.length) return 0;
    const rows = counts.length;
    const cols = counts[0].length;
    let max = 0;
    for (const row of counts) for (const n of row) max = Math.max(max, n);
    const c = this.ctx;
    const dx = (x[1] - x[0]) / cols;
    const dy = (y[1] - y[0]) / rows;
    c.save();
    c.font = '11px system-ui, sans-serif';
    c.textAlign = 'center';
    c.textBaseline = 'middle';
    for (let r = 0; r < rows; r++) {
      for (let k = 0; k < cols; k++) {
        const n = counts[r][k];
        const [h0, v0] = this.px([x[0] + k * dx, y[0] + r * dy]);
        const [h1, v1] = this.px([x[0] + (k + 1) * dx, y[0] + (r + 1) * dy]);
        const a = max ? n / max : 0;
        c.fillStyle = `rgba(255, 90, 95, ${0.08 + 0.8 * a})`;
        c.fillRect(Math.min(h0, h1), Math.min(v0, v1), Math.abs(h1 - h0), Math.abs(v1 - v0));
        c.strokeStyle = 'rgba(255,255,255,0.25)';
        c.lineWidth = 1;
        c.strokeRect(Math.min(h0, h1), Math.min(v0, v1), Math.abs(h1 - h0), Math.abs(v1 - v0));
        if (n) {
          c.fillStyle = '#fff';
          c.fillText(String(n), (h0 + h1) / 2, (v0 + v1) / 2);
        }
      }
    }
    c.restore();
    return max;
  }
}

// Bins landings [x, y] over the opponent's half (row 0 at the net, column 0 at −x), like the
// server's heat maps: 6 columns × 4 rows.
export function binLandings(landings, cols = 6, rows = 4) {
  const counts = Array.from({ length: rows }, () => new Array(cols).fill(0));
  for (const p of landings) {
    if (!p) continue;
    const [x, y] = p;
    if (y < 0 || y > HALF_L || x < -HALF_W || x > HALF_W) continue;
    const k = Math.min(cols - 1, Math.floor(((x + HALF_W) / TABLE.width) * cols));
    const r = Math.min(rows - 1, Math.floor((y / HALF_L) * rows));
    counts[r][k] += 1;
  }
  return counts;
}
