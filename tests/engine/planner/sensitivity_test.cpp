// The sensitivity objective (issue 5): a first-order landing spread under actuator error, and a
// plan that minimises it really spreads less when its strike is perturbed. And its shortcut
// (issue 17): below a cutoff the cost is exact, at or above it a lower bound, and a swarm given
// the cutoff moves exactly as with the exact cost.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "engine/physics/contact.hpp"
#include "engine/physics/linear_flight.hpp"
#include "engine/core/random.hpp"
#include "bench/suite.hpp"
#include "engine/planner/pso.hpp"
#include "engine/planner/strike_planner.hpp"

namespace pingpong::planner {
namespace {

PlanRequest case1() {
  PlanRequest r;
  r.ball.position = {-0.2, -0.4, 0.0};
  r.ball.velocity = {0.5, -5.0, 4.0};
  r.ball.spin = {10.0, 10.0, 10.0};
  r.target = {-0.3, 1.0};
  r.options = preset_options(Preset::kDefault);
  return r;
}

// Where strike p lands, flown independently with the physics engine (no feasibility rules: a
// perturbed racket may exceed its nominal limits).
bool land(const StrikeModel& model, const PlanRequest& req, const StrikeVector& p, Vec2* out) {
  const physics::LinearFlight in(model.flight, req.ball);
  physics::BallState at = in.state_at(p[0]);
  const auto struck = physics::racket_contact(at, Vec3(p[1], p[2], p[3]), model.racket);
  if (!struck) return false;
  const physics::LinearFlight flight(model.flight, *struck);
  const auto t = flight.first_crossing(physics::Plane::table(), 0.0, 3.0);
  if (!t) return false;
  *out = flight.position_at(*t).head<2>();
  return true;
}

// The landing's RMS distance from its unperturbed point under Gaussian actuator error with the
// model's σ (timing, racket velocity): Monte Carlo on the linear model.
double spread(const StrikeModel& model, const PlanRequest& req, const StrikeVector& p,
              std::uint64_t seed) {
  Vec2 base;
  EXPECT_TRUE(land(model, req, p, &base));
  Rng rng(seed);
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < 2000; ++i) {
    StrikeVector q = p;
    for (int k = 0; k < 4; ++k) q[k] += model.sensitivity_sigma[k] * rng.normal();
    Vec2 l;
    if (!land(model, req, q, &l)) continue;
    sum += (l - base).squaredNorm();
    ++n;
  }
  EXPECT_GT(n, 1950);
  return std::sqrt(sum / n);
}

TEST(Sensitivity, IsTheFirstOrderSpreadOfTheLanding) {
  const StrikeModel model;
  PlanRequest req = case1();
  req.objectives = {{Quantity::kSensitivity, Goal::kMin, 0.0}};  // computed, not optimised
  const StrikePlan plan = plan_strike(model, req);
  ASSERT_TRUE(plan.feasible);
  const double predicted = plan.outcome.sensitivity;
  const double measured = spread(model, req, plan.strike, 7);
  EXPECT_GT(predicted, 0.0);
  // First order against Monte Carlo: within 15% (the landing is smooth at this σ).
  EXPECT_NEAR(measured / predicted, 1.0, 0.15) << predicted << " vs " << measured;
}

// Since issue 17 the sensitivity's landing derivatives come from the flights' tangents
// (LinearFlight::tangent_at), not from differences of landing solves: on random feasible strikes
// of a seeded suite they agree with central differences of independent flights (steps 1e-4 s and
// 1e-3 m/s: the landings' 1e-9 s solve then adds < 1e-5 of relative error).
TEST(Sensitivity, EqualsCentralDifferencesOfIndependentFlightsOnASuite) {
  const StrikeModel model;
  const std::vector<Objective> terms = {{Quantity::kSensitivity, Goal::kMin, 0.0}};
  Rng rng(41);
  int checked = 0;
  double worst = 0.0;
  for (const auto& b : bench::make_reachable_suite(60)) {
    if (!b.constructed) continue;
    const StrikeProblem problem(model, b.c.ball, b.c.target, terms, false,
                                InfeasiblePolicy::kInfinity);
    PlanRequest req;
    req.ball = b.c.ball;
    for (int draw = 0; draw < 200; ++draw) {
      StrikeVector p = StrikeVector::Zero();
      for (int d = 0; d < problem.dims(); ++d) {
        p[d] = rng.uniform(problem.lower()[d], problem.upper()[d]);
      }
      const StrikeOutcome o = problem.evaluate(p);
      if (!o.feasible()) continue;
      double sum = 0.0;
      bool ok = true;
      for (int k = 0; k < 4 && ok; ++k) {
        const double h = k == 0 ? 1e-4 : 1e-3;
        StrikeVector a = p, c = p;
        a[k] += h;
        c[k] -= h;
        Vec2 la, lc;
        ok = land(model, req, a, &la) && land(model, req, c, &lc);
        sum += ((la - lc) / (2 * h) * model.sensitivity_sigma[k]).squaredNorm();
      }
      if (!ok) continue;
      const double independent = std::sqrt(sum);
      const double relative = std::abs(o.sensitivity - independent) / independent;
      worst = std::max(worst, relative);
      EXPECT_LT(relative, 1e-4) << o.sensitivity << " vs " << independent;
      ++checked;
      break;  // one strike a ball
    }
  }
  EXPECT_GT(checked, 30);
  std::printf("%d strikes: worst relative difference %.2e\n", checked, worst);
}

TEST(Sensitivity, MinimisingItLowersTheSpreadOnASuiteAndKeepsTheTarget) {
  // The redundancy of 4 unknowns for 2 landing equations leaves little room on most balls (on
  // case 1 every on-target strike spreads 5.4–5.5 cm), so the claim is statistical: over a
  // seeded suite, the plans that minimise `sensitivity` spread less under Monte Carlo actuator
  // error than the plans that ignore it, and still land on target.
  const StrikeModel model;
  const auto suite = bench::make_reachable_suite(30);
  double plain_sum = 0.0, robust_sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < suite.size(); ++i) {
    if (!suite[i].constructed) continue;
    PlanRequest req;
    req.ball = suite[i].c.ball;
    req.target = suite[i].c.target;
    req.options = preset_options(Preset::kDefault);
    req.options.seed = i + 1;
    const StrikePlan a = plan_strike(model, req);
    req.objectives = {{Quantity::kSensitivity, Goal::kMin, 1.0}};
    const StrikePlan b = plan_strike(model, req);
    if (!a.feasible || !b.feasible) continue;
    EXPECT_LT(b.outcome.error, 0.01) << "ball " << i;
    plain_sum += spread(model, req, a.strike, 100 + i);
    robust_sum += spread(model, req, b.strike, 100 + i);
    ++n;
  }
  ASSERT_GT(n, 15);
  EXPECT_LT(robust_sum / n, 0.97 * (plain_sum / n))
      << "mean spread " << plain_sum / n << " m without, " << robust_sum / n << " m with";
}

// The problems of a seeded suite, each with a landing-speed term before and a sensitivity term
// after (the order of a match plan's terms: the request's, then the robot's robustness).
std::vector<StrikeProblem> problems_with_sensitivity(const StrikeModel& model, int n) {
  std::vector<StrikeProblem> out;
  static const std::vector<Objective> terms = {{Quantity::kLandingSpeed, Goal::kMax, 0.2},
                                               {Quantity::kSensitivity, Goal::kMin, 1.0}};
  for (const auto& b : bench::make_reachable_suite(n)) {
    if (!b.constructed) continue;
    out.emplace_back(model, b.c.ball, b.c.target, terms, true, InfeasiblePolicy::kRanked);
  }
  return out;
}

TEST(SensitivityCutoff, IsExactBelowTheCutoffAndALowerBoundAtOrAbove) {
  const StrikeModel model;
  Rng rng(11);
  int bounded = 0, exact_answers = 0;
  for (const StrikeProblem& problem : problems_with_sensitivity(model, 20)) {
    const StrikeVector lo = problem.lower(), hi = problem.upper();
    for (int i = 0; i < 200; ++i) {
      StrikeVector p = lo;
      for (int k = 0; k < 4; ++k) p[k] = lo[k] + (hi[k] - lo[k]) * rng.uniform01();
      const double exact = problem.cost(p);
      for (double f : {0.5, 1.0, 1.0 + 1e-12, 2.0}) {
        const double cutoff = exact * f;
        const double c = problem.cost(p, cutoff);
        if (exact < cutoff) {
          EXPECT_EQ(c, exact) << "below the cutoff the cost is exact";
          ++exact_answers;
        } else {
          EXPECT_GE(c, cutoff);
          EXPECT_LE(c, exact);
          if (c != exact) ++bounded;
        }
      }
      EXPECT_EQ(problem.cost(p, std::numeric_limits<double>::infinity()), exact);
    }
  }
  EXPECT_GT(exact_answers, 100);
  EXPECT_GT(bounded, 100) << "the shortcut was never taken";
}

TEST(SensitivityCutoff, TheSwarmMovesAsWithTheExactCost) {
  const StrikeModel model;
  int compared = 0;
  for (const StrikeProblem& problem : problems_with_sensitivity(model, 12)) {
    PsoOptions pso;
    pso.swarm = 20;
    pso.iterations = 20;
    pso.seed = 1234 + static_cast<std::uint64_t>(compared);
    PsoScratch<4> scratch;
    const Eigen::Vector4d lower = problem.lower().head<4>(), upper = problem.upper().head<4>();
    auto expand = [](const Eigen::Vector4d& q) {
      StrikeVector p = StrikeVector::Zero();
      p.head<4>() = q;
      return p;
    };
    const auto exact = pso_minimize<4>(
        [&](const Eigen::Vector4d& q) { return problem.cost(expand(q)); }, lower, upper, pso,
        scratch);
    const auto cut = pso_minimize<4>(
        [&](const Eigen::Vector4d& q, double cutoff) { return problem.cost(expand(q), cutoff); },
        lower, upper, pso, scratch);
    EXPECT_EQ(exact.best, cut.best);
    EXPECT_EQ(exact.best_cost, cut.best_cost);
    EXPECT_EQ(exact.evaluations, cut.evaluations);
    ++compared;
  }
  EXPECT_GE(compared, 8);
}

TEST(Sensitivity, NameRoundTrips) {
  Quantity q{};
  ASSERT_TRUE(parse_quantity("sensitivity", &q));
  EXPECT_EQ(q, Quantity::kSensitivity);
  EXPECT_EQ(to_string(q), "sensitivity");
}

}  // namespace
}  // namespace pingpong::planner
