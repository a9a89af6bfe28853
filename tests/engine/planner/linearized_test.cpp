// StrikeProblem::linearized (issue 17): the landing's Jacobian by the flights' tangents, which
// the refinement's Gauss–Newton and the compensation read instead of 2N finite-difference
// evaluations. It must be the derivative of the landing the problem itself computes, for the
// paper's robot (4 components) and the wrist's (6), and follow the cutoff's contract.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "bench/suite.hpp"
#include "engine/core/random.hpp"
#include "engine/planner/strike_planner.hpp"

namespace pingpong::planner {
namespace {

// A random feasible strike of `problem` (up to 400 draws in its box), or false.
bool feasible_strike(const StrikeProblem& problem, Rng& rng, StrikeVector* p) {
  for (int draw = 0; draw < 400; ++draw) {
    *p = StrikeVector::Zero();
    for (int d = 0; d < problem.dims(); ++d) {
      (*p)[d] = rng.uniform(problem.lower()[d], problem.upper()[d]);
    }
    if (problem.outcome(*p).feasible()) return true;
  }
  return false;
}

// On random feasible strikes of a seeded suite, each column against central differences of the
// problem's own landings (steps 1e-4 s, 1e-3 m/s and 1e-3 rad: the bracketed landing solve's
// 1e-10 s then adds < 1e-6 m/unit, the curvature < 1e-4 relative).
void expect_jacobian_matches_differences(const StrikeModel& model,
                                         const std::vector<Objective>& terms) {
  Rng rng(43);
  int checked = 0, without = 0;
  double worst = 0.0;
  for (const auto& b : bench::make_reachable_suite(60)) {
    if (!b.constructed) continue;
    const StrikeProblem problem(model, b.c.ball, b.c.target, terms, false,
                                InfeasiblePolicy::kInfinity);
    for (int draw = 0; draw < 200; ++draw) {
      StrikeVector p = StrikeVector::Zero();
      for (int d = 0; d < problem.dims(); ++d) {
        p[d] = rng.uniform(problem.lower()[d], problem.upper()[d]);
      }
      const StrikeOutcome o = problem.linearized(p);
      if (!o.feasible()) continue;
      if (!o.has_jacobian) {
        // Degree 16 does not reach (extreme spin, a very long flight): the callers difference.
        ++without;
        continue;
      }
      bool ok = true;
      LandingJacobian differences = LandingJacobian::Zero();
      for (int k = 0; k < problem.dims() && ok; ++k) {
        const double h = k == 0 ? 1e-4 : 1e-3;
        StrikeVector a = p, c = p;
        a[k] += h;
        c[k] -= h;
        const StrikeOutcome oa = problem.outcome(a), oc = problem.outcome(c);
        ok = oa.feasible() && oc.feasible();
        if (ok) differences.col(k) = (oa.landing - oc.landing) / (2 * h);
      }
      if (!ok) continue;  // a rule's edge within a step: try another strike
      for (int k = problem.dims(); k < 6; ++k) EXPECT_EQ(o.jacobian.col(k).norm(), 0.0);
      const double scale = differences.norm();
      const double relative = (o.jacobian - differences).norm() / scale;
      worst = std::max(worst, relative);
      EXPECT_LT(relative, 1e-3) << "tangents\n" << o.jacobian << "\ndifferences\n"
                                << differences;
      ++checked;
      break;  // one strike a ball
    }
  }
  EXPECT_GT(checked, 30);
  EXPECT_LE(without, checked / 10);
  std::printf("%d strikes, %d components: worst relative difference %.2e (%d without)\n",
              checked, model.robot.has_wrist ? 6 : 4, worst, without);
}

TEST(Linearized, TheJacobianIsTheLandingsDerivativeForThePapersRobot) {
  expect_jacobian_matches_differences(StrikeModel{}, {});
}

TEST(Linearized, TheJacobianIsTheLandingsDerivativeForTheWrist) {
  expect_jacobian_matches_differences(with_robot(StrikeModel{}, robot::wrist_robot()), {});
}

TEST(Linearized, WithASensitivityTermItIsTheSameJacobianAndTheSameOutcome) {
  const StrikeModel model;
  const std::vector<Objective> terms = {{Quantity::kSensitivity, Goal::kMin, 1.0}};
  Rng rng(44);
  int checked = 0;
  for (const auto& b : bench::make_reachable_suite(20)) {
    if (!b.constructed) continue;
    const StrikeProblem plain(model, b.c.ball, b.c.target, {}, false,
                              InfeasiblePolicy::kInfinity);
    const StrikeProblem sensitive(model, b.c.ball, b.c.target, terms, false,
                                  InfeasiblePolicy::kInfinity);
    StrikeVector p;
    if (!feasible_strike(plain, rng, &p)) continue;
    const StrikeOutcome a = plain.linearized(p), c = sensitive.linearized(p);
    const StrikeOutcome exact = sensitive.outcome(p);
    ASSERT_TRUE(exact.feasible());
    ASSERT_TRUE(a.has_jacobian && c.has_jacobian);
    EXPECT_EQ(a.jacobian, c.jacobian);
    // The Jacobian is a by-product: the outcome is outcome()'s bit for bit.
    EXPECT_EQ(c.cost, exact.cost);
    EXPECT_EQ(c.sensitivity, exact.sensitivity);
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(Linearized, AtOrAboveTheCutoffItNeedNotComputeTheJacobian) {
  const StrikeModel model;
  Rng rng(45);
  int checked = 0;
  for (const auto& b : bench::make_reachable_suite(10)) {
    if (!b.constructed) continue;
    const StrikeProblem problem(model, b.c.ball, b.c.target, {}, false,
                                InfeasiblePolicy::kInfinity);
    StrikeVector p;
    if (!feasible_strike(problem, rng, &p)) continue;
    const StrikeOutcome exact = problem.linearized(p);
    ASSERT_TRUE(exact.has_jacobian);
    const StrikeOutcome above = problem.linearized(p, exact.cost);  // not better
    EXPECT_FALSE(above.has_jacobian);
    EXPECT_EQ(above.cost, exact.cost);
    const StrikeOutcome below = problem.linearized(p, exact.cost + 1e-3);
    EXPECT_TRUE(below.has_jacobian);
    EXPECT_EQ(below.jacobian, exact.jacobian);
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

TEST(Linearized, AnInfeasibleStrikeHasNoJacobian) {
  const StrikeModel model;
  for (const auto& b : bench::make_reachable_suite(5)) {
    const StrikeProblem problem(model, b.c.ball, b.c.target, {}, false,
                                InfeasiblePolicy::kRanked);
    StrikeVector p = problem.upper();
    p[0] = problem.window_end() + 1.0;  // out of the window: rule 1
    const StrikeOutcome o = problem.linearized(p);
    EXPECT_FALSE(o.feasible());
    EXPECT_FALSE(o.has_jacobian);
  }
}

}  // namespace
}  // namespace pingpong::planner
