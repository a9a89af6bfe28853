// The world's flight model (MODEL §3): quadratic drag and Magnus. It is what a simulated match
// really flies in; the planner never sees it.
//
// One integration per flight: Boost.Odeint's Dormand–Prince 5(4) with error control
// (WorldFlightParams::tolerance), extended lazily as far as a caller asks and kept, so states
// are read from its dense output and events are located on it, never re-integrated from the
// start. The fixed-step RK4 of earlier versions stays selectable (Integrator::kRk4) as the
// reference the benchmarks compare against; it keeps its grid (whole steps of `step` from t = 0,
// then one partial step) and is cached the same way.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "engine/physics/plane.hpp"
#include "engine/physics/types.hpp"

namespace pingpong::physics {

// A moving plane the ball may cross: gap(t, s) = normal · (s.position − point − velocity·t), the
// ball's signed distance in front of it (for a unit normal). A crossing is the gap going from
// > 0 to ≤ 0. Axis planes (Plane) are gaps with a unit axis normal and no velocity; a racket's
// face is one with the racket's normal and velocity.
struct Gap {
  Vec3 normal = Vec3::UnitZ();
  Vec3 point = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();

  double value(double t, const BallState& s) const {
    return normal.dot(s.position - point - velocity * t);
  }
  double rate(const BallState& s) const { return normal.dot(s.velocity - velocity); }
};

class WorldFlight {
 public:
  WorldFlight(const WorldFlightParams& params, const BallState& initial);
  ~WorldFlight();
  WorldFlight(const WorldFlight& other);
  WorldFlight& operator=(const WorldFlight& other);
  WorldFlight(WorldFlight&&) noexcept;
  WorldFlight& operator=(WorldFlight&&) noexcept;

  const BallState& initial() const { return initial_; }
  const WorldFlightParams& params() const { return params_; }

  // The state `t` ≥ 0 seconds after the initial one.
  BallState state_at(double t) const;
  Vec3 acceleration(const Vec3& velocity) const;
  // One classic RK4 step of `dt` seconds from `state` (the kRk4 integrator's step).
  BallState step(const BallState& state, double dt) const;

  // The earliest time in (t_begin, t_end] at which one of `gaps` falls from > 0 to ≤ 0, with
  // the index of that gap; located to event_tolerance, the time reported being the first at
  // which the gap is ≤ 0. A gap is armed once it has been > 0 at or after t_begin (at t_begin,
  // a zero gap that is rising counts as > 0; a zero gap falling there is a crossing at
  // t_begin). A crossing and recrossing inside one integration step (a graze) is found from the
  // gap's extremum there.
  std::optional<Crossing> first_fall(std::span<const Gap> gaps, double t_begin,
                                     double t_end) const;
  // The same for axis planes, from t = 0: a kEither plane is crossed in whichever direction
  // the initial state moves towards it.
  std::optional<Crossing> first_event(std::span<const Plane> planes, double t_end) const;
  std::optional<double> first_crossing(const Plane& plane, double t_begin, double t_end) const;

  // Integration steps taken so far, and the times they end at (from 0): for benchmarks and tests.
  std::size_t steps() const;
  std::vector<double> node_times() const;

 private:
  struct Dense;  // the integration so far (world_flight.cpp)
  Dense& dense() const;

  WorldFlightParams params_;
  BallState initial_;
  mutable std::unique_ptr<Dense> dense_;  // made on first use
};

// The gap of an axis plane for a flight whose state at the plane's first look is `s` (a kEither
// plane takes its side from it).
Gap plane_gap(const Plane& plane, const BallState& s);

}  // namespace pingpong::physics
