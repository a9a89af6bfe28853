// The world's flight model (MODEL §3): quadratic drag and Magnus, fixed-step RK4.
// It is what a simulated match really flies in; the planner never sees it.
#pragma once

#include <optional>
#include <span>

#include "engine/physics/plane.hpp"
#include "engine/physics/types.hpp"

namespace pingpong::physics {

class WorldFlight {
 public:
  WorldFlight(const WorldFlightParams& params, const BallState& initial);

  const BallState& initial() const { return initial_; }
  const WorldFlightParams& params() const { return params_; }

  // The state `t` ≥ 0 seconds after the initial one: whole RK4 steps from the initial state,
  // then one partial step (so a time on the step grid is reached exactly as by stepping).
  BallState state_at(double t) const;
  Vec3 acceleration(const Vec3& velocity) const;
  // One RK4 step of `dt` seconds from `state`.
  BallState step(const BallState& state, double dt) const;

  // The earliest crossing of any of `planes` in (0, t_end], located to event_tolerance.
  // Crossings are detected on the RK4 step grid (a sign change between two steps).
  std::optional<Crossing> first_event(std::span<const Plane> planes, double t_end) const;
  std::optional<double> first_crossing(const Plane& plane, double t_begin, double t_end) const;

 private:
  WorldFlightParams params_;
  BallState initial_;
};

}  // namespace pingpong::physics
