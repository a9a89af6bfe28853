// Tests of the strike cost (engine/planner/strike.hpp, MODEL §6) and the strike planner
// (engine/planner/strike_planner.hpp, MODEL §6–7): presets, determinism, the search window, the
// returned strike's cost, the predicted landing against the physics engine, the objective terms,
// the feasibility rules and their costs, invalid targets and unreachable balls.
#include "engine/planner/strike_planner.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/physics/contact.hpp"
#include "engine/physics/linear_flight.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/planner/pso.hpp"
#include "tests/support/bitwise.hpp"

namespace pingpong::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using pingpong::testing::bits;
using pingpong::testing::bitwise_equal;

std::string str(const StrikeVector& p) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "(T %.17g, v_r %.17g %.17g %.17g)", p[0], p[1], p[2], p[3]);
  return buffer;
}

// The paper's case 1: just after the bounce on the robot's half.
BallState case1_ball() {
  BallState b;
  b.position = Vec3(-0.2, -0.4, 0.0);
  b.velocity = Vec3(0.5, -5.0, 4.0);
  b.spin = Vec3(10.0, 10.0, 10.0);
  return b;
}
const Vec2 kCase1Target(-0.3, 1.0);

BallState make_ball(const Vec3& position, const Vec3& velocity, const Vec3& spin = Vec3::Zero()) {
  BallState b;
  b.position = position;
  b.velocity = velocity;
  b.spin = spin;
  return b;
}

PlanRequest case1_request(Preset preset, std::uint64_t seed = 1) {
  PlanRequest r;
  r.ball = case1_ball();
  r.target = kCase1Target;
  r.options = preset_options(preset);
  r.options.seed = seed;
  return r;
}

// The StrikeProblem plan_strike builds for `request`.
StrikeProblem problem_for(const StrikeModel& model, const PlanRequest& request) {
  return StrikeProblem(model, request.ball, request.target, request.objectives,
                       !target_is_valid(model.table, request.target) ||
                           request.options.require_legal_landing,
                       request.options.infeasible);
}

// ---------------------------------------------------------------------------------------------
// Presets

TEST(StrikePresets, PaperPresetIsExactlyThePublishedSettings) {
  const PlannerOptions o = preset_options(Preset::kPaper);
  EXPECT_EQ(o.swarm, 10);
  EXPECT_EQ(o.iterations, 20);
  EXPECT_EQ(o.inertia, 0.6);
  EXPECT_EQ(o.cognitive, 1.5);
  EXPECT_EQ(o.social, 1.5);
  EXPECT_EQ(o.infeasible, InfeasiblePolicy::kInfinity);
  EXPECT_EQ(o.refine_iterations, 0);
}

TEST(StrikePresets, NamesParseAndTheRequestDefaultsToTheDefaultPreset) {
  Preset p = Preset::kDefault;
  ASSERT_TRUE(parse_preset("paper", &p));
  EXPECT_EQ(p, Preset::kPaper);
  ASSERT_TRUE(parse_preset("default", &p));
  EXPECT_EQ(p, Preset::kDefault);
  EXPECT_FALSE(parse_preset("Paper", &p));
  EXPECT_FALSE(parse_preset("", &p));
  const PlannerOptions d = preset_options(Preset::kDefault);
  const PlanRequest r;
  EXPECT_EQ(r.options.swarm, d.swarm);
  EXPECT_EQ(r.options.iterations, d.iterations);
  EXPECT_EQ(r.options.inertia, d.inertia);
  EXPECT_EQ(r.options.cognitive, d.cognitive);
  EXPECT_EQ(r.options.social, d.social);
  EXPECT_EQ(r.options.infeasible, d.infeasible);
  EXPECT_EQ(r.options.refine_iterations, d.refine_iterations);
}

TEST(StrikePresets, QuantityNamesRoundTrip) {
  for (int i = 0; i <= static_cast<int>(Quantity::kFlightTime); ++i) {
    const auto q = static_cast<Quantity>(i);
    Quantity back = Quantity::kLandingSpeed;
    ASSERT_TRUE(parse_quantity(to_string(q), &back)) << to_string(q);
    EXPECT_EQ(back, q);
  }
  Quantity unused;
  EXPECT_FALSE(parse_quantity("speed", &unused));
}

// ---------------------------------------------------------------------------------------------
// Determinism

TEST(StrikePlanner, SameRequestAndSeedGiveBitIdenticalPlans) {
  const StrikeModel model;
  for (const Preset preset : {Preset::kPaper, Preset::kDefault}) {
    PlanRequest request = case1_request(preset, 7);
    request.objectives = {{Quantity::kLandingSpeed, Goal::kMax, 0.5}};
    const StrikePlan a = plan_strike(model, request);
    const StrikePlan b = plan_strike(model, request);
    ASSERT_TRUE(a.feasible) << a.reason;
    EXPECT_TRUE(bitwise_equal(a.strike, b.strike)) << str(a.strike) << " vs " << str(b.strike);
    EXPECT_EQ(bits(a.outcome.cost), bits(b.outcome.cost));
    EXPECT_EQ(bits(a.outcome.landing.x()), bits(b.outcome.landing.x()));
    EXPECT_EQ(bits(a.outcome.landing.y()), bits(b.outcome.landing.y()));
    EXPECT_EQ(bits(a.outcome.flight_time), bits(b.outcome.flight_time));
    EXPECT_EQ(a.evaluations, b.evaluations);
    EXPECT_EQ(a.feasible, b.feasible);
    EXPECT_EQ(a.reason, b.reason);

    request.options.seed = 8;
    const StrikePlan c = plan_strike(model, request);
    EXPECT_FALSE(bitwise_equal(a.strike, c.strike))
        << "seeds 7 and 8 gave the same strike " << str(a.strike);
  }
}

TEST(StrikePlanner, PaperPresetEvaluatesSwarmTimesIterationsPlusOne) {
  const StrikePlan plan = plan_strike(StrikeModel{}, case1_request(Preset::kPaper));
  EXPECT_EQ(plan.evaluations, 10L * (20 + 1));
}

// ---------------------------------------------------------------------------------------------
// The search window for T

// Checks, on a fine grid from 0 until the ball meets the table again, that the ball is in the
// workspace exactly inside [window_begin, window_end] (to within `edge` of the window's ends),
// and that just outside the window it is not.
void expect_window_brackets_the_workspace(const BallState& ball, const char* name) {
  SCOPED_TRACE(name);
  const StrikeModel model;
  PlanRequest request;
  request.ball = ball;
  request.target = Vec2(0.0, 0.8);
  request.options = preset_options(Preset::kPaper);
  const StrikePlan plan = plan_strike(model, request);
  const StrikeProblem problem = problem_for(model, request);
  ASSERT_TRUE(problem.has_window());
  EXPECT_EQ(plan.window_begin, problem.window_begin());
  EXPECT_EQ(plan.window_end, problem.window_end());
  const double t0 = plan.window_begin, t1 = plan.window_end;
  ASSERT_LT(t0, t1);
  EXPECT_TRUE(plan.feasible) << plan.reason;
  EXPECT_GE(plan.strike[0], t0);
  EXPECT_LE(plan.strike[0], t1);
  const StrikeVector lo = problem.lower(), hi = problem.upper();
  EXPECT_EQ(lo[0], t0);
  EXPECT_EQ(hi[0], t1);
  for (int k = 1; k < 4; ++k) {
    EXPECT_EQ(lo[k], -4.0);
    EXPECT_EQ(hi[k], 4.0);
  }

  const physics::LinearFlight flight(model.flight, ball);
  const Workspace& ws = model.robot.workspace;
  // The ball's first return to the table plane (z falling through 0) after leaving it.
  double table_again = 3.0;
  for (double t = 1e-4; t < 3.0; t += 1e-4) {
    if (flight.position_at(t).z() <= 0.0 && flight.position_at(t - 1e-4).z() > 0.0) {
      table_again = t;
      break;
    }
  }
  constexpr double kEdge = 1e-7;  // [s] the window's ends are crossing times, found to 1e-9
  // Inside the window, ends included (to within rounding of the position at a crossing).
  constexpr int kSamples = 4000;
  for (int i = 0; i <= kSamples; ++i) {
    const double t = t0 + (t1 - t0) * i / kSamples;
    const Vec3 p = flight.position_at(t);
    const bool inside = i == 0 || i == kSamples ? ws.distance(p) < 1e-9 : ws.contains(p);
    ASSERT_TRUE(inside) << "t = " << t << " in [" << t0 << ", " << t1 << "], p = "
                        << p.transpose();
  }
  // Just outside it, before the window: not in the workspace.
  if (t0 > kEdge) {
    const Vec3 p = flight.position_at(t0 - kEdge);
    EXPECT_FALSE(ws.contains(p)) << "just before the window, p = " << p.transpose();
  }
  // Just after it: out of the workspace, or past the table's second meeting.
  {
    const double t = t1 + kEdge;
    const Vec3 p = flight.position_at(t);
    EXPECT_TRUE(!ws.contains(p) || t >= table_again - 1e-4)
        << "just after the window, p = " << p.transpose();
  }
  // Everywhere outside the window before the table's second meeting: the ball is out of reach
  // or (after the window) this is not its first passage, which the window need not include.
  for (double t = 0.0; t < t0 - kEdge; t += 1e-4) {
    ASSERT_FALSE(ws.contains(flight.position_at(t))) << "in reach before the window, t = " << t;
  }
}

TEST(StrikeWindow, BracketsTheTimesTheBallIsInTheWorkspace) {
  // Case 1: enters across z = 0.05 rising, leaves across the robot's end y = −1.62.
  expect_window_brackets_the_workspace(case1_ball(), "case 1");
  // Starts beyond the side line (x < −1.0125) and comes in across the x face.
  expect_window_brackets_the_workspace(
      make_ball(Vec3(-1.2, -0.3, 0.0), Vec3(3.0, -2.0, 3.5), Vec3(0.0, 0.0, 30.0)), "from the side");
  // A high lob that leaves across the top face (z = 0.76) before it can leave the table.
  expect_window_brackets_the_workspace(
      make_ball(Vec3(0.3, -0.3, 0.0), Vec3(-0.2, -1.0, 5.0), Vec3(-20.0, 0.0, 0.0)), "lob");
  // A short ball that meets the table again before leaving the workspace.
  expect_window_brackets_the_workspace(
      make_ball(Vec3(0.1, -0.2, 0.0), Vec3(0.0, -1.5, 2.0)), "short");
}

TEST(StrikeWindow, EndsAtTheTopFaceOnTheFirstPassage) {
  // The lob's window ends where it rises through z = 0.76.
  const StrikeModel model;
  const BallState lob = make_ball(Vec3(0.3, -0.3, 0.0), Vec3(-0.2, -1.0, 5.0));
  const StrikeProblem problem(model, lob, Vec2(0.0, 0.8), {}, false, InfeasiblePolicy::kInfinity);
  const physics::LinearFlight flight(model.flight, lob);
  EXPECT_NEAR(flight.position_at(problem.window_end()).z(), 0.76, 1e-9);
  EXPECT_NEAR(flight.position_at(problem.window_begin()).z(), 0.05, 1e-9);
}

// BUG (engine/planner/strike.cpp:163-168, StrikeProblem::StrikeProblem, the exit loop): exits are
// searched only from t_in, the latest entry, so an axis the ball has already left before
// entering another one is not seen (first_crossing from t_in starts on the far side of that
// face and looks for a return that never comes). This ball leaves across y = −1.62 at
// t ≈ 0.014 s and only rises through z = 0.05 at t ≈ 0.039 s: it is never in the workspace,
// yet the window is [0.039, 0.289] and the planner spends its evaluations there.
TEST(StrikeWindow, BallThatLeavesBeforeItEntersHasNoWindow) {
  const StrikeModel model;
  const BallState ball = make_ball(Vec3(0.0, -1.55, 0.0), Vec3(0.0, -5.0, 1.5));
  const physics::LinearFlight flight(model.flight, ball);
  for (double t = 0.0; t < 0.5; t += 1e-4) {
    ASSERT_FALSE(model.robot.workspace.contains(flight.position_at(t))) << "t = " << t;
  }
  const StrikeProblem problem(model, ball, Vec2(0.0, 0.8), {}, false, InfeasiblePolicy::kInfinity);
  EXPECT_FALSE(problem.has_window()) << "window [" << problem.window_begin() << ", "
                                     << problem.window_end() << "]";
  if (problem.has_window()) {
    EXPECT_TRUE(model.robot.workspace.contains(flight.position_at(problem.window_begin())))
        << "the window begins at a time the ball is out of reach";
  }
  PlanRequest request;
  request.ball = ball;
  const StrikePlan plan = plan_strike(model, request);
  EXPECT_FALSE(plan.feasible);
  EXPECT_NE(plan.reason.find("reach"), std::string::npos) << plan.reason;
}

// ---------------------------------------------------------------------------------------------
// The returned strike's cost

void expect_same_outcome(const StrikeOutcome& a, const StrikeOutcome& b) {
  EXPECT_EQ(a.infeasibility, b.infeasibility);
  EXPECT_EQ(bits(a.cost), bits(b.cost));
  EXPECT_EQ(bits(a.error), bits(b.error));
  EXPECT_EQ(bits(a.terms), bits(b.terms));
  EXPECT_TRUE(bitwise_equal<2>(a.landing, b.landing));
  EXPECT_TRUE(bitwise_equal<3>(a.landing_velocity, b.landing_velocity));
  EXPECT_TRUE(bitwise_equal<3>(a.before.position, b.before.position));
  EXPECT_TRUE(bitwise_equal<3>(a.after.velocity, b.after.velocity));
  EXPECT_TRUE(bitwise_equal<3>(a.after.spin, b.after.spin));
  EXPECT_EQ(bits(a.flight_time), bits(b.flight_time));
  EXPECT_EQ(bits(a.max_height), bits(b.max_height));
  EXPECT_EQ(bits(a.net_clearance), bits(b.net_clearance));
}

struct Evaluation {
  StrikeVector point;
  double cost;
};

TEST(StrikePlanner, ReturnsTheCheapestStrikeTheSwarmEvaluated) {
  const StrikeModel model;
  for (const Preset preset : {Preset::kPaper, Preset::kDefault}) {
    SCOPED_TRACE(preset == Preset::kPaper ? "paper" : "default (refine 0)");
    PlanRequest request = case1_request(preset, 3);
    request.objectives = {{Quantity::kLandingSpeed, Goal::kMax, 0.5},
                          {Quantity::kMaxHeight, Goal::kMax, 0.1}};
    request.options.refine_iterations = 0;
    request.options.max_restarts = 0;  // one swarm
    const StrikePlan plan = plan_strike(model, request);
    ASSERT_TRUE(plan.feasible) << plan.reason;

    // The outcome is the problem's own evaluation of the strike.
    const StrikeProblem problem = problem_for(model, request);
    expect_same_outcome(plan.outcome, problem.evaluate(plan.strike));
    EXPECT_EQ(bits(problem.cost(plan.strike)), bits(plan.outcome.cost));

    // The same swarm, recording every cost it is given.
    std::vector<Evaluation> log;
    PsoOptions pso;
    pso.swarm = request.options.swarm;
    pso.iterations = request.options.iterations;
    pso.inertia = request.options.inertia;
    pso.cognitive = request.options.cognitive;
    pso.social = request.options.social;
    pso.seed = request.options.seed;
    const auto result = pso_minimize<4>(
        [&](const Eigen::Vector4d& q) {
          StrikeVector p = StrikeVector::Zero();
          p.head<4>() = q;
          const double c = problem.cost(p);
          log.push_back({p, c});
          return c;
        },
        Eigen::Vector4d(problem.lower().head<4>()), Eigen::Vector4d(problem.upper().head<4>()),
        pso);
    ASSERT_EQ(static_cast<long>(log.size()), plan.evaluations);
    EXPECT_TRUE(bitwise_equal(result.best, Eigen::Vector4d(plan.strike.head<4>())))
        << str(make_strike(result.best[0], result.best[1], result.best[2], result.best[3])) << " vs " << str(plan.strike);
    double least = kInf;
    for (const auto& e : log) {
      least = std::min(least, e.cost);
      EXPECT_LE(plan.outcome.cost, e.cost) << "a cheaper strike was evaluated: " << str(e.point);
    }
    EXPECT_EQ(bits(plan.outcome.cost), bits(least));
    // ... and each recorded cost is that point's evaluation.
    for (std::size_t i = 0; i < log.size(); i += 17) {
      EXPECT_EQ(bits(problem.evaluate(log[i].point).cost), bits(log[i].cost)) << str(log[i].point);
    }
  }
}

TEST(StrikePlanner, RefinementNeverMakesThePlanWorse) {
  const StrikeModel model;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    PlanRequest request = case1_request(Preset::kDefault, seed);
    request.objectives = {{Quantity::kLandingSpeed, Goal::kMax, 0.5}};
    request.options.max_restarts = 0;  // the same single swarm in both
    request.options.refine_iterations = 0;
    const StrikePlan swarm_only = plan_strike(model, request);
    request.options.refine_iterations = 4;
    const StrikePlan refined = plan_strike(model, request);
    ASSERT_TRUE(refined.feasible) << refined.reason;
    EXPECT_LE(refined.outcome.cost, swarm_only.outcome.cost) << "seed " << seed;
    EXPECT_GE(refined.evaluations, swarm_only.evaluations);
    expect_same_outcome(refined.outcome, problem_for(model, request).evaluate(refined.strike));
    EXPECT_LT(refined.outcome.error, 0.01) << "seed " << seed;
  }
}

// ---------------------------------------------------------------------------------------------
// The predicted landing against the physics engine

void expect_prediction_matches_simulation(const StrikeModel& model, const PlanRequest& request,
                                          const char* name) {
  SCOPED_TRACE(name);
  const StrikePlan plan = plan_strike(model, request);
  ASSERT_TRUE(plan.feasible) << plan.reason;
  const double T = plan.strike[0];
  const Vec3 racket(plan.strike[1], plan.strike[2], plan.strike[3]);

  // Independently: the ball at T, the racket contact, the flight to the first event.
  const physics::LinearFlight incoming(model.flight, request.ball);
  const BallState before = incoming.state_at(T);
  const auto after = physics::racket_contact(before, racket, model.racket);
  ASSERT_TRUE(after.has_value());
  EXPECT_LT((before.position - plan.outcome.before.position).norm(), 1e-12);
  EXPECT_LT((after->velocity - plan.outcome.after.velocity).norm(), 1e-12);
  EXPECT_LT((after->spin - plan.outcome.after.spin).norm(), 1e-9);

  physics::SimulationParams params;
  params.model = physics::FlightModelKind::kPlanner;
  params.linear = model.flight;
  params.table = model.table;
  params.duration = 3.0;
  const physics::Trajectory traj = physics::simulate(*after, params);
  ASSERT_FALSE(traj.events.empty());
  const physics::TrajectoryEvent& first = traj.events.front();
  EXPECT_EQ(first.type, physics::TrajectoryEvent::Type::kBounce)
      << "first event: " << physics::to_string(first.type);
  EXPECT_TRUE(first.on_table);
  EXPECT_EQ(first.side, physics::Side::kOpponent);
  EXPECT_NEAR(first.state.position.x(), plan.outcome.landing.x(), 1e-9);
  EXPECT_NEAR(first.state.position.y(), plan.outcome.landing.y(), 1e-9);
  EXPECT_NEAR(first.time, plan.outcome.flight_time, 1e-9);
  // The simulator's samples agree on the apex too.
  std::vector<double> times;
  for (int i = 0; i <= 2000; ++i) times.push_back(first.time * i / 2000.0);
  double apex = -kInf;
  for (const auto& s : physics::sample(traj, params, times)) apex = std::max(apex, s.position.z());
  EXPECT_NEAR(apex, plan.outcome.max_height, 1e-5);
  EXPECT_GE(plan.outcome.max_height, apex - 1e-12);
}

TEST(StrikePlanner, PredictedLandingEqualsAnIndependentSimulation) {
  const StrikeModel model;
  PlanRequest request = case1_request(Preset::kDefault);
  expect_prediction_matches_simulation(model, request, "case 1, default, no terms");
  request.objectives = {{Quantity::kLandingSpeed, Goal::kMax, 0.5}};
  expect_prediction_matches_simulation(model, request, "case 1, default, landing_speed max");
  request = case1_request(Preset::kPaper, 5);
  request.objectives = {{Quantity::kSpinXY, Goal::kMax, 1.0}};
  expect_prediction_matches_simulation(model, request, "case 1, paper, spin_xy max");
  request = case1_request(Preset::kDefault, 2);
  request.ball = make_ball(Vec3(0.4, -0.6, 0.0), Vec3(-1.0, -3.0, 3.0), Vec3(-40.0, 5.0, 20.0));
  request.target = Vec2(0.5, 0.5);
  request.objectives = {{Quantity::kLandingVz, Goal::kMin, 0.01},
                        {Quantity::kLandingVy, Goal::kMax, 0.5}};
  expect_prediction_matches_simulation(model, request, "another ball, case 3 terms");
}

// ---------------------------------------------------------------------------------------------
// Objective terms move their quantity the right way

TEST(StrikeObjectives, MaxGivesAtLeastTheQuantityOfMin) {
  const StrikeModel model;
  for (int i = 0; i <= static_cast<int>(Quantity::kFlightTime); ++i) {
    const auto q = static_cast<Quantity>(i);
    for (const double weight : {0.05, 0.2, 1.0}) {
      PlanRequest request = case1_request(Preset::kDefault);
      request.objectives = {{q, Goal::kMax, weight}};
      const StrikePlan max_plan = plan_strike(model, request);
      request.objectives = {{q, Goal::kMin, weight}};
      const StrikePlan min_plan = plan_strike(model, request);
      ASSERT_TRUE(max_plan.feasible) << to_string(q) << " max: " << max_plan.reason;
      ASSERT_TRUE(min_plan.feasible) << to_string(q) << " min: " << min_plan.reason;
      const double hi = quantity_value(q, max_plan.outcome);
      const double lo = quantity_value(q, min_plan.outcome);
      EXPECT_GE(hi, lo) << to_string(q) << ", weight " << weight;
      // The term is what the cost says it is.
      EXPECT_NEAR(max_plan.outcome.terms, weight / std::max(hi, 1e-6), 1e-12 * (1 + weight / hi));
      EXPECT_NEAR(min_plan.outcome.terms, weight * lo, 1e-12);
      EXPECT_NEAR(max_plan.outcome.cost, max_plan.outcome.error + max_plan.outcome.terms, 1e-12);
    }
  }
}

TEST(StrikeObjectives, ControllableQuantitiesActuallyMove) {
  // For the quantities a strike can change a lot, max must beat min by a clear margin. spin_y is
  // not among them: the racket's normal is ŷ, so its friction impulse (in x, z) cannot change
  // ω_y; it stays the incoming 10 rad/s.
  const StrikeModel model;
  const Quantity movable[] = {Quantity::kLandingVy, Quantity::kLandingVz, Quantity::kSpin,
                              Quantity::kSpinX,     Quantity::kSpinZ,     Quantity::kSpinXY,
                              Quantity::kMaxHeight, Quantity::kNetClearance};
  for (const Quantity q : movable) {
    PlanRequest request = case1_request(Preset::kDefault);
    request.objectives = {{q, Goal::kMax, 0.2}};
    const double hi = quantity_value(q, plan_strike(model, request).outcome);
    request.objectives = {{q, Goal::kMin, 0.2}};
    const double lo = quantity_value(q, plan_strike(model, request).outcome);
    EXPECT_GT(hi, 1.1 * lo) << to_string(q);
  }
}

// The paper's case 1 claim: {landing_speed, max, 0.5} serves its objective (MODEL §6).
// KNOWN FAILURE with the working tree's default preset (20 × 20 swarm, constriction weights,
// refine_starts 3, max_restarts 3): for weights 0.05, 0.2 and 0.5 the plan is bit-identical to
// the plan without the term (T = 0.039444710934039923, landing speed 3.6774 m/s), so the term
// has no effect. The Gauss–Newton refinement (strike_planner.cpp, refine) drives only the
// landing residual and ends at the exact landing nearest its start, whatever the terms say.
TEST(StrikeObjectives, LandingSpeedMaxLandsFasterThanNoTerm) {
  const StrikeModel model;
  PlanRequest request = case1_request(Preset::kDefault);
  const StrikePlan none = plan_strike(model, request);
  request.objectives = {{Quantity::kLandingSpeed, Goal::kMax, 0.5}};
  const StrikePlan fast = plan_strike(model, request);
  ASSERT_TRUE(none.feasible && fast.feasible);
  EXPECT_GT(quantity_value(Quantity::kLandingSpeed, fast.outcome),
            quantity_value(Quantity::kLandingSpeed, none.outcome));
  EXPECT_LT(none.outcome.error, 0.01);
}

// ---------------------------------------------------------------------------------------------
// Feasibility rules and infeasible costs

TEST(StrikeRules, EachRuleIsReportedAndCostedByPolicy) {
  const StrikeModel model;
  const BallState ball = case1_ball();
  const StrikeProblem inf(model, ball, kCase1Target, {}, false, InfeasiblePolicy::kInfinity);
  const StrikeProblem ranked(model, ball, kCase1Target, {}, false, InfeasiblePolicy::kRanked);
  const double mid = 0.5 * (inf.window_begin() + inf.window_end());

  // A feasible strike (the planner's) to compare with.
  const StrikePlan plan = plan_strike(model, case1_request(Preset::kDefault));
  ASSERT_TRUE(plan.feasible);

  struct Case {
    const char* name;
    StrikeVector p = StrikeVector::Zero();
    Infeasibility why;
  };
  std::vector<Case> cases = {
      // Rule 1: at t = 0 the ball is on the table surface, below the workspace's floor; after
      // the window it is behind the robot's end.
      {"out of reach before", make_strike(0.0, 0.0, 1.0, 0.0), Infeasibility::kOutOfReach},
      {"out of reach after", make_strike(inf.window_end() + 0.05, 0.0, 1.0, 0.0),
       Infeasibility::kOutOfReach},
      // Rule 2: one component over 4 m/s.
      {"racket x too fast", make_strike(mid, 4.01, 1.0, 0.0), Infeasibility::kRacketTooFast},
      {"racket y too fast", make_strike(mid, 0.0, -4.5, 0.0), Infeasibility::kRacketTooFast},
      {"racket z too fast", make_strike(mid, 0.0, 1.0, -4.0001), Infeasibility::kRacketTooFast},
  };
  // Rule 4, the net: a weak, low strike. Searched for on a grid; checked against the simulator.
  bool found_net = false;
  for (double T = inf.window_begin(); T <= inf.window_end() && !found_net; T += 0.005) {
    for (double vy = -4.0; vy <= 4.0 && !found_net; vy += 0.25) {
      for (double vz = -4.0; vz <= 4.0 && !found_net; vz += 0.25) {
        const StrikeVector p = make_strike(T, 0.0, vy, vz);
        const StrikeOutcome o = inf.evaluate(p);
        if (o.infeasibility == Infeasibility::kNet) {
          found_net = true;
          cases.push_back({"net", p, Infeasibility::kNet});
          // The simulator agrees: the struck ball's first event is the net.
          physics::SimulationParams params;
          params.linear = model.flight;
          const auto traj = physics::simulate(o.after, params);
          ASSERT_FALSE(traj.events.empty());
          EXPECT_EQ(traj.events.front().type, physics::TrajectoryEvent::Type::kNet) << str(p);
          EXPECT_TRUE(o.crosses_net);
          EXPECT_LE(o.net_clearance, 0.0);
        }
      }
    }
  }
  EXPECT_TRUE(found_net) << "no strike into the net found on the grid";

  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const StrikeOutcome o = inf.evaluate(c.p);
    EXPECT_EQ(o.infeasibility, c.why) << to_string(o.infeasibility) << " for " << str(c.p);
    EXPECT_FALSE(o.feasible());
    EXPECT_GE(o.violation, 0.0);
    EXPECT_EQ(o.cost, kInf);
    EXPECT_EQ(inf.cost(c.p), kInf);
    const StrikeOutcome r = ranked.evaluate(c.p);
    EXPECT_EQ(r.infeasibility, c.why);
    EXPECT_TRUE(std::isfinite(r.cost));
    EXPECT_EQ(bits(ranked.cost(c.p)), bits(r.cost));
    EXPECT_GT(r.cost, 1e6 * std::max(1.0, plan.outcome.cost));
  }

  // Limits are inclusive: exactly 4 m/s is allowed.
  EXPECT_NE(inf.evaluate(make_strike(mid, 4.0, 1.0, 0.0)).infeasibility,
            Infeasibility::kRacketTooFast);
  EXPECT_NE(inf.evaluate(make_strike(mid, -4.0, -4.0, 4.0)).infeasibility,
            Infeasibility::kRacketTooFast);
}

TEST(StrikeRules, RacketRecedingFasterThanTheBallIsNotApproaching) {
  const StrikeModel model;
  // A slow ball (v_y = −2 m/s), so that a racket within 4 m/s can recede faster.
  const BallState ball = make_ball(Vec3(0.0, -0.4, 0.0), Vec3(0.0, -2.0, 3.0));
  const StrikeProblem inf(model, ball, Vec2(0.0, 0.8), {}, false, InfeasiblePolicy::kInfinity);
  const StrikeProblem ranked(model, ball, Vec2(0.0, 0.8), {}, false, InfeasiblePolicy::kRanked);
  ASSERT_TRUE(inf.has_window());
  const double T = 0.5 * (inf.window_begin() + inf.window_end());
  Vec3 v;
  inf.incoming().kinematics_at(T, nullptr, &v);
  ASSERT_GT(v.y(), -3.5);
  for (const double vyr : {v.y() - 0.5, v.y()}) {  // receding faster, and exactly as fast
    const StrikeVector p = make_strike(T, 0.0, vyr, 1.0);
    const StrikeOutcome o = inf.evaluate(p);
    EXPECT_EQ(o.infeasibility, Infeasibility::kNotApproaching) << str(p);
    EXPECT_EQ(o.cost, kInf);
    const double r = ranked.cost(p);
    EXPECT_TRUE(std::isfinite(r));
    EXPECT_GT(r, 1e6);
  }
  // Slightly slower than the ball: it does approach.
  EXPECT_NE(inf.evaluate(make_strike(T, 0.0, v.y() + 0.5, 1.0)).infeasibility,
            Infeasibility::kNotApproaching);
}

TEST(StrikeRules, RankedCostsRankEarlierRulesHigher) {
  const StrikeModel model;
  const StrikeProblem ranked(model, case1_ball(), kCase1Target, {}, false,
                             InfeasiblePolicy::kRanked);
  const StrikeProblem inf(model, case1_ball(), kCase1Target, {}, false,
                          InfeasiblePolicy::kInfinity);
  // Farthest from feasible first (MODEL §6 rules in order). Hitting the net and landing off the
  // opponent's half share one rank (one continuous violation for "does not land legally over
  // the net", strike.cpp), so they are not ordered against each other.
  const std::vector<std::vector<Infeasibility>> ranks = {
      {Infeasibility::kOutOfReach},
      {Infeasibility::kRacketTooFast},
      {Infeasibility::kNotApproaching},
      {Infeasibility::kNoLanding},
      {Infeasibility::kNet, Infeasibility::kIllegalLanding}};
  for (std::size_t i = 0; i < ranks.size(); ++i) {
    for (const Infeasibility why : ranks[i]) {
      EXPECT_EQ(inf.infeasible_cost(why, 1.0), kInf);
      EXPECT_TRUE(std::isfinite(ranked.infeasible_cost(why, 1e300)));
      // More violation costs more (within a rule).
      EXPECT_LT(ranked.infeasible_cost(why, 0.1), ranked.infeasible_cost(why, 0.2));
      for (std::size_t j = i + 1; j < ranks.size(); ++j) {
        for (const Infeasibility later : ranks[j]) {
          EXPECT_GT(ranked.infeasible_cost(why, 0.0), ranked.infeasible_cost(later, 1e300))
              << to_string(why) << " vs " << to_string(later);
        }
      }
    }
  }
  // Larger than any feasible cost seen on a grid over the whole box.
  const StrikeVector lo = ranked.lower(), hi = ranked.upper();
  double worst_feasible = 0.0;
  int feasible = 0;
  for (int a = 0; a <= 8; ++a) {
    for (int b = 0; b <= 8; ++b) {
      for (int c = 0; c <= 8; ++c) {
        for (int d = 0; d <= 8; ++d) {
          const StrikeVector p = make_strike(lo[0] + (hi[0] - lo[0]) * a / 8, lo[1] + (hi[1] - lo[1]) * b / 8,
                               lo[2] + (hi[2] - lo[2]) * c / 8, lo[3] + (hi[3] - lo[3]) * d / 8);
          const StrikeOutcome o = ranked.evaluate(p);
          if (o.feasible()) {
            ++feasible;
            worst_feasible = std::max(worst_feasible, o.cost);
          }
        }
      }
    }
  }
  ASSERT_GT(feasible, 0);
  EXPECT_GT(ranked.infeasible_cost(Infeasibility::kIllegalLanding, 0.0), worst_feasible);
}

TEST(StrikeRules, IllegalLandingOnlyWhenTheTargetIsInvalid) {
  const StrikeModel model;
  const BallState ball = case1_ball();
  const StrikeProblem free_landing(model, ball, Vec2(0.0, 2.0), {}, false,
                                   InfeasiblePolicy::kInfinity);
  const StrikeProblem legal_only(model, ball, Vec2(0.0, 2.0), {}, true,
                                 InfeasiblePolicy::kInfinity);
  // Find a strike that lands long (off the far end) and clears the net.
  bool found = false;
  for (double vy = 4.0; vy >= 0.0 && !found; vy -= 0.25) {
    for (double vz = 4.0; vz >= -4.0 && !found; vz -= 0.25) {
      const StrikeVector p = make_strike(0.5 * (free_landing.window_begin() + free_landing.window_end()), 0.0,
                           vy, vz);
      const StrikeOutcome o = free_landing.evaluate(p);
      if (o.feasible() && o.landing.y() > model.table.half_length()) {
        found = true;
        EXPECT_EQ(legal_only.evaluate(p).infeasibility, Infeasibility::kIllegalLanding) << str(p);
      }
    }
  }
  EXPECT_TRUE(found) << "no long landing found";
}

// ---------------------------------------------------------------------------------------------
// Invalid targets

TEST(StrikeTargets, TargetOnTheNetGivesTheClosestLegalLanding) {
  const StrikeModel model;
  EXPECT_FALSE(target_is_valid(model.table, Vec2(0.0, 0.0)));
  EXPECT_FALSE(target_is_valid(model.table, Vec2(0.0, 2.0)));
  EXPECT_FALSE(target_is_valid(model.table, Vec2(0.0, -0.5)));
  EXPECT_TRUE(target_is_valid(model.table, Vec2(0.0, 1.37)));
  EXPECT_TRUE(target_is_valid(model.table, Vec2(0.7625, 0.01)));
  for (const Preset preset : {Preset::kPaper, Preset::kDefault}) {
    SCOPED_TRACE(preset == Preset::kPaper ? "paper" : "default");
    PlanRequest request = case1_request(preset);
    request.target = Vec2(0.0, 0.0);  // Table I's last row
    const StrikePlan plan = plan_strike(model, request);
    EXPECT_FALSE(plan.target_valid);
    ASSERT_TRUE(plan.feasible) << plan.reason;
    EXPECT_TRUE(plan.reason.empty());
    const Vec2 l = plan.outcome.landing;
    EXPECT_TRUE(model.table.on_opponent_half(l.x(), l.y())) << l.transpose();
    EXPECT_GT(l.y(), 0.0);
    EXPECT_LT(l.y(), 0.6) << "not close to the net";
  }
}

TEST(StrikeTargets, TargetOffTheTableGivesALegalLanding) {
  const StrikeModel model;
  for (const Vec2& target : {Vec2(0.0, 2.0), Vec2(1.5, 0.8), Vec2(0.0, -0.8)}) {
    PlanRequest request = case1_request(Preset::kDefault);
    request.target = target;
    const StrikePlan plan = plan_strike(model, request);
    EXPECT_FALSE(plan.target_valid) << target.transpose();
    ASSERT_TRUE(plan.feasible) << plan.reason;
    const Vec2 l = plan.outcome.landing;
    EXPECT_TRUE(model.table.on_opponent_half(l.x(), l.y()))
        << "target " << target.transpose() << " landing " << l.transpose();
  }
  // A valid target is reported valid.
  const StrikePlan ok = plan_strike(model, case1_request(Preset::kDefault));
  EXPECT_TRUE(ok.target_valid);
}

// ---------------------------------------------------------------------------------------------
// Balls that never come within reach

TEST(StrikeReach, BallThatNeverEntersTheWorkspaceIsInfeasibleWithAReason) {
  const StrikeModel model;
  const BallState balls[] = {
      // Leaves the workspace low, across the robot's end, without rising 5 cm.
      make_ball(Vec3(0.0, -1.3, 0.0), Vec3(0.0, -7.0, 1.0)),
      // On the robot's half, moving fast downward: it meets the table at once.
      make_ball(Vec3(0.0, -0.5, 0.03), Vec3(0.0, -1.0, -5.0)),
      // Far outside, moving away.
      make_ball(Vec3(5.0, -1.0, 0.3), Vec3(3.0, 0.0, 1.0)),
  };
  for (const BallState& ball : balls) {
    for (const Preset preset : {Preset::kPaper, Preset::kDefault}) {
      PlanRequest request;
      request.ball = ball;
      request.target = Vec2(0.0, 0.8);
      request.options = preset_options(preset);
      StrikePlan plan;
      EXPECT_NO_THROW(plan = plan_strike(model, request));
      EXPECT_FALSE(plan.feasible) << ball.position.transpose();
      EXPECT_FALSE(plan.reason.empty());
      EXPECT_NE(plan.reason.find("reach"), std::string::npos) << plan.reason;
      EXPECT_EQ(plan.outcome.infeasibility, Infeasibility::kOutOfReach);
    }
  }
}

}  // namespace
}  // namespace pingpong::planner
