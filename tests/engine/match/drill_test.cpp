// Training drills (issue 6): a programmed session is played ball by ball, deterministically, and
// its results add up.
#include <gtest/gtest.h>

#include "engine/match/drill.hpp"
#include "engine/match/match.hpp"
#include "engine/physics/simulator.hpp"

namespace pingpong::match {
namespace {

// A fixed-target strategy: the middle of the opponent's half, deep.
class MiddleDeep : public ShotChooser {
 public:
  ShotIntent choose(const RallyContext&, Rng&) const override {
    ShotIntent intent;
    intent.target = Vec2(0.0, 0.9);
    return intent;
  }
};

DrillConfig easy_drill(std::uint64_t seed) {
  DrillConfig c;
  c.seed = seed;
  c.drill.name = "forehand-backhand";
  DrillBall forehand;
  forehand.placement = Vec2(0.35, -0.9);
  forehand.placement_spread = Vec2(0.05, 0.05);
  forehand.speed = 5.5;
  forehand.spin = SpinKind::kTopspin;
  forehand.spin_amount = 30.0;
  forehand.repeat = 4;
  DrillBall backhand = forehand;
  backhand.placement = Vec2(-0.35, -0.9);
  backhand.spin = SpinKind::kBackspin;
  backhand.repeat = 3;
  c.drill.balls = {forehand, backhand};
  c.robot.planner = planner::preset_options(planner::Preset::kPaper);  // fast tests
  c.robot.planner.refine_iterations = 4;
  c.robot.planner.infeasible = planner::InfeasiblePolicy::kRanked;
  c.robot.planner.require_legal_landing = true;
  return c;
}

TEST(Drill, PlaysEveryProgrammedBallAndTheResultsAddUp) {
  const MiddleDeep strategy;
  const DrillResult r = run_drill(easy_drill(5), strategy);
  ASSERT_EQ(r.records.size(), 7u);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(r.records[static_cast<std::size_t>(i)].index, i);
    EXPECT_EQ(r.records[static_cast<std::size_t>(i)].ball, i < 4 ? 0 : 1);
  }
  EXPECT_DOUBLE_EQ(r.records[4].time, 4 * 1.5);
  int fed = 0, returned = 0, mapped = 0;
  for (const auto& rec : r.records) {
    fed += rec.fed;
    returned += rec.returned;
    if (rec.returned) {
      EXPECT_GT(rec.landing.y(), 0.0);
    } else if (rec.fed) {
      EXPECT_FALSE(rec.reason.empty()) << "ball " << rec.index;
    }
  }
  for (const auto& row : r.landing_map) {
    for (int n : row) mapped += n;
  }
  EXPECT_EQ(fed, r.fed);
  EXPECT_EQ(returned, r.returned);
  EXPECT_EQ(mapped, r.returned);
  EXPECT_EQ(r.fed, 7);  // easy balls: the feeder plays them all
  EXPECT_GE(r.returned, 5) << "an easy drill is mostly returned";
  EXPECT_NEAR(r.return_rate, static_cast<double>(r.returned) / r.fed, 1e-12);
  EXPECT_LE(r.median_error, r.p90_error);
}

TEST(Drill, ReplaysFromItsSeed) {
  const MiddleDeep strategy;
  const DrillResult a = run_drill(easy_drill(9), strategy);
  const DrillResult b = run_drill(easy_drill(9), strategy);
  const DrillResult c = run_drill(easy_drill(10), strategy);
  ASSERT_EQ(a.records.size(), b.records.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    EXPECT_EQ(a.records[i].landing, b.records[i].landing);
    EXPECT_EQ(a.records[i].aim.bounce_point, b.records[i].aim.bounce_point);
    differs |= a.records[i].aim.bounce_point != c.records[i].aim.bounce_point;
  }
  EXPECT_TRUE(differs);
}

TEST(Drill, InvalidDrillsNameTheField) {
  Drill d;
  EXPECT_EQ(validate(d), "balls: at least one ball is needed");
  d.balls.push_back(DrillBall{});
  EXPECT_EQ(validate(d), "");
  d.balls[0].repeat = 0;
  EXPECT_EQ(validate(d).rfind("balls[0].repeat", 0), 0u);
  d.balls[0].repeat = 1;
  d.balls[0].placement = Vec2(0.0, 0.5);
  EXPECT_EQ(validate(d).rfind("balls[0].placement", 0), 0u);
  d.balls[0].placement = Vec2(0.0, -0.5);
  d.feeder = Vec3(0.0, 0.5, 0.3);
  EXPECT_EQ(validate(d).rfind("feeder", 0), 0u);
}

}  // namespace
}  // namespace pingpong::match

namespace pingpong::match {
namespace {

// The robot's two observations (issue 5): it plans at the sender's strike from a predicted
// bounce and starts moving, then replans at the bounce from the racket's state on that motion.
TEST(TwoObservations, PlansAtTheStrikeThenReplansFromTheMovingRacket) {
  const physics::TableParams table;
  const planner::StrikeModel model;
  const ShotAim aim{Vec2(0.2, -0.8), 6.0, Vec3(20.0, 0.0, 0.0)};
  const auto shot = solve_shot(physics::WorldFlightParams{}, table, Vec3(0.0, 1.6, 0.3), aim);
  ASSERT_TRUE(shot.has_value());
  physics::SimulationParams sim;
  sim.model = physics::FlightModelKind::kWorld;
  const auto traj = physics::simulate(*shot, sim);
  ASSERT_FALSE(traj.events.empty());
  const auto& bounce = traj.events[0];
  ASSERT_EQ(bounce.side, physics::Side::kRobot);

  planner::PlannerOptions options = planner::preset_options(planner::Preset::kDefault);
  options.compensate = true;
  Rng rng(3);
  ShotIntent intent;
  TwoObservations seen;
  plan_two_observations(model, options, world::SensorNoise{}, rng, *shot, 0, bounce.state,
                        bounce.time,
                        [](const physics::BallState&) {
                          ShotIntent in;
                          in.target = Vec2(0.0, 0.9);
                          return in;
                        },
                        &intent, &seen);
  // Noiseless, the prediction (world model at nominal coefficients) is the true bounce.
  ASSERT_TRUE(seen.predicted);
  EXPECT_NEAR(seen.predicted_time, bounce.time, 1e-5);
  EXPECT_LT((seen.predicted_bounce.position - bounce.state.position).norm(), 1e-4);
  ASSERT_TRUE(seen.first.feasible) << seen.first.reason;
  ASSERT_TRUE(seen.first.motion.has_value());
  // The racket at the bounce is where the first motion has it.
  Vec3 p, v;
  seen.first.motion->state_at(bounce.time, &p, &v, nullptr);
  EXPECT_EQ(seen.racket_at_bounce.position, p);
  EXPECT_EQ(seen.racket_at_bounce.velocity, v);
  EXPECT_GT(v.norm(), 0.0) << "the racket is moving when the ball bounces";
  // A strike comes out, in the bounce's frame, and the world returns it.
  ASSERT_TRUE(seen.strike.has_value());
  ASSERT_NE(seen.used, nullptr);
  EXPECT_GT(seen.strike->time, 0.0);
  const auto e = world::execute_strike(world::WorldCoefficients{}, bounce.state, *seen.strike,
                                       table);
  EXPECT_TRUE(e.hit);
  EXPECT_TRUE(e.on_opponent_half);
}

// A fixed target in the opponent's deep forehand corner.
class DeepCorner : public ShotChooser {
 public:
  ShotIntent choose(const RallyContext&, Rng&) const override {
    ShotIntent intent;
    intent.target = Vec2(0.55, 1.15);
    return intent;
  }
};

TEST(Drill, TheWristTurnsTheBackhandBallsToTheCornerThePaperRobotCannot) {
  const DeepCorner strategy;
  DrillConfig paper = easy_drill(9);
  paper.robot.planner = match_planner_options();  // compensated, as matches and the server play
  DrillConfig wrist = paper;
  wrist.robot.model = planner::with_robot(wrist.robot.model, robot::wrist_robot());
  const DrillResult p = run_drill(paper, strategy);
  const DrillResult w = run_drill(wrist, strategy);
  const DrillResult again = run_drill(wrist, strategy);
  ASSERT_EQ(w.records.size(), again.records.size());
  for (std::size_t i = 0; i < w.records.size(); ++i) {  // deterministic by seed
    EXPECT_EQ(w.records[i].landing, again.records[i].landing);
  }
  EXPECT_GE(w.returned, 6);  // of 7
  // The backhand balls (fed to x = −0.35): the paper's racket cannot turn them to the forehand
  // corner (it lands them 0.9 m away); the wrist does, within its angle error's spread.
  double paper_backhand = 0.0, wrist_backhand = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < w.records.size(); ++i) {
    if (w.records[i].ball != 1) continue;
    ASSERT_TRUE(w.records[i].hit && p.records[i].hit);
    paper_backhand += p.records[i].error;
    wrist_backhand += w.records[i].error;
    ++n;
  }
  ASSERT_EQ(n, 3);
  EXPECT_GT(paper_backhand / n, 0.5);
  EXPECT_LT(wrist_backhand / n, 0.15);
}

}  // namespace
}  // namespace pingpong::match
