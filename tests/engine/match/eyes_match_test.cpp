// Matches with the robot's eyes (issue 16): the default camera sensing, the wrist robot against
// the intermediate opponent, over the three strategies and two seeds (best-of-1). The robot
// returns ≥ 85 % of its rally strikes to the opponent's half, ≤ 3 % of its strikes are feasible
// plans whose racket missed the ball, and its median velocity error at the strike is ≤ 0.15 m/s;
// with σ = 1 cm frames the error at least doubles (the estimate comes from the frames). The same
// seed gives the same match, and the summary's loss counts agree with the points.
#include <gtest/gtest.h>

#include <vector>

#include <nlohmann/json.hpp>

#include "engine/match/match.hpp"
#include "strategies/registry.hpp"

namespace pingpong {
namespace {

struct Seen : match::MatchObserver {
  bool serve = false;
  int strikes = 0, on_half = 0, missed = 0, incoming_with_frames = 0;
  std::vector<double> velocity_error;
  std::vector<match::PointEvent> points;
  void on_ball_incoming(const match::BallIncoming& b) override {
    if (!b.frames.empty() && !b.track.empty()) ++incoming_with_frames;
  }
  void on_strike_planned(const planner::StrikePlan&, const match::ShotIntent&,
                         const match::StrikePlanInfo& info) override {
    serve = info.serve;
    if (!serve && info.estimate_error) velocity_error.push_back(info.estimate_error->velocity);
  }
  void on_strike_executed(const match::StrikeExecuted& s) override {
    if (serve) return;
    ++strikes;
    if (s.on_opponent_half) ++on_half;
    if (!s.hit) ++missed;
  }
  void on_point(const match::PointEvent& p) override { points.push_back(p); }
};

struct Pooled {
  Seen seen;
  match::RobotLosses losses;
};

Pooled play_all(double sigma) {
  Pooled pooled;
  for (const char* name : {"random", "corner", "spin-heavy"}) {
    const auto strategy = strategies::Registry::global().create(name, nlohmann::json::object());
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      match::MatchConfig c;
      c.robot = robot::wrist_robot();
      c.rules.best_of = 1;
      c.opponent = match::intermediate();
      c.seed = seed;
      c.sensing.camera.sigma = sigma;
      const auto summary = match::play_match(c, *strategy, &pooled.seen);
      pooled.losses.infeasible += summary.robot_losses.infeasible;
      pooled.losses.missed += summary.robot_losses.missed;
      pooled.losses.out += summary.robot_losses.out;
      pooled.losses.net += summary.robot_losses.net;
    }
  }
  return pooled;
}

TEST(EyesMatch, TheCameraRobotReturnsMostBallsFromItsOwnEstimate) {
  const Pooled fine = play_all(0.002);
  const Seen& s = fine.seen;
  ASSERT_GT(s.strikes, 60);
  EXPECT_GT(s.incoming_with_frames, 60) << "the frames and the track reach the observer";
  EXPECT_GE(static_cast<double>(s.on_half), 0.85 * s.strikes);
  EXPECT_LE(static_cast<double>(s.missed), 0.03 * s.strikes);
  EXPECT_LE(match::quantile(s.velocity_error, 0.5), 0.15);
  // The summary's losses are the points the robot lost in rallies, by cause.
  int lost_missed = 0, lost_infeasible = 0, lost_net = 0, lost_out = 0;
  for (const auto& p : s.points) {
    if (p.winner != match::Player::kOpponent) continue;
    switch (p.reason) {
      case match::PointReason::kNoFeasibleStrike: ++lost_infeasible; break;
      case match::PointReason::kRobotMiss:
      case match::PointReason::kDoubleBounce: ++lost_missed; break;
      case match::PointReason::kNet: lost_net += 1; break;
      case match::PointReason::kOut:
      case match::PointReason::kWrongHalf: ++lost_out; break;
      default: break;
    }
  }
  EXPECT_EQ(fine.losses.infeasible, lost_infeasible);
  EXPECT_EQ(fine.losses.missed, lost_missed);
  EXPECT_EQ(fine.losses.missed, s.missed);
  // Net and out also count the robot's serves' faults as points, but not as rally losses.
  EXPECT_LE(fine.losses.net, lost_net);
  EXPECT_LE(fine.losses.out, lost_out);

  const Pooled coarse = play_all(0.01);
  EXPECT_GE(match::quantile(coarse.seen.velocity_error, 0.5),
            2.0 * match::quantile(s.velocity_error, 0.5));
}

TEST(EyesMatch, TheSameSeedGivesTheSameMatchAndStateSensingAnother) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  match::MatchConfig c;
  c.robot = robot::wrist_robot();
  c.rules.best_of = 1;
  c.opponent = match::intermediate();
  c.seed = 4;
  const auto a = match::play_match(c, *strategy);
  const auto b = match::play_match(c, *strategy);
  EXPECT_EQ(a.event_hash, b.event_hash);
  EXPECT_GT(a.median_plans, 1.0) << "the robot replans as frames arrive";
  EXPECT_GT(a.median_estimate_error.velocity, 0.0);
  c.sensing.mode = match::Sensing::kState;
  const auto state = match::play_match(c, *strategy);
  EXPECT_NE(state.event_hash, a.event_hash);
  EXPECT_EQ(state.median_plans, 2.0);  // the two observations
}

}  // namespace
}  // namespace pingpong
