// Tests of evaluate's report (server/cli/evaluate_report.cpp) on synthetic outcomes: the Wilson
// interval against known values, the aggregation of a cell's matches (the pooled median
// placement error), the cells' order and seeds, and the checks of a spec.
#include <gtest/gtest.h>

#include "server/api/opponent_api.hpp"
#include "server/cli/evaluate.hpp"
#include "server/cli/evaluate_report.hpp"

namespace {

using namespace pingpong;

TEST(WilsonInterval, MatchesKnownValuesAndStaysInZeroToOne) {
  const cli::Interval a = cli::wilson_interval(7, 10);  // p = 0.7, z = 1.96
  EXPECT_NEAR(a.low, 0.3968, 1e-4);
  EXPECT_NEAR(a.high, 0.8922, 1e-4);
  const cli::Interval none = cli::wilson_interval(0, 20);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.1611, 1e-4);
  const cli::Interval all = cli::wilson_interval(20, 20);
  EXPECT_NEAR(all.low, 0.8389, 1e-4);
  EXPECT_EQ(all.high, 1.0);
  const cli::Interval half = cli::wilson_interval(50, 100);  // symmetric about 0.5
  EXPECT_NEAR(half.low + half.high, 1.0, 1e-12);
  EXPECT_NEAR(half.low, 0.4038, 1e-4);
}

cli::EvaluateSpec two_by_one() {
  cli::EvaluateSpec spec;
  spec.strategies = {"random", "corner"};
  spec.opponents = {api::decode_opponent(api::json("beginner"))};
  spec.robots = {api::named_robot("wrist")};
  spec.matches = 2;
  spec.seed = 10;
  return spec;
}

TEST(EvaluateReport, AggregatesEachCellsMatchesInOrder) {
  const cli::EvaluateSpec spec = two_by_one();
  cli::EvaluateRun run;
  run.cells = cli::evaluate_cells(spec);
  ASSERT_EQ(run.cells.size(), 2u);
  run.matches.resize(4);
  auto set = [&](std::size_t i, bool won, int rp, int op, int strikes, int on_table,
                 std::vector<double> errors) {
    auto& m = run.matches[i];
    m.seed = cli::evaluate_seed(spec, static_cast<int>(i % 2));
    m.summary.winner = won ? match::Player::kRobot : match::Player::kOpponent;
    m.summary.robot_points = rp;
    m.summary.opponent_points = op;
    m.summary.robot_strikes = strikes;
    m.summary.robot_returns_on_table = on_table;
    m.placement_errors = std::move(errors);
  };
  set(0, true, 11, 5, 10, 8, {0.03, 0.01});
  set(1, false, 9, 11, 6, 3, {0.02, 0.10});
  set(2, false, 2, 11, 4, 0, {});
  set(3, false, 4, 11, 2, 1, {});
  const auto cells = cli::aggregate(spec, run);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0].strategy, "random");
  EXPECT_EQ(cells[0].wins, 1);
  EXPECT_DOUBLE_EQ(cells[0].win_rate, 0.5);
  EXPECT_EQ(cells[0].robot_points, 20);
  EXPECT_EQ(cells[0].opponent_points, 16);
  EXPECT_DOUBLE_EQ(cells[0].points_won, 20.0 / 36.0);
  EXPECT_DOUBLE_EQ(cells[0].on_table_rate, 11.0 / 16.0);  // pooled, not a mean of ratios
  EXPECT_EQ(cells[0].landed_strikes, 4);
  ASSERT_TRUE(cells[0].median_placement_error);
  EXPECT_DOUBLE_EQ(*cells[0].median_placement_error, 0.025);  // of 0.01, 0.02, 0.03, 0.10
  EXPECT_EQ(cells[1].strategy, "corner");
  EXPECT_EQ(cells[1].wins, 0);
  EXPECT_EQ(cells[1].win_rate_ci95.low, 0.0);
  EXPECT_FALSE(cells[1].median_placement_error);

  const api::json j = cli::report_json(spec, run, cells, false);
  EXPECT_TRUE(j["cells"][1]["median_placement_error"].is_null());
  EXPECT_EQ(j["cells"][1]["match_seeds"], api::json::array({10, 11}));
  const std::string table = cli::report_table(spec, cells, "state");
  EXPECT_NE(table.find("seeds 10 to 11"), std::string::npos) << table;
  EXPECT_NE(table.find("25.0 mm"), std::string::npos) << table;
}

TEST(EvaluateSpec, CellsRunStrategiesThenOpponentsThenRobots) {
  cli::EvaluateSpec spec = two_by_one();
  spec.opponents.push_back(api::decode_opponent(api::json("advanced")));
  spec.robots.push_back(api::named_robot("paper"));
  const auto cells = cli::evaluate_cells(spec);
  ASSERT_EQ(cells.size(), 8u);
  EXPECT_EQ(cells[1].robot, 1);
  EXPECT_EQ(cells[2].opponent, 1);
  EXPECT_EQ(cells[4].strategy, 1);
  EXPECT_EQ(cli::evaluate_seed(spec, 0), 10u);
  EXPECT_EQ(cli::evaluate_seed(spec, 7), 17u);
}

TEST(EvaluateSpec, CheckNamesTheField) {
  auto field_of = [](const cli::EvaluateSpec& spec) -> std::string {
    try {
      cli::check_spec(spec);
    } catch (const api::FieldError& e) {
      return e.field();
    }
    return "";
  };
  EXPECT_EQ(field_of(two_by_one()), "");
  cli::EvaluateSpec s = two_by_one();
  s.strategies = {};
  EXPECT_EQ(field_of(s), "strategies");
  s = two_by_one();
  s.robots = {};
  EXPECT_EQ(field_of(s), "robots");
  s = two_by_one();
  s.matches = 0;
  EXPECT_EQ(field_of(s), "matches");
  s = two_by_one();
  s.threads = 0;
  EXPECT_EQ(field_of(s), "threads");
  s = two_by_one();
  s.best_of = 2;
  EXPECT_EQ(field_of(s), "best_of");
}

}  // namespace
