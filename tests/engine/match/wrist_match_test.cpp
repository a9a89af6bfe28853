// Matches with the wrist robot (issue 15): deterministic by seed, every executed strike's face
// within the wrist's travel and its normal n(ψ, θ), and the robot's returns on the opponent's
// half and near the strategy's target far more often than with the paper's fixed racket.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/match/match.hpp"
#include "strategies/registry.hpp"

namespace pingpong {
namespace {

struct Returns : match::MatchObserver {
  bool serve = false;
  int strikes = 0, on_half = 0;
  std::vector<double> distance;
  double max_angle = 0.0;
  bool normals_ok = true;
  void on_strike_planned(const planner::StrikePlan&, const match::ShotIntent&,
                         const match::StrikePlanInfo& info) override {
    serve = info.serve;
  }
  void on_strike_executed(const match::StrikeExecuted& s) override {
    max_angle = std::max(max_angle, s.racket_angles.cwiseAbs().maxCoeff());
    normals_ok = normals_ok &&
                 (s.racket_normal - robot::racket_normal(s.racket_angles)).norm() < 1e-15;
    if (serve) return;  // rally strikes only
    ++strikes;
    if (s.on_opponent_half) ++on_half;
    if (s.hit && s.landed) distance.push_back((s.landing - s.target).norm());
  }
  double median() {
    std::sort(distance.begin(), distance.end());
    return distance.empty() ? 1e9 : distance[distance.size() / 2];
  }
};

match::MatchConfig config(const robot::RobotModel& robot, std::uint64_t seed) {
  match::MatchConfig c;
  c.robot = robot;
  c.rules.best_of = 1;
  c.opponent = match::intermediate();
  c.seed = seed;
  return c;
}

TEST(WristMatch, DeterministicAnglesWithinTravelAndBetterPlacement) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  Returns wrist, paper;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    const auto a = match::play_match(config(robot::wrist_robot(), seed), *strategy, &wrist);
    const auto b = match::play_match(config(robot::wrist_robot(), seed), *strategy);
    EXPECT_EQ(a.event_hash, b.event_hash);
    match::play_match(config(robot::paper_robot(), seed), *strategy, &paper);
  }
  ASSERT_GT(wrist.strikes, 20);
  EXPECT_GT(wrist.max_angle, 0.05);                         // it does tilt the face
  EXPECT_LE(wrist.max_angle, 30 * robot::kDegree + 0.05);   // the travel plus actuator error
  EXPECT_TRUE(wrist.normals_ok);
  EXPECT_TRUE(paper.normals_ok);
  EXPECT_EQ(paper.max_angle, 0.0);
  EXPECT_GE(wrist.on_half, (8 * wrist.strikes) / 10);       // ≥ 80 % on the opponent's half
  EXPECT_LT(wrist.median(), 0.5 * paper.median());
}

}  // namespace
}  // namespace pingpong
