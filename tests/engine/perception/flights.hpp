// Synthetic incoming balls for the perception tests: the opponent's returns, solved in the world's
// flight model (match::solve_shot) to bounce on the robot's half at 3–8 m/s with up to 150 rad/s
// of topspin, backspin, sidespin or spin about a random axis, on the low (drive) arc; all drawn
// from a seeded Rng.
#pragma once

#include <cmath>
#include <optional>

#include "engine/match/opponent.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/core/random.hpp"
#include "engine/world/camera.hpp"

namespace pingpong::perception::testing {

struct Flight {
  physics::BallState initial;     // leaving the opponent's racket, t = 0
  physics::SimulationParams sim;  // the truth's model and coefficients
  physics::Trajectory trajectory;
  double bounce_time = 0.0;         // its first bounce, on the robot's half [s]
  physics::BallState after_bounce;  // just after it
};

inline physics::Vec3 draw_spin(Rng& rng) {
  const double w = rng.uniform(0.0, 150.0);
  switch (static_cast<int>(rng.uniform01() * 4.0)) {
    case 0:
      return {w, 0.0, 0.0};  // topspin
    case 1:
      return {-w, 0.0, 0.0};  // backspin
    case 2:
      return {0.0, 0.0, rng.uniform01() < 0.5 ? w : -w};  // sidespin
    default: {
      physics::Vec3 axis(rng.normal(), rng.normal(), rng.normal());
      return w * axis.normalized();
    }
  }
}

// A return in the world at `coefficients`, drawn until one solves and bounces on the robot's half.
inline Flight draw_flight(Rng& rng, const world::WorldCoefficients& coefficients = {}) {
  const physics::TableParams table;
  for (;;) {
    const physics::Vec3 hit(rng.uniform(-0.5, 0.5), rng.uniform(1.5, 1.9), rng.uniform(0.15, 0.4));
    match::ShotAim aim;
    aim.bounce_point = Eigen::Vector2d(rng.uniform(-0.6, 0.6), rng.uniform(-1.2, -0.4));
    aim.speed = rng.uniform(3.0, 8.0);
    aim.spin = draw_spin(rng);
    match::ShotSolveParams solve;
    solve.allow_high_arc = false;  // a drive, not a lob: a redraw instead
    const auto shot = match::solve_shot(coefficients.flight, table, hit, aim, solve);
    if (!shot) continue;
    Flight f;
    f.initial = *shot;
    f.sim = world::world_simulation(coefficients, table, 3.0);
    f.trajectory = physics::simulate(f.initial, f.sim);
    if (f.trajectory.events.empty()) continue;
    const auto& first = f.trajectory.events.front();
    if (first.type != physics::TrajectoryEvent::Type::kBounce ||
        first.side != physics::Side::kRobot)
      continue;
    f.bounce_time = first.time;
    f.after_bounce = first.state;
    return f;
  }
}

inline physics::BallState truth_at(const Flight& f, double t) {
  return physics::sample(f.trajectory, f.sim, {t}).front();
}

}  // namespace pingpong::perception::testing
