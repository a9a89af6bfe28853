// Tests of `pingpong evaluate` (server/main.cpp, server/cli/evaluate*.cpp), run as a child
// process: the JSON report and its counts, its table, the matches replayed by `pingpong match`
// from their seeds, the same report whatever the threads, every match in --db, and the exit
// status 2 naming the field for each bad argument. Fast: best-of-1 matches with state sensing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/api/history_api.hpp"
#include "server/store/store.hpp"
#include "tests/support/cli_fixture.hpp"

namespace {

using json = nlohmann::ordered_json;
using pingpong::testing::Result;
using Cli = pingpong::testing::CliFixture;

const std::vector<std::string> kEvaluate = {"evaluate",    "--strategies", "random,corner",
                                            "--opponents", "beginner",     "--matches",
                                            "2",           "--seed",       "5",
                                            "--sensing",   "state",        "--threads",
                                            "1",           "--json"};

std::vector<std::string> with(std::vector<std::string> args, const std::string& option,
                              const std::string& value) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] == option) {
      args[i + 1] = value;
      return args;
    }
  }
  args.insert(args.end() - 1, {option, value});  // before --json
  return args;
}

std::vector<std::string> without(std::vector<std::string> args, const std::string& option) {
  const auto it = std::find(args.begin(), args.end(), option);
  if (it != args.end()) args.erase(it, option == "--json" ? it + 1 : it + 2);
  return args;
}

// The standard error without the closing line about the wall time.
bool only_the_rate_line(const std::string& err) {
  return err.rfind("evaluated ", 0) == 0 && err.find("matches/s\n") != std::string::npos &&
         std::count(err.begin(), err.end(), '\n') == 1;
}

TEST_F(Cli, EvaluatePrintsAJsonReportWhoseCountsAddUp) {
  const Result r = run(kEvaluate);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(only_the_rate_line(r.err)) << r.err;  // not a terminal: no progress line
  const json j = json::parse(r.out);
  EXPECT_EQ(j["seed"], 5);
  EXPECT_EQ(j["matches_per_cell"], 2);
  EXPECT_EQ(j["best_of"], 1);
  EXPECT_EQ(j["sensing"], "state");
  EXPECT_EQ(j["robots"], json::array({"wrist"}));  // the default robot
  ASSERT_EQ(j["cells"].size(), 2u);                // 2 strategies × 1 opponent × 1 robot
  EXPECT_EQ(j["cells"][0]["strategy"], "random");
  EXPECT_EQ(j["cells"][1]["strategy"], "corner");
  for (const json& c : j["cells"]) {
    SCOPED_TRACE(c["strategy"].get<std::string>());
    EXPECT_EQ(c["opponent"], "beginner");
    EXPECT_EQ(c["robot"], "wrist");
    const int matches = c["matches"], wins = c["wins"];
    EXPECT_EQ(matches, 2);
    EXPECT_GE(wins, 0);
    EXPECT_LE(wins, matches);
    const double rate = c["win_rate"];
    EXPECT_DOUBLE_EQ(rate, static_cast<double>(wins) / matches);
    const double low = c["win_rate_ci95"][0], high = c["win_rate_ci95"][1];
    EXPECT_GE(low, 0.0);
    EXPECT_LE(high, 1.0);
    EXPECT_LE(low, rate);
    EXPECT_GE(high, rate);
    EXPECT_GT(high - low, 0.3);  // two matches say little
    EXPECT_EQ(c["match_seeds"], json::array({5, 6}));
    ASSERT_EQ(c["matches_detail"].size(), 2u);
    int detail_wins = 0, robot_points = 0, opponent_points = 0;
    for (std::size_t k = 0; k < 2; ++k) {
      const json& m = c["matches_detail"][k];
      EXPECT_EQ(m["seed"], 5 + static_cast<int>(k));
      detail_wins += m["winner"] == "robot" ? 1 : 0;
      robot_points += m["robot_points"].get<int>();
      opponent_points += m["opponent_points"].get<int>();
      ASSERT_EQ(m["games"].size(), 1u);
      EXPECT_EQ(m["games"][0][0], m["robot_points"]);
      EXPECT_FALSE(m.contains("match_id"));  // no --db
    }
    EXPECT_EQ(detail_wins, wins);
    EXPECT_EQ(c["robot_points"], robot_points);
    EXPECT_EQ(c["opponent_points"], opponent_points);
    EXPECT_DOUBLE_EQ(c["points_won"].get<double>(),
                     static_cast<double>(robot_points) / (robot_points + opponent_points));
    const int strikes = c["robot_strikes"], on_table = c["returns_on_table"];
    EXPECT_GT(strikes, 0);
    EXPECT_LE(on_table, strikes);
    EXPECT_DOUBLE_EQ(c["on_table_rate"].get<double>(), static_cast<double>(on_table) / strikes);
    EXPECT_GE(c["landed_strikes"].get<int>(), on_table);
    ASSERT_TRUE(c["median_placement_error"].is_number());
    EXPECT_GT(c["median_placement_error"].get<double>(), 0.0);
    EXPECT_LT(c["median_placement_error"].get<double>(), 1.0);
  }
}

TEST_F(Cli, EvaluatePlaysTheMatchesPingpongMatchPlaysFromTheSameSeeds) {
  const Result r = run(with(kEvaluate, "--strategies", "corner"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json cell = json::parse(r.out)["cells"][0];
  for (std::size_t k = 0; k < 2; ++k) {
    const Result m = run({"match", "--strategy", "corner", "--opponent", "beginner", "--best-of",
                          "1", "--seed", std::to_string(5 + k), "--sensing", "state", "--json"});
    ASSERT_EQ(m.exit_code, 0) << m.err;
    const json one = json::parse(m.out);
    EXPECT_EQ(cell["matches_detail"][k]["event_hash"], one["event_hash"]) << k;
    EXPECT_EQ(cell["matches_detail"][k]["robot_points"], one["robot_points"]) << k;
  }
}

TEST_F(Cli, EvaluateGivesTheSameReportForTheSameSeedWhateverTheThreads) {
  const Result one = run(kEvaluate);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const Result again = run(kEvaluate);
  EXPECT_EQ(again.out, one.out);
  const Result two = run(with(kEvaluate, "--threads", "2"));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(two.out, one.out);
  EXPECT_NE(two.err.find("on 2 threads"), std::string::npos) << two.err;
  const Result many = run(with(kEvaluate, "--threads", "7"));  // more workers than matches
  EXPECT_EQ(many.out, one.out);
  const Result other = run(with(kEvaluate, "--seed", "9"));
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_NE(json::parse(other.out)["cells"][0]["matches_detail"][0]["event_hash"],
            json::parse(one.out)["cells"][0]["matches_detail"][0]["event_hash"]);
}

TEST_F(Cli, EvaluatePrintsATableWithARowACellAsInTheJson) {
  const Result j = run(kEvaluate);
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const json report = json::parse(j.out);
  const Result t = run(without(kEvaluate, "--json"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  std::istringstream lines(t.out);
  std::vector<std::string> rows;
  std::string line, header;
  while (std::getline(lines, line)) {
    if (line.rfind("strategy ", 0) == 0) header = line;
    if (line.rfind("random ", 0) == 0 || line.rfind("corner ", 0) == 0) rows.push_back(line);
  }
  EXPECT_NE(t.out.find("seeds 5 to 6"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("sensing: state"), std::string::npos) << t.out;
  for (const char* column : {"opponent", "robot", "matches", "wins", "win rate", "95% CI",
                             "points won", "on table", "median error"}) {
    EXPECT_NE(header.find(column), std::string::npos) << column << " in " << header;
  }
  ASSERT_EQ(rows.size(), 2u) << t.out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const json& c = report["cells"][i];
    std::istringstream row(rows[i]);
    std::string strategy, opponent, robot;
    int matches = 0, wins = 0;
    row >> strategy >> opponent >> robot >> matches >> wins;
    EXPECT_EQ(strategy, c["strategy"]);
    EXPECT_EQ(opponent, c["opponent"]);
    EXPECT_EQ(robot, c["robot"]);
    EXPECT_EQ(matches, c["matches"]);
    EXPECT_EQ(wins, c["wins"]);
    char text[160];
    std::snprintf(text, sizeof text, "%.1f%%", 100.0 * c["win_rate"].get<double>());
    EXPECT_NE(rows[i].find(text), std::string::npos) << text << " in " << rows[i];
    std::snprintf(text, sizeof text, "%.1f-%.1f%%", 100.0 * c["win_rate_ci95"][0].get<double>(),
                  100.0 * c["win_rate_ci95"][1].get<double>());
    EXPECT_NE(rows[i].find(text), std::string::npos) << text << " in " << rows[i];
    std::snprintf(text, sizeof text, "%.1f%%", 100.0 * c["points_won"].get<double>());
    EXPECT_NE(rows[i].find(text), std::string::npos) << text << " in " << rows[i];
    std::snprintf(text, sizeof text, "%.1f%%", 100.0 * c["on_table_rate"].get<double>());
    EXPECT_NE(rows[i].find(text), std::string::npos) << text << " in " << rows[i];
    std::snprintf(text, sizeof text, "%.1f mm", 1000.0 * c["median_placement_error"].get<double>());
    EXPECT_NE(rows[i].find(text), std::string::npos) << text << " in " << rows[i];
  }
}

TEST_F(Cli, EvaluateRecordsEveryMatchInTheStore) {
  const std::string db = (dir_ / "history.db").string();
  const Result r = run(with(with(kEvaluate, "--db", db), "--threads", "2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json report = json::parse(r.out);
  std::set<std::int64_t> ids;
  for (const json& c : report["cells"]) {
    for (const json& m : c["matches_detail"]) ids.insert(m["match_id"].get<std::int64_t>());
  }
  EXPECT_EQ(ids.size(), 4u);
  auto store = pingpong::store::Store::open(db);
  EXPECT_EQ(store->count_matches("finished"), 4);
  EXPECT_EQ(store->count_matches("running"), 0);
  const auto stats =
      pingpong::api::stats_json(*store, {pingpong::store::StatsBy::kStrategy, {}, {}});
  ASSERT_EQ(stats["by_strategy"].size(), 2u);  // corner, random (sorted by key)
  for (const auto& s : stats["by_strategy"]) {
    const std::size_t cell = s["key"] == "random" ? 0 : 1;
    EXPECT_EQ(s["matches"], 2);
    EXPECT_EQ(s["wins"], report["cells"][cell]["wins"]);
    EXPECT_EQ(s["robot_strikes"], report["cells"][cell]["robot_strikes"]);
  }
  for (std::int64_t id : ids) {
    const auto m = pingpong::api::match_json(*store, id);
    EXPECT_EQ(m["opponent"], "beginner");
    EXPECT_TRUE(m["seed"] == 5 || m["seed"] == 6) << m["seed"];
    EXPECT_EQ(m["sensing"], "state");
    // Its event stream too (as `match --db`, store_cli_test): match_started … match_over, the
    // rallies' parts between, the seq without a gap.
    pingpong::store::PageRequest page;
    page.page_size = 200;
    const auto events = store->list_events(id, page);
    ASSERT_FALSE(events.records.empty()) << "match " << id << " has no stored events";
    ASSERT_FALSE(events.next_page_token.has_value()) << "a beginner's best of 1 fits one page";
    std::int64_t next = 0;
    int rally_parts = 0;
    for (const auto& record : events.records) {
      EXPECT_EQ(record.first_seq, next) << "match " << id;
      next = record.last_seq + 1;
      if (record.rally) ++rally_parts;
    }
    EXPECT_GE(rally_parts, m["rallies"].get<int>());  // a game_over is its rally's part too
    EXPECT_NE(events.records.front().envelopes.find("\"type\":\"match_started\""),
              std::string::npos);
    EXPECT_NE(events.records.back().envelopes.find("\"type\":\"match_over\""),
              std::string::npos);
    EXPECT_NE(events.records.back().envelopes.find("\"status\":\"finished\""),
              std::string::npos);
  }
}

TEST_F(Cli, EvaluateRejectsBadArgumentsNamingTheField) {
  struct Case {
    std::vector<std::string> args;
    std::string field;
    std::string also;  // more the message must say
  };
  const std::vector<Case> cases = {
      {with(kEvaluate, "--strategies", "random,nope"), "strategies", "known: corner, random"},
      {with(kEvaluate, "--strategies", ""), "strategies", "at least one"},
      {with(kEvaluate, "--strategies", "random,,corner"), "strategies", "empty"},
      {with(kEvaluate, "--strategies", "random,random"), "strategies", "twice"},
      {without(kEvaluate, "--strategies"), "strategies", "at least one"},
      {with(kEvaluate, "--opponents", "beginner,nope"), "opponents", "nope"},
      {with(kEvaluate, "--opponents", "beginner,beginner"), "opponents", "twice"},
      {without(kEvaluate, "--opponents"), "opponents", "at least one"},
      {with(kEvaluate, "--robots", "wrist,arm"), "robots", "arm"},
      {with(kEvaluate, "--robots", ""), "robots", "at least one"},
      {with(kEvaluate, "--matches", "0"), "matches", "from 1 to 100000"},
      {with(kEvaluate, "--matches", "100001"), "matches", "100001"},
      {with(kEvaluate, "--matches", "99999999999999999999"), "matches", "from 1"},
      {with(kEvaluate, "--matches", "two"), "matches", "two"},
      {with(kEvaluate, "--threads", "0"), "threads", "from 1 to 256"},
      {with(kEvaluate, "--threads", "1000"), "threads", "1000"},
      {with(kEvaluate, "--seed", "9007199254740991"), "seed", "2^53"},
      {with(kEvaluate, "--best-of", "4"), "best_of", ""},
      {with(kEvaluate, "--preset", "fast"), "preset", "paper or default"},
      {with(kEvaluate, "--sensing", "sonar"), "--sensing", "camera or state"},
      {with(kEvaluate, "--camera-hz", "100"), "--camera-hz", "only with --sensing camera"},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    SCOPED_TRACE(c.field + " " + r.err);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err.rfind("error: " + c.field + ": ", 0), 0u);
    EXPECT_NE(r.err.find(c.also), std::string::npos);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  }
  const std::string bad_db = (dir_ / "no" / "such" / "folder.db").string();
  const Result db = run(with(kEvaluate, "--db", bad_db));
  EXPECT_EQ(db.exit_code, 2);
  EXPECT_EQ(db.err.rfind("error: db: ", 0), 0u) << db.err;
}

}  // namespace
