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
