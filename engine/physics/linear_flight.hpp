// The planner's flight model in closed form (MODEL §2): no time stepping.
//
// dv/dt = M v + b with M = −Kv·I + km·[ω]×, b = (0, 0, −g), ω constant in flight.
// M is normal; on the spin axis it acts as −Kv, on the plane ⟂ ω as the complex number
// λ = −Kv + i·km·|ω| (multiplying by i is ω̂ × ·). Every matrix function f(M) applied to a
// vector therefore splits into one real and one complex scalar function, evaluated exactly.
#pragma once

#include <optional>
#include <span>

#include "engine/physics/plane.hpp"
#include "engine/physics/types.hpp"

namespace pingpong::physics {

class LinearFlight {
 public:
  LinearFlight(const LinearFlightParams& params, const BallState& initial);

  const BallState& initial() const { return initial_; }
  const LinearFlightParams& params() const { return params_; }

  // The state `t` seconds after the initial one (t ≥ 0; negative t extrapolates backwards).
  BallState state_at(double t) const;
  Vec3 position_at(double t) const;
  void kinematics_at(double t, Vec3* position, Vec3* velocity) const;
  // dv/dt for a ball moving at `velocity` with this flight's spin.
  Vec3 acceleration(const Vec3& velocity) const;

  // The first time in (t_begin, t_end] at which the ball crosses `plane` in its direction,
  // to 1e-9 s or better. Conservative advancement on a rigorous bound of the coordinate's
  // second derivative: it cannot step over a crossing, however brief.
  std::optional<double> first_crossing(const Plane& plane, double t_begin, double t_end) const;

  // The earliest crossing of any of `planes` in (0, t_end].
  std::optional<Crossing> first_event(std::span<const Plane> planes, double t_end) const;

 private:
  // f(t) = sign·(position[axis](t) − level) and its derivative.
  void signed_distance(int axis, double level, double sign, double t, double* f, double* df) const;
  // One coordinate of position and velocity at t (the root finders' inner loop).
  void axis_kinematics(int axis, double t, double* position, double* velocity) const;
  // A bound on |v| over [t0, t1].
  double speed_bound(double t0, double t1) const;
  std::optional<double> first_root(int axis, double level, double sign, double t_begin,
                                   double t_end) const;

  LinearFlightParams params_;
  BallState initial_;
  double omega_ = 0.0;   // km·|ω| [rad/s]
  double norm_m_ = 0.0;  // ‖M‖₂ = √(Kv² + omega_²)
  double speed0_ = 0.0;  // |v0|
  Vec3 axis_ = Vec3::UnitZ();  // ω̂ (any unit vector when ω = 0)
  // v0 and b split along ω̂, in the plane ⟂ ω̂, and that plane rotated by +90° about ω̂.
  Vec3 v_par_, v_perp_, v_cross_;
  Vec3 b_par_, b_perp_, b_cross_;
};

}  // namespace pingpong::physics
