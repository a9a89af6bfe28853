#include "strategies/strategy.hpp"

#include <cmath>
#include <utility>

namespace pingpong::strategies {

ParamError::ParamError(std::string field, std::string reason)
    : std::invalid_argument(field + ": " + reason), field_(std::move(field)),
      reason_(std::move(reason)) {}

Strategy::~Strategy() = default;

ShotIntent with_coach_objectives(ShotIntent intent, const std::vector<planner::Objective>& coach) {
  for (std::size_t i = 0; i < coach.size(); ++i) {
    const planner::Objective& term = coach[i];
    const std::string field = "coach_objectives[" + std::to_string(i) + "]";
    if (!std::isfinite(term.weight) || term.weight < 0.0) {
      throw ParamError(field + ".weight", "must be a finite number ≥ 0");
    }
    bool merged = false;
    for (planner::Objective& existing : intent.objectives) {
      if (existing.quantity == term.quantity && existing.goal == term.goal) {
        existing.weight += term.weight;
        merged = true;
        break;
      }
    }
    if (merged) continue;
    if (intent.objectives.size() >= planner::kMaxObjectives) {
      throw ParamError("coach_objectives",
                       "too many objective terms: the strategy's and the coach's together exceed " +
                           std::to_string(planner::kMaxObjectives) + " (at coach term " +
                           std::to_string(i) + ")");
    }
    intent.objectives.push_back(term);
  }
  return intent;
}

}  // namespace pingpong::strategies
