// The robot in the store (schema/0002_wrist.sql, issue 15): a match's and a training session's
// robot (name and full description) and each strike's racket angles read back as written; rows
// without a description (from before the migration) read as the named robot's; a file at
// version 1 holding a match keeps it through the upgrade, played by the paper's robot. On both
// backends (store_backends.hpp).
#include <string>

#include <gtest/gtest.h>

#include "engine/match/match.hpp"
#include "server/api/robot_api.hpp"
#include "server/store/migrations.hpp"
#include "server/store/store.hpp"
#include "tests/server/store/store_backends.hpp"
#include "tests/server/store/store_json_view.hpp"

namespace {

using namespace pingpong;
using api::json;
using namespace store::testing;  // the *_json views
using store::Store;
class RobotStoreTest : public store::testing::BackendTest {};

// One rally of one strike planned with the face at `angles`, executed, through the match writer.
void write_one_rally(Store& s, std::int64_t id, const planner::Vec2& angles) {
  auto w = s.match_writer(id);
  w->on_rally_started(0, match::Player::kOpponent);
  match::BallIncoming in;
  in.observed.position = physics::Vec3(0.1, -1.0, 0.1);
  in.truth = in.observed;
  in.lead_time = 0.5;
  w->on_ball_incoming(in);
  planner::StrikePlan plan;
  plan.feasible = true;
  plan.strike = planner::make_strike(0.25, physics::Vec3(0.5, 2.5, 1.0), angles.x(), angles.y());
  plan.outcome.landing = planner::Vec2(0.2, 0.9);
  match::ShotIntent intent;
  intent.target = planner::Vec2(0.3, 0.8);
  w->on_strike_planned(plan, intent, match::StrikePlanInfo{});
  match::StrikeExecuted e;
  e.hit = true;
  e.miss = world::Miss::kNone;
  e.landed = true;
  e.landing = planner::Vec2(0.25, 0.85);
  e.on_opponent_half = true;
  e.target = intent.target;
  w->on_strike_executed(e);
  match::PointEvent p;
  p.winner = match::Player::kRobot;
  p.reason_text = "opponent_miss";
  p.score = {1, 0};
  w->on_point(p);
}

TEST_P(RobotStoreTest, AMatchKeepsItsRobotAndEachStrikeItsAngles) {
  auto s = open();
  api::RobotChoice robot = api::decode_robot(json::parse(
      R"({"base": "wrist", "name": "stiff wrist", "wrist": {"yaw": {"max_rate": 3.5}}})"));
  store::MatchInfo info;
  info.strategy = "corner";
  info.opponent = "beginner";
  info.robot = robot.name;
  info.robot_description = api::encode_robot(robot);
  const auto id = s->create_match(info);
  const planner::Vec2 angles(0.1 / 3.0, -0.2);
  write_one_rally(*s, id, angles);
  s->flush();

  const json m = get_match_json(*s, id, true);
  EXPECT_EQ(m["robot"], api::encode_robot(robot));
  const api::RobotChoice back = api::decode_robot(m["robot"]);
  EXPECT_EQ(back.name, "stiff wrist");
  EXPECT_TRUE(back.model == robot.model);
  ASSERT_EQ(m["rallies_detail"].size(), 1u);
  ASSERT_EQ(m["rallies_detail"][0]["strikes"].size(), 1u);
  // Bit for bit: the angles are REAL columns.
  EXPECT_EQ(m["rallies_detail"][0]["strikes"][0]["racket_angles"],
            json::array({angles.x(), angles.y()}));
  EXPECT_EQ(list_matches_json(*s, {})["matches"][0]["robot"], m["robot"]);
  EXPECT_EQ(list_rallies_json(*s, id, {})["rallies"][0]["strikes"][0]["racket_angles"],
            json::array({angles.x(), angles.y()}));
}

TEST_P(RobotStoreTest, ARowWithoutADescriptionAnswersTheNamedRobots) {
  auto s = open();
  store::MatchInfo info;
  info.strategy = "random";
  info.opponent = "beginner";
  const auto paper = s->create_match(info);  // the defaults: "paper", no description
  info.robot = "wrist";
  const auto wrist = s->create_match(info);
  info.robot = "prototype";
  const auto other = s->create_match(info);
  EXPECT_EQ(get_match_json(*s, paper)["robot"], api::encode_robot(api::named_robot("paper")));
  EXPECT_EQ(get_match_json(*s, wrist)["robot"], api::encode_robot(api::named_robot("wrist")));
  EXPECT_EQ(get_match_json(*s, other)["robot"], json({{"name", "prototype"}}));
}

TEST_P(RobotStoreTest, ATrainingSessionKeepsItsRobot) {
  auto s = open();
  store::TrainingInfo info;
  info.drill = {{"name", "one"}};
  info.drill_name = "one";
  info.strategy = "corner";
  const api::RobotChoice robot = api::named_robot("wrist");
  info.robot = robot.name;
  info.robot_description = api::encode_robot(robot);
  const auto id = s->create_training_session(info);
  EXPECT_EQ(get_training_session_json(*s, id)["robot"], api::encode_robot(robot));
  EXPECT_EQ(list_training_sessions_json(*s, {})["training_sessions"][0]["robot"],
            api::encode_robot(robot));
  // Each ball keeps the played strike's face angles.
  match::DrillResult result;
  match::DrillRecord played;
  played.fed = played.feasible = played.hit = true;
  played.racket_angles = planner::Vec2(0.25, -0.125);
  match::DrillRecord unplayed;
  unplayed.index = 1;
  result.records = {played, unplayed};
  s->finish_training_session(id, result);
  s->flush();
  const json balls = get_training_session_json(*s, id)["balls"];
  ASSERT_EQ(balls.size(), 2u);
  EXPECT_EQ(balls[0]["racket_angles"], json::array({0.25, -0.125}));
  EXPECT_EQ(balls[1]["racket_angles"], json::array({0.0, 0.0}));
  info.robot = "paper";
  info.robot_description = nullptr;
  const auto old = s->create_training_session(info);
  EXPECT_EQ(get_training_session_json(*s, old)["robot"]["name"], "paper");
  EXPECT_FALSE(get_training_session_json(*s, old)["robot"].contains("wrist"));
}

// A database written by the program before migration 0002 (at version 1): its match and strike
// read back after the upgrade as the paper robot's, the strike's angles 0.
TEST_P(RobotStoreTest, AVersionOneFileUpgradesToThePaperRobot) {
  ASSERT_GE(store::migrations().size(), 2u);
  make_before(
      "_wrist.sql",
      "INSERT INTO matches (id, status, strategy, opponent, best_of, seed, started_at) "
      "VALUES (1, 'finished', 'corner', 'beginner', 1, 3, '2026-12-01T09:00:00.000Z');"
      "INSERT INTO rallies (id, match_id, idx, game, server, winner, reason, score_robot, "
      "score_opponent) VALUES (1, 1, 0, 0, 'robot', 'robot', 'opponent_miss', 1, 0);"
      "INSERT INTO strikes (rally_id, idx, serve, observed, truth, lead_time, target_x, "
      "target_y, objectives, feasible, t, vx, vy, vz, evaluations, plan_time, replanned, "
      "executed) VALUES (1, 0, 0, 'null', 'null', 0.5, 0.3, 0.8, '[]', 1, 0.25, 0.5, 2.5, 1.0, "
      "100, 0.001, 0, 0);"
      "INSERT INTO training_sessions (drill, drill_name, strategy, seed, started_at) "
      "VALUES ('{}', 'd', 'corner', 1, '2026-12-01T09:00:00.000Z')");
  if (HasFatalFailure()) return;
  ASSERT_EQ(version(), 1);
  auto s = open();
  EXPECT_EQ(version(), Store::schema_version());
  const json m = get_match_json(*s, 1, true);
  EXPECT_EQ(m["robot"], api::encode_robot(api::named_robot("paper")));
  EXPECT_EQ(m["rallies_detail"][0]["strikes"][0]["racket_angles"], json::array({0.0, 0.0}));
  EXPECT_EQ(m["rallies_detail"][0]["strikes"][0]["racket_velocity"], json::array({0.5, 2.5, 1.0}));
  const json sessions = list_training_sessions_json(*s, {});
  ASSERT_EQ(sessions["training_sessions"].size(), 1u);
  EXPECT_EQ(sessions["training_sessions"][0]["robot"]["name"], "paper");
}

PINGPONG_ON_EVERY_BACKEND(RobotStoreTest);

}  // namespace
