// MatchWriter::row_as_written (issue 20) on both backends: the row its writes leave, as the
// server announces it while the end waits for a database that is not back, is the row
// get_match() reads once they are written, field for field, however the match ended: finished,
// stopped mid-rally (a landing in the cut-short rally only: the summary's mean, the row's null),
// stopped between games, aborted after rallies (the running mean) and stopped before it began.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <ostream>

#include "server/store/match_writer.hpp"
#include "server/store/store.hpp"
#include "tests/server/store/store_backends.hpp"

namespace pingpong::store {

// What a failed comparison prints.
void PrintTo(const MatchRecord& m, std::ostream* os) {
  const auto opt = [](const auto& v) { return v ? ::testing::PrintToString(*v) : "null"; };
  *os << "{status " << m.status << ", finished_at " << opt(m.finished_at) << ", winner "
      << opt(m.winner) << ", games " << m.games.size() << ", score " << m.score.first << "-"
      << m.score.second << ", rallies " << m.rallies << ", strikes " << m.robot_strikes
      << ", returns " << m.robot_returns_on_table << ", mean " << opt(m.mean_landing_error)
      << ", losses " << (m.robot_losses ? "set" : "null") << ", median error "
      << (m.median_estimate_error ? "set" : "null") << ", median plans " << opt(m.median_plans)
      << ", hash " << opt(m.event_hash) << "}";
}

namespace {

class MatchRowTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    store_ = open();
    MatchInfo info;
    info.strategy = "corner";
    info.opponent = "beginner";
    id_ = store_->create_match(info);
    created_ = store_->get_match(id_);
    writer_ = store_->match_writer(created_);
  }

  // A rally the robot serves, with one return that lands `error` from its target (none: it goes
  // into the net); ended by the point when `point`, else cut short.
  void rally(int index, std::optional<double> error, std::pair<int, int> score, bool point = true) {
    writer_->on_rally_started(index, match::Player::kRobot);
    planner::StrikePlan plan;
    plan.feasible = true;
    plan.strike << 0.31, 1.5, 4.25, 0.5, 0.125, -0.0625;
    match::ShotIntent intent;
    intent.target = {0.75, 0.25};
    match::StrikePlanInfo info;
    info.strike_in_rally = 1;
    writer_->on_strike_planned(plan, intent, info);
    match::StrikeExecuted s;
    s.strike_in_rally = 1;
    s.hit = true;
    s.landed = error.has_value();
    s.hit_net = !error;
    s.on_opponent_half = error.has_value();
    s.target = intent.target;
    s.landing = {0.75 + error.value_or(0.0), 0.25};
    writer_->on_strike_executed(s);
    if (!point) return;
    match::PointEvent p;
    p.rally_index = index;
    p.winner = score.first > last_.first ? match::Player::kRobot : match::Player::kOpponent;
    p.reason_text = "net";
    p.score = score;
    last_ = score;
    writer_->on_point(p);
  }
  void game(std::pair<int, int> score) {
    match::GameOver g;
    g.score = score;
    writer_->on_game_over(g);
    last_ = {0, 0};
  }
  static match::MatchSummary summary(bool stopped, int rallies, double mean) {
    match::MatchSummary s;
    s.stopped = stopped;
    s.winner = match::Player::kRobot;
    s.rallies = rallies;
    s.robot_strikes = rallies;
    s.robot_returns_on_table = rallies;
    s.mean_landing_error = mean;
    s.robot_losses = {1, 0, 2, 0};
    s.median_estimate_error = {0.015625, 0.25, 3.5};
    s.median_plans = 2.0;
    s.event_hash = 0x00c0ffee12345678ULL;
    return s;
  }
  // The row as written, then as read.
  void expect_as_written(const char* status) {
    const MatchRecord announced = writer_->row_as_written(created_);
    store_->flush();
    const MatchRecord stored = store_->get_match(id_);
    EXPECT_EQ(stored.status, status);
    EXPECT_EQ(announced, stored);
  }

  std::unique_ptr<Store> store_;
  std::int64_t id_ = 0;
  MatchRecord created_;
  std::unique_ptr<MatchWriter> writer_;
  std::pair<int, int> last_{0, 0};
};

TEST_P(MatchRowTest, AFinishedMatch) {
  rally(0, 0.125, {1, 0});
  rally(1, std::nullopt, {1, 1});
  rally(2, 0.375, {2, 1});
  game({2, 1});
  writer_->on_match_over(summary(false, 3, 0.25));
  expect_as_written("finished");
  EXPECT_EQ(store_->get_match(id_).mean_landing_error, 0.25);
}

TEST_P(MatchRowTest, AMatchStoppedMidRallyWhoseOnlyLandingWasInTheRallyCutShort) {
  rally(0, std::nullopt, {0, 1});
  rally(1, 0.125, {0, 1}, false);  // stopped after its return landed: never committed
  writer_->on_match_over(summary(true, 1, 0.125));
  expect_as_written("stopped");
  EXPECT_EQ(store_->get_match(id_).mean_landing_error, std::nullopt);
  EXPECT_EQ(store_->get_match(id_).score, (std::pair<int, int>{0, 1}));
}

TEST_P(MatchRowTest, AMatchStoppedBetweenGames) {
  rally(0, 0.125, {1, 0});
  game({1, 0});
  writer_->on_match_over(summary(true, 1, 0.125));
  expect_as_written("stopped");
  EXPECT_EQ(store_->get_match(id_).games.size(), 1u);
}

TEST_P(MatchRowTest, AMatchAbortedAfterRallies) {
  rally(0, 0.125, {1, 0});
  rally(1, 0.375, {2, 0});
  rally(2, 0.125, {2, 1}, false);  // the rally that failed
  writer_->mark("aborted");
  expect_as_written("aborted");
  const MatchRecord stored = store_->get_match(id_);
  EXPECT_TRUE(stored.finished_at.has_value());
  EXPECT_EQ(stored.mean_landing_error, 0.25);  // the committed rallies' running mean
  EXPECT_EQ(stored.rallies, 2);
}

TEST_P(MatchRowTest, AMatchStoppedBeforeItBegan) {
  writer_->mark("stopped");
  expect_as_written("stopped");
  EXPECT_TRUE(store_->get_match(id_).finished_at.has_value());
}

PINGPONG_ON_EVERY_BACKEND(MatchRowTest);

}  // namespace
}  // namespace pingpong::store
