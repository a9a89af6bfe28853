#include "server/api/budget.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "engine/planner/evaluation_bound.hpp"

namespace pingpong::api {

namespace {

std::string number_text(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

}  // namespace

long plan_evaluation_bound(const PlanJob& job) {
  const int dims = job.robot.model.has_wrist ? planner::kWristDims : planner::kPaperDims;
  const long bound =
      planner::evaluation_bound(job.request.options, dims, job.request.warm_start.has_value());
  // A sensitivity term (asked for, or the robustness option's) flies up to 2 × dims more
  // landings in every feasible evaluation (strike.cpp: forward differences, backward when the
  // forward one fails).
  bool sensitivity = job.request.options.robustness > 0.0;
  for (const auto& o : job.request.objectives) {
    sensitivity = sensitivity || o.quantity == planner::Quantity::kSensitivity;
  }
  if (!sensitivity) return bound;
  const long weight = 1 + 2L * dims;
  return bound > std::numeric_limits<long>::max() / weight ? std::numeric_limits<long>::max()
                                                           : bound * weight;
}

void check_plan_budget(const PlanJob& job, long max_evaluations) {
  const long estimate = plan_evaluation_bound(job);
  if (estimate <= max_evaluations) return;
  // Which member to name: the one that, put back to its preset's value (or dropped), saves the
  // most.
  const planner::PlannerOptions base = planner::preset_options(job.preset);
  using Reset = void (*)(PlanJob*, const planner::PlannerOptions&);
  const std::array<std::pair<const char*, Reset>, 6> members{{
      {"planner.iterations",
       [](PlanJob* j, const planner::PlannerOptions& b) {
         j->request.options.iterations = b.iterations;
       }},
      {"planner.swarm",
       [](PlanJob* j, const planner::PlannerOptions& b) { j->request.options.swarm = b.swarm; }},
      {"planner.refine_iterations",
       [](PlanJob* j, const planner::PlannerOptions& b) {
         j->request.options.refine_iterations = b.refine_iterations;
       }},
      {"compensate",
       [](PlanJob* j, const planner::PlannerOptions&) { j->request.options.compensate = false; }},
      {"planner.robustness",
       [](PlanJob* j, const planner::PlannerOptions& b) {
         j->request.options.robustness = b.robustness;
       }},
      {"objectives",  // its sensitivity terms
       [](PlanJob* j, const planner::PlannerOptions&) {
         std::erase_if(j->request.objectives, [](const planner::Objective& o) {
           return o.quantity == planner::Quantity::kSensitivity;
         });
       }},
  }};
  std::string field = "planner.preset";
  long lowest = estimate;
  for (const auto& [name, reset] : members) {
    PlanJob trial = job;
    reset(&trial, base);
    const long e = plan_evaluation_bound(trial);
    if (e < lowest) {
      lowest = e;
      field = name;
    }
  }
  std::string detail = "without the coach token a plan may spend at most " +
                       std::to_string(max_evaluations) +
                       " cost evaluations; this one may spend up to " + std::to_string(estimate) +
                       " (swarm × (iterations + 1) per attempt, times the preset's restarts, "
                       "plus refinement and compensation, times 1 + 2 × the strike's "
                       "components with a sensitivity term; docs/api.md): lower " +
                       field + ", or send the coach token";
  throw BudgetError(field, std::move(detail), static_cast<double>(max_evaluations),
                    static_cast<double>(estimate));
}

void check_simulate_budget(const SimulateRequest& request, double max_seconds) {
  const double duration = request.params.duration;
  if (!(duration > max_seconds)) return;
  throw BudgetError("duration",
                    "without the coach token a simulation may cover at most " +
                        number_text(max_seconds) + " s of flight; duration is " +
                        number_text(duration) + " s: shorten it, or send the coach token",
                    max_seconds, duration);
}

}  // namespace pingpong::api
