// The robot's serve (issue 6): the planner's cost uses the second landing, after the ball's
// bounce on the robot's own half; an independent simulation of the planned serve agrees.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/physics/contact.hpp"
#include "engine/physics/linear_flight.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/planner/strike_planner.hpp"

namespace pingpong::planner {
namespace {

PlanRequest toss(double x, const Vec2& target) {
  PlanRequest r;
  r.ball.position = {x, -1.45, 0.3};  // released behind the end line, tossed up 16.5 cm
  r.ball.velocity = {0.0, 0.0, 1.8};
  r.target = target;
  r.options = preset_options(Preset::kDefault);
  r.options.serve = true;
  return r;
}

TEST(Serve, BouncesOnTheRobotsHalfThenLandsOnTarget) {
  const StrikeModel model;
  for (const auto& [x, target] : {std::pair{0.0, Vec2(0.0, 0.9)}, std::pair{0.3, Vec2(0.32, 1.1)},
                                 std::pair{-0.4, Vec2(-0.45, 0.6)}}) {
    const PlanRequest req = toss(x, target);
    const StrikePlan plan = plan_strike(model, req);
    ASSERT_TRUE(plan.feasible) << plan.reason;
    EXPECT_LT(plan.outcome.error, 0.01) << "toss at x = " << x;
    // Fly the struck ball independently: first bounce on the robot's half, then the landing.
    const auto after = physics::racket_contact(
        plan.outcome.before, Vec3(plan.strike[1], plan.strike[2], plan.strike[3]));
    ASSERT_TRUE(after.has_value());
    const auto traj = physics::simulate(*after, physics::SimulationParams{});
    ASSERT_GE(traj.events.size(), 2u);
    EXPECT_EQ(traj.events[0].type, physics::TrajectoryEvent::Type::kBounce);
    EXPECT_EQ(traj.events[0].side, physics::Side::kRobot);
    EXPECT_TRUE(traj.events[0].on_table);
    EXPECT_EQ(traj.events[1].type, physics::TrajectoryEvent::Type::kBounce);
    EXPECT_EQ(traj.events[1].side, physics::Side::kOpponent);
    EXPECT_NEAR(traj.events[1].state.position.x(), plan.outcome.landing.x(), 1e-6);
    EXPECT_NEAR(traj.events[1].state.position.y(), plan.outcome.landing.y(), 1e-6);
    EXPECT_NEAR(traj.events[1].time, plan.outcome.flight_time, 1e-6);
  }
}

TEST(Serve, AStrikeThatFliesStraightOverIsNotAServe) {
  // The same toss planned as an ordinary strike lands on the opponent's half directly; as a
  // serve, that strike is infeasible (it does not bounce on the robot's half first).
  const StrikeModel model;
  PlanRequest req = toss(0.0, Vec2(0.0, 0.9));
  req.options.serve = false;
  const StrikePlan direct = plan_strike(model, req);
  ASSERT_TRUE(direct.feasible);
  const StrikeProblem as_serve(model, req.ball, req.target, {}, true, InfeasiblePolicy::kRanked,
                               std::nullopt, /*serve=*/true);
  const StrikeOutcome o = as_serve.evaluate(direct.strike);
  EXPECT_FALSE(o.feasible());
  EXPECT_EQ(o.infeasibility, Infeasibility::kIllegalLanding);
}

// The sensitivity of a serve is the spread of the landing that counts, its second (issue 17
// found it was the difference between a perturbed first landing and the second: a metre over
// 1e-6, a term of about 1e3 that drowned the serve's error). Checked against central differences
// of independent simulations with a step a hundred times larger.
TEST(Serve, ItsSensitivityIsTheSpreadOfTheSecondLanding) {
  const StrikeModel model;
  PlanRequest req = toss(0.3, Vec2(0.32, 1.1));
  req.objectives = {{Quantity::kSensitivity, Goal::kMin, 0.0}};  // computed, not optimised
  const StrikePlan plan = plan_strike(model, req);
  ASSERT_TRUE(plan.feasible) << plan.reason;
  const physics::LinearFlight tossed(model.flight, req.ball);
  auto second_landing = [&](const StrikeVector& p) {
    const physics::BallState before = tossed.state_at(p[0]);
    const auto after = physics::racket_contact(before, Vec3(p[1], p[2], p[3]), model.racket);
    EXPECT_TRUE(after.has_value());
    const auto traj = physics::simulate(*after, physics::SimulationParams{});
    EXPECT_GE(traj.events.size(), 2u);
    return Vec2(traj.events[1].state.position.head<2>());
  };
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double h = 1e-4 * (k == 0 ? 1.0 : 10.0);
    StrikeVector a = plan.strike, b = plan.strike;
    a[k] += h;
    b[k] -= h;
    const Vec2 column = (second_landing(a) - second_landing(b)) / (2 * h) *
                        model.sensitivity_sigma[k];
    sum += column.squaredNorm();
  }
  const double independent = std::sqrt(sum);
  EXPECT_GT(independent, 0.0);
  EXPECT_LT(independent, 0.5);
  EXPECT_NEAR(plan.outcome.sensitivity / independent, 1.0, 0.02)
      << plan.outcome.sensitivity << " vs " << independent;
}

}  // namespace
}  // namespace pingpong::planner
