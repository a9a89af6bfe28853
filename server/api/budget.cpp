#include "server/api/budget.hpp"

#include <array>
#include <cmath>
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
  return planner::evaluation_bound(job.request.options, planner::kWristDims,
                                   job.request.warm_start.has_value());
}

void check_plan_budget(const PlanJob& job, long max_evaluations) {
  const long estimate = plan_evaluation_bound(job);
  if (estimate <= max_evaluations) return;
  // Which member to name: the one that, put back to its preset's value, saves the most.
  const planner::PlannerOptions base = planner::preset_options(job.preset);
  using Reset = void (*)(planner::PlannerOptions*, const planner::PlannerOptions&);
  const std::array<std::pair<const char*, Reset>, 4> members{{
      {"planner.iterations",
       [](planner::PlannerOptions* o, const planner::PlannerOptions& b) {
         o->iterations = b.iterations;
       }},
      {"planner.swarm",
       [](planner::PlannerOptions* o, const planner::PlannerOptions& b) { o->swarm = b.swarm; }},
      {"planner.refine_iterations",
       [](planner::PlannerOptions* o, const planner::PlannerOptions& b) {
         o->refine_iterations = b.refine_iterations;
       }},
      {"compensate",
       [](planner::PlannerOptions* o, const planner::PlannerOptions&) { o->compensate = false; }},
  }};
  std::string field = "planner.preset";
  long lowest = estimate;
  for (const auto& [name, reset] : members) {
    PlanJob trial = job;
    reset(&trial.request.options, base);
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
                       "plus refinement and compensation; docs/api.md): lower " +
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
