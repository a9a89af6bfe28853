// The racket's face as the views draw it, pure functions (no DOM), so that the e2e tests can
// check the geometry in the page. MODEL.md §8: the face is a disc of radius 7.5 cm through the
// strike point with normal n(ψ, θ) = (sin ψ cos θ, cos ψ cos θ, sin θ); the paper's robot
// holds n = +ŷ (ψ = θ = 0). Angles in radians, as on the wire.

export const RACKET_RADIUS = 0.075;   // m
export const NORMAL_ARROW = 0.12;     // m: the length of the drawn normal, before projection
export const PAPER_NORMAL = Object.freeze([0, 1, 0]);

const EPS = 1e-9;

function finiteVector(v, n) {
  return Array.isArray(v) && v.length === n && v.every((c) => typeof c === 'number' && Number.isFinite(c));
}

export function normalFromAngles(psi, theta) {
  return [Math.sin(psi) * Math.cos(theta), Math.cos(psi) * Math.cos(theta), Math.sin(theta)];
}

// The yaw ψ and pitch θ of a unit normal (the inverse of normalFromAngles for |θ| < 90°).
export function anglesFromNormal(n) {
  return [Math.atan2(n[0], n[1]), Math.asin(Math.max(-1, Math.min(1, n[2])))];
}

// The racket of a strike event or a stored strike: its racket_normal when it has a usable one,
// else the normal of its racket_angles, else the paper robot's +ŷ (events and strikes recorded
// before the wrist carry neither). `source` says which.
export function racketOf(item) {
  const o = item && typeof item === 'object' ? item : {};
  if (finiteVector(o.racket_normal, 3)) {
    const n = o.racket_normal;
    const len = Math.hypot(n[0], n[1], n[2]);
    if (len > EPS) {
      const unit = n.map((c) => c / len);
      const angles = finiteVector(o.racket_angles, 2) ? [...o.racket_angles] : anglesFromNormal(unit);
      return { normal: unit, angles, source: 'normal' };
    }
  }
  if (finiteVector(o.racket_angles, 2)) {
    return { normal: normalFromAngles(o.racket_angles[0], o.racket_angles[1]), angles: [...o.racket_angles], source: 'angles' };
  }
  return { normal: [...PAPER_NORMAL], angles: null, source: 'paper' };
}

// The face seen from one view, in world coordinates [x, y, z]:
// - top (the x–y plane): the segment through `centre` perpendicular to the normal's horizontal
//   projection (a yaw rotates it); its ends are the two rim points of the disc with z = centre z.
// - side (the y–z plane): the segment perpendicular to the normal's (y, z) projection (a pitch
//   tilts it); its ends are the rim points with x = centre x.
// Each end lies RACKET_RADIUS from the centre, so the segment is the disc's silhouette to scale.
// `tip` is centre + NORMAL_ARROW · n, which the view projects (so the arrow foreshortens).
export function racketSegment(centre, normal, view) {
  const c = [centre[0], centre[1], centre[2] ?? 0];
  const n = normal || PAPER_NORMAL;
  let u;
  if (view === 'top') {
    const h = Math.hypot(n[0], n[1]);
    u = h > EPS ? [-n[1] / h, n[0] / h, 0] : [1, 0, 0];   // face up or down: any horizontal line
  } else if (view === 'side') {
    const h = Math.hypot(n[1], n[2]);
    u = h > EPS ? [0, -n[2] / h, n[1] / h] : [0, 0, 1];   // face along ±x: upright in the view
  } else {
    throw new Error(`racketSegment: no view ${view}`);
  }
  const R = RACKET_RADIUS;
  return {
    a: [c[0] + R * u[0], c[1] + R * u[1], c[2] + R * u[2]],
    b: [c[0] - R * u[0], c[1] - R * u[1], c[2] - R * u[2]],
    centre: c,
    tip: [c[0] + NORMAL_ARROW * n[0], c[1] + NORMAL_ARROW * n[1], c[2] + NORMAL_ARROW * n[2]],
  };
}

// A point of the world in a view's plane: [x, y] from above, [y, z] from the side.
export function inPlane(p, view) {
  return view === 'top' ? [p[0], p[1]] : [p[1], p[2]];
}

// ψ and θ in degrees for the tables, or '—' without angles.
export function anglesText(angles, digits = 1) {
  if (!finiteVector(angles, 2)) return '—';
  const deg = (r) => {
    const d = (r * 180) / Math.PI;
    const s = Math.abs(d) < 0.5 * 10 ** -digits ? 0 : d;   // no "−0.0"
    return s.toFixed(digits).replace('-', '−');
  };
  return `ψ ${deg(angles[0])}°, θ ${deg(angles[1])}°`;
}

// The robot's name from a match, a training session or a robot entry: a string, or an object
// with `name`; null when it is missing (recorded before the robot was stored).
export function robotName(robot) {
  if (typeof robot === 'string' && robot) return robot;
  if (robot && typeof robot === 'object' && typeof robot.name === 'string' && robot.name) return robot.name;
  return null;
}
