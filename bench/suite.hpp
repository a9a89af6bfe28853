// The planner's accuracy suite: a fixed, seeded set of incoming balls over realistic ranges
// (issue 3): post-bounce position anywhere on the robot's half, v_y ∈ [−7, −1.5] m/s,
// v_z ∈ [1, 5] m/s, v_x ∈ [−2, 2] m/s, spin ∈ [−150, 150] rad/s per axis, and a target
// anywhere on the opponent's half.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/random.hpp"
#include "engine/planner/strike_planner.hpp"

namespace pingpong::bench {

struct SuiteCase {
  physics::BallState ball;
  planner::Vec2 target;
};

inline std::vector<SuiteCase> make_suite(int count, std::uint64_t seed = 20261213) {
  Rng rng(seed);
  const physics::TableParams table;
  std::vector<SuiteCase> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    SuiteCase c;
    c.ball.position = {rng.uniform(-table.half_width(), table.half_width()),
                       rng.uniform(-table.half_length(), 0.0), 0.0};
    c.ball.velocity = {rng.uniform(-2.0, 2.0), rng.uniform(-7.0, -1.5), rng.uniform(1.0, 5.0)};
    c.ball.spin = {rng.uniform(-150.0, 150.0), rng.uniform(-150.0, 150.0),
                   rng.uniform(-150.0, 150.0)};
    // Strictly inside the opponent's half (y > 0 is the rule; the net line itself is invalid).
    c.target = {rng.uniform(-table.half_width(), table.half_width()),
                rng.uniform(1e-3, table.half_length())};
    out.push_back(c);
  }
  return out;
}

// The same balls with targets that are reachable by construction: the landing of a random
// strike p drawn uniformly in the planner's search box that is feasible and lands on the
// opponent's half (up to `tries` draws; a ball with none keeps its uniform target and is
// flagged). Separates the planner's accuracy from the physics of what can be reached at all.
struct ReachableCase {
  SuiteCase c;
  bool constructed = false;
};

inline std::vector<ReachableCase> make_reachable_suite(int count, std::uint64_t seed = 20261213,
                                                       int tries = 400) {
  const auto base = make_suite(count, seed);
  Rng rng(seed ^ 0x9e3779b97f4a7c15ULL);
  const planner::StrikeModel model;
  std::vector<ReachableCase> out;
  out.reserve(base.size());
  for (const auto& b : base) {
    ReachableCase r{b, false};
    const planner::StrikeProblem problem(model, b.ball, b.target, {}, false,
                                         planner::InfeasiblePolicy::kInfinity);
    if (problem.has_window()) {
      const planner::StrikeVector lo = problem.lower(), hi = problem.upper();
      for (int k = 0; k < tries && !r.constructed; ++k) {
        planner::StrikeVector p = planner::StrikeVector::Zero();
        for (int d = 0; d < problem.dims(); ++d) p[d] = rng.uniform(lo[d], hi[d]);
        const auto o = problem.evaluate(p);
        if (o.feasible() && model.table.on_opponent_half(o.landing.x(), o.landing.y())) {
          r.c.target = o.landing;
          r.constructed = true;
        }
      }
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace pingpong::bench
