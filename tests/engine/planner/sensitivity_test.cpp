// The sensitivity objective (issue 5): a first-order landing spread under actuator error, and a
// plan that minimises it really spreads less when its strike is perturbed.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/physics/contact.hpp"
#include "engine/physics/linear_flight.hpp"
#include "engine/core/random.hpp"
#include "bench/suite.hpp"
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

TEST(Sensitivity, NameRoundTrips) {
  Quantity q{};
  ASSERT_TRUE(parse_quantity("sensitivity", &q));
  EXPECT_EQ(q, Quantity::kSensitivity);
  EXPECT_EQ(to_string(q), "sensitivity");
}

}  // namespace
}  // namespace pingpong::planner
