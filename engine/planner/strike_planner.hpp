// The strike planner (paper §V, MODEL §6–7): PSO over p = (T, v_xr, v_yr, v_zr), then an
// optional local refinement of the landing point.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/planner/compensation.hpp"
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
  // Count a landing off the opponent's half as infeasible even for a valid target. A ball that
  // falls short of the net is a lost point, and leaving it feasible gives the swarm a false
  // basin (landing just short of the net) cut off from the real one by net hits.
  bool require_legal_landing = false;
  // Refine from this many of the swarm's best distinct personal bests and keep the best.
  int refine_starts = 1;
  // Run the whole search again with a new seed (derived from `seed`) while the best strike is
  // infeasible or lands farther than `restart_tolerance` from a valid target, at most this often.
  // Only the hard balls pay for it, so the median plan time does not move.
  int max_restarts = 0;
  double restart_tolerance = 0.005;  // [m]
  // Correct the strike on the world's quadratic-drag model at nominal coefficients
  // (planner/compensation.hpp): this many quasi-Newton iterations (0 or `compensate` false: no).
  bool compensate = false;
  int compensate_iterations = 4;
  // The robot's serve: the ball is the robot's own toss (not a ball after a bounce), and the
  // struck ball must bounce on the robot's half first; the cost uses its second landing, on the
  // opponent's half. Compensation does not model the serve's bounce yet and is skipped.
  bool serve = false;
  // The robot's own preference for strikes whose landing is robust to its actuator error: a
  // `min sensitivity` term of this weight added to the request's objectives (0: none; the
  // presets have none, matches and drills 1: match::match_planner_options). Measured in
  // bench/wrist_bench's matches: weight 1 cuts the wrist's median distance from the target by
  // about 2 cm for about twice the plan time.
  double robustness = 0.0;
  // With a warm start: first correct the warm start alone, without the swarm (with compensation
  // and a refinement: compensated in the world as it is, else refined and compensated), and
  // keep that plan when it is feasible (its motion too) and lands within local_tolerance of a
  // valid target; else plan in full (the evaluations of both counted). A replan's shortcut: when
  // the estimate has moved a little, the last strike is a few corrections from the new one.
  bool local_first = false;
  // With local_first: a feasible local plan is kept when it lands within this of a valid target
  // (+∞: whenever it is feasible; the full plan then runs only when the correction finds nothing
  // feasible). Matches replan with +∞ (match::robot_turn): a warm start that is a searched strike
  // for the same target, corrected, is what a new search ends on too when the target is out of
  // reach (measured in docs/speed-2.md).
  double local_tolerance = 0.005;  // [m]

  bool operator==(const PlannerOptions&) const = default;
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
  std::optional<RobotStart> robot;   // the racket's state now: enables rule 5 and the motion
  // A strike to start from besides the swarm (a replan's previous strike, say): it is refined
  // like the swarm's best and kept when it ends cheaper.
  std::optional<StrikeVector> warm_start;
};

struct StrikePlan {
  bool feasible = false;
  bool target_valid = true;
  std::string reason;        // why not feasible (empty when feasible)
  StrikeVector strike = StrikeVector::Zero();
  StrikeOutcome outcome;     // the model's prediction for `strike`
  double window_begin = 0.0, window_end = 0.0;  // the T search box [s]
  long evaluations = 0;
  // With a racket state and a feasible strike: the robot's motion from now through the strike
  // and the follow-through to rest, then back to the ready pose.
  std::optional<robot::Motion> motion;
  // With compensation: the world's prediction of the returned strike, and of the linear one.
  std::optional<Compensation> compensation;
};

// A target the rules allow: on the opponent's half (edges count, the net line does not).
bool target_is_valid(const physics::TableParams& table, const Vec2& target);

StrikePlan plan_strike(const StrikeModel& model, const PlanRequest& request);

}  // namespace pingpong::planner
