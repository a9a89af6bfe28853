// A whole simulated match (engine/match/match.hpp): it finishes, its scores are legal ITTF end
// states, it replays bit for bit from its seed, and the observer sees a consistent sequence.
#include "engine/match/match.hpp"

#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "strategies/registry.hpp"

namespace {

using namespace pingpong;
using match::MatchConfig;
using match::MatchSummary;
using match::Player;

MatchConfig paper_config(const match::OpponentProfile& opponent, std::uint64_t seed) {
  MatchConfig config;
  config.rules.best_of = 1;
  config.opponent = opponent;
  config.planner = match::match_planner_options(planner::Preset::kPaper);
  config.seed = seed;
  return config;
}

bool legal_game(const std::pair<int, int>& g) {
  const int hi = std::max(g.first, g.second);
  const int lo = std::min(g.first, g.second);
  return hi >= 11 && hi - lo >= 2 && (hi == 11 || hi - lo == 2);
}

// Records the sequence of events by kind.
class Recorder : public match::MatchObserver {
 public:
  std::vector<std::string> kinds;
  int points = 0, games = 0, rallies = 0, incoming = 0, planned = 0, executed = 0, serves = 0;
  int strikes_in_rally = 0;
  bool robot_served = false;
  std::vector<match::PointEvent> point_events;
  bool samples_ok = true;
  void on_match_started(const MatchConfig&) override { kinds.push_back("match_started"); }
  void on_rally_started(int rally, Player server) override {
    EXPECT_EQ(rally, rallies);
    ++rallies;
    strikes_in_rally = 0;
    robot_served = server == Player::kRobot;
    kinds.push_back("rally");
  }
  void on_ball_incoming(const match::BallIncoming& b) override {
    ++incoming;
    samples_ok = samples_ok && !b.times.empty() && b.times.size() == b.positions.size() &&
                 (b.serve ? b.times.front() == 0.0 : b.times.back() == b.lead_time);
    kinds.push_back("incoming");
  }
  void on_strike_planned(const planner::StrikePlan&, const match::ShotIntent& intent,
                         const match::StrikePlanInfo& info) override {
    ++planned;
    EXPECT_LE(intent.objectives.size(), planner::kMaxObjectives);
    // The robot's strikes count 0, 1, 2 … in every rally, its serve included.
    EXPECT_EQ(info.strike_in_rally, strikes_in_rally) << "rally " << info.rally_index;
    EXPECT_EQ(info.serve, info.strike_in_rally == 0 && robot_served);
    if (info.serve) ++serves;
    ++strikes_in_rally;
    kinds.push_back("planned");
  }
  void on_strike_executed(const match::StrikeExecuted& s) override {
    EXPECT_EQ(s.strike_in_rally, strikes_in_rally - 1) << "rally " << s.rally_index;
    ++executed;
    samples_ok = samples_ok && s.times.size() == s.positions.size() && (!s.hit || !s.times.empty());
    kinds.push_back("executed");
  }
  void on_ball_landed(const match::BallLanded&) override { kinds.push_back("landed"); }
  void on_point(const match::PointEvent& p) override {
    ++points;
    point_events.push_back(p);
    kinds.push_back("point");
  }
  void on_game_over(const match::GameOver&) override {
    ++games;
    kinds.push_back("game_over");
  }
  void on_match_over(const MatchSummary&) override { kinds.push_back("match_over"); }
};

void expect_same(const MatchSummary& a, const MatchSummary& b) {
  EXPECT_EQ(a.event_hash, b.event_hash);
  EXPECT_EQ(a.winner, b.winner);
  EXPECT_EQ(a.games, b.games);
  EXPECT_EQ(a.rallies, b.rallies);
  EXPECT_EQ(a.robot_strikes, b.robot_strikes);
  EXPECT_EQ(a.robot_returns_on_table, b.robot_returns_on_table);
  EXPECT_EQ(a.mean_landing_error, b.mean_landing_error);
  EXPECT_EQ(a.robot_points, b.robot_points);
  EXPECT_EQ(a.opponent_points, b.opponent_points);
}

class WholeMatch : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(WholeMatch, IsLegalReplaysAndReportsConsistently) {
  const std::string strategy_name = std::get<0>(GetParam());
  const match::OpponentProfile profiles[] = {match::beginner(), match::intermediate(),
                                             match::advanced()};
  const auto& profile = profiles[std::get<1>(GetParam())];
  const auto strategy =
      strategies::Registry::global().create(strategy_name, nlohmann::json::object());
  const MatchConfig config = paper_config(profile, 11);

  Recorder recorder;
  const MatchSummary a = match::play_match(config, *strategy, &recorder);
  // Legal end state: one game, won at 11+ by 2.
  ASSERT_EQ(a.games.size(), 1u);
  EXPECT_TRUE(legal_game(a.games[0])) << a.games[0].first << "-" << a.games[0].second;
  EXPECT_EQ(a.winner, a.games[0].first > a.games[0].second ? Player::kRobot : Player::kOpponent);
  EXPECT_EQ(a.robot_points, a.games[0].first);
  EXPECT_EQ(a.opponent_points, a.games[0].second);
  EXPECT_EQ(a.rallies, a.robot_points + a.opponent_points);
  EXPECT_LE(a.robot_returns_on_table, a.robot_strikes);
  EXPECT_GE(a.mean_landing_error, 0.0);

  // The observer's sequence.
  ASSERT_FALSE(recorder.kinds.empty());
  EXPECT_EQ(recorder.kinds.front(), "match_started");
  EXPECT_EQ(recorder.kinds.back(), "match_over");
  EXPECT_EQ(recorder.rallies, a.rallies);
  EXPECT_EQ(recorder.points, a.rallies);
  EXPECT_EQ(recorder.games, static_cast<int>(a.games.size()));
  EXPECT_EQ(recorder.executed, a.robot_strikes);
  EXPECT_EQ(recorder.incoming, recorder.planned);
  EXPECT_GT(recorder.serves, 0);  // the strike numbering was checked across robot serves
  EXPECT_TRUE(recorder.samples_ok);
  // Exactly one point between consecutive rally starts, and the game over right after the last.
  int points_in_rally = -1;
  for (const auto& k : recorder.kinds) {
    if (k == "rally") {
      EXPECT_NE(points_in_rally, 0);
      points_in_rally = 0;
    } else if (k == "point") {
      ++points_in_rally;
      EXPECT_EQ(points_in_rally, 1);
    }
  }
  EXPECT_EQ(recorder.kinds[recorder.kinds.size() - 2], "game_over");
  EXPECT_EQ(recorder.point_events.back().score, a.games[0]);
  for (const auto& p : recorder.point_events) {
    EXPECT_EQ(p.reason_text, match::to_string(p.reason));
  }

  // Replays identically (without an observer too: observing changes nothing), and a different
  // seed gives a different match.
  expect_same(a, match::play_match(config, *strategy));
  MatchConfig other = config;
  other.seed = 12;
  EXPECT_NE(match::play_match(other, *strategy).event_hash, a.event_hash);
}

INSTANTIATE_TEST_SUITE_P(
    StrategiesAndProfiles, WholeMatch,
    ::testing::Combine(::testing::Values("random", "corner", "spin-heavy"),
                       ::testing::Values(0, 1, 2)),
    [](const auto& param_info) {
      std::string name = std::get<0>(param_info.param);
      for (auto& c : name) {
        if (c == '-') c = '_';
      }
      return name + "_" + std::to_string(std::get<1>(param_info.param));
    });

TEST(Match, BestOfThreeEndsWhenOneSideWinsTwoGames) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  MatchConfig config = paper_config(match::intermediate(), 5);
  config.rules.best_of = 3;
  config.first_server = Player::kRobot;
  Recorder recorder;
  const MatchSummary s = match::play_match(config, *strategy, &recorder);
  ASSERT_GE(s.games.size(), 2u);
  ASSERT_LE(s.games.size(), 3u);
  int robot_games = 0, points = 0;
  for (const auto& g : s.games) {
    EXPECT_TRUE(legal_game(g));
    robot_games += g.first > g.second ? 1 : 0;
    points += g.first + g.second;
  }
  const int opponent_games = static_cast<int>(s.games.size()) - robot_games;
  EXPECT_EQ(std::max(robot_games, opponent_games), 2);
  EXPECT_EQ(s.winner, robot_games == 2 ? Player::kRobot : Player::kOpponent);
  EXPECT_EQ(points, s.rallies);
  EXPECT_EQ(recorder.games, static_cast<int>(s.games.size()));
}

TEST(Match, CoachObjectivesChangeTheMatchAndAreCapped) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  MatchConfig config = paper_config(match::beginner(), 9);
  const MatchSummary plain = match::play_match(config, *strategy);
  config.coach_objectives.assign(
      20, planner::Objective{planner::Quantity::kLandingSpeed, planner::Goal::kMax, 0.01});
  Recorder recorder;
  const MatchSummary coached = match::play_match(config, *strategy, &recorder);
  EXPECT_NE(plain.event_hash, coached.event_hash);
  EXPECT_GT(recorder.planned, 0);
}

// Stops the match before rally `stop_at`, and from rally `change_at` on plays with `strategy`
// and `objectives`.
class Controller : public match::MatchObserver {
 public:
  int stop_at = -1, change_at = -1;
  const match::ShotChooser* strategy = nullptr;
  std::optional<std::vector<planner::Objective>> objectives;
  int rallies_started = 0, controls = 0, planned = 0, timed = 0;
  bool over = false, stopped = false;
  void before_rally(int rally, match::RallyControl& control) override {
    ++controls;
    if (rally == stop_at) control.stop = true;
    if (rally == change_at) {
      control.strategy = strategy;
      control.coach_objectives = objectives;
    }
  }
  void on_rally_started(int, Player) override { ++rallies_started; }
  std::vector<std::string> points;  // each point's winner, reason and detail
  void on_point(const match::PointEvent& p) override {
    points.push_back(std::string(match::to_string(p.winner)) + " " + p.reason_text + " " +
                     p.detail);
  }
  void on_strike_planned(const planner::StrikePlan& plan, const match::ShotIntent&,
                         const match::StrikePlanInfo& info) override {
    ++planned;
    if (info.plan_time > 0.0) ++timed;
    EXPECT_GE(info.evaluations, plan.evaluations);
  }
  void on_match_over(const MatchSummary& s) override {
    over = true;
    stopped = s.stopped;
  }
};

TEST(Match, BeforeRallyStopsTheMatchAndReportsIt) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  MatchConfig config = paper_config(match::beginner(), 3);
  Controller controller;
  controller.stop_at = 4;
  const MatchSummary s = match::play_match(config, *strategy, &controller);
  EXPECT_TRUE(s.stopped);
  EXPECT_TRUE(controller.over);
  EXPECT_TRUE(controller.stopped);
  EXPECT_EQ(s.rallies, 4);
  EXPECT_EQ(controller.rallies_started, 4);
  EXPECT_EQ(s.robot_points + s.opponent_points, 4);
  EXPECT_EQ(s.winner, s.robot_points >= s.opponent_points ? Player::kRobot : Player::kOpponent);
  // A match that is not stopped says so.
  Controller none;
  const MatchSummary full = match::play_match(config, *strategy, &none);
  EXPECT_FALSE(full.stopped);
  EXPECT_GE(none.controls, full.rallies);
}

// Asks stop_now once the robot has executed `stop_after` strikes: mid-rally, after the robot's stroke.
class MidRallyStopper : public match::MatchObserver {
 public:
  int stop_after = 0;
  int executed = 0, executed_at_stop = -1, polls = 0, points = 0, rallies_started = 0;
  int rally_at_stop = -1, rally = -1;
  bool over = false, stopped = false;
  int rallies_in_summary = -1;
  void on_rally_started(int r, Player) override {
    ++rallies_started;
    rally = r;
  }
  void on_strike_executed(const match::StrikeExecuted&) override { ++executed; }
  bool stop_now() override {
    ++polls;
    if (executed < stop_after) return false;
    if (executed_at_stop < 0) {
      executed_at_stop = executed;
      rally_at_stop = rally;
    }
    return true;
  }
  void on_point(const match::PointEvent&) override { ++points; }
  void on_match_over(const MatchSummary& s) override {
    over = true;
    stopped = s.stopped;
    rallies_in_summary = s.rallies;
  }
};

TEST(Match, StopNowEndsTheMatchMidRallyUnscored) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  MatchConfig config = paper_config(match::intermediate(), 4);
  MidRallyStopper stopper;
  stopper.stop_after = 3;  // a few of the robot's strikes in: some rally is under way
  const MatchSummary s = match::play_match(config, *strategy, &stopper);
  ASSERT_TRUE(stopper.over);
  EXPECT_TRUE(s.stopped);
  EXPECT_TRUE(stopper.stopped);
  ASSERT_GE(stopper.executed_at_stop, 3) << "the robot struck three times before the stop";
  // Not one strike more once stop_now said so, and the rally it stopped in was not scored: the
  // points are those of the rallies before it.
  EXPECT_EQ(stopper.executed, stopper.executed_at_stop);
  EXPECT_EQ(stopper.points, stopper.rally_at_stop);
  EXPECT_EQ(s.rallies, stopper.rally_at_stop);
  EXPECT_EQ(s.robot_points + s.opponent_points, stopper.rally_at_stop);
  EXPECT_GE(stopper.rallies_started, stopper.rally_at_stop + 1);  // lets replay a rally index
  // The same match without a stop goes on past that point, and replays identically.
  MidRallyStopper never;
  never.stop_after = 1 << 30;
  const MatchSummary full = match::play_match(config, *strategy, &never);
  EXPECT_FALSE(full.stopped);
  EXPECT_GT(never.executed, stopper.executed);
  EXPECT_GT(never.polls, 0);
}

TEST(Match, StrategyAndObjectivesChangeFromTheNextRallyOnly) {
  const auto random = strategies::Registry::global().create("random", nlohmann::json::object());
  const auto corner = strategies::Registry::global().create("corner", nlohmann::json::object());
  MatchConfig config = paper_config(match::beginner(), 11);
  // Changing to the same strategy (and leaving the objectives) from rally 3 changes nothing.
  Controller same;
  same.change_at = 3;
  same.strategy = random.get();
  const MatchSummary plain = match::play_match(config, *random, nullptr);
  // (an observer's presence does not change the match either)
  const MatchSummary with_same = match::play_match(config, *random, &same);
  EXPECT_EQ(plain.event_hash, with_same.event_hash);
  // Changing to the corner strategy with a coach term from rally 3 changes the match, and is
  // the same as a match of the same seed changed the same way.
  Controller changed;
  changed.change_at = 3;
  changed.strategy = corner.get();
  changed.objectives = std::vector<planner::Objective>{
      planner::Objective{planner::Quantity::kLandingSpeed, planner::Goal::kMax, 0.01}};
  const MatchSummary a = match::play_match(config, *random, &changed);
  Controller again = changed;
  const MatchSummary b = match::play_match(config, *random, &again);
  EXPECT_NE(a.event_hash, plain.event_hash);
  EXPECT_EQ(a.event_hash, b.event_hash);
  // The first three rallies are the same as without the change: it applies from rally 3 on.
  ASSERT_GE(same.points.size(), 3u);
  ASSERT_GE(changed.points.size(), 3u);
  EXPECT_EQ(std::vector<std::string>(same.points.begin(), same.points.begin() + 3),
            std::vector<std::string>(changed.points.begin(), changed.points.begin() + 3));
  EXPECT_NE(same.points, changed.points);
}

TEST(Match, AnInjectedClockTimesEveryPlanWithoutChangingTheMatch) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  MatchConfig config = paper_config(match::beginner(), 13);
  const MatchSummary plain = match::play_match(config, *strategy);
  double now = 0.0;
  config.clock = [&now] { return now += 0.001; };
  Controller controller;
  const MatchSummary timed = match::play_match(config, *strategy, &controller);
  EXPECT_EQ(plain.event_hash, timed.event_hash);
  ASSERT_GT(controller.planned, 0);
  EXPECT_EQ(controller.timed, controller.planned);
}

TEST(Match, InvalidRulesThrow) {
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  MatchConfig config = paper_config(match::beginner(), 1);
  config.rules.best_of = 4;
  EXPECT_THROW(match::play_match(config, *strategy), std::invalid_argument);
}

}  // namespace
