// A playing strategy: the rally's context in, a shot intent (where to land, which objective
// terms) out. Strategies are created by name from validated JSON parameters (registry.hpp).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/physics/types.hpp"
#include "engine/planner/random.hpp"
#include "engine/planner/strike.hpp"

namespace pingpong::strategies {

// What the strategy knows when it chooses a shot. Table frame (MODEL §1): robot at y < 0.
struct RallyContext {
  physics::BallState incoming;                           // observed, at t = 0
  physics::Vec3 opponent_position = physics::Vec3::Zero();  // where the opponent stands [m]
  int robot_points = 0, opponent_points = 0;            // in the current game
  int robot_games = 0, opponent_games = 0;
  int rally_index = 0;       // 0-based, over the match
  int strike_in_rally = 0;   // 0-based: the robot's strikes so far in this rally
  bool robot_serving = false;  // when serving, `target` is the serve's second landing
};

// What the strategy wants from the planner: a landing point on the opponent's half and
// objective terms (at most planner::kMaxObjectives).
struct ShotIntent {
  planner::Vec2 target = planner::Vec2::Zero();  // (x, y) [m]
  std::vector<planner::Objective> objectives;
};

// One tunable parameter: a finite number within [min, max], `default_value` when omitted.
struct ParamSpec {
  std::string name;
  std::string description;
  double default_value = 0.0;
  double min = 0.0;
  double max = 0.0;
  std::string unit;  // "m", "-", "rad/s", ...; "-" for dimensionless
};

// Bad parameters: `field` is a path such as "params.margin", "strategy" or
// "coach_objectives[3].weight"; `reason` says what is wrong. what() is "field: reason".
class ParamError : public std::invalid_argument {
 public:
  ParamError(std::string field, std::string reason);
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string field_;
  std::string reason_;
};

class Strategy {
 public:
  virtual ~Strategy();
  virtual std::string_view name() const = 0;
  virtual const std::vector<ParamSpec>& schema() const = 0;
  // The current configuration: every schema parameter, defaults filled in.
  virtual nlohmann::json params() const = 0;
  // Deterministic given the generator's state (and the context).
  virtual ShotIntent choose(const RallyContext& context, Rng& rng) const = 0;
};

// Layers a coach's extra objective terms on whatever the strategy chose. A coach term with the
// same quantity and goal as one already present adds its weight to it (the cost is a sum of
// weight/q or weight·q, so this is the same cost as a separate term, in fewer slots); the
// others are appended in order. Throws ParamError("coach_objectives[i].weight", ...) for a
// negative or non-finite weight, and ParamError("coach_objectives", ...) when the result would
// hold more than planner::kMaxObjectives terms.
ShotIntent with_coach_objectives(ShotIntent intent, const std::vector<planner::Objective>& coach);

}  // namespace pingpong::strategies
