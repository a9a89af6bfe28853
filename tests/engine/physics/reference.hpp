// Independent references for the physics tests: a long-double RK4 integrator of both flight
// ODEs (MODEL §2, §3) and brute-force event location (fine scan + bisection). Nothing here
// calls the engine's flight code, so agreement with it means something.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include <Eigen/Core>

#include "engine/physics/types.hpp"

namespace pingpong::testing {

using LVec3 = Eigen::Matrix<long double, 3, 1>;

inline LVec3 to_long(const Eigen::Vector3d& v) { return v.cast<long double>(); }
inline Eigen::Vector3d to_double(const LVec3& v) { return v.cast<double>(); }

struct RefState {
  LVec3 p = LVec3::Zero();
  LVec3 v = LVec3::Zero();
};

// A ball state from its three vectors (the tests' shorthand).
inline physics::BallState ball(const physics::Vec3& p, const physics::Vec3& v,
                               const physics::Vec3& w) {
  physics::BallState b;
  b.position = p;
  b.velocity = v;
  b.spin = w;
  return b;
}

inline RefState to_ref(const physics::BallState& b) { return {to_long(b.position), to_long(b.velocity)}; }

// dv/dt = −Kv·v + km·(ω × v) − g·ẑ (MODEL §2).
struct LinearAccel {
  long double kv, km, g;
  LVec3 spin;
  LVec3 operator()(const LVec3& v) const {
    return -kv * v + km * spin.cross(v) - g * LVec3::UnitZ();
  }
};

// dv/dt = −kd·|v|·v + km·(ω × v) − g·ẑ (MODEL §3).
struct QuadraticAccel {
  long double kd, km, g;
  LVec3 spin;
  LVec3 operator()(const LVec3& v) const {
    return -kd * v.norm() * v + km * spin.cross(v) - g * LVec3::UnitZ();
  }
};

inline LinearAccel linear_accel(const physics::LinearFlightParams& p, const Eigen::Vector3d& spin) {
  return {static_cast<long double>(p.kv), static_cast<long double>(p.km),
          static_cast<long double>(p.g), to_long(spin)};
}
inline QuadraticAccel quadratic_accel(const physics::WorldFlightParams& p,
                                      const Eigen::Vector3d& spin) {
  return {static_cast<long double>(p.kd), static_cast<long double>(p.km),
          static_cast<long double>(p.g), to_long(spin)};
}

// One classical RK4 step of the state (p, v) with dp/dt = v, dv/dt = accel(v).
template <typename Accel>
RefState rk4_step(const Accel& accel, const RefState& s, long double h) {
  const LVec3 k1v = accel(s.v);
  const LVec3 k1p = s.v;
  const LVec3 k2v = accel(s.v + 0.5L * h * k1v);
  const LVec3 k2p = s.v + 0.5L * h * k1v;
  const LVec3 k3v = accel(s.v + 0.5L * h * k2v);
  const LVec3 k3p = s.v + 0.5L * h * k2v;
  const LVec3 k4v = accel(s.v + h * k3v);
  const LVec3 k4p = s.v + h * k3v;
  RefState out;
  out.p = s.p + (h / 6.0L) * (k1p + 2.0L * k2p + 2.0L * k3p + k4p);
  out.v = s.v + (h / 6.0L) * (k1v + 2.0L * k2v + 2.0L * k3v + k4v);
  return out;
}

// Integrates for `t` seconds in equal steps no longer than `max_step`.
template <typename Accel>
RefState integrate(const Accel& accel, RefState s, long double t, long double max_step = 1e-5L) {
  if (t <= 0.0L) return s;
  const long n = std::max(1L, static_cast<long>(std::ceil(t / max_step)));
  const long double h = t / static_cast<long double>(n);
  for (long k = 0; k < n; ++k) s = rk4_step(accel, s, h);
  return s;
}

// The first root of a signed-distance function f (f > 0 before the crossing, ≤ 0 at it) in
// (t_begin, t_end], by scanning f every `scan` seconds and bisecting the first sign change to
// the resolution of a double. `armed` starts false when f ≤ 0 at t_begin (the far side of a
// directed plane): then only a crossing after f has been seen > 0 counts.
inline std::optional<double> scan_root(const std::function<double(double)>& f, double t_begin,
                                       double t_end, double scan = 1e-5) {
  double prev_t = t_begin;
  bool armed = f(t_begin) > 0.0;
  const long n = static_cast<long>(std::ceil((t_end - t_begin) / scan));
  for (long k = 1; k <= n; ++k) {
    const double t = std::min(t_begin + static_cast<double>(k) * scan, t_end);
    const double ft = f(t);
    if (armed && ft <= 0.0) {
      double lo = prev_t, hi = t;
      for (int it = 0; it < 200 && hi - lo > 0.0; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (f(mid) > 0.0 ? lo : hi) = mid;
      }
      return hi;
    }
    if (ft > 0.0) armed = true;
    prev_t = t;
  }
  return std::nullopt;
}

// Brute-force event time of the quadratic-drag (or any) ODE: RK4 at `scan` seconds, the first
// grid step over which sign·(x_axis − level) goes from > 0 to ≤ 0 bisected with one RK4
// sub-step from the grid point (local error ~ scan⁵).
template <typename Accel>
std::optional<long double> ode_crossing(const Accel& accel, RefState s, int axis,
                                        long double level, long double sign, long double t_end,
                                        long double scan = 1e-5L) {
  auto f = [&](const RefState& st) { return sign * (st.p[axis] - level); };
  bool armed = f(s) > 0.0L;
  long double t = 0.0L;
  while (t < t_end) {
    const long double h = std::min(scan, t_end - t);
    const RefState next = rk4_step(accel, s, h);
    if (armed && f(next) <= 0.0L) {
      long double lo = 0.0L, hi = h;
      for (int it = 0; it < 80; ++it) {
        const long double mid = 0.5L * (lo + hi);
        (f(rk4_step(accel, s, mid)) > 0.0L ? lo : hi) = mid;
      }
      return t + hi;
    }
    if (f(next) > 0.0L) armed = true;
    s = next;
    t += h;
  }
  return std::nullopt;
}

}  // namespace pingpong::testing
