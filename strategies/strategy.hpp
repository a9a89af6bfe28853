// A playing strategy: the rally's context in, a shot intent (where to land, which objective
// terms) out. Strategies are created by name from validated JSON parameters (registry.hpp).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/match/intent.hpp"
#include "engine/physics/types.hpp"
#include "engine/core/random.hpp"
#include "engine/planner/strike.hpp"

namespace pingpong::strategies {

// The rally context and the shot intent live in the engine (engine/match/intent.hpp), which
// plays them; these are the same types.
using RallyContext = match::RallyContext;
using ShotIntent = match::ShotIntent;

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

class Strategy : public match::ShotChooser {
 public:
  ~Strategy() override;
  virtual std::string_view name() const = 0;
  virtual const std::vector<ParamSpec>& schema() const = 0;
  // The current configuration: every schema parameter, defaults filled in.
  virtual nlohmann::json params() const = 0;
  // Deterministic given the generator's state (and the context).
  ShotIntent choose(const RallyContext& context, Rng& rng) const override = 0;
};

// Layers a coach's extra objective terms on whatever the strategy chose. A coach term with the
// same quantity and goal as one already present adds its weight to it (the cost is a sum of
// weight/q or weight·q, so this is the same cost as a separate term, in fewer slots); the
// others are appended in order. Throws ParamError("coach_objectives[i].weight", ...) for a
// negative or non-finite weight, and ParamError("coach_objectives", ...) when the result would
// hold more than planner::kMaxObjectives terms.
ShotIntent with_coach_objectives(ShotIntent intent, const std::vector<planner::Objective>& coach);

}  // namespace pingpong::strategies
