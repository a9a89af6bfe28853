// The planner with the wrist robot (MODEL §8, issue 15): the tilted contact against hand-derived
// values, the search box, wrist strikes re-flown by an independent simulation (RK4 of MODEL §2
// and MODEL §4's contact written out again here), reach on held-out balls against the paper's
// robot, rule 5 naming the wrist's axes, the motion, compensation, serve, sensitivity and a
// replan's local plan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "bench/suite.hpp"
#include "engine/physics/contact.hpp"
#include "engine/planner/compensation.hpp"
#include "engine/planner/strike_planner.hpp"

namespace pingpong::planner {
namespace {

constexpr double kDeg = robot::kDegree;

StrikeModel wrist_model() { return with_robot(StrikeModel{}, robot::wrist_robot()); }

TEST(WristContact, TiltedFaceHandValues) {
  // v = (0, −5, 0), no spin, the racket at rest, ψ = 30°: n = (1/2, √3/2, 0), w·n = −5√3/2.
  physics::BallState ball;
  ball.velocity = Vec3(0.0, -5.0, 0.0);
  physics::ContactParams frictionless = physics::kRacketContact;
  frictionless.friction = 0.0;
  const Vec3 n = robot::racket_normal(30 * kDeg, 0.0);
  // Frictionless: v' = v − (1 + e)(v·n) n = (1.8 · 5√3/2 · 1/2, −5 + 1.8 · 5√3/2 · √3/2, 0).
  auto out = physics::apply_contact(ball, n, Vec3::Zero(), frictionless);
  ASSERT_TRUE(out.has_value());
  EXPECT_NEAR(out->velocity.x(), 1.8 * 5.0 * std::sqrt(3.0) / 4.0, 1e-12);
  EXPECT_NEAR(out->velocity.y(), 1.75, 1e-12);
  EXPECT_NEAR(out->velocity.z(), 0.0, 1e-12);
  EXPECT_EQ(out->spin, Vec3::Zero());
  // μ = 0.2: slip = w − (w·n)n = (5√3/4, −5/4, 0), |slip| = 2.5; μΔvn = 1.559 > (2/5)·2.5 = 1:
  // the cap, Δvt = −slip/|slip| = (−√3/2, 1/2, 0); ω' = (3/(2r)) (−n × Δvt) = (0, 0, −75).
  out = physics::apply_contact(ball, n, Vec3::Zero(), physics::kRacketContact);
  ASSERT_TRUE(out.has_value());
  EXPECT_NEAR(out->velocity.x(), 1.8 * 5.0 * std::sqrt(3.0) / 4.0 - std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_NEAR(out->velocity.y(), 2.25, 1e-12);
  EXPECT_NEAR(out->velocity.z(), 0.0, 1e-12);
  EXPECT_NEAR(out->spin.x(), 0.0, 1e-12);
  EXPECT_NEAR(out->spin.y(), 0.0, 1e-12);
  EXPECT_NEAR(out->spin.z(), -75.0, 1e-9);
  // Pitch 30° up, frictionless: the ball leaves upwards, v' = (0, 1.75, 1.8 · 5√3/2 · 1/2).
  out = physics::apply_contact(ball, robot::racket_normal(0.0, 30 * kDeg), Vec3::Zero(),
                               frictionless);
  ASSERT_TRUE(out.has_value());
  EXPECT_NEAR(out->velocity.y(), 1.75, 1e-12);
  EXPECT_NEAR(out->velocity.z(), 1.8 * 5.0 * std::sqrt(3.0) / 4.0, 1e-12);
}

TEST(WristProblem, SearchBoxAndTheStrikesContact) {
  const StrikeModel model = wrist_model();
  physics::BallState ball;
  ball.position = Vec3(0.1, -0.5, 0.0);
  ball.velocity = Vec3(-0.3, -4.5, 3.0);
  ball.spin = Vec3(20.0, -5.0, 10.0);
  const StrikeProblem problem(model, ball, Vec2(0.5, 1.0), {}, true, InfeasiblePolicy::kRanked);
  EXPECT_EQ(problem.dims(), 6);
  EXPECT_NEAR(problem.lower()[4], -30 * kDeg, 1e-15);
  EXPECT_NEAR(problem.upper()[5], 30 * kDeg, 1e-15);
  const StrikeProblem paper(StrikeModel{}, ball, Vec2(0.5, 1.0), {}, true,
                            InfeasiblePolicy::kRanked);
  EXPECT_EQ(paper.dims(), 4);
  EXPECT_EQ(paper.lower()[4], 0.0);
  EXPECT_EQ(paper.upper()[5], 0.0);
  // The outcome's post-strike state is MODEL §4 with n(ψ, θ) and u = v_r at the ball at T.
  const double T = 0.5 * (problem.window_begin() + problem.window_end());
  const StrikeVector p = make_strike(T, Vec3(0.3, 1.5, 0.8), 12 * kDeg, -8 * kDeg);
  const StrikeOutcome o = problem.evaluate(p);
  const Vec3 n = robot::racket_normal(12 * kDeg, -8 * kDeg);
  EXPECT_NEAR((o.normal - n).norm(), 0.0, 1e-15);
  const auto expected = physics::apply_contact(o.before, n, strike_velocity(p), model.racket);
  ASSERT_TRUE(expected.has_value());
  EXPECT_NEAR((o.after.velocity - expected->velocity).norm(), 0.0, 1e-12);
  EXPECT_NEAR((o.after.spin - expected->spin).norm(), 0.0, 1e-12);
  // Angles past the travel are the robot's limit, named.
  const StrikeOutcome past = problem.evaluate(make_strike(T, Vec3(0.3, 1.5, 0.8), 0.0, 31 * kDeg));
  EXPECT_EQ(past.infeasibility, Infeasibility::kRobotLimit);
  EXPECT_EQ(past.robot.axis, robot::kPitchAxis);
  // Rule 3 on the tilted face: (v − v_r)·n ≥ 0 with n = n(30°, 0) although v_y − v_yr < 0.
  const StrikeOutcome away =
      problem.evaluate(make_strike(T, Vec3(-4.0, -4.0, 0.0), 30 * kDeg, 0.0));
  EXPECT_EQ(away.infeasibility, Infeasibility::kNotApproaching);
  EXPECT_LT(away.before.velocity.y() - (-4.0), 0.0);
}

// An independent re-flight: RK4 (1e-4 s) of dv/dt = −Kv v + km ω×v − g ẑ and MODEL §4's contact.
struct Flown {
  bool lands = false;
  Vec2 landing = Vec2::Zero();
  bool net = false;
};

Vec3 accel(const physics::LinearFlightParams& f, const Vec3& v, const Vec3& w) {
  return -f.kv * v + f.km * w.cross(v) - Vec3(0.0, 0.0, f.g);
}

void rk4(const physics::LinearFlightParams& f, const Vec3& w, double h, Vec3* p, Vec3* v) {
  const Vec3 k1v = accel(f, *v, w), k1p = *v;
  const Vec3 k2v = accel(f, *v + 0.5 * h * k1v, w), k2p = *v + 0.5 * h * k1v;
  const Vec3 k3v = accel(f, *v + 0.5 * h * k2v, w), k3p = *v + 0.5 * h * k2v;
  const Vec3 k4v = accel(f, *v + h * k3v, w), k4p = *v + h * k3v;
  *p += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
  *v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

Flown refly(const StrikeModel& model, const physics::BallState& ball, const StrikeVector& p) {
  Flown out;
  const double h = 1e-4;
  Vec3 pos = ball.position, vel = ball.velocity;
  const auto steps = static_cast<long>(std::floor(p[0] / h));
  for (long k = 0; k < steps; ++k) rk4(model.flight, ball.spin, h, &pos, &vel);
  rk4(model.flight, ball.spin, p[0] - static_cast<double>(steps) * h, &pos, &vel);
  // MODEL §4 written out: relative velocity, normal impulse, capped friction, spin change.
  const Vec3 n = robot::racket_normal(p[4], p[5]);
  const Vec3 u = strike_velocity(p);
  const double e = model.racket.restitution, mu = model.racket.friction, r = 0.02;
  const Vec3 w = vel - u;
  const double wn = w.dot(n);
  if (!(wn < 0.0)) return out;
  const double dvn = -(1.0 + e) * wn;
  const Vec3 slip = (w - wn * n) + ball.spin.cross(-r * n);
  Vec3 dvt = Vec3::Zero();
  if (slip.norm() > 0.0) dvt = -std::min(mu * dvn, 0.4 * slip.norm()) * slip.normalized();
  vel = vel + dvn * n + dvt;
  const Vec3 spin = ball.spin + (1.5 / r) * (-n).cross(dvt);
  for (double t = 0.0; t < 3.0; t += h) {
    const Vec3 before = pos;
    rk4(model.flight, spin, h, &pos, &vel);
    if (before.y() < 0.0 && pos.y() >= 0.0) {
      const double s = -before.y() / (pos.y() - before.y());
      const Vec3 at = before + s * (pos - before);
      if (std::abs(at.x()) <= 0.9125 && at.z() <= 0.1525) {
        out.net = true;
        return out;
      }
    }
    if (pos.z() <= 0.0) {
      const double s = before.z() / (before.z() - pos.z());
      out.landing = (before + s * (pos - before)).head<2>();
      out.lands = true;
      return out;
    }
  }
  return out;
}

TEST(WristPlanner, StrikesReflownIndependentlyAndLegal) {
  const StrikeModel model = wrist_model();
  const auto suite = bench::make_suite(30, 4242);
  int feasible = 0;
  for (const auto& c : suite) {
    PlanRequest r;
    r.ball = c.ball;
    r.target = c.target;
    r.options.seed = 11;
    const StrikePlan plan = plan_strike(model, r);
    if (!plan.feasible) continue;
    ++feasible;
    const StrikeVector& p = plan.strike;
    // Every rule of MODEL §8.
    EXPECT_TRUE(model.robot.workspace.contains(plan.outcome.before.position));
    EXPECT_LE(strike_velocity(p).cwiseAbs().maxCoeff(), 4.0);
    EXPECT_LE(std::abs(p[4]), 30 * kDeg + 1e-12);
    EXPECT_LE(std::abs(p[5]), 30 * kDeg + 1e-12);
    EXPECT_LT((plan.outcome.before.velocity - strike_velocity(p)).dot(plan.outcome.normal), 0.0);
    EXPECT_TRUE(model.table.on_opponent_half(plan.outcome.landing.x(), plan.outcome.landing.y()));
    const Flown f = refly(model, c.ball, p);
    ASSERT_TRUE(f.lands) << "net " << f.net;
    EXPECT_LT((f.landing - plan.outcome.landing).norm(), 1e-3)
        << f.landing.transpose() << " vs " << plan.outcome.landing.transpose();
  }
  EXPECT_GE(feasible, 27);
}

TEST(WristPlanner, ReachesNinetyPercentOfUniformTargetsAndTwiceThePaper) {
  // Held-out balls (a seed no benchmark or tuning used), uniform targets on the opponent's half.
  const auto suite = bench::make_suite(80, 99173);
  int wrist_hits = 0, paper_hits = 0, windowed = 0;
  for (const auto& c : suite) {
    PlanRequest r;
    r.ball = c.ball;
    r.target = c.target;
    r.options.seed = 5;
    const StrikePlan w = plan_strike(wrist_model(), r);
    const StrikePlan pp = plan_strike(StrikeModel{}, r);
    if (w.window_end > w.window_begin) ++windowed;
    if (w.feasible && w.outcome.error <= 0.01) ++wrist_hits;
    if (pp.feasible && pp.outcome.error <= 0.01) ++paper_hits;
  }
  EXPECT_GE(wrist_hits, (9 * windowed + 9) / 10) << wrist_hits << " of " << windowed;
  EXPECT_GE(wrist_hits, 2 * paper_hits) << wrist_hits << " vs paper " << paper_hits;
}

TEST(WristPlanner, RobotStartMotionAndNamedLimit) {
  const StrikeModel model = wrist_model();
  const auto c = bench::make_suite(3, 31)[1];
  PlanRequest r;
  r.ball = c.ball;
  r.target = Vec2(0.6, 1.2);
  RobotStart start;
  start.racket.position = model.robot.ready;
  start.lead_time = 0.3;
  r.robot = start;
  const StrikePlan plan = plan_strike(model, r);
  ASSERT_TRUE(plan.feasible) << plan.reason;
  ASSERT_TRUE(plan.motion.has_value());
  EXPECT_TRUE(plan.motion->has_wrist);
  EXPECT_TRUE(robot::check_motion(model.robot, *plan.motion).feasible);
  Vec2 at_strike;
  plan.motion->angles_at(plan.motion->strike_time, &at_strike, nullptr);
  EXPECT_NEAR((at_strike - strike_angles(plan.strike)).norm(), 0.0, 1e-12);
  // The wrist now past its travel: refused at once, naming the axis.
  r.robot->racket.angles = Vec2(0.0, -40 * kDeg);
  const StrikePlan refused = plan_strike(model, r);
  EXPECT_FALSE(refused.feasible);
  EXPECT_EQ(refused.outcome.robot.axis, robot::kPitchAxis);
  EXPECT_NE(refused.reason.find("pitch"), std::string::npos) << refused.reason;
}

TEST(WristPlanner, DeterministicWarmStartCompensationServeSensitivity) {
  const StrikeModel model = wrist_model();
  const auto c = bench::make_suite(4, 808)[2];
  PlanRequest r;
  r.ball = c.ball;
  r.target = Vec2(-0.5, 0.9);
  r.options.seed = 21;
  const StrikePlan a = plan_strike(model, r), b = plan_strike(model, r);
  ASSERT_TRUE(a.feasible) << a.reason;
  EXPECT_EQ(a.strike, b.strike);  // the same seed, the same plan, bit for bit
  // A warm start from the plan keeps (at least) its cost.
  PlanRequest warm = r;
  warm.warm_start = a.strike;
  warm.options.seed = 22;
  EXPECT_LE(plan_strike(model, warm).outcome.cost, a.outcome.cost + 1e-12);
  // Compensation: the world's landing of the corrected strike near the target.
  PlanRequest comp = r;
  comp.options.compensate = true;
  const StrikePlan cp = plan_strike(model, comp);
  ASSERT_TRUE(cp.feasible);
  ASSERT_TRUE(cp.compensation.has_value());
  EXPECT_TRUE(cp.compensation->world.lands);
  EXPECT_LT(cp.compensation->world.error, 0.01);
  const WorldPrediction again = predict_world(model, r.ball, cp.compensation->strike, r.target);
  EXPECT_NEAR((again.landing - cp.compensation->world.landing).norm(), 0.0, 1e-12);
  // Serve: the robot's toss, first bounce on its own half, then the target.
  PlanRequest serve;
  serve.ball.position = Vec3(0.0, -1.5, 0.3);
  serve.ball.velocity = Vec3(0.0, 0.0, 1.4);
  serve.target = Vec2(0.5, 1.0);
  serve.options.serve = true;
  const StrikePlan sp = plan_strike(model, serve);
  EXPECT_TRUE(sp.feasible) << sp.reason;
  if (sp.feasible) {
    EXPECT_LT(sp.outcome.error, 0.02);
  }
  // Sensitivity counts the angles' σ: zero angle errors give a smaller spread for the same strike.
  const std::vector<Objective> sens{{Quantity::kSensitivity, Goal::kMin, 1.0}};
  const StrikeProblem with(model, r.ball, r.target, sens, true, InfeasiblePolicy::kRanked);
  StrikeModel quiet = model;
  quiet.sensitivity_sigma[4] = quiet.sensitivity_sigma[5] = 0.0;
  const StrikeProblem without(quiet, r.ball, r.target, sens, true, InfeasiblePolicy::kRanked);
  EXPECT_GT(with.evaluate(a.strike).sensitivity, without.evaluate(a.strike).sensitivity);
}

// The refinement with the flights' tangents differences the terms only along the landing's null
// space (dims − 2 directions in the free components): the robustness term must still fall. On
// these 12 balls the refined strike is less sensitive than the swarm's best in all 12; with the
// null-space step's sign flipped (the Gauss–Newton part alone moves the strike), in none.
TEST(WristPlanner, TheRefinementTradesTheSensitivityAlongTheLandingsNullSpace) {
  const StrikeModel model = wrist_model();
  const auto suite = bench::make_suite(12, 5150);
  int compared = 0, lowered = 0;
  for (const auto& c : suite) {
    PlanRequest r;
    r.ball = c.ball;
    r.target = Vec2(0.3 * c.target.x(), 0.5 + 0.5 * (c.target.y() - 0.5));  // mostly reachable
    r.options.robustness = 1.0;
    r.options.max_restarts = 0;  // the same single swarm in both
    r.options.refine_starts = 1;
    r.options.seed = 41;
    r.options.refine_iterations = 0;
    const StrikePlan swarm_only = plan_strike(model, r);
    r.options.refine_iterations = 4;
    const StrikePlan refined = plan_strike(model, r);
    if (!swarm_only.feasible) continue;
    ++compared;
    ASSERT_TRUE(refined.feasible) << refined.reason;
    EXPECT_LE(refined.outcome.cost, swarm_only.outcome.cost);
    if (refined.outcome.sensitivity < swarm_only.outcome.sensitivity) ++lowered;
  }
  EXPECT_GE(compared, 10);
  EXPECT_GE(lowered, compared - 1) << lowered << " of " << compared;
}

// A first plan as a match makes it: compensated, with the robot's robustness term.
PlanRequest compensated_request(const physics::BallState& ball, const Vec2& target) {
  PlanRequest r;
  r.ball = ball;
  r.target = target;
  r.options.compensate = true;
  r.options.robustness = 1.0;
  r.options.seed = 31;
  return r;
}

// A replan as a match makes it, warm-started from the first plan of ball i of `suite` (every
// other ball aimed at a far corner, mostly out of the wrist's reach); none when that first plan
// is infeasible.
std::optional<PlanRequest> far_corner_replan(const StrikeModel& model,
                                             const std::vector<bench::SuiteCase>& suite,
                                             std::size_t i) {
  PlanRequest r = compensated_request(suite[i].ball, i % 2 == 0 ? suite[i].target : Vec2(0.7, 1.3));
  const StrikePlan first = plan_strike(model, r);
  if (!first.feasible) return std::nullopt;
  r.warm_start = first.strike;
  r.options.seed = 32;
  return r;
}

// local_first, a replan's shortcut: the warm start alone corrected (in the world directly, else
// refined and compensated), kept when it lands within restart_tolerance; else the full plan,
// which takes the warm start as the local plan refined it (not refining it again). After a
// local plan that found nothing feasible, that is the same strike, bit for bit, as the full plan
// alone. After one that was feasible but landed too far, its strike is still a candidate but no
// bar for the restarts' gain (it is known to miss): the same swarms, stopped no sooner.
TEST(WristPlanner, LocalFirstKeepsACloseCorrectionElsePlansInFullFromTheSameRefinedWarmStart) {
  const StrikeModel model = wrist_model();
  const auto suite = bench::make_suite(12, 909);
  int kept = 0, escalated = 0;
  for (std::size_t i = 0; i < suite.size(); ++i) {
    const auto replan = far_corner_replan(model, suite, i);
    if (!replan) continue;
    const PlanRequest& r = *replan;
    const PlanRequest& full = *replan;
    PlanRequest local = full;
    local.options.local_first = true;
    // The same local plan kept whenever it is feasible: tells the two kinds of escalation apart.
    PlanRequest probe = local;
    probe.options.local_tolerance = std::numeric_limits<double>::infinity();
    const StrikePlan a = plan_strike(model, local), b = plan_strike(model, full);
    ASSERT_TRUE(a.compensation.has_value());
    const double error = a.compensation->world.lands ? a.compensation->world.error : a.outcome.error;
    const long swarm = static_cast<long>(r.options.swarm) * (r.options.iterations + 1);
    if (a.evaluations < swarm) {
      ++kept;  // no swarm ran: the correction alone, feasible and within the tolerance
      EXPECT_TRUE(a.feasible) << "ball " << i;
      EXPECT_LE(error, local.options.restart_tolerance) << "ball " << i;
      continue;
    }
    ++escalated;  // the full plan, from the warm start as the local plan refined it
    const StrikePlan p = plan_strike(model, probe);
    if (p.evaluations >= swarm) {  // the local plan found nothing feasible
      EXPECT_EQ(a.strike, b.strike) << "ball " << i;
      EXPECT_EQ(a.feasible, b.feasible) << "ball " << i;
    }
    EXPECT_GE(a.evaluations, b.evaluations) << "ball " << i;  // the local plan's counted too
  }
  EXPECT_GT(kept, 0);
  EXPECT_GT(escalated, 0);
}

// local_tolerance +∞ (how matches replan): a feasible correction is kept however far it lands
// from the target, so a target out of reach costs no full search; the full plan runs only when
// the correction finds nothing feasible, and is then the full plan alone, bit for bit.
TEST(WristPlanner, AnInfiniteLocalToleranceKeepsEveryFeasibleCorrection) {
  const StrikeModel model = wrist_model();
  const auto suite = bench::make_suite(12, 909);
  int kept_beyond = 0, compared = 0;
  for (std::size_t i = 0; i < suite.size(); ++i) {
    const auto replan = far_corner_replan(model, suite, i);
    if (!replan) continue;
    const PlanRequest& r = *replan;
    const PlanRequest& full = *replan;
    PlanRequest bounded = full;
    bounded.options.local_first = true;
    PlanRequest unbounded = bounded;
    unbounded.options.local_tolerance = std::numeric_limits<double>::infinity();
    const StrikePlan a = plan_strike(model, unbounded), b = plan_strike(model, bounded);
    const long swarm = static_cast<long>(r.options.swarm) * (r.options.iterations + 1);
    ++compared;
    if (a.evaluations < b.evaluations) {
      // Kept here, searched in full by the bounded plan (the local plan's evaluations and at
      // least a swarm's more): a feasible correction beyond the tolerance.
      ++kept_beyond;
      EXPECT_TRUE(a.feasible) << "ball " << i;
      ASSERT_TRUE(a.compensation.has_value()) << "ball " << i;
      const double error =
          a.compensation->world.lands ? a.compensation->world.error : a.outcome.error;
      EXPECT_GT(error, bounded.options.local_tolerance) << "ball " << i;
      EXPECT_GE(b.evaluations - a.evaluations, swarm) << "ball " << i;
    } else {
      // Kept by both (within the tolerance) or escalated by both (nothing feasible locally):
      // the same plan.
      EXPECT_EQ(a.strike, b.strike) << "ball " << i;
      EXPECT_EQ(a.feasible, b.feasible) << "ball " << i;
      EXPECT_EQ(a.evaluations, b.evaluations) << "ball " << i;
    }
  }
  EXPECT_GT(compared, 6);
  EXPECT_GT(kept_beyond, 0);
}

// A replan's usual case: the estimate has moved a little since the last plan, whose strike is
// compensated (corrected for the world's model). The local plan corrects that strike in the world
// from where it is (it does not refine it on the linear model first, which undid the
// compensation): what it started from is the warm start itself, its world landing is within the
// tolerance, and it takes a few linear evaluations instead of a refinement's dozens.
TEST(WristPlanner, ALocalPlanCorrectsACompensatedWarmStartInTheWorldDirectly) {
  const StrikeModel model = wrist_model();
  const auto suite = bench::make_suite(12, 4242);
  int direct = 0, tried = 0;
  for (std::size_t i = 0; i < suite.size(); ++i) {
    const PlanRequest r = compensated_request(suite[i].ball, suite[i].target);
    const StrikePlan first = plan_strike(model, r);
    if (!first.feasible || !first.compensation || !first.compensation->world.lands ||
        first.compensation->world.error > r.options.restart_tolerance) {
      continue;
    }
    ++tried;
    PlanRequest local = r;
    local.ball.position += Vec3(0.002, -0.001, 0.001);  // the estimate moved by a few mm
    local.ball.velocity += Vec3(0.01, 0.02, -0.01);
    local.warm_start = first.strike;
    local.options.local_first = true;
    local.options.seed = 32;
    const StrikePlan a = plan_strike(model, local);
    ASSERT_TRUE(a.feasible) << "ball " << i;
    ASSERT_TRUE(a.compensation.has_value()) << "ball " << i;
    ASSERT_TRUE(a.compensation->world.lands) << "ball " << i;
    EXPECT_LE(a.compensation->world.error, local.options.restart_tolerance) << "ball " << i;
    const WorldPrediction from_warm = predict_world(model, local.ball, first.strike, r.target);
    if (a.compensation->uncorrected.landing != from_warm.landing) continue;  // not direct
    ++direct;
    EXPECT_LE(a.evaluations, local.options.compensate_iterations + 1) << "ball " << i;
    // The world's landing as the plan says, re-predicted for the strike it returns.
    const WorldPrediction w = predict_world(model, local.ball, a.strike, r.target);
    EXPECT_NEAR((w.landing - a.compensation->world.landing).norm(), 0.0, 1e-9) << "ball " << i;
    EXPECT_EQ(a.outcome.infeasibility, Infeasibility::kNone) << "ball " << i;
  }
  ASSERT_GT(tried, 6);
  EXPECT_GE(direct, tried - 1) << "of " << tried;
}
}  // namespace
}  // namespace pingpong::planner
