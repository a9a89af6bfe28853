// The robot's eyes in the store (schema/0003_eyes.sql, issue 16): a match's and a training
// session's sensing and camera, a strike's and a training ball's frames, plans and estimate
// error, a match's robot losses and median errors read back as written; a file at version 2
// holding a match and a session keeps them through the upgrade, state-sensed. On both backends
// (store_backends.hpp).
#include <string>

#include <gtest/gtest.h>

#include "engine/match/match.hpp"
#include "server/api/sensing_api.hpp"
#include "server/store/migrations.hpp"
#include "server/store/store.hpp"
#include "tests/server/store/store_backends.hpp"
#include "tests/server/store/store_json_view.hpp"

namespace {

using namespace pingpong;
using api::json;
using namespace store::testing;  // the *_json views
using store::Store;
class EyesStoreTest : public store::testing::BackendTest {};

// Not round numbers: a REAL column keeps every bit.
const match::EstimateError kError{0.0021 / 3.0, 0.083 / 7.0, 12.5 / 3.0};

json error_json(const match::EstimateError& e) {
  return {{"position", e.position}, {"velocity", e.velocity}, {"spin", e.spin}};
}

// One rally through the match writer: the robot's serve (state-sensed, no error), then a return
// planned from `frames` camera frames in `plans` plans with the estimate error `error`, executed.
void write_rally(Store& s, std::int64_t id, int frames, int plans,
                 const std::optional<match::EstimateError>& error) {
  auto w = s.match_writer(id);
  w->on_rally_started(0, match::Player::kRobot);
  match::BallIncoming toss;
  toss.serve = true;
  w->on_ball_incoming(toss);
  planner::StrikePlan plan;
  plan.feasible = true;
  plan.strike = planner::make_strike(0.25, physics::Vec3(0.5, 2.5, 1.0), 0.0, 0.0);
  plan.outcome.landing = planner::Vec2(0.2, 0.9);
  match::ShotIntent intent;
  intent.target = planner::Vec2(0.3, 0.8);
  match::StrikePlanInfo serve;
  serve.serve = true;
  serve.sensing = match::Sensing::kState;
  w->on_strike_planned(plan, intent, serve);

  match::BallIncoming in;
  in.strike_in_rally = 1;
  in.observed.position = physics::Vec3(0.1, -1.0, 0.1);
  in.truth.position = physics::Vec3(0.1, -1.0, 0.1005);
  in.lead_time = 0.5;
  w->on_ball_incoming(in);
  match::StrikePlanInfo info;
  info.strike_in_rally = 1;
  info.sensing = match::Sensing::kCamera;
  info.frames = frames;
  info.plans = plans;
  info.estimate_error = error;
  w->on_strike_planned(plan, intent, info);
  match::StrikeExecuted e;
  e.strike_in_rally = 1;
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
  match::MatchSummary summary;
  summary.winner = match::Player::kRobot;
  summary.rallies = 1;
  summary.robot_losses = {3, 2, 5, 1};
  summary.median_estimate_error = kError;
  summary.median_plans = 3.5;
  w->on_match_over(summary);
}

TEST_P(EyesStoreTest, AMatchKeepsItsSensingAndEachStrikeWhatTheRobotKnew) {
  auto s = open();
  store::MatchInfo info;
  info.strategy = "corner";
  info.opponent = "intermediate";
  match::SensingConfig sensing;
  sensing.camera = {100.0, 0.004 / 3.0, 0.02};
  info.sensing = "camera";
  info.camera = api::camera_or_null(sensing);
  const auto id = s->create_match(info);
  EXPECT_EQ(get_match_json(*s, id)["robot_losses"], json(nullptr))
      << "null until the match is over";
  EXPECT_EQ(get_match_json(*s, id)["median_estimate_error"], json(nullptr));
  write_rally(*s, id, 37, 4, kError);
  s->flush();

  const json m = get_match_json(*s, id, true);
  EXPECT_EQ(m["sensing"], "camera");
  EXPECT_EQ(m["camera"], json({{"hz", 100.0}, {"sigma", 0.004 / 3.0}, {"latency", 0.02}}));
  EXPECT_EQ(m["robot_losses"], json({{"infeasible", 3}, {"missed", 2}, {"out", 5}, {"net", 1}}));
  EXPECT_EQ(m["median_estimate_error"], error_json(kError));
  EXPECT_EQ(m["median_plans"], 3.5);
  ASSERT_EQ(m["rallies_detail"].size(), 1u);
  const json& strikes = m["rallies_detail"][0]["strikes"];
  ASSERT_EQ(strikes.size(), 2u);
  EXPECT_EQ(strikes[0]["frames"], 0);  // the serve: its toss is read directly
  EXPECT_EQ(strikes[0]["plans"], 1);
  EXPECT_EQ(strikes[0]["estimate_error"], json(nullptr));
  EXPECT_EQ(strikes[1]["frames"], 37);
  EXPECT_EQ(strikes[1]["plans"], 4);
  EXPECT_EQ(strikes[1]["estimate_error"], error_json(kError));
  // `observed` keeps the estimate it struck from, beside the truth.
  EXPECT_EQ(strikes[1]["incoming"]["observed"]["position"], json::array({0.1, -1.0, 0.1}));
  EXPECT_EQ(strikes[1]["incoming"]["truth"]["position"], json::array({0.1, -1.0, 0.1005}));
  // The list and the rally pages answer the same.
  const json listed = list_matches_json(*s, {})["matches"][0];
  EXPECT_EQ(listed["sensing"], "camera");
  EXPECT_EQ(listed["camera"], m["camera"]);
  EXPECT_EQ(listed["robot_losses"], m["robot_losses"]);
  EXPECT_EQ(list_rallies_json(*s, id, {})["rallies"][0]["strikes"], strikes);
}

TEST_P(EyesStoreTest, AStrikeWithoutACommittedPlanHasNoError) {
  auto s = open();
  store::MatchInfo info;
  info.strategy = "corner";
  info.opponent = "beginner";
  info.sensing = "state";
  const auto id = s->create_match(info);
  write_rally(*s, id, 0, 2, std::nullopt);
  s->flush();
  const json m = get_match_json(*s, id, true);
  EXPECT_EQ(m["sensing"], "state");
  EXPECT_EQ(m["camera"], json(nullptr));
  const json& strike = m["rallies_detail"][0]["strikes"][1];
  EXPECT_EQ(strike["frames"], 0);
  EXPECT_EQ(strike["plans"], 2);
  EXPECT_EQ(strike["estimate_error"], json(nullptr));
}

TEST_P(EyesStoreTest, ATrainingSessionKeepsItsSensingAndEachBallWhatTheRobotKnew) {
  auto s = open();
  store::TrainingInfo info;
  info.drill = {{"name", "one"}};
  info.drill_name = "one";
  info.strategy = "corner";
  info.sensing = "camera";
  info.camera = api::encode_camera({400.0, 0.001, 0.005});
  const auto id = s->create_training_session(info);
  EXPECT_EQ(get_training_session_json(*s, id)["sensing"], "camera");
  EXPECT_EQ(get_training_session_json(*s, id)["median_estimate_error"], json(nullptr));
  match::DrillResult result;
  match::DrillRecord played;
  played.fed = played.feasible = played.hit = true;
  played.frames = 51;
  played.plans = 6;
  played.estimate_error = kError;
  match::DrillRecord unplayed;
  unplayed.index = 1;
  unplayed.fed = true;
  unplayed.plans = 0;
  result.records = {played, unplayed};
  result.median_estimate_error = kError;
  s->finish_training_session(id, result);
  s->flush();
  const json t = get_training_session_json(*s, id);
  EXPECT_EQ(t["camera"], json({{"hz", 400.0}, {"sigma", 0.001}, {"latency", 0.005}}));
  EXPECT_EQ(t["median_estimate_error"], error_json(kError));
  const json& balls = t["balls"];
  ASSERT_EQ(balls.size(), 2u);
  EXPECT_EQ(balls[0]["frames"], 51);
  EXPECT_EQ(balls[0]["plans"], 6);
  EXPECT_EQ(balls[0]["estimate_error"], error_json(kError));
  EXPECT_EQ(balls[1]["frames"], 0);
  EXPECT_EQ(balls[1]["plans"], 0);
  EXPECT_EQ(balls[1]["estimate_error"], json(nullptr));
  EXPECT_EQ(list_training_sessions_json(*s, {})["training_sessions"][0]["sensing"], "camera");
}

// A database written by the program before migration 0003 (at version 2): its match, strike,
// session and ball read back after the upgrade as state-sensed, without camera, frames or errors.
// The old rows take the first ids of their tables (1, as the store's own inserts would give
// them): a PostgreSQL identity does not move past an id written into it, and the match created
// after the upgrade must not collide with the old one.
TEST_P(EyesStoreTest, AVersionTwoFileUpgradesAsStateSensed) {
  ASSERT_GE(store::migrations().size(), 3u);
  make_before(
      "_eyes.sql",
      "INSERT INTO matches (status, strategy, opponent, best_of, seed, started_at, robot, "
      "mean_landing_error, event_hash) VALUES ('finished', 'corner', 'beginner', 1, 3, "
      "'2026-12-10T09:00:00.000Z', 'wrist', 0.1, '0123456789abcdef');"
      "INSERT INTO rallies (match_id, idx, game, server, winner, reason, score_robot, "
      "score_opponent) VALUES (1, 0, 0, 'opponent', 'robot', 'opponent_miss', 1, 0);"
      "INSERT INTO strikes (rally_id, idx, serve, observed, truth, lead_time, target_x, "
      "target_y, objectives, feasible, t, vx, vy, vz, evaluations, plan_time, replanned, "
      "executed, yaw, pitch) VALUES (1, 0, 0, 'null', 'null', 0.5, 0.3, 0.8, '[]', 1, 0.25, "
      "0.5, 2.5, 1.0, 100, 0.001, 1, 1, 0.1, -0.05);"
      "INSERT INTO training_sessions (status, drill, drill_name, strategy, seed, "
      "started_at, fed, returned) VALUES ('finished', '{}', 'd', 'corner', 1, "
      "'2026-12-10T09:00:00.000Z', 1, 1);"
      "INSERT INTO training_balls (session_id, idx, ball, repetition, time, fed, aim_x, aim_y, "
      "aim_speed, aim_spin, feasible, hit, returned, target_x, target_y, landing_x, landing_y, "
      "error, evaluations) VALUES (1, 0, 0, 0, 0.0, 1, 0.3, -0.9, 5.0, '[0, 0, 0]', 1, 1, 1, "
      "0.3, 0.8, 0.31, 0.82, 0.02, 500)");
  if (HasFatalFailure()) return;
  ASSERT_EQ(version(), 2);
  ASSERT_EQ(count("SELECT id FROM matches"), 1);
  ASSERT_EQ(count("SELECT id FROM training_sessions"), 1);
  auto s = open();
  EXPECT_EQ(version(), Store::schema_version());
  const json m = get_match_json(*s, 1, true);
  EXPECT_EQ(m["sensing"], "state");
  EXPECT_EQ(m["camera"], json(nullptr));
  EXPECT_EQ(m["robot_losses"], json(nullptr));
  EXPECT_EQ(m["median_estimate_error"], json(nullptr));
  EXPECT_EQ(m["median_plans"], json(nullptr));
  EXPECT_EQ(m["event_hash"], "0123456789abcdef");  // the old row's own members are kept
  EXPECT_EQ(m["robot"]["name"], "wrist");
  const json& strike = m["rallies_detail"][0]["strikes"][0];
  EXPECT_EQ(strike["frames"], 0);
  EXPECT_EQ(strike["plans"], 1);
  EXPECT_EQ(strike["estimate_error"], json(nullptr));
  EXPECT_EQ(strike["racket_angles"], json::array({0.1, -0.05}));
  const json t = get_training_session_json(*s, 1);
  EXPECT_EQ(t["sensing"], "state");
  EXPECT_EQ(t["camera"], json(nullptr));
  EXPECT_EQ(t["median_estimate_error"], json(nullptr));
  ASSERT_EQ(t["balls"].size(), 1u);
  EXPECT_EQ(t["balls"][0]["frames"], 0);
  EXPECT_EQ(t["balls"][0]["plans"], 1);
  EXPECT_EQ(t["balls"][0]["estimate_error"], json(nullptr));
  // A new match in the upgraded file is stored as written.
  store::MatchInfo info;
  info.strategy = "random";
  info.opponent = "beginner";
  info.sensing = "camera";
  info.camera = api::encode_camera({});
  EXPECT_EQ(get_match_json(*s, s->create_match(info))["sensing"], "camera");
}

// The schema refuses a sensing that is not one (a row written by hand, or a bug).
TEST_P(EyesStoreTest, TheSchemaRefusesAnUnknownSensing) {
  { auto s = open(); }
  auto db = connect();
  EXPECT_THROW(db->exec("INSERT INTO matches (strategy, opponent, best_of, seed, started_at, "
                        "sensing) VALUES ('corner', 'beginner', 1, 1, 'x', 'eyes')"),
               store::database::Error);
}

PINGPONG_ON_EVERY_BACKEND(EyesStoreTest);

}  // namespace
