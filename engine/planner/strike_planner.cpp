#include "engine/planner/strike_planner.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "engine/planner/pso.hpp"

namespace pingpong::planner {

PlannerOptions preset_options(Preset preset) {
  PlannerOptions o;  // the paper's settings
  if (preset == Preset::kDefault) {
    o.swarm = 24;
    o.iterations = 30;
    o.infeasible = InfeasiblePolicy::kRanked;
    o.refine_iterations = 4;
  }
  return o;
}

bool parse_preset(std::string_view name, Preset* out) {
  if (name == "paper") {
    *out = Preset::kPaper;
    return true;
  }
  if (name == "default") {
    *out = Preset::kDefault;
    return true;
  }
  return false;
}

bool target_is_valid(const physics::TableParams& table, const Vec2& target) {
  return table.on_opponent_half(target.x(), target.y());
}

namespace {

std::string reason_for(Infeasibility why) {
  switch (why) {
    case Infeasibility::kOutOfReach:
      return "never in reach: the ball does not pass through the robot's workspace";
    case Infeasibility::kRacketTooFast:
      return "too fast: no strike within the racket's speed limits meets the ball";
    case Infeasibility::kNotApproaching:
      return "too fast: the racket cannot meet the ball within its speed limits";
    case Infeasibility::kNoLanding:
      return "no strike within the racket's limits makes the ball land within the flight limit";
    case Infeasibility::kNet:
      return "every strike found hits the net";
    case Infeasibility::kIllegalLanding:
      return "no strike found lands on the opponent's half";
    case Infeasibility::kNone:
      break;
  }
  return "";
}

// Minimum-norm Gauss–Newton on the landing residual r(p) = landing(p) − target (2 equations,
// 4 unknowns): Δ = −Jᵀ(JJᵀ)⁻¹r, J by central differences, halving the step until the full
// cost (objective terms included) improves. Keeps `best` the best strike evaluated.
void refine(const StrikeProblem& problem, int iterations, StrikeVector* best, double* best_cost,
            long* evaluations) {
  const StrikeVector lo = problem.lower(), hi = problem.upper();
  const StrikeVector step(1e-6, 1e-6, 1e-6, 1e-6);
  StrikeOutcome at = problem.evaluate(*best);
  ++*evaluations;
  if (!at.feasible()) return;
  for (int it = 0; it < iterations; ++it) {
    const Vec2 r = at.landing - problem.target();
    if (r.norm() < 1e-9) break;
    Eigen::Matrix<double, 2, 4> J;
    bool ok = true;
    for (int k = 0; k < 4 && ok; ++k) {
      StrikeVector a = *best, b = *best;
      a[k] = std::min(a[k] + step[k], hi[k]);
      b[k] = std::max(b[k] - step[k], lo[k]);
      const StrikeOutcome oa = problem.evaluate(a), ob = problem.evaluate(b);
      *evaluations += 2;
      ok = oa.feasible() && ob.feasible() && a[k] > b[k];
      if (ok) J.col(k) = (oa.landing - ob.landing) / (a[k] - b[k]);
    }
    if (!ok) return;
    const Eigen::Matrix2d JJt = J * J.transpose();
    if (std::abs(JJt.determinant()) < 1e-18) return;
    const StrikeVector delta = -J.transpose() * JJt.ldlt().solve(r);
    bool improved = false;
    for (double scale = 1.0; scale > 1.0 / 64.0; scale *= 0.5) {
      const StrikeVector trial = (*best + scale * delta).cwiseMax(lo).cwiseMin(hi);
      const StrikeOutcome ot = problem.evaluate(trial);
      ++*evaluations;
      if (ot.feasible() && ot.cost < *best_cost) {
        *best = trial;
        *best_cost = ot.cost;
        at = ot;
        improved = true;
        break;
      }
    }
    if (!improved) return;
  }
}

}  // namespace

StrikePlan plan_strike(const StrikeModel& model, const PlanRequest& request) {
  StrikePlan plan;
  plan.target_valid = target_is_valid(model.table, request.target);
  const PlannerOptions& opt = request.options;
  const StrikeProblem problem(model, request.ball, request.target, request.objectives,
                              !plan.target_valid, opt.infeasible);
  plan.window_begin = problem.window_begin();
  plan.window_end = problem.window_end();
  if (!problem.has_window()) {
    plan.feasible = false;
    plan.reason = reason_for(Infeasibility::kOutOfReach);
    plan.outcome.infeasibility = Infeasibility::kOutOfReach;
    return plan;
  }
  PsoOptions pso;
  pso.swarm = opt.swarm;
  pso.iterations = opt.iterations;
  pso.inertia = opt.inertia;
  pso.cognitive = opt.cognitive;
  pso.social = opt.social;
  pso.seed = opt.seed;
  const auto result = pso_minimize<4>([&](const StrikeVector& p) { return problem.cost(p); },
                                      problem.lower(), problem.upper(), pso);
  plan.evaluations = result.evaluations;
  plan.strike = result.best;
  double best_cost = result.best_cost;
  if (opt.refine_iterations > 0 && std::isfinite(best_cost)) {
    refine(problem, opt.refine_iterations, &plan.strike, &best_cost, &plan.evaluations);
  }
  plan.outcome = problem.evaluate(plan.strike);
  plan.feasible = plan.outcome.feasible();
  if (!plan.feasible) plan.reason = reason_for(plan.outcome.infeasibility);
  return plan;
}

}  // namespace pingpong::planner
