// The strike planner (paper §V, MODEL §6–7): PSO over p = (T, v_xr, v_yr, v_zr), then an
// optional local refinement of the landing point.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/planner/strike.hpp"

namespace pingpong::planner {

struct PlannerOptions {
  int swarm = 10;
  int iterations = 20;
  double inertia = 0.6;
  double cognitive = 1.5;
  double social = 1.5;
  std::uint64_t seed = 1;
  InfeasiblePolicy infeasible = InfeasiblePolicy::kInfinity;
  // Gauss–Newton iterations on the two landing residuals after the swarm (0: none).
  int refine_iterations = 0;
};

enum class Preset { kPaper, kDefault };
// `paper`: exactly as published (swarm 10, 20 iterations, w = 0.6, C1 = C2 = 1.5, +∞).
// `default`: tuned by bench/planner_bench for ≥ 99% of feasible balls within 1 cm, ≤ 1 ms.
PlannerOptions preset_options(Preset preset);
bool parse_preset(std::string_view name, Preset* out);

struct PlanRequest {
  BallState ball;                    // at t = 0, just after the bounce on the robot's half
  Vec2 target = Vec2(0.0, 0.8);      // on the opponent's half [m]
  std::vector<Objective> objectives;
  PlannerOptions options = preset_options(Preset::kDefault);
};

struct StrikePlan {
  bool feasible = false;
  bool target_valid = true;
  std::string reason;        // why not feasible (empty when feasible)
  StrikeVector strike = StrikeVector::Zero();
  StrikeOutcome outcome;     // the model's prediction for `strike`
  double window_begin = 0.0, window_end = 0.0;  // the T search box [s]
  long evaluations = 0;
};

// A target the rules allow: on the opponent's half (edges count, the net line does not).
bool target_is_valid(const physics::TableParams& table, const Vec2& target);

StrikePlan plan_strike(const StrikeModel& model, const PlanRequest& request);

}  // namespace pingpong::planner
