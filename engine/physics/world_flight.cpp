#include "engine/physics/world_flight.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace pingpong::physics {
namespace {

// The sign that makes f = sign·(x − level) positive before a crossing of `plane`.
double plane_sign(const Plane& plane, const BallState& s) {
  switch (plane.direction) {
    case Plane::kFalling:
      return 1.0;
    case Plane::kRising:
      return -1.0;
    case Plane::kEither:
    default: {
      const double d = s.position[plane.axis] - plane.level;
      if (d != 0.0) return d > 0.0 ? 1.0 : -1.0;
      return s.velocity[plane.axis] >= 0.0 ? 1.0 : -1.0;
    }
  }
}

}  // namespace

WorldFlight::WorldFlight(const WorldFlightParams& params, const BallState& initial)
    : params_(params), initial_(initial) {}

Vec3 WorldFlight::acceleration(const Vec3& v) const {
  return -params_.kd * v.norm() * v + params_.km * initial_.spin.cross(v) +
         Vec3(0.0, 0.0, -params_.g);
}

BallState WorldFlight::step(const BallState& s, double dt) const {
  const Vec3& p = s.position;
  const Vec3& v = s.velocity;
  const Vec3 k1v = acceleration(v);
  const Vec3 k1p = v;
  const Vec3 k2v = acceleration(v + 0.5 * dt * k1v);
  const Vec3 k2p = v + 0.5 * dt * k1v;
  const Vec3 k3v = acceleration(v + 0.5 * dt * k2v);
  const Vec3 k3p = v + 0.5 * dt * k2v;
  const Vec3 k4v = acceleration(v + dt * k3v);
  const Vec3 k4p = v + dt * k3v;
  BallState out;
  out.position = p + (dt / 6.0) * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
  out.velocity = v + (dt / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  out.spin = s.spin;
  return out;
}

BallState WorldFlight::state_at(double t) const {
  const double h = params_.step;
  const auto whole = static_cast<long>(std::floor(t / h));
  BallState s = initial_;
  for (long k = 0; k < whole; ++k) s = step(s, h);
  const double rest = t - static_cast<double>(whole) * h;
  if (rest > 0.0) s = step(s, rest);
  return s;
}

std::optional<Crossing> WorldFlight::first_event(std::span<const Plane> planes,
                                                 double t_end) const {
  if (planes.empty() || !(t_end > 0.0)) return std::nullopt;
  constexpr std::size_t kMaxPlanes = 8;
  const std::size_t n = std::min(planes.size(), kMaxPlanes);
  std::array<double, kMaxPlanes> sign{};
  std::array<bool, kMaxPlanes> armed{};  // f > 0 seen: a later f ≤ 0 is a crossing
  for (std::size_t i = 0; i < n; ++i) {
    sign[i] = plane_sign(planes[i], initial_);
    const double f0 = sign[i] * (initial_.position[planes[i].axis] - planes[i].level);
    const double df0 = sign[i] * initial_.velocity[planes[i].axis];
    armed[i] = f0 > 0.0 || (f0 == 0.0 && df0 > 0.0);
    if (f0 == 0.0 && df0 < 0.0) return Crossing{static_cast<int>(i), 0.0, initial_};
  }
  auto f_of = [&](std::size_t i, const BallState& s) {
    return sign[i] * (s.position[planes[i].axis] - planes[i].level);
  };
  const double h = params_.step;
  BallState s = initial_;
  double t = 0.0;
  for (long k = 0; t < t_end; ++k) {
    const double t_next = std::min(static_cast<double>(k + 1) * h, t_end);
    const double dt = t_next - t;
    const BallState next = step(s, dt);
    // The earliest plane that changes sign in this step, located by bisection on the sub-step.
    int hit = -1;
    double hit_dt = dt;
    BallState hit_state;
    for (std::size_t i = 0; i < n; ++i) {
      const double f1 = f_of(i, next);
      if (!armed[i]) {
        if (f1 > 0.0) armed[i] = true;
        continue;
      }
      if (f1 > 0.0) continue;
      double lo = 0.0, hi = dt;
      BallState at_hi = next;
      while (hi - lo > params_.event_tolerance) {
        const double mid = 0.5 * (lo + hi);
        const BallState m = step(s, mid);
        if (f_of(i, m) > 0.0) {
          lo = mid;
        } else {
          hi = mid;
          at_hi = m;
        }
      }
      if (hit < 0 || hi < hit_dt) {
        hit = static_cast<int>(i);
        hit_dt = hi;
        hit_state = at_hi;
      }
    }
    if (hit >= 0) return Crossing{hit, t + hit_dt, hit_state};
    s = next;
    t = t_next;
  }
  return std::nullopt;
}

std::optional<double> WorldFlight::first_crossing(const Plane& plane, double t_begin,
                                                  double t_end) const {
  const WorldFlight from(params_, t_begin > 0.0 ? state_at(t_begin) : initial_);
  const std::array<Plane, 1> one{plane};
  const auto c = from.first_event(one, t_end - t_begin);
  if (!c) return std::nullopt;
  return t_begin + c->time;
}

}  // namespace pingpong::physics
