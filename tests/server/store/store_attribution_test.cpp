// Attribution (issue 18, schema/NNNN_attribution.sql): each rally records the strategy, its
// parameters and the coach's objectives it was played with. A match whose strategy and
// objectives change mid-way through the match writer: the rallies say what played them, and the
// statistics count the rallies and strikes under the strategy that played them (the matches and
// wins under the starting one); /api/stats' from / to; an earlier file's rallies get their
// match's strategy and params and null objectives. On both backends (store_backends.hpp).
#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "engine/match/match.hpp"
#include "server/api/history_query.hpp"
#include "server/store/match_writer.hpp"
#include "server/store/migrations.hpp"
#include "server/store/store.hpp"
#include "tests/server/store/store_backends.hpp"
#include "tests/server/store/store_json_view.hpp"
#include "tests/server/store/store_test_clock.hpp"

namespace {

using namespace pingpong;
using api::json;
using store::Store;
using namespace store::testing;  // the *_json views, TestClock

class AttributionTest : public store::testing::BackendTest {};

// One rally through the writer: `strikes` executed returns (not serves), each landing on the
// opponent's half; the robot wins it.
void play_rally(store::MatchWriter& w, int index, int strikes, std::pair<int, int> score) {
  w.on_rally_started(index, match::Player::kRobot);
  for (int k = 0; k < strikes; ++k) {
    planner::StrikePlan plan;
    plan.feasible = true;
    plan.strike = planner::make_strike(0.3, physics::Vec3(0.1, 2.5, 1.0), 0.0, 0.0);
    plan.outcome.landing = planner::Vec2(0.1, 0.6);
    match::ShotIntent intent;
    intent.target = planner::Vec2(0.1, 0.6);
    match::StrikePlanInfo info;
    info.rally_index = index;
    info.strike_in_rally = k;
    w.on_strike_planned(plan, intent, info);
    match::StrikeExecuted e;
    e.rally_index = index;
    e.strike_in_rally = k;
    e.hit = true;
    e.landed = true;
    e.landing = planner::Vec2(0.1, 0.7);
    e.target = intent.target;
    e.on_opponent_half = true;
    w.on_strike_executed(e);
  }
  match::PointEvent p;
  p.rally_index = index;
  p.winner = match::Player::kRobot;
  p.reason_text = "opponent_miss";
  p.score = score;
  w.on_point(p);
}

store::MatchInfo corner_match() {
  store::MatchInfo info;
  info.strategy = "corner";
  info.params = {{"margin", 0.1}};
  info.opponent = "beginner";
  return info;
}

// corner plays rally 0 (2 strikes) with the coach's spin objective; from rally 1 random plays
// (rally 1: 3 strikes, rally 2: 1 strike), and from rally 2 the coach has no objectives.
std::int64_t write_two_strategy_match(Store& s) {
  const std::int64_t id = s.create_match(corner_match());
  auto w = s.match_writer(id);
  match::MatchConfig config;
  config.coach_objectives = {{planner::Quantity::kSpin, planner::Goal::kMax, 0.25}};
  w->on_match_started(config);
  match::RallyControl none;
  w->before_rally(0, none);
  play_rally(*w, 0, 2, {1, 0});
  w->play_with("random", R"({"spread":0.3})");
  w->before_rally(1, none);
  play_rally(*w, 1, 3, {2, 0});
  match::RallyControl cleared;
  cleared.coach_objectives = std::vector<planner::Objective>{};
  w->before_rally(2, cleared);
  play_rally(*w, 2, 1, {3, 0});
  match::GameOver g;
  g.score = {3, 0};
  w->on_game_over(g);
  match::MatchSummary summary;
  summary.winner = match::Player::kRobot;
  summary.games = {{3, 0}};
  summary.rallies = 3;
  summary.robot_strikes = 6;
  summary.robot_returns_on_table = 6;
  w->on_match_over(summary);
  s.flush();
  return id;
}

const json* stats_of(const json& list, const std::string& key) {
  for (const json& s : list) {
    if (s["key"] == key) return &s;
  }
  return nullptr;
}

TEST_P(AttributionTest, EachRallyRecordsTheStrategyParamsAndObjectivesThatPlayedIt) {
  auto s = open();
  const std::int64_t id = write_two_strategy_match(*s);
  const json rallies = list_rallies_json(*s, id, {})["rallies"];
  ASSERT_EQ(rallies.size(), 3u);
  const json spin = json::array({{{"quantity", "spin"}, {"goal", "max"}, {"weight", 0.25}}});
  EXPECT_EQ(rallies[0]["strategy"], "corner");
  EXPECT_EQ(rallies[0]["params"], json({{"margin", 0.1}}));
  EXPECT_EQ(rallies[0]["objectives"], spin);
  EXPECT_EQ(rallies[1]["strategy"], "random");
  EXPECT_EQ(rallies[1]["params"], json({{"spread", 0.3}}));
  EXPECT_EQ(rallies[1]["objectives"], spin);
  EXPECT_EQ(rallies[2]["strategy"], "random");
  EXPECT_EQ(rallies[2]["objectives"], json::array());
  // The match keeps its starting strategy; its detail lists the same rallies.
  const json m = get_match_json(*s, id, true);
  EXPECT_EQ(m["strategy"], "corner");
  EXPECT_EQ(m["rallies_detail"], rallies);
}

TEST_P(AttributionTest, StatsCountRalliesAndStrikesUnderTheStrategyThatPlayedThem) {
  auto s = open();
  write_two_strategy_match(*s);
  const json stats = stats_json(*s);
  const json* corner = stats_of(stats["by_strategy"], "corner");
  const json* random = stats_of(stats["by_strategy"], "random");
  ASSERT_NE(corner, nullptr);
  ASSERT_NE(random, nullptr);
  // Matches and wins under the starting strategy.
  EXPECT_EQ((*corner)["matches"], 1);
  EXPECT_EQ((*corner)["wins"], 1);
  EXPECT_EQ((*corner)["win_rate"], 1.0);
  EXPECT_EQ((*random)["matches"], 0);
  EXPECT_EQ((*random)["wins"], 0);
  EXPECT_EQ((*random)["win_rate"], json(nullptr));
  // Rallies and strikes under the strategy that played them.
  EXPECT_EQ((*corner)["robot_strikes"], 2);
  EXPECT_EQ((*corner)["returns_on_table"], 2);
  EXPECT_EQ((*corner)["rally_length_histogram"], json::array({{{"strikes", 2}, {"rallies", 1}}}));
  EXPECT_EQ((*random)["robot_strikes"], 4);
  EXPECT_EQ((*random)["return_rate"], 1.0);
  EXPECT_EQ((*random)["rally_length_histogram"],
            json::array({{{"strikes", 1}, {"rallies", 1}}, {{"strikes", 3}, {"rallies", 1}}}));
  int heat = 0;
  for (const json& row : (*random)["landing_heatmap"]["counts"]) {
    for (const json& n : row) heat += n.get<int>();
  }
  EXPECT_EQ(heat, 4);
  EXPECT_NEAR((*random)["mean_landing_error"].get<double>(), 0.1, 1e-12);
  // By opponent, all of it counts under the match's opponent.
  const json* beginner = stats_of(stats["by_opponent"], "beginner");
  ASSERT_NE(beginner, nullptr);
  EXPECT_EQ((*beginner)["matches"], 1);
  EXPECT_EQ((*beginner)["robot_strikes"], 6);
}

TEST_P(AttributionTest, StatsFromAndToFilterByTheMatchesStart) {
  TestClock clock;  // 2026-12-01T09:00Z
  auto s = open(clock.options());
  s->create_match(corner_match());
  clock.now += std::chrono::hours(24 * 3);  // 2026-12-04T09:00Z
  store::MatchInfo later = corner_match();
  later.opponent = "advanced";
  s->create_match(later);
  const auto matches_in = [&](const api::QueryParams& q) {
    const json stats = api::stats_json(*s, api::decode_stats_query(q));
    int n = 0;
    for (const json& g : stats["by_opponent"]) n += g["matches"].get<int>();
    return n;
  };
  EXPECT_EQ(matches_in({}), 2);
  EXPECT_EQ(matches_in({{"from", "2026-12-02"}}), 1);
  EXPECT_EQ(matches_in({{"to", "2026-12-01"}}), 1);  // a date is its whole day
  EXPECT_EQ(matches_in({{"from", "2026-12-01T09:00Z"}, {"to", "2026-12-04T09:00:00.000Z"}}), 2);
  EXPECT_EQ(matches_in({{"from", "2026-12-05"}}), 0);
  const json only =
      api::stats_json(*s, api::decode_stats_query({{"by", "opponent"}, {"from", "2026-12-02"}}));
  EXPECT_FALSE(only.contains("by_strategy"));
  ASSERT_EQ(only["by_opponent"].size(), 1u);
  EXPECT_EQ(only["by_opponent"][0]["key"], "advanced");
  const auto field_of = [](const api::QueryParams& q) {
    try {
      api::decode_stats_query(q);
    } catch (const api::FieldError& e) {
      return e.field();
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(field_of({{"from", "yesterday"}}), "from");
  EXPECT_EQ(field_of({{"to", "2026-02-30"}}), "to");
  EXPECT_EQ(field_of({{"from", "2026-12-04"}, {"to", "2026-12-01"}}), "to");
  EXPECT_EQ(field_of({{"colour", "red"}}), "colour");
  EXPECT_EQ(field_of({{"by", "strategy"}, {"from", "2026-12-01T00:00Z"}}), "<no error>");
}

// A database at the version before the attribution migration (whatever its number after merges).
TEST_P(AttributionTest, AnEarlierFilesRalliesGetTheirMatchsStrategy) {
  make_before(
      "_attribution.sql",
      "INSERT INTO matches (id, status, strategy, params, opponent, best_of, seed, started_at) "
      "VALUES (1, 'finished', 'corner', '{\"margin\":0.2}', 'beginner', 1, 3, "
      "'2026-12-10T09:00:00.000Z');"
      "INSERT INTO rallies (id, match_id, idx, game, server, winner, reason, score_robot, "
      "score_opponent) VALUES (1, 1, 0, 0, 'opponent', 'robot', 'opponent_miss', 1, 0)");
  if (HasFatalFailure()) return;
  auto s = open();
  EXPECT_EQ(version(), Store::schema_version());
  const json r = list_rallies_json(*s, 1, {})["rallies"][0];
  EXPECT_EQ(r["strategy"], "corner");
  EXPECT_EQ(r["params"], json({{"margin", 0.2}}));
  EXPECT_EQ(r["objectives"], json(nullptr));
  EXPECT_EQ(count("SELECT count(*) FROM rallies WHERE strategy = 'corner'"), 1);
}

PINGPONG_ON_EVERY_BACKEND(AttributionTest);

}  // namespace
