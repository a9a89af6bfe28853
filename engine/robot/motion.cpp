#include "engine/robot/motion.hpp"

#include "engine/robot/wrist_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pingpong::robot {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double excess(const AxisLimits& l, double x) {
  if (x < l.lower) return l.lower - x;
  if (x > l.upper) return x - l.upper;
  return std::isnan(x) ? x : 0.0;
}

// The profiles below work in a mirrored frame where E = Δ − (v0 + v1)·D/2 ≥ 0: the displacement is
// at least the one of constant acceleration from v0 to v1, so the profile accelerates first
// (towards +) and decelerates last. The caller multiplies the accelerations by the sign back.
struct Solution {
  Limit limit = Limit::kNone;
  double violation = 0.0;
  std::array<Phase, 3> phases{};
  double acceleration = 0.0;  // A
};

// The full-acceleration profile's coast velocity, A given: the unique vc with
// D(vc) = vc·D − (vc − v0)|vc − v0|/(2A) + (v1 − vc)|v1 − vc|/(2A) = Δ. D(·) is increasing
// (its slope is the coast time) and piecewise: linear while vc lies between v0 and v1, quadratic
// above both, where D(vc) = D(v_hi) − (v_hi − vc)²/A with v_hi = (v0 + v1 + A·D)/2 the bang–bang
// peak. E ≥ 0 puts vc at or above the midpoint (v0 + v1)/2, where D = (v0 + v1)·D/2.
double full_coast_velocity(double delta, double v0, double v1, double duration, double a) {
  const double d_v = std::abs(v1 - v0);
  const double mid = 0.5 * (v0 + v1);
  const double e = delta - mid * duration;
  const double coast_between = duration - d_v / a;  // the coast time while vc is between v0, v1
  if (e <= coast_between * 0.5 * d_v) {
    return coast_between > 0.0 ? mid + e / coast_between : mid;
  }
  const double v_hi = 0.5 * (v0 + v1 + a * duration);
  const double ad = a * duration;
  const double arg = 0.25 * (ad - d_v) * (ad + d_v) - a * e;  // A·(D(v_hi) − Δ)
  return v_hi - std::sqrt(std::max(arg, 0.0));
}

// Phases from v0 to vc at ±A, coast at vc, vc to v1 at ±A, over `duration`.
std::array<Phase, 3> coast_phases(double v0, double vc, double v1, double duration, double a) {
  std::array<Phase, 3> ph{};
  ph[0].duration = std::abs(vc - v0) / a;
  ph[0].acceleration = vc >= v0 ? a : -a;
  ph[2].duration = std::abs(v1 - vc) / a;
  ph[2].acceleration = v1 >= vc ? a : -a;
  ph[1].duration = std::max(duration - ph[0].duration - ph[2].duration, 0.0);
  return ph;
}

Solution full_acceleration(double delta, double v0, double v1, double duration, double v_max,
                           double a_max) {
  Solution s;
  const double vc = std::min(full_coast_velocity(delta, v0, v1, duration, a_max), v_max);
  s.phases = coast_phases(v0, vc, v1, duration, a_max);
  s.acceleration = a_max;
  return s;
}

// The least peak acceleration: for a double integrator over a fixed time D under |a| ≤ A, the
// largest displacement reachable from v0 to v1 is the bang–bang +A then −A, which covers
// (v0 + v1)·D/2 + A·D²/4 − δ²/(4A), increasing in A; equating it to Δ gives the least A.
// With |v| ≤ v_max as well, the largest displacement saturates at a coast at v_max once the
// bang–bang peak (v0 + v1 + A·D)/2 passes v_max, and covers v_max·D − ((v_max − v0)² +
// (v_max − v1)²)/(2A), again increasing in A.
Solution least_acceleration(double delta, double v0, double v1, double duration, double v_max,
                            double a_max) {
  Solution s;
  const double d_v = v1 - v0;
  const double e = delta - 0.5 * (v0 + v1) * duration;
  // (√(x² + y²), not std::hypot: no overflow at these magnitudes, and several times faster.)
  const double a =
      (2.0 * e + std::sqrt(4.0 * e * e + duration * duration * d_v * d_v)) / (duration * duration);
  if (!(a <= a_max)) {
    s.limit = Limit::kAcceleration;
    s.violation = a - a_max;
    return s;
  }
  if (a == 0.0) {  // E = 0 and v0 = v1: a coast at v0
    s.phases[1].duration = duration;
    return s;
  }
  const double peak = 0.5 * (v0 + v1 + a * duration);
  if (peak <= v_max) {
    const double t1 = std::clamp(0.5 * duration + d_v / (2.0 * a), 0.0, duration);
    s.phases[0] = {t1, a};
    s.phases[2] = {duration - t1, -a};
    s.acceleration = a;
    return s;
  }
  // The speed limit binds: coast at v_max.
  const double room = v_max * duration - delta;
  if (room > 0.0) {
    const double num = (v_max - v0) * (v_max - v0) + (v_max - v1) * (v_max - v1);
    const double a_coast = num / (2.0 * room);
    if (a_coast <= a_max) {
      s.phases = coast_phases(v0, v_max, v1, duration, a_coast);
      s.acceleration = a_coast;
      return s;
    }
  }
  // Within a_max without the speed limit, but not with it: the speed limit is the one at fault,
  // by the least peak speed a motion within a_max would need.
  s.limit = Limit::kVelocity;
  s.violation = full_coast_velocity(delta, v0, v1, duration, a_max) - v_max;
  return s;
}

// How far the approach's position leaves the travel between its end points. Every approach is
// accelerate (v0 → vc), coast at vc, accelerate (vc → v1), so the velocity can change sign only
// in the first phase, turning at p0 − v0²/(2a₁), or in the last, turning at p1 − v1²/(2a₃).
// 0 when it stays inside.
double excursion(const AxisLimits& l, double p0, double v0, double p1, double v1,
                 const std::array<Phase, 3>& phases) {
  const double vc = v0 + phases[0].acceleration * phases[0].duration;
  double worst = 0.0;
  if ((v0 < 0.0 && vc > 0.0) || (v0 > 0.0 && vc < 0.0)) {
    worst = excess(l, p0 - v0 * v0 / (2.0 * phases[0].acceleration));
  }
  if ((vc < 0.0 && v1 > 0.0) || (vc > 0.0 && v1 < 0.0)) {
    worst = std::max(worst, excess(l, p1 - v1 * v1 / (2.0 * phases[2].acceleration)));
  }
  return worst;
}

// One axis of check_strike and plan_motion: the same code decides both.
Feasibility check_axis(const AxisLimits& l, double ready, double p0, double v0, double p1,
                       double v1, double duration, int axis, AxisApproach* approach) {
  if (const double x = excess(l, p0); x != 0.0) return refused(axis, Limit::kWorkspace, x);
  if (const double x = excess(l, ready); x != 0.0) return refused(axis, Limit::kWorkspace, x);
  if (const double x = excess(l, p1); x != 0.0) return refused(axis, Limit::kWorkspace, x);
  *approach = solve_axis_approach(l, p0, v0, p1, v1, duration);
  if (!approach->feasibility.feasible) {
    Feasibility f = approach->feasibility;
    f.axis = axis;
    return f;
  }
  // The follow-through: brake at a_max, the shortest stop there is.
  const double stop = p1 + v1 * std::abs(v1) / (2.0 * l.max_acceleration);
  if (const double x = excess(l, stop); x != 0.0) return refused(axis, Limit::kWorkspace, x);
  return Feasibility{};
}

}  // namespace

// The time-optimal rest-to-rest move over `distance`: a triangle, or a trapezoid at v_max.
std::array<Phase, 3> rest_to_rest(double distance, double v_max, double a_max) {
  std::array<Phase, 3> ph{};
  const double x = std::abs(distance);
  if (x == 0.0) return ph;
  const double a = distance > 0.0 ? a_max : -a_max;
  if (x <= v_max * v_max / a_max) {
    const double t = std::sqrt(x / a_max);
    ph[0] = {t, a};
    ph[2] = {t, -a};
  } else {
    const double t = v_max / a_max;
    ph[0] = {t, a};
    ph[1] = {(x - v_max * t) / v_max, 0.0};
    ph[2] = {t, -a};
  }
  return ph;
}

std::string_view to_string(Limit limit) {
  switch (limit) {
    case Limit::kNone:
      return "none";
    case Limit::kVelocity:
      return "velocity";
    case Limit::kAcceleration:
      return "acceleration";
    case Limit::kWorkspace:
      return "workspace";
    case Limit::kTime:
      return "time";
  }
  return "?";
}

AxisLimits axis_limits(const RobotModel& model, int axis) {
  AxisLimits l;
  l.lower = model.workspace.lower[axis];
  l.upper = model.workspace.upper[axis];
  l.max_velocity = model.max_velocity[axis];
  l.max_acceleration = model.max_acceleration[axis];
  return l;
}

AxisApproach solve_axis_approach(const AxisLimits& limits, double p0, double v0, double p1,
                                 double v1, double duration) {
  AxisApproach out;
  const double v_max = limits.max_velocity;
  const double a_max = limits.max_acceleration;
  if (!(duration > 0.0)) {
    out.feasibility = refused(-1, Limit::kTime, -duration);
    return out;
  }
  if (!(std::abs(v0) <= v_max)) {
    out.feasibility = refused(-1, Limit::kVelocity, std::abs(v0) - v_max);
    return out;
  }
  if (!(std::abs(v1) <= v_max)) {
    out.feasibility = refused(-1, Limit::kVelocity, std::abs(v1) - v_max);
    return out;
  }
  const double delta = p1 - p0;
  const double sign = delta - 0.5 * (v0 + v1) * duration >= 0.0 ? 1.0 : -1.0;
  const Solution least =
      least_acceleration(sign * delta, sign * v0, sign * v1, duration, v_max, a_max);
  if (least.limit != Limit::kNone) {
    out.feasibility = refused(-1, least.limit, least.violation);
    return out;
  }
  out.profile = Profile::kLeastAcceleration;
  out.phases = least.phases;
  for (Phase& ph : out.phases) ph.acceleration *= sign;
  out.acceleration = least.acceleration;
  out.least_acceleration = least.acceleration;
  if (excursion(limits, p0, v0, p1, v1, out.phases) == 0.0) return out;

  // The gentle profile swings out of the travel; turn around at a_max instead.
  const Solution full = full_acceleration(sign * delta, sign * v0, sign * v1, duration, v_max,
                                          a_max);
  out.profile = Profile::kFullAcceleration;
  out.phases = full.phases;
  for (Phase& ph : out.phases) ph.acceleration *= sign;
  out.acceleration = full.acceleration;
  if (const double x = excursion(limits, p0, v0, p1, v1, out.phases); x != 0.0) {
    out.feasibility = refused(-1, Limit::kWorkspace, x);
  }
  return out;
}

Feasibility refused(int axis, Limit limit, double violation) {
  Feasibility f;
  f.feasible = false;
  f.axis = axis;
  f.limit = limit;
  f.violation = violation > 0.0 ? violation : (std::isnan(violation) ? violation : 0.0);
  return f;
}

void AxisMotion::push(double start, double position, double velocity, double acceleration) {
  Segment& s = segments[static_cast<std::size_t>(count++)];
  s.start = start;
  s.position = position;
  s.velocity = velocity;
  s.acceleration = acceleration;
}

std::string_view axis_name(int axis) {
  switch (axis) {
    case 0:
      return "x";
    case 1:
      return "y";
    case 2:
      return "z";
    case kYawAxis:
      return "yaw";
    case kPitchAxis:
      return "pitch";
    default:
      return "";
  }
}

Feasibility check_strike(const RobotModel& model, const RacketState& now, double lead_time,
                         double T, const Vec3& strike_position, const Vec3& strike_velocity,
                         const Vec2& strike_angles) {
  const double duration = lead_time + T;
  if (!(duration > 0.0)) return refused(-1, Limit::kTime, -duration);
  AxisApproach approach;
  for (int axis = 0; axis < 3; ++axis) {
    const Feasibility f = check_axis(axis_limits(model, axis), model.ready[axis],
                                     now.position[axis], now.velocity[axis],
                                     strike_position[axis], strike_velocity[axis], duration, axis,
                                     &approach);
    if (!f.feasible) return f;
  }
  if (model.has_wrist) {
    return check_wrist(model.wrist, now.angles, strike_angles, duration - model.wrist.settle_time);
  }
  return Feasibility{};
}

const Segment& AxisMotion::at(double t) const {
  int i = 0;
  while (i + 1 < count && segments[static_cast<std::size_t>(i + 1)].start <= t) ++i;
  return segments[static_cast<std::size_t>(i)];
}

double AxisMotion::end(int i) const {
  return i + 1 < count ? segments[static_cast<std::size_t>(i + 1)].start : kInf;
}

void Motion::state_at(double t, Vec3* position, Vec3* velocity, Vec3* acceleration) const {
  for (int axis = 0; axis < 3; ++axis) {
    const Segment& s = axes[static_cast<std::size_t>(axis)].at(t);
    const double dt = t - s.start;
    if (position) (*position)[axis] = s.position_after(dt);
    if (velocity) (*velocity)[axis] = s.velocity_after(dt);
    if (acceleration) (*acceleration)[axis] = s.acceleration;
  }
}

void Motion::angles_at(double t, Vec2* angles, Vec2* rates) const {
  for (int k = 0; k < 2; ++k) {
    double a = 0.0, r = 0.0;
    if (has_wrist) {
      const Segment& s = rotary[static_cast<std::size_t>(k)].at(t);
      a = s.position_after(t - s.start);
      r = s.velocity_after(t - s.start);
    }
    if (angles) (*angles)[k] = a;
    if (rates) (*rates)[k] = r;
  }
}

MotionPlan plan_motion(const RobotModel& model, const RacketState& now, double lead_time,
                       double T, const Vec3& strike_position, const Vec3& strike_velocity,
                       const Vec2& strike_angles) {
  MotionPlan plan;
  const double duration = lead_time + T;
  if (!(duration > 0.0)) {
    plan.feasibility = refused(-1, Limit::kTime, -duration);
    return plan;
  }
  std::array<AxisApproach, 3> approaches;
  for (int axis = 0; axis < 3; ++axis) {
    plan.feasibility = check_axis(axis_limits(model, axis), model.ready[axis],
                                  now.position[axis], now.velocity[axis], strike_position[axis],
                                  strike_velocity[axis], duration, axis,
                                  &approaches[static_cast<std::size_t>(axis)]);
    if (!plan.feasibility.feasible) return plan;
  }
  if (model.has_wrist) {
    plan.feasibility = check_wrist(model.wrist, now.angles, strike_angles,
                                   duration - model.wrist.settle_time);
    if (!plan.feasibility.feasible) return plan;
  }

  Motion& m = plan.motion;
  m.strike_time = duration;
  std::array<double, 3> axis_stop{};
  m.stop_time = duration;
  for (int axis = 0; axis < 3; ++axis) {
    const double a_max = model.max_acceleration[axis];
    const double v1 = strike_velocity[axis];
    axis_stop[static_cast<std::size_t>(axis)] = duration + std::abs(v1) / a_max;
    m.stop_time = std::max(m.stop_time, axis_stop[static_cast<std::size_t>(axis)]);
  }
  m.ready_time = m.stop_time;

  for (int axis = 0; axis < 3; ++axis) {
    const auto ax = static_cast<std::size_t>(axis);
    AxisMotion& am = m.axes[ax];
    const AxisApproach& ap = approaches[ax];
    const double v_max = model.max_velocity[axis];
    const double a_max = model.max_acceleration[axis];
    m.profiles[ax] = ap.profile;
    m.approach_acceleration[axis] = ap.acceleration;

    // The approach, integrated phase by phase from the racket's state now.
    // A phase too short to move the clock is left out: it moves the state by < 1e-14.
    double t = 0.0, p = now.position[axis], v = now.velocity[axis];
    for (const Phase& ph : ap.phases) {
      const double next = t + ph.duration;
      if (next > t && t < duration) am.push(t, p, v, ph.acceleration);
      p += ph.duration * (v + 0.5 * ph.acceleration * ph.duration);
      v += ph.acceleration * ph.duration;
      t = next;
    }
    // The follow-through starts exactly at the strike state.
    const double p1 = strike_position[axis];
    const double v1 = strike_velocity[axis];
    double stop = p1;
    if (axis_stop[ax] > duration) {
      const double brake = v1 > 0.0 ? -a_max : a_max;
      am.push(duration, p1, v1, brake);
      const double dt = std::abs(v1) / a_max;
      stop = p1 + dt * (v1 + 0.5 * brake * dt);
    }
    m.stop_position[axis] = stop;
    const double ready = model.ready[axis];
    if (stop == ready) {
      am.push(axis_stop[ax], ready, 0.0, 0.0);
      continue;
    }
    if (axis_stop[ax] < m.stop_time) am.push(axis_stop[ax], stop, 0.0, 0.0);
    // The return, time-optimal, from the common stop time.
    t = m.stop_time;
    p = stop;
    v = 0.0;
    for (const Phase& ph : rest_to_rest(ready - stop, v_max, a_max)) {
      const double next = t + ph.duration;
      if (next > t) am.push(t, p, v, ph.acceleration);
      p += ph.duration * (v + 0.5 * ph.acceleration * ph.duration);
      v += ph.acceleration * ph.duration;
      t = next;
    }
    am.push(t, ready, 0.0, 0.0);
    m.ready_time = std::max(m.ready_time, t);
  }
  if (model.has_wrist) {
    m.has_wrist = true;
    m.ready_time =
        std::max(m.ready_time, plan_wrist(model.wrist, now.angles, strike_angles, m.stop_time,
                                          &m.rotary));
  }
  return plan;
}

Feasibility check_motion(const RobotModel& model, const Motion& motion, double tolerance) {
  for (int axis = 0; axis < 3; ++axis) {
    const AxisLimits l = axis_limits(model, axis);
    const double v_lim = l.max_velocity * (1.0 + tolerance);
    const double a_lim = l.max_acceleration * (1.0 + tolerance);
    const AxisMotion& am = motion.axes[static_cast<std::size_t>(axis)];
    if (am.count <= 0) return refused(axis, Limit::kTime, 0.0);
    auto check_state = [&](double p, double v) -> Feasibility {
      if (!(std::abs(v) <= v_lim)) {
        return refused(axis, Limit::kVelocity, std::abs(v) - l.max_velocity);
      }
      if (const double x = excess(l, p); !(x <= tolerance)) {
        return refused(axis, Limit::kWorkspace, x);
      }
      return Feasibility{};
    };
    for (int i = 0; i < am.count; ++i) {
      const Segment& s = am.segments[static_cast<std::size_t>(i)];
      if (!(std::abs(s.acceleration) <= a_lim)) {
        return refused(axis, Limit::kAcceleration, std::abs(s.acceleration) - l.max_acceleration);
      }
      if (const Feasibility f = check_state(s.position, s.velocity); !f.feasible) return f;
      const double end = am.end(i);
      if (end == kInf) {  // the last segment holds for ever: it must be at rest
        if (s.velocity != 0.0) return refused(axis, Limit::kVelocity, std::abs(s.velocity));
        if (s.acceleration != 0.0) {
          return refused(axis, Limit::kAcceleration, std::abs(s.acceleration));
        }
        continue;
      }
      const double dt = end - s.start;
      const double vb = s.velocity_after(dt);
      if (const Feasibility f = check_state(s.position_after(dt), vb); !f.feasible) return f;
      if ((s.velocity < 0.0 && vb > 0.0) || (s.velocity > 0.0 && vb < 0.0)) {
        const double turn = s.position - s.velocity * s.velocity / (2.0 * s.acceleration);
        if (const Feasibility f = check_state(turn, 0.0); !f.feasible) return f;
      }
    }
  }
  if (model.has_wrist != motion.has_wrist) return refused(kYawAxis, Limit::kWorkspace, 0.0);
  if (motion.has_wrist) {
    Vec2 strike_angles;
    motion.angles_at(motion.strike_time, &strike_angles, nullptr);
    return check_wrist_motion(model.wrist, motion.rotary, motion.strike_time, motion.stop_time,
                              strike_angles, tolerance);
  }
  return Feasibility{};
}

MotionSamples sample_motion(const Motion& motion, double max_step, bool through_return) {
  if (!(max_step > 0.0)) max_step = kMaxSampleStep;
  MotionSamples out;
  std::vector<double>& times = out.times;
  times.push_back(0.0);
  auto stretch = [&](double a, double b) {
    if (!(b > a)) return;
    const double n_steps = std::max(std::ceil((b - a) / max_step), 1.0);
    const auto n = static_cast<long>(n_steps);
    for (long k = 1; k < n; ++k) times.push_back(a + (b - a) * (static_cast<double>(k) / n_steps));
    times.push_back(b);
  };
  stretch(0.0, motion.strike_time);
  stretch(motion.strike_time, motion.stop_time);
  if (through_return) stretch(motion.stop_time, motion.ready_time);

  out.position.resize(times.size());
  out.velocity.resize(times.size());
  out.acceleration.resize(times.size());
  out.angles.resize(times.size());
  out.angular_velocity.resize(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    motion.state_at(times[i], &out.position[i], &out.velocity[i], &out.acceleration[i]);
    motion.angles_at(times[i], &out.angles[i], &out.angular_velocity[i]);
  }
  // Ending at the stop: the follow-through is over and the return has not begun.
  if (!through_return) out.acceleration.back().setZero();
  return out;
}

}  // namespace pingpong::robot
