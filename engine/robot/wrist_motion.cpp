#include "engine/robot/wrist_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pingpong::robot {
namespace {

const RotaryAxis& axis_of(const Wrist& wrist, int k) { return k == 0 ? wrist.yaw : wrist.pitch; }

// The move's phases pushed from `start` at `from`; returns the time it ends.
double push_move(AxisMotion* m, const RotaryAxis& axis, double start, double from, double to) {
  double t = start, p = from, v = 0.0;
  for (const Phase& ph : rest_to_rest(to - from, axis.max_rate, axis.max_acceleration)) {
    const double next = t + ph.duration;
    if (next > t) m->push(t, p, v, ph.acceleration);
    p += ph.duration * (v + 0.5 * ph.acceleration * ph.duration);
    v += ph.acceleration * ph.duration;
    t = next;
  }
  return t;
}

}  // namespace

double rotary_move_time(const RotaryAxis& axis, double distance) {
  const double d = std::abs(distance);
  if (d == 0.0) return 0.0;
  const double w = axis.max_rate, a = axis.max_acceleration;
  if (d <= w * w / a) return 2.0 * std::sqrt(d / a);
  return d / w + w / a;
}

Feasibility check_wrist_angle(const Wrist& wrist, int k, double angle) {
  if (const double over = std::abs(angle) - axis_of(wrist, k).limit; !(over <= 0.0)) {
    return refused(kYawAxis + k, Limit::kWorkspace, over);
  }
  return Feasibility{};
}

Feasibility check_wrist_angles(const Wrist& wrist, const Vec2& angles) {
  for (int k = 0; k < 2; ++k) {
    if (const Feasibility f = check_wrist_angle(wrist, k, angles[k]); !f.feasible) return f;
  }
  return Feasibility{};
}

Feasibility check_wrist(const Wrist& wrist, const Vec2& from, const Vec2& to, double available) {
  for (int k = 0; k < 2; ++k) {
    const RotaryAxis& ax = axis_of(wrist, k);
    const int id = kYawAxis + k;
    if (const Feasibility f = check_wrist_angle(wrist, k, from[k]); !f.feasible) return f;
    if (const Feasibility f = check_wrist_angle(wrist, k, to[k]); !f.feasible) return f;
    const double d = std::abs(to[k] - from[k]);
    if (d == 0.0) continue;
    if (rotary_move_time(ax, d) <= available) continue;
    const double t = std::max(available, 1e-3);
    const double a = ax.max_acceleration;
    if (2.0 * std::sqrt(d / a) > available) {
      return refused(id, Limit::kAcceleration, 4.0 * d / (t * t) - a);
    }
    // Within max_acceleration a trapezoid with peak rate w covers w·t − w²/a in t: the least w
    // that covers d (the discriminant is ≥ 0 since the triangle fits).
    const double disc = std::max(a * a * t * t - 4.0 * a * d, 0.0);
    const double w = 0.5 * (a * t - std::sqrt(disc));
    return refused(id, Limit::kVelocity, w - ax.max_rate);
  }
  return Feasibility{};
}

double plan_wrist(const Wrist& wrist, const Vec2& from, const Vec2& to, double stop_time,
                  std::array<AxisMotion, 2>* rotary) {
  double ready = stop_time;
  for (int k = 0; k < 2; ++k) {
    const RotaryAxis& ax = axis_of(wrist, k);
    AxisMotion& m = (*rotary)[static_cast<std::size_t>(k)];
    m = AxisMotion{};
    const double arrived = push_move(&m, ax, 0.0, from[k], to[k]);
    // Hold the strike angle through the contact and the follow-through.
    m.push(arrived, to[k], 0.0, 0.0);
    if (to[k] != 0.0) {
      const double back = push_move(&m, ax, std::max(stop_time, arrived), to[k], 0.0);
      m.push(back, 0.0, 0.0, 0.0);
      ready = std::max(ready, back);
    }
  }
  return ready;
}

Feasibility check_wrist_motion(const Wrist& wrist, const std::array<AxisMotion, 2>& rotary,
                               double strike_time, double stop_time, const Vec2& strike_angles,
                               double tolerance) {
  const double settle_start = strike_time - wrist.settle_time;
  for (int k = 0; k < 2; ++k) {
    const RotaryAxis& ax = axis_of(wrist, k);
    const int id = kYawAxis + k;
    const AxisMotion& m = rotary[static_cast<std::size_t>(k)];
    if (m.count <= 0) return refused(id, Limit::kTime, 0.0);
    for (int i = 0; i < m.count; ++i) {
      const Segment& s = m.segments[static_cast<std::size_t>(i)];
      if (!(std::abs(s.acceleration) <= ax.max_acceleration * (1.0 + tolerance))) {
        return refused(id, Limit::kAcceleration, std::abs(s.acceleration) - ax.max_acceleration);
      }
      const double end = m.end(i);
      const double dt = std::isfinite(end) ? end - s.start : 0.0;
      for (const double v : {s.velocity, s.velocity_after(dt)}) {
        if (!(std::abs(v) <= ax.max_rate * (1.0 + tolerance))) {
          return refused(id, Limit::kVelocity, std::abs(v) - ax.max_rate);
        }
      }
      // Rest-to-rest moves are monotone: the angle's extrema are at the segments' ends.
      for (const double p : {s.position, s.position_after(dt)}) {
        if (!(std::abs(p) <= ax.limit + tolerance)) {
          return refused(id, Limit::kWorkspace, std::abs(p) - ax.limit);
        }
      }
      // Moving while it must be at rest at the strike angle.
      const bool overlaps = s.start < stop_time && (!std::isfinite(end) || end > settle_start);
      const bool at_rest = s.velocity == 0.0 && s.acceleration == 0.0;
      if (overlaps && !(at_rest && std::abs(s.position - strike_angles[k]) <= tolerance)) {
        return refused(id, Limit::kTime, std::max(s.start, settle_start) - settle_start);
      }
      if (!std::isfinite(end) && !at_rest) {
        return refused(id, Limit::kVelocity, std::abs(s.velocity));
      }
    }
  }
  return Feasibility{};
}

}  // namespace pingpong::robot
