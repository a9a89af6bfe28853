#include "engine/planner/strike_planner.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "engine/planner/pso.hpp"
#include "engine/robot/wrist_motion.hpp"

namespace pingpong::planner {

PlannerOptions preset_options(Preset preset) {
  PlannerOptions o;  // the paper's settings
  if (preset == Preset::kDefault) {
    // Each choice is measured in bench/planner_bench (docs/benchmarks.md): a 20 × 20 swarm with
    // Clerc–Kennedy constriction weights, infeasible strikes ranked by their violation, landings
    // off the opponent's half infeasible, Gauss–Newton from the 3 best distinct personal bests,
    // and up to 3 restarts for the balls that still miss by more than 5 mm.
    o.swarm = 20;
    o.iterations = 20;
    o.inertia = 0.7298;
    o.cognitive = 1.49618;
    o.social = 1.49618;
    o.infeasible = InfeasiblePolicy::kRanked;
    o.refine_iterations = 4;
    o.require_legal_landing = true;
    o.refine_starts = 3;
    o.max_restarts = 3;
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

std::string robot_reason(const robot::Feasibility& f) {
  std::string limit(robot::to_string(f.limit));
  if (f.limit == robot::Limit::kTime) {
    return "the robot cannot make the strike: it would be in the past (time limit)";
  }
  return "the robot cannot make the strike: its " + std::string(robot::axis_name(f.axis)) +
         " axis would exceed its " +
         limit + " limit";
}

std::string reason_for(Infeasibility why) {
  switch (why) {
    case Infeasibility::kRobotLimit:
      return "the robot cannot make the strike within its limits";
    case Infeasibility::kOutOfReach:
      return "never in reach: the ball does not pass through the robot's workspace";
    case Infeasibility::kRacketTooFast:
      return "too fast: no strike within the racket's speed limits meets the ball";
    case Infeasibility::kNotApproaching:
      return "too fast: the racket cannot meet the ball within its speed limits";
    case Infeasibility::kNoLanding:
      return "no strike within the racket's limits makes the ball land within the flight limit";
    case Infeasibility::kNet:
      return "no strike found clears the net and lands on the opponent's half (the closest "
             "hits the net)";
    case Infeasibility::kIllegalLanding:
      return "no strike found lands on the opponent's half (the closest lands off it)";
    case Infeasibility::kNone:
      break;
  }
  return "";
}

// The refinement's descent of the terms with the tangents: −P·g, where only that projection is
// differenced: the terms' derivatives along an orthonormal basis B of the null space of J in the
// `free` components, P·g = Σ_i (B_i·g) B_i, one forward difference a direction (backward where
// the forward step leaves the box): m − 2 evaluations instead of the N a full gradient takes
// (m free components; none when m ≤ 2). `u` is the strike in box-scaled coordinates, `terms`
// its terms, `full` the strike vector whose first N components are searched.
template <int N>
Eigen::Matrix<double, N, 1> null_space_descent(
    const StrikeProblem& problem, const Eigen::Matrix<double, 2, N>& J,
    const Eigen::Matrix<double, N, 1>& free, const Eigen::Matrix<double, N, 1>& u,
    const Eigen::Matrix<double, N, 1>& lo, const Eigen::Matrix<double, N, 1>& width, double terms,
    const StrikeVector& full, long* evaluations) {
  using Vec = Eigen::Matrix<double, N, 1>;
  Vec descent = Vec::Zero();
  const int m = static_cast<int>(free.sum());
  if (m <= 2) return descent;
  std::array<int, N> index{};
  Eigen::Matrix<double, Eigen::Dynamic, 2, 0, N, 2> jt(m, 2);
  for (int k = 0, i = 0; k < N; ++k) {
    if (free[k] > 0.0) {
      index[static_cast<std::size_t>(i)] = k;
      jt.row(i++) = J.col(k).transpose();
    }
  }
  // Householder QR of Jᵀ restricted to the free components: Q's columns after the first two
  // span the null space (J has rank 2 there: the caller solved JJᵀ).
  const Eigen::HouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 2, 0, N, 2>> qr(jt);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, N, N> q = qr.householderQ();
  constexpr double kDirectionStep = 2e-6;  // in the box-scaled coordinates
  auto outside = [](const Vec& x) { return (x.array() < 0.0).any() || (x.array() > 1.0).any(); };
  for (int j = 2; j < m; ++j) {
    Vec dir = Vec::Zero();
    for (int i = 0; i < m; ++i) dir[index[static_cast<std::size_t>(i)]] = q(i, j);
    double step = kDirectionStep;
    Vec ua = u + step * dir;
    if (outside(ua)) {
      step = -kDirectionStep;
      ua = u + step * dir;
      if (outside(ua)) continue;
    }
    StrikeVector p = full;
    p.template head<N>() = lo + ua.cwiseProduct(width);
    const StrikeOutcome oa = problem.outcome(p);
    ++*evaluations;
    if (oa.feasible()) descent -= ((oa.terms - terms) / step) * dir;
  }
  return descent;
}

// Minimum-norm Gauss–Newton on the landing residual r(p) = landing(p) − target (2 equations,
// 4 unknowns), plus descent of the objective terms in the null space of the landing Jacobian,
// all in box-scaled coordinates u = (p − lower)/(upper − lower):
//   Δu = −J⁺r − L·P·g/|P·g|,   J⁺ = Jᵀ(JJᵀ)⁻¹, P = I − J⁺J, g = ∇(terms),
// with J by the flights' tangents and P·g by forward differences along an orthonormal basis of
// that null space (N − 2 evaluations; J and the whole g by central differences where a tangent
// is not available). Without the null-space part the refinement would settle
// on the exact landing nearest its start and ignore the objectives. A component that the step
// would push out of the box is fixed at its bound and the step solved again in the others (an
// active set: the optimum often lies on a bound). Step lengths L and GN scalings are tried
// until the full cost improves, so `best` stays the best strike evaluated.
// N: the searched components (4 for the paper's robot, 6 for the wrist); the others of the strike
// vector stay as they are (0).
template <int N>
void refine(const StrikeProblem& problem, int iterations, bool has_terms, StrikeVector* best_full,
            double* best_cost, long* evaluations) {
  using Vec = Eigen::Matrix<double, N, 1>;
  const StrikeVector full = *best_full;
  auto expand = [&full](const Vec& q) {
    StrikeVector out = full;
    out.template head<N>() = q;
    return out;
  };
  Vec best_head = best_full->template head<N>();
  Vec* best = &best_head;
  const Vec lo = problem.lower().template head<N>(), hi = problem.upper().template head<N>();
  const Vec width = (hi - lo).cwiseMax(1e-12);
  constexpr double kStep = 1e-6;  // finite-difference step, relative to the box (≥ 1e-6 absolute)
  StrikeOutcome at = problem.linearized(expand(*best));
  ++*evaluations;
  if (!at.feasible()) return;
  for (int it = 0; it < iterations; ++it) {
    const Vec2 r = at.landing - problem.target();
    if (r.norm() < 1e-9 && !has_terms) break;
    Eigen::Matrix<double, 2, N> J;  // d landing / d u
    Vec g = Vec::Zero();            // d terms / d u (without the tangents: by central differences)
    if (at.has_jacobian) {
      for (int k = 0; k < N; ++k) J.col(k) = at.jacobian.col(k) * width[k];
    }
    for (int k = 0; k < N && !at.has_jacobian; ++k) {
      Vec a = *best, b = *best;
      const double h = std::max(kStep, kStep * width[k]);
      a[k] = std::min(a[k] + h, hi[k]);
      b[k] = std::max(b[k] - h, lo[k]);
      const StrikeOutcome oa = problem.outcome(expand(a)), ob = problem.outcome(expand(b));
      *evaluations += 2;
      const double du = (a[k] - b[k]) / width[k];
      if (oa.feasible() && ob.feasible() && du > 0.0) {
        J.col(k) = (oa.landing - ob.landing) / du;
        g[k] = (oa.terms - ob.terms) / du;
      } else {
        J.col(k).setZero();  // not differentiable here: leave this component alone
        g[k] = 0.0;
      }
    }
    const Vec u = (*best - lo).cwiseQuotient(width);
    Vec d_gn = Vec::Zero(), d_null = Vec::Zero();
    Vec free = Vec::Ones();
    // The active set of the last pass that solved (its free components and pseudo-inverse).
    Vec solved_free = Vec::Zero();
    Eigen::Matrix<double, N, 2> solved_pinv = Eigen::Matrix<double, N, 2>::Zero();
    for (int pass = 0; pass < 3; ++pass) {
      const Eigen::Matrix<double, 2, N> Jf = J * free.asDiagonal();
      const Eigen::Matrix2d JJt = Jf * Jf.transpose();
      if (std::abs(JJt.determinant()) < 1e-18) break;
      const Eigen::Matrix<double, N, 2> pinv = Jf.transpose() * JJt.inverse();
      d_gn = -pinv * r;
      solved_free = free;
      solved_pinv = pinv;
      bool clipped = false;
      for (int k = 0; k < N; ++k) {
        const double x = u[k] + d_gn[k];
        if (free[k] > 0.0 && (x < 0.0 || x > 1.0)) {
          free[k] = 0.0;
          clipped = true;
        }
      }
      if (!clipped) break;
    }
    if (has_terms && !at.has_jacobian) {
      // The terms' gradient projected on the landing's null space in the free components:
      // P·g = g − J⁺J·g (the Gauss–Newton part keeps the landing, this part trades the terms).
      const Eigen::Matrix<double, 2, N> Jf = J * solved_free.asDiagonal();
      const Vec gf = solved_free.asDiagonal() * g;
      d_null = -(gf - solved_pinv * (Jf * gf));
    } else if (has_terms) {
      d_null =
          null_space_descent<N>(problem, J, solved_free, u, lo, width, at.terms, full, evaluations);
    }
    const double null_norm = d_null.norm();
    auto try_step = [&](const Vec& du) {
      const Vec trial = (lo + (u + du).cwiseProduct(width)).cwiseMax(lo).cwiseMin(hi);
      // Exact (and with its Jacobian) if better.
      const StrikeOutcome ot = problem.linearized(expand(trial), *best_cost);
      ++*evaluations;
      if (ot.feasible() && ot.cost < *best_cost) {
        *best = trial;
        *best_full = expand(trial);
        *best_cost = ot.cost;
        at = ot;
        return true;
      }
      return false;
    };
    bool improved = false;
    if (has_terms && null_norm > 1e-12) {
      for (double length : {0.03, 0.01, 0.003, 0.001}) {
        if ((improved = try_step(d_gn + (length / null_norm) * d_null))) break;
      }
    }
    for (double scale = 1.0; !improved && scale > 1.0 / 64.0; scale *= 0.5) {
      improved = try_step(scale * d_gn);
    }
    if (!improved) return;
  }
}

// One swarm from `seed` over the first N components, then the refinement from its best distinct
// personal bests.
template <int N>
void search_n(const StrikeProblem& problem, const PlannerOptions& opt, bool has_terms,
              std::uint64_t seed, StrikeVector* strike, double* strike_cost, long* evaluations) {
  using Vec = Eigen::Matrix<double, N, 1>;
  auto expand = [](const Vec& q) {
    StrikeVector out = StrikeVector::Zero();
    out.template head<N>() = q;
    return out;
  };
  PsoOptions pso;
  pso.swarm = opt.swarm;
  pso.iterations = opt.iterations;
  pso.inertia = opt.inertia;
  pso.cognitive = opt.cognitive;
  pso.social = opt.social;
  pso.seed = seed;
  thread_local PsoScratch<N> scratch;  // reused: the swarm allocates nothing after warm-up
  scratch.reserve(pso.swarm);
  const Vec lower = problem.lower().template head<N>(), upper = problem.upper().template head<N>();
  // The cutoff form: a strike that cannot beat its particle's best skips the sensitivity's
  // finite differences (StrikeProblem::cost); the swarm moves as with the exact cost.
  const auto result = pso_minimize<N>(
      [&](const Vec& p, double cutoff) { return problem.cost(expand(p), cutoff); }, lower, upper,
      pso, scratch);
  *evaluations += result.evaluations;
  *strike = expand(result.best);
  double best_cost = result.best_cost;
  if (opt.refine_iterations > 0 && std::isfinite(best_cost)) {
    // Starting points: Gbest, then the next best personal bests that are feasible and lie apart
    // from those already chosen (1% of the box in every scaled coordinate).
    constexpr int kMaxStarts = 8;
    std::array<Vec, kMaxStarts> starts;
    int n_starts = 0;
    starts[n_starts++] = result.best;
    const Vec width = (upper - lower).cwiseMax(1e-12);
    const int wanted = std::clamp(opt.refine_starts, 1, kMaxStarts);
    std::array<int, 256> order{};
    const int swarm = std::min(pso.swarm, 256);
    for (int i = 0; i < swarm; ++i) order[static_cast<std::size_t>(i)] = i;
    std::sort(order.begin(), order.begin() + swarm, [&](int a, int b) {
      return scratch.particle(a).best_cost < scratch.particle(b).best_cost;
    });
    for (int k = 0; k < swarm && n_starts < wanted; ++k) {
      const auto& particle = scratch.particle(order[static_cast<std::size_t>(k)]);
      if (!(particle.best_cost < 1e8)) break;  // infeasible from here on
      bool distinct = true;
      for (int j = 0; j < n_starts && distinct; ++j) {
        distinct = ((particle.best - starts[static_cast<std::size_t>(j)]).cwiseQuotient(width))
                       .cwiseAbs()
                       .maxCoeff() > 0.01;
      }
      if (distinct) starts[static_cast<std::size_t>(n_starts++)] = particle.best;
    }
    for (int j = 0; j < n_starts; ++j) {
      StrikeVector p = expand(starts[static_cast<std::size_t>(j)]);
      double c = problem.cost(p);
      ++*evaluations;
      refine<N>(problem, opt.refine_iterations, has_terms, &p, &c, evaluations);
      if (c < best_cost) {
        best_cost = c;
        *strike = p;
      }
    }
  }
  *strike_cost = best_cost;
}

void search(const StrikeProblem& problem, const PlannerOptions& opt, bool has_terms,
            std::uint64_t seed, StrikeVector* strike, double* strike_cost, long* evaluations) {
  if (problem.dims() == kWristDims) {
    search_n<kWristDims>(problem, opt, has_terms, seed, strike, strike_cost, evaluations);
  } else {
    search_n<kPaperDims>(problem, opt, has_terms, seed, strike, strike_cost, evaluations);
  }
}

void refine_any(const StrikeProblem& problem, int iterations, bool has_terms, StrikeVector* best,
                double* best_cost, long* evaluations) {
  if (problem.dims() == kWristDims) {
    refine<kWristDims>(problem, iterations, has_terms, best, best_cost, evaluations);
  } else {
    refine<kPaperDims>(problem, iterations, has_terms, best, best_cost, evaluations);
  }
}

}  // namespace

constexpr double kRestartGain = 1e-4;  // [cost units ≈ m]

namespace {

// The warm start after its refinement (plan_once's first step): a local plan's, handed to the
// full plan that follows it on the same request, which would compute the same again.
struct RefinedWarm {
  StrikeVector strike;
  double cost = 0.0;
};

// The robot's motion from its state now through strike `p`, meeting the ball at `meeting_point`
// (the world's, with compensation), and back to the ready pose.
robot::MotionPlan motion_to(const StrikeModel& model, const RobotStart& start,
                            const StrikeVector& p, const Vec3& meeting_point) {
  return robot::plan_motion(model.robot, start.racket, start.lead_time, p[0], meeting_point,
                            strike_velocity(p), strike_angles(p));
}

// A local plan's first try (compensated plans only): the warm start, a strike already
// corrected for the world's model, corrected again in the world from where it is, without
// refining it on the linear model first (that would undo its compensation, which the compensation
// after it then redoes from the linear model's landing). Kept when the world's ball lands within
// restart_tolerance of a valid target, the rules hold in the world and on the linear model, and
// the robot can make the strike; `plan` then holds it. Otherwise `plan` keeps the evaluations
// spent, and the local plan goes on as before.
bool direct_correction(const StrikeProblem& problem, const PlanRequest& request, StrikePlan* plan) {
  const PlannerOptions& opt = request.options;
  // Without a refinement (the paper preset) the local plan compensates the warm start as it is
  // anyway: the same correction.
  if (!opt.compensate || opt.compensate_iterations <= 0 || opt.serve || !request.warm_start ||
      opt.refine_iterations <= 0) {
    return false;
  }
  const StrikeModel& model = problem.model();
  const StrikeVector start =
      request.warm_start->cwiseMax(problem.lower()).cwiseMin(problem.upper());
  const Compensation c = compensate(problem, start, opt.compensate_iterations);
  plan->evaluations += c.linear_evaluations;
  const WorldPrediction& w = c.world;
  if (!w.lands || (plan->target_valid && w.error > opt.restart_tolerance)) return false;
  if (!world_rules_ok(problem, c.strike, w)) return false;
  const StrikeOutcome outcome = problem.evaluate(c.strike);
  ++plan->evaluations;
  if (!outcome.feasible()) return false;
  if (request.robot) {
    const auto mp = motion_to(model, *request.robot, c.strike, w.before.position);
    if (!mp.feasibility.feasible) return false;
    plan->motion = mp.motion;
  }
  plan->feasible = true;
  plan->strike = c.strike;
  plan->outcome = outcome;
  plan->compensation = c;
  return true;
}

// One plan; `swarm` false skips the swarm's search: the warm start alone is corrected, in the
// world directly (direct_correction) or else refined and compensated. `refined`, when given, holds
// the refined warm start or receives it. `warm_is_bar` false: a feasible warm start is kept as a
// candidate but is not the cost the searches must beat to count as gaining (the full plan after a
// local plan that landed, feasibly, too far from the target: that strike is known to miss).
StrikePlan plan_once(const StrikeModel& model, const PlanRequest& request, bool swarm,
                     std::optional<RefinedWarm>* refined = nullptr, bool warm_is_bar = true) {
  StrikePlan plan;
  plan.target_valid = target_is_valid(model.table, request.target);
  const PlannerOptions& opt = request.options;
  // The request's terms, plus the robot's own preference for strikes robust to its actuator
  // error (a `min sensitivity` term) when the options ask for one and there is room.
  std::vector<Objective> objectives = request.objectives;
  if (opt.robustness > 0.0 && objectives.size() < kMaxObjectives) {
    objectives.push_back({Quantity::kSensitivity, Goal::kMin, opt.robustness});
  }
  const bool has_terms = !objectives.empty();
  const StrikeProblem problem(model, request.ball, request.target, objectives,
                              !plan.target_valid || opt.require_legal_landing,
                              opt.infeasible, request.robot, opt.serve);
  plan.window_begin = problem.window_begin();
  plan.window_end = problem.window_end();
  if (request.robot) {
    // What no strike can change: the racket now and the ready pose inside the travel, the
    // racket's speed within its limit. Refuse at once, naming the axis, rather than let the
    // swarm chase the smallest violation of whichever axis happens to be checked first.
    const robot::RobotModel& rm = model.robot;
    const robot::RacketState& now = request.robot->racket;
    auto refuse = [&plan](const robot::Feasibility& f) {
      plan.feasible = false;
      plan.outcome.infeasibility = Infeasibility::kRobotLimit;
      plan.outcome.robot = f;
      plan.reason = robot_reason(f);
      return plan;
    };
    for (int axis = 0; axis < 3; ++axis) {
      robot::Feasibility f;
      if (const double out = rm.workspace.axis_excess(axis, now.position[axis]); !(out <= 0.0)) {
        f = {false, axis, robot::Limit::kWorkspace, out};
      } else if (const double over = std::abs(now.velocity[axis]) - rm.max_velocity[axis];
                 !(over <= 0.0)) {
        f = {false, axis, robot::Limit::kVelocity, over};
      } else if (const double ready = rm.workspace.axis_excess(axis, rm.ready[axis]);
                 !(ready <= 0.0)) {
        f = {false, axis, robot::Limit::kWorkspace, ready};
      } else {
        continue;
      }
      return refuse(f);
    }
    if (rm.has_wrist) {
      if (const auto f = robot::check_wrist_angles(rm.wrist, now.angles); !f.feasible) {
        return refuse(f);
      }
    }
  }
  if (!problem.has_window()) {
    plan.feasible = false;
    plan.reason = reason_for(Infeasibility::kOutOfReach);
    plan.outcome.infeasibility = Infeasibility::kOutOfReach;
    return plan;
  }
  if (!swarm && direct_correction(problem, request, &plan)) return plan;
  long evaluations = plan.evaluations;
  StrikeVector best = StrikeVector::Zero();
  double best_cost = std::numeric_limits<double>::infinity();
  bool have_best = false;
  std::optional<RefinedWarm> infeasible_warm;
  if (request.warm_start) {
    // The warm start, refined, is the feasible strike to beat: a search that does not beat it by
    // kRestartGain counts as not gaining (unless warm_is_bar is false: then only the searches'
    // own bests set that bar), and when it lands within restart_tolerance no restart follows
    // (measured in docs/speed.md: 13 % fewer evaluations in wrist matches, the same points won).
    // An infeasible one is kept only if nothing beats it.
    std::optional<RefinedWarm> own;
    std::optional<RefinedWarm>& warm = refined != nullptr ? *refined : own;
    if (!warm) {
      StrikeVector p = request.warm_start->cwiseMax(problem.lower()).cwiseMin(problem.upper());
      double c = problem.cost(p);
      ++evaluations;
      if (opt.refine_iterations > 0 && std::isfinite(c) && c < 1e8) {
        refine_any(problem, opt.refine_iterations, has_terms, &p, &c, &evaluations);
      }
      warm = RefinedWarm{p, c};
    }
    const StrikeVector& p = warm->strike;
    const double c = warm->cost;
    if (std::isfinite(c) && c < 1e8) {
      best = p;
      best_cost = c;
      have_best = true;
    } else {
      infeasible_warm = RefinedWarm{p, c};
    }
  }
  int stale = 0;
  // The cost a search must beat by kRestartGain to count as gaining: the best so far, the warm
  // start's included unless it is no bar.
  bool have_bar = have_best && warm_is_bar;
  double bar_cost = best_cost;
  for (int attempt = 0; swarm && attempt <= std::max(opt.max_restarts, 0); ++attempt) {
    // Seeds of later attempts: a fixed odd-constant stride from the request's seed.
    const std::uint64_t seed =
        opt.seed + static_cast<std::uint64_t>(attempt) * 0x9e3779b97f4a7c15ULL;
    StrikeVector strike;
    double cost = 0.0;
    search(problem, opt, has_terms, seed, &strike, &cost, &evaluations);
    // Two restarts in a row that gain less than 0.1 mm of cost say the miss is the problem's,
    // not the search's (an unreachable target, or objective terms that pull the landing off).
    if (have_bar && !(cost < bar_cost - kRestartGain))
      ++stale;
    else
      stale = 0;
    const bool gained = stale < 2;
    if (!have_bar || cost < bar_cost) bar_cost = cost;
    have_bar = true;
    if (!have_best || cost < best_cost) {
      best = strike;
      best_cost = cost;
      have_best = true;
    }
    if (!gained) break;
    if (attempt >= opt.max_restarts) break;
    const StrikeOutcome o = problem.outcome(best);
    ++evaluations;
    const bool good =
        o.feasible() && (!plan.target_valid || o.error <= opt.restart_tolerance);
    if (good) break;
  }
  if (infeasible_warm && (!have_best || infeasible_warm->cost < best_cost)) {
    best = infeasible_warm->strike;
    best_cost = infeasible_warm->cost;
    have_best = true;
  }
  plan.evaluations = evaluations;
  plan.strike = best;
  plan.outcome = problem.evaluate(plan.strike);
  plan.feasible = plan.outcome.feasible();
  if (!plan.feasible) {
    plan.reason = plan.outcome.infeasibility == Infeasibility::kRobotLimit
                      ? robot_reason(plan.outcome.robot)
                      : reason_for(plan.outcome.infeasibility);
  } else {
    Vec3 meeting_point = plan.outcome.before.position;
    if (opt.compensate && opt.compensate_iterations > 0 && !opt.serve) {
      plan.compensation = compensate(problem, plan.strike, opt.compensate_iterations);
      const Compensation& first = *plan.compensation;
      if (!first.world.lands || first.world.error > opt.restart_tolerance) {
        // The local correction could not reach the target from this strike (the world's ball
        // meets the net, or a rule stops the walk). Shift the aim by the model error the world
        // showed (or, for a net ball, 20 cm deeper, since the world's ball flies lower), plan
        // again on the linear model, and correct that strike towards the real target.
        Vec2 shift(0.0, -0.2);
        if (first.uncorrected.lands) shift = first.uncorrected.landing - plan.outcome.landing;
        const Vec2 aim = request.target - shift;
        const StrikeProblem aimed(model, request.ball, aim, objectives,
                                  !plan.target_valid || opt.require_legal_landing,
                                  opt.infeasible, request.robot, opt.serve);
        StrikeVector second;
        double second_cost = 0.0;
        long second_evaluations = 0;
        search(aimed, opt, has_terms, opt.seed ^ 0x5bd1e995ULL, &second,
               &second_cost, &second_evaluations);
        plan.evaluations += second_evaluations;
        if (std::isfinite(second_cost) && problem.evaluate(second).feasible()) {
          const Compensation retry = compensate(problem, second, opt.compensate_iterations);
          const bool better = retry.world.lands &&
                              (!first.world.lands || retry.world.error < first.world.error);
          if (better) {
            Compensation merged = retry;
            merged.uncorrected = first.uncorrected;
            merged.world_evaluations += first.world_evaluations;
            merged.linear_evaluations += first.linear_evaluations;
            plan.compensation = merged;
          }
        }
      }
      plan.strike = plan.compensation->strike;
      plan.outcome = problem.evaluate(plan.strike);
      plan.evaluations += plan.compensation->linear_evaluations + 1;
      if (plan.compensation->world.lands) meeting_point = plan.compensation->world.before.position;
    }
    if (request.robot) {
      const auto mp = motion_to(model, *request.robot, plan.strike, meeting_point);
      if (mp.feasibility.feasible) {
        plan.motion = mp.motion;
      } else {
        // Rule 5 held on the linear model, but the robot cannot make this strike: the world's
        // meeting point (after compensation) is another, or the follow-through and the way back
        // to the ready pose exceed a limit. A strike without a motion is not a plan.
        plan.feasible = false;
        plan.outcome.infeasibility = Infeasibility::kRobotLimit;
        plan.outcome.robot = mp.feasibility;
        plan.reason = robot_reason(mp.feasibility);
      }
    }
  }
  return plan;
}

}  // namespace

StrikePlan plan_strike(const StrikeModel& model, const PlanRequest& request) {
  if (request.options.local_first && request.warm_start) {
    std::optional<RefinedWarm> refined;
    StrikePlan local = plan_once(model, request, false, &refined);
    const double error = local.compensation && local.compensation->world.lands
                             ? local.compensation->world.error
                             : local.outcome.error;
    if (local.feasible && (!local.target_valid || error <= request.options.local_tolerance)) {
      return local;
    }
    // Its warm start as refined; a local plan that was feasible but landed too far is no bar.
    StrikePlan full = plan_once(model, request, true, &refined, !local.feasible);
    full.evaluations += local.evaluations;
    return full;
  }
  return plan_once(model, request, true);
}

}  // namespace pingpong::planner
