// Tests of the strike planner with the racket's state given (MODEL §6 rule 5, issue 4):
// engine/planner/strike.hpp (the rule in the cost) and strike_planner.hpp (the returned motion).
// The paper's cases with the racket at rest at the ready pose: feasible, the motion meets the
// strike state at lead_time + T, stays within the robot's limits and ends at rest inside the
// workspace, and the landing stays on target; a seeded random suite: every strike the planner
// returns passes the robot's check and its sampled motion respects the limits; refusals (a
// racket already over its speed limit, a racket far away with no lead time) and their reasons;
// determinism; and the robot rule only ever removes strikes (a strike it accepts is feasible
// without it).
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bench/suite.hpp"
#include "engine/core/random.hpp"
#include "engine/planner/strike_planner.hpp"
#include "engine/robot/motion.hpp"

namespace pingpong::planner {
namespace {

constexpr double kTol = 1e-9;
constexpr double kLead = 0.3;  // [s] from now until t = 0

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

bool bitwise_equal(const Vec3& a, const Vec3& b) {
  return bits(a.x()) == bits(b.x()) && bits(a.y()) == bits(b.y()) && bits(a.z()) == bits(b.z());
}

std::string str(const Vec3& v) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "(%.17g, %.17g, %.17g)", v.x(), v.y(), v.z());
  return buffer;
}

std::string str(const StrikeVector& p) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "(T %.17g, v_r %.17g %.17g %.17g)", p[0], p[1], p[2], p[3]);
  return buffer;
}

std::string describe(const robot::Feasibility& f) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "{feasible %d, axis %d, %s, violation %.17g}",
                f.feasible ? 1 : 0, f.axis, std::string(robot::to_string(f.limit)).c_str(),
                f.violation);
  return buffer;
}

BallState make_ball(const Vec3& position, const Vec3& velocity, const Vec3& spin) {
  BallState b;
  b.position = position;
  b.velocity = velocity;
  b.spin = spin;
  return b;
}

struct PaperCase {
  const char* name;
  BallState ball;
  Vec2 target;
  std::vector<Objective> objectives;  // the paper's (MODEL §6, last paragraph)
};

std::vector<PaperCase> paper_cases() {
  return {
      {"case 1", make_ball({-0.2, -0.4, 0.0}, {0.5, -5.0, 4.0}, {10.0, 10.0, 10.0}), {-0.3, 1.0},
       {{Quantity::kLandingSpeed, Goal::kMax, 0.5}}},
      // x_t = 0.75 is on the table (|x| ≤ 0.7625): a valid target.
      {"case 2", make_ball({0.5, -0.1, 0.0}, {0.7, -2.0, 3.0}, {-6.0, 5.0, 0.0}), {0.75, 0.3},
       {{Quantity::kSpinXY, Goal::kMax, 1.0}}},
      {"case 3", make_ball({0.0, -1.0, 0.0}, {0.0, -5.0, 3.0}, {1.0, 5.0, -5.0}), {-0.2, 1.0},
       {{Quantity::kLandingVz, Goal::kMin, 0.01}, {Quantity::kLandingVy, Goal::kMax, 0.5}}},
  };
}

RobotStart at_ready(const StrikeModel& model, double lead = kLead) {
  RobotStart s;
  s.racket.position = model.robot.ready;
  s.racket.velocity = Vec3::Zero();
  s.lead_time = lead;
  return s;
}

PlanRequest request_for(const BallState& ball, const Vec2& target,
                        std::vector<Objective> objectives, std::optional<RobotStart> robot,
                        std::uint64_t seed = 1) {
  PlanRequest r;
  r.ball = ball;
  r.target = target;
  r.objectives = std::move(objectives);
  r.options = preset_options(Preset::kDefault);
  r.options.seed = seed;
  r.robot = robot;
  return r;
}

// The StrikeProblem plan_strike builds for `request`, with `robot` as its robot start.
StrikeProblem problem_for(const StrikeModel& model, const PlanRequest& request,
                          std::optional<RobotStart> robot) {
  return StrikeProblem(model, request.ball, request.target, request.objectives,
                       !target_is_valid(model.table, request.target) ||
                           request.options.require_legal_landing,
                       request.options.infeasible, robot);
}

Vec3 racket_velocity(const StrikeVector& p) { return Vec3(p[1], p[2], p[3]); }

// Everything a feasible plan with a racket state must satisfy.
void expect_plan_with_motion_is_sound(const StrikeModel& model, const PlanRequest& request,
                                      const StrikePlan& plan) {
  ASSERT_TRUE(request.robot.has_value());
  ASSERT_TRUE(plan.feasible) << plan.reason;
  ASSERT_TRUE(plan.reason.empty());
  ASSERT_TRUE(plan.motion.has_value());
  const RobotStart& start = *request.robot;
  const robot::Motion& m = *plan.motion;
  const double T = plan.strike[0];
  const Vec3 v_r = racket_velocity(plan.strike);
  const Vec3 strike_point = plan.outcome.before.position;

  // The outcome's robot verdict, and the robot's own check of the returned strike: feasible.
  EXPECT_TRUE(plan.outcome.robot.feasible) << describe(plan.outcome.robot);
  const robot::Feasibility f =
      robot::check_strike(model.robot, start.racket, start.lead_time, T, strike_point, v_r);
  EXPECT_TRUE(f.feasible) << describe(f) << " for " << str(plan.strike);

  // The strike time is lead_time + T on the robot's clock.
  EXPECT_EQ(m.strike_time, start.lead_time + T);
  // Starts at the racket's given state.
  Vec3 p, v, a;
  m.state_at(0.0, &p, &v, nullptr);
  EXPECT_LE((p - start.racket.position).cwiseAbs().maxCoeff(), kTol) << str(p);
  EXPECT_LE((v - start.racket.velocity).cwiseAbs().maxCoeff(), kTol) << str(v);
  // Meets the strike state exactly at the strike time.
  m.state_at(m.strike_time, &p, &v, nullptr);
  EXPECT_LE((p - strike_point).cwiseAbs().maxCoeff(), kTol)
      << str(p) << " vs the ball at T " << str(strike_point);
  EXPECT_LE((v - v_r).cwiseAbs().maxCoeff(), kTol) << str(v) << " vs v_r " << str(v_r);
  // The analytic check of the whole motion against the limits.
  const robot::Feasibility analytic = robot::check_motion(model.robot, m);
  EXPECT_TRUE(analytic.feasible) << describe(analytic);
  // The follow-through ends at rest inside the workspace; the motion ends at rest at the ready
  // pose (inside the workspace too).
  EXPECT_LE(m.strike_time, m.stop_time);
  EXPECT_LE(m.stop_time, m.ready_time);
  m.state_at(m.stop_time, &p, &v, nullptr);
  EXPECT_LE(v.cwiseAbs().maxCoeff(), kTol) << str(v);
  EXPECT_LE((p - m.stop_position).cwiseAbs().maxCoeff(), kTol);
  EXPECT_TRUE(model.robot.workspace.contains(m.stop_position)) << str(m.stop_position);
  m.state_at(m.ready_time + 1.0, &p, &v, &a);
  EXPECT_LE(v.cwiseAbs().maxCoeff(), kTol) << str(v);
  EXPECT_LE(a.cwiseAbs().maxCoeff(), kTol) << str(a);
  EXPECT_LE((p - model.robot.ready).cwiseAbs().maxCoeff(), kTol) << str(p);
  EXPECT_TRUE(model.robot.workspace.contains(p)) << str(p);

  // The robot rule only removes strikes: without it the same strike is feasible, same landing.
  const StrikeProblem without = problem_for(model, request, std::nullopt);
  const StrikeOutcome o = without.evaluate(plan.strike);
  EXPECT_TRUE(o.feasible()) << to_string(o.infeasibility) << " for " << str(plan.strike);
  EXPECT_EQ(bits(o.landing.x()), bits(plan.outcome.landing.x()));
  EXPECT_EQ(bits(o.landing.y()), bits(plan.outcome.landing.y()));
  EXPECT_EQ(bits(o.cost), bits(plan.outcome.cost));
}

// The sampled motion: from 0 through a sample exactly at the strike time to the stop, at most
// 5 ms apart, and at every sample within the limits and the workspace.
void expect_samples_within_limits(const StrikeModel& model, const robot::Motion& m) {
  const robot::MotionSamples s = robot::sample_motion(m);
  ASSERT_FALSE(s.times.empty());
  ASSERT_EQ(s.position.size(), s.times.size());
  ASSERT_EQ(s.velocity.size(), s.times.size());
  ASSERT_EQ(s.acceleration.size(), s.times.size());
  EXPECT_EQ(s.times.front(), 0.0);
  EXPECT_EQ(s.times.back(), m.stop_time);
  bool has_strike = false;
  for (std::size_t i = 0; i < s.times.size(); ++i) {
    if (s.times[i] == m.strike_time) has_strike = true;
    if (i > 0) {
      EXPECT_GT(s.times[i], s.times[i - 1]) << i;
      EXPECT_LE(s.times[i] - s.times[i - 1], robot::kMaxSampleStep + 1e-12) << i;
    }
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_LE(std::abs(s.velocity[i][axis]), model.robot.max_velocity[axis] + 1e-9)
          << "axis " << axis << " at t = " << s.times[i];
      EXPECT_LE(std::abs(s.acceleration[i][axis]), model.robot.max_acceleration[axis] + 1e-9)
          << "axis " << axis << " at t = " << s.times[i];
    }
    EXPECT_LE(model.robot.workspace.distance(s.position[i]), 1e-9)
        << str(s.position[i]) << " at t = " << s.times[i];
  }
  EXPECT_TRUE(has_strike) << "no sample at the strike time " << m.strike_time;
  EXPECT_LE(s.velocity.back().cwiseAbs().maxCoeff(), kTol);
}

// Case 3 cannot land within 1 cm with the robot, and that is physics, not the search: its
// window is short (T ∈ [0.017, 0.130] s) and its on-target strikes (the planner without a
// racket state lands within 1 cm) meet the ball at the workspace's floor, z = 0.05 m, with the
// racket moving UP at up to 4 m/s. To be at the floor moving up at v_z, the racket must have
// turned around v_z²/(2·a_max) below it (0.2 m at 4 m/s): outside the travel (rule 5's
// workspace limit on z). The robot-feasible strikes nearest the target land 1.8 cm from it
// (the best over 40 seeds with a 60 × 60 swarm and any lead time ≥ 0.3 s); the default preset
// finds 2.2–2.4 cm. So: the free plan's strike is refused by the robot on z's workspace limit
// by the turn-around, and the plan with the racket lands within 2.5 cm.
void expect_case3_miss_is_physical(const StrikeModel& model, const PaperCase& c,
                                   const StrikePlan& plan) {
  const RobotStart start = at_ready(model);
  const StrikePlan free_plan = plan_strike(model, request_for(c.ball, c.target, {}, std::nullopt));
  ASSERT_TRUE(free_plan.feasible) << free_plan.reason;
  EXPECT_LE(free_plan.outcome.error, 0.01);
  const double vz = free_plan.strike[3];
  const double z = free_plan.outcome.before.position.z();
  std::printf("[ case 3   ] free on-target strike %s at z %.4f (error %.2e m); with the racket "
              "error %.2e m\n",
              str(free_plan.strike).c_str(), z, free_plan.outcome.error, plan.outcome.error);
  EXPECT_GT(vz, 0.0);
  const robot::Feasibility f =
      robot::check_strike(model.robot, start.racket, start.lead_time, free_plan.strike[0],
                          free_plan.outcome.before.position, racket_velocity(free_plan.strike));
  EXPECT_FALSE(f.feasible);
  EXPECT_EQ(f.axis, 2) << describe(f);
  EXPECT_EQ(f.limit, robot::Limit::kWorkspace) << describe(f);
  // The turn-around's depth below the floor.
  const double floor = model.robot.workspace.lower.z();
  EXPECT_NEAR(f.violation, floor - (z - vz * vz / (2.0 * model.robot.max_acceleration.z())), 1e-9)
      << describe(f);
  EXPECT_LE(plan.outcome.error, 0.025);
}

// ---------------------------------------------------------------------------------------------
// The paper's cases, the racket at rest at the ready pose, 0.3 s before t = 0

TEST(RobotPlanPaperCases, FeasibleWithAMotionThatMeetsTheStrikeAndLandsOnTarget) {
  const StrikeModel model;
  for (const PaperCase& c : paper_cases()) {
    SCOPED_TRACE(c.name);
    const PlanRequest request =
        request_for(c.ball, c.target, c.objectives, at_ready(model));
    ASSERT_TRUE(target_is_valid(model.table, c.target));
    const StrikePlan plan = plan_strike(model, request);
    expect_plan_with_motion_is_sound(model, request, plan);
    if (!plan.motion) continue;
    expect_samples_within_limits(model, *plan.motion);
    // The landing: the cost is error + terms, so the error is at most the cost.
    EXPECT_LE(plan.outcome.error, plan.outcome.cost);
    if (std::string(c.name) != "case 3") {
      // Cases 1 and 2: still on target.
      EXPECT_LE(plan.outcome.error, 0.01)
          << "lands at (" << plan.outcome.landing.x() << ", " << plan.outcome.landing.y() << ")";
    } else {
      expect_case3_miss_is_physical(model, c, plan);
      // The objective terms trade some landing error for |v_y| and |v_z| (docs/paper-cases.md):
      // the plan costs no more than the landing-only plan's strike does with the terms.
      const StrikePlan landing_only =
          plan_strike(model, request_for(c.ball, c.target, {}, at_ready(model)));
      ASSERT_TRUE(landing_only.feasible) << landing_only.reason;
      const StrikeOutcome o =
          problem_for(model, request, request.robot).evaluate(landing_only.strike);
      ASSERT_TRUE(o.feasible());
      EXPECT_LE(plan.outcome.cost, o.cost);
    }
    const StrikePlan free_plan =
        plan_strike(model, request_for(c.ball, c.target, c.objectives, std::nullopt));
    ASSERT_TRUE(free_plan.feasible);
    EXPECT_FALSE(free_plan.motion.has_value());
    std::printf("[ paper    ] %s: with the racket T %.4f error %.2e m cost %.6f (approach A %.3g "
                "%.3g %.3g m/s^2); without T %.4f error %.2e m cost %.6f\n",
                c.name, plan.strike[0], plan.outcome.error, plan.outcome.cost,
                plan.motion->approach_acceleration.x(), plan.motion->approach_acceleration.y(),
                plan.motion->approach_acceleration.z(), free_plan.strike[0],
                free_plan.outcome.error, free_plan.outcome.cost);
  }
}

TEST(RobotPlanPaperCases, LandingOnlyPlansWithTheRacketLandOnTarget) {
  const StrikeModel model;
  for (const PaperCase& c : paper_cases()) {
    SCOPED_TRACE(c.name);
    const PlanRequest request = request_for(c.ball, c.target, {}, at_ready(model));
    const StrikePlan plan = plan_strike(model, request);
    expect_plan_with_motion_is_sound(model, request, plan);
    if (std::string(c.name) == "case 3") {
      expect_case3_miss_is_physical(model, c, plan);
      continue;
    }
    EXPECT_LE(plan.outcome.error, 0.01)
        << "lands at (" << plan.outcome.landing.x() << ", " << plan.outcome.landing.y() << ")";
  }
}

TEST(RobotPlanPaperCases, WithoutARacketStateThereIsNoMotion) {
  const StrikeModel model;
  const PaperCase c = paper_cases()[0];
  const StrikePlan plan =
      plan_strike(model, request_for(c.ball, c.target, c.objectives, std::nullopt));
  ASSERT_TRUE(plan.feasible) << plan.reason;
  EXPECT_FALSE(plan.motion.has_value());
  EXPECT_TRUE(plan.outcome.robot.feasible);
}

// ---------------------------------------------------------------------------------------------
// A seeded random suite

TEST(RobotPlanSuite, EveryFeasiblePlanPassesTheRobotCheckAndItsSamplesRespectTheLimits) {
  const StrikeModel model;
  const auto suite = bench::make_reachable_suite(60);
  int constructed = 0, feasible_with = 0, feasible_without = 0, with_motion = 0, within_cm = 0;
  for (std::size_t i = 0; i < suite.size(); ++i) {
    const auto& rc = suite[i];
    if (!rc.constructed) continue;
    ++constructed;
    SCOPED_TRACE("suite ball " + std::to_string(i));
    const PlanRequest request =
        request_for(rc.c.ball, rc.c.target, {}, at_ready(model), 1 + i);
    const StrikePlan plan = plan_strike(model, request);
    const StrikePlan free_plan =
        plan_strike(model, request_for(rc.c.ball, rc.c.target, {}, std::nullopt, 1 + i));
    if (free_plan.feasible) ++feasible_without;
    if (!plan.feasible) {
      EXPECT_FALSE(plan.motion.has_value());
      EXPECT_FALSE(plan.reason.empty());
      continue;
    }
    ++feasible_with;
    if (plan.outcome.error <= 0.01) ++within_cm;
    expect_plan_with_motion_is_sound(model, request, plan);
    const auto mp =
        robot::plan_motion(model.robot, request.robot->racket, request.robot->lead_time,
                           plan.strike[0], plan.outcome.before.position,
                           racket_velocity(plan.strike));
    ASSERT_TRUE(mp.feasibility.feasible) << describe(mp.feasibility);
    if (plan.motion) ++with_motion;
    expect_samples_within_limits(model, mp.motion);
  }
  std::printf("[ suite    ] %d reachable balls of %zu: feasible with the racket %d (motions %d), "
              "%d of them within 1 cm; without the racket %d\n",
              constructed, suite.size(), feasible_with, with_motion, within_cm, feasible_without);
  ::testing::Test::RecordProperty("reachable", constructed);
  ::testing::Test::RecordProperty("feasible_with_racket", feasible_with);
  ::testing::Test::RecordProperty("feasible_without_racket", feasible_without);
  ::testing::Test::RecordProperty("within_1cm_with_racket", within_cm);
  EXPECT_GT(constructed, 0);
  EXPECT_GT(feasible_with, 0);
  EXPECT_EQ(with_motion, feasible_with);
}

// Compensation corrects the strike for the world, so the racket must meet the ball at the
// world's meeting point, not the linear model's, and a plan may pass rule 5 on the linear model
// yet have no motion the robot can make. Such a plan is infeasible, with the robot's reason:
// a plan that says feasible always carries its motion (before, /api/plan answered feasible
// with no motion and the match engine had to catch it).
TEST(RobotPlanSuite, ACompensatedPlanThatSaysFeasibleAlwaysHasAMotion) {
  const StrikeModel model;
  int feasible = 0, refused_for_the_motion = 0;
  const auto suite = bench::make_suite(80);
  for (std::size_t i = 0; i < suite.size(); ++i) {
    SCOPED_TRACE("suite ball " + std::to_string(i));
    PlanRequest request = request_for(suite[i].ball, suite[i].target, {}, at_ready(model), 1 + i);
    request.options.compensate = true;
    request.options.robustness = 1.0;  // as a match plans
    const StrikePlan plan = plan_strike(model, request);
    if (plan.feasible) {
      ++feasible;
      EXPECT_TRUE(plan.motion.has_value());
      continue;
    }
    EXPECT_FALSE(plan.motion.has_value());
    EXPECT_FALSE(plan.reason.empty());
    // Refused after the search found a strike the linear model accepts: the motion's verdict.
    if (plan.compensation && plan.outcome.infeasibility == Infeasibility::kRobotLimit) {
      ++refused_for_the_motion;
      EXPECT_FALSE(plan.outcome.robot.feasible);
      EXPECT_NE(plan.reason.find("the robot cannot make the strike"), std::string::npos)
          << plan.reason;
    }
  }
  std::printf("[ suite    ] %zu balls: %d feasible with a motion, %d refused for the motion\n",
              suite.size(), feasible, refused_for_the_motion);
  EXPECT_GT(feasible, 20);
}

// ---------------------------------------------------------------------------------------------
// Rule 5 refuses

TEST(RobotPlanRefusals, RacketFarAwayWithNoLeadTimeAgreesWithTheRobotCheck) {
  const StrikeModel model;
  const PaperCase c = paper_cases()[0];
  RobotStart start;
  start.racket.position = Vec3(1.0, -1.6, 0.7);
  start.racket.velocity = Vec3(-4.0, 0.0, 0.0);
  start.lead_time = 0.0;
  const PlanRequest request = request_for(c.ball, c.target, c.objectives, start);
  const StrikePlan plan = plan_strike(model, request);
  const robot::Feasibility f =
      robot::check_strike(model.robot, start.racket, start.lead_time, plan.strike[0],
                          plan.outcome.before.position, racket_velocity(plan.strike));
  if (plan.feasible) {
    expect_plan_with_motion_is_sound(model, request, plan);
    if (plan.motion) expect_samples_within_limits(model, *plan.motion);
    std::printf("[ far      ] feasible: T %.4f error %.2e m\n", plan.strike[0],
                plan.outcome.error);
  } else {
    EXPECT_FALSE(plan.motion.has_value());
    std::printf("[ far      ] infeasible: %s (%s)\n", plan.reason.c_str(),
                describe(plan.outcome.robot).c_str());
    if (plan.outcome.infeasibility == Infeasibility::kRobotLimit) {
      EXPECT_NE(plan.reason.find("robot"), std::string::npos) << plan.reason;
      EXPECT_FALSE(plan.outcome.robot.feasible);
      if (plan.outcome.robot.limit != robot::Limit::kTime) {
        ASSERT_GE(plan.outcome.robot.axis, 0);
        const std::string axis =
            std::string(1, "xyz"[plan.outcome.robot.axis]) + " axis";
        EXPECT_NE(plan.reason.find(axis), std::string::npos) << plan.reason;
        EXPECT_NE(plan.reason.find(std::string(robot::to_string(plan.outcome.robot.limit))),
                  std::string::npos)
            << plan.reason;
      }
    }
  }
  // The robot's check agrees with the plan's verdict on its strike (when rule 5 was reached).
  const Infeasibility why = plan.outcome.infeasibility;
  if (why != Infeasibility::kOutOfReach && why != Infeasibility::kRacketTooFast &&
      why != Infeasibility::kNotApproaching) {
    EXPECT_EQ(f.feasible, plan.outcome.robot.feasible) << describe(f);
    EXPECT_EQ(f.feasible, why != Infeasibility::kRobotLimit) << describe(f);
    if (!f.feasible) {
      EXPECT_EQ(f.axis, plan.outcome.robot.axis);
      EXPECT_EQ(f.limit, plan.outcome.robot.limit);
    }
  }
}

TEST(RobotPlanRefusals, RacketAlreadyOverItsSpeedLimitRefusesEveryStrike) {
  const StrikeModel model;
  for (const PaperCase& c : paper_cases()) {
    SCOPED_TRACE(c.name);
    RobotStart start = at_ready(model);
    start.racket.velocity = Vec3(5.0, 0.0, 0.0);
    const PlanRequest request = request_for(c.ball, c.target, c.objectives, start);
    const StrikePlan plan = plan_strike(model, request);
    EXPECT_FALSE(plan.feasible);
    EXPECT_FALSE(plan.motion.has_value());
    EXPECT_EQ(plan.outcome.infeasibility, Infeasibility::kRobotLimit)
        << to_string(plan.outcome.infeasibility);
    EXPECT_FALSE(plan.outcome.robot.feasible);
    EXPECT_EQ(plan.outcome.robot.axis, 0) << describe(plan.outcome.robot);
    EXPECT_EQ(plan.outcome.robot.limit, robot::Limit::kVelocity) << describe(plan.outcome.robot);
    EXPECT_NEAR(plan.outcome.robot.violation, 1.0, 1e-12);
    EXPECT_NE(plan.reason.find("robot"), std::string::npos) << plan.reason;
    EXPECT_NE(plan.reason.find("x axis"), std::string::npos) << plan.reason;
    EXPECT_NE(plan.reason.find("velocity"), std::string::npos) << plan.reason;

    // Every strike in the search box: none is feasible, and each that passes rules 1–3 fails
    // rule 5 on the x axis's velocity limit. The same with |v_x| = 5 the other way.
    for (const double vx : {5.0, -5.0}) {
      start.racket.velocity = Vec3(vx, 0.0, 0.0);
      const StrikeProblem problem = problem_for(model, request, start);
      ASSERT_TRUE(problem.has_window());
      Rng rng(7);
      int reached_rule5 = 0;
      for (int k = 0; k < 2000; ++k) {
        StrikeVector p = StrikeVector::Zero();
        for (int d = 0; d < 4; ++d) p[d] = rng.uniform(problem.lower()[d], problem.upper()[d]);
        const StrikeOutcome o = problem.evaluate(p);
        ASSERT_FALSE(o.feasible()) << str(p);
        if (o.infeasibility == Infeasibility::kOutOfReach ||
            o.infeasibility == Infeasibility::kRacketTooFast ||
            o.infeasibility == Infeasibility::kNotApproaching) {
          continue;
        }
        ++reached_rule5;
        ASSERT_EQ(o.infeasibility, Infeasibility::kRobotLimit) << str(p);
        ASSERT_EQ(o.robot.axis, 0) << describe(o.robot);
        ASSERT_EQ(o.robot.limit, robot::Limit::kVelocity) << describe(o.robot);
      }
      EXPECT_GT(reached_rule5, 0);
    }
  }
}

// Regression: a racket state that makes every strike impossible on z (|v_z| = 4.5 m/s now) was
// reported on y with a hair's violation, because the swarm chased the first failing axis.
// plan_strike now refuses strike-independent robot states up front, naming the axis.
TEST(RobotPlanRefusals, RacketOverItsZSpeedLimitIsReportedOnZ) {
  const StrikeModel model;
  const PaperCase c = paper_cases()[0];
  RobotStart start = at_ready(model);
  start.racket.velocity = Vec3(0.0, 0.0, -4.5);
  const PlanRequest request = request_for(c.ball, c.target, c.objectives, start);
  // Every strike fails the z axis's velocity limit (whatever check_strike reports first).
  for (const double T : {0.05, 0.1, 0.2}) {
    robot::AxisLimits z = robot::axis_limits(model.robot, 2);
    const auto a = robot::solve_axis_approach(z, start.racket.position.z(), -4.5, 0.3, 0.0,
                                              start.lead_time + T);
    EXPECT_FALSE(a.feasibility.feasible);
    EXPECT_EQ(a.feasibility.limit, robot::Limit::kVelocity);
  }
  const StrikePlan plan = plan_strike(model, request);
  EXPECT_FALSE(plan.feasible);
  EXPECT_EQ(plan.outcome.infeasibility, Infeasibility::kRobotLimit);
  EXPECT_EQ(plan.outcome.robot.axis, 2) << describe(plan.outcome.robot) << " " << plan.reason;
  EXPECT_EQ(plan.outcome.robot.limit, robot::Limit::kVelocity) << describe(plan.outcome.robot);
  EXPECT_NEAR(plan.outcome.robot.violation, 0.5, 1e-12);
  EXPECT_NE(plan.reason.find("z axis"), std::string::npos) << plan.reason;
}

// ---------------------------------------------------------------------------------------------
// Determinism

TEST(RobotPlanDeterminism, SameSeedGivesBitIdenticalPlansAndMotions) {
  const StrikeModel model;
  for (const PaperCase& c : paper_cases()) {
    SCOPED_TRACE(c.name);
    const PlanRequest request = request_for(c.ball, c.target, c.objectives, at_ready(model), 42);
    const StrikePlan a = plan_strike(model, request);
    const StrikePlan b = plan_strike(model, request);
    ASSERT_EQ(a.feasible, b.feasible);
    for (int d = 0; d < 4; ++d) EXPECT_EQ(bits(a.strike[d]), bits(b.strike[d])) << d;
    EXPECT_EQ(bits(a.outcome.cost), bits(b.outcome.cost));
    EXPECT_EQ(a.evaluations, b.evaluations);
    EXPECT_EQ(a.reason, b.reason);
    ASSERT_EQ(a.motion.has_value(), b.motion.has_value());
    if (!a.motion) continue;
    EXPECT_EQ(bits(a.motion->strike_time), bits(b.motion->strike_time));
    EXPECT_EQ(bits(a.motion->stop_time), bits(b.motion->stop_time));
    EXPECT_EQ(bits(a.motion->ready_time), bits(b.motion->ready_time));
    const auto sa = robot::sample_motion(*a.motion, robot::kMaxSampleStep, true);
    const auto sb = robot::sample_motion(*b.motion, robot::kMaxSampleStep, true);
    ASSERT_EQ(sa.times.size(), sb.times.size());
    for (std::size_t i = 0; i < sa.times.size(); ++i) {
      ASSERT_EQ(bits(sa.times[i]), bits(sb.times[i])) << i;
      ASSERT_TRUE(bitwise_equal(sa.position[i], sb.position[i])) << i;
      ASSERT_TRUE(bitwise_equal(sa.velocity[i], sb.velocity[i])) << i;
      ASSERT_TRUE(bitwise_equal(sa.acceleration[i], sb.acceleration[i])) << i;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The robot rule only removes strikes

TEST(RobotPlanRule5, AStrikeTheRobotAcceptsIsFeasibleWithoutTheRobotRule) {
  // Not "the cost with the racket is never lower": the swarm takes different paths with and
  // without the rule, so that need not hold. What must hold: the rule is an extra filter.
  const StrikeModel model;
  const PaperCase c = paper_cases()[0];
  const PlanRequest request = request_for(c.ball, c.target, c.objectives, at_ready(model));
  const StrikeProblem with = problem_for(model, request, at_ready(model));
  const StrikeProblem without = problem_for(model, request, std::nullopt);
  Rng rng(11);
  int accepted = 0, refused_by_robot = 0;
  for (int k = 0; k < 4000; ++k) {
    StrikeVector p = StrikeVector::Zero();
    for (int d = 0; d < 4; ++d) p[d] = rng.uniform(with.lower()[d], with.upper()[d]);
    const StrikeOutcome ow = with.evaluate(p);
    const StrikeOutcome oo = without.evaluate(p);
    if (ow.feasible()) {
      ++accepted;
      ASSERT_TRUE(oo.feasible()) << str(p);
      ASSERT_EQ(bits(ow.cost), bits(oo.cost)) << str(p);
    }
    if (ow.infeasibility == Infeasibility::kRobotLimit) {
      ++refused_by_robot;
      // Rules 1–3 passed; rule 5 is the only difference.
      EXPECT_NE(oo.infeasibility, Infeasibility::kOutOfReach);
      EXPECT_NE(oo.infeasibility, Infeasibility::kRacketTooFast);
      EXPECT_NE(oo.infeasibility, Infeasibility::kNotApproaching);
    } else {
      ASSERT_EQ(ow.infeasibility, oo.infeasibility) << str(p);
    }
  }
  std::printf("[ rule 5   ] of 4000 random strikes: %d feasible with the robot rule, %d refused by "
              "it\n",
              accepted, refused_by_robot);
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace pingpong::planner
