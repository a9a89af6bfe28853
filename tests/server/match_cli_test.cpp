// Tests of `pingpong match` (server/main.cpp), run as a child process: the JSON summary, its
// replay from the seed, and the exit status 2 naming the field for bad arguments.
#include <fcntl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_fixture.hpp"

#ifndef PINGPONG_BIN
#error "PINGPONG_BIN must name the pingpong program"
#endif

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

using pingpong::testing::Result;
using Cli = pingpong::testing::CliFixture;

const std::vector<std::string> kMatch = {"match",    "--strategy", "random", "--opponent",
                                          "beginner", "--best-of",  "1",      "--seed",
                                          "3",        "--json",     "--preset", "paper"};

std::vector<std::string> with(std::vector<std::string> args, const std::string& option,
                              const std::string& value) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] == option) args[i + 1] = value;
  }
  return args;
}

TEST_F(Cli, MatchPrintsItsSummaryAsJsonAndReplaysFromItsSeed) {
  const Result a = run(kMatch);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.err, "");  // standard error is not a terminal: no progress bar
  const json j = json::parse(a.out);
  for (const char* key : {"winner", "games", "rallies", "robot_strikes", "robot_returns_on_table",
                          "mean_landing_error", "robot_points", "opponent_points", "event_hash",
                          "seed", "strategy", "opponent"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["winner"] == "robot" || j["winner"] == "opponent");
  ASSERT_EQ(j["games"].size(), 1u);
  const int r = j["games"][0][0].get<int>();
  const int o = j["games"][0][1].get<int>();
  EXPECT_GE(std::max(r, o), 11);
  EXPECT_GE(std::abs(r - o), 2);
  EXPECT_EQ(j["rallies"].get<int>(), r + o);
  EXPECT_EQ(j["seed"].get<int>(), 3);
  EXPECT_EQ(j["strategy"], "random");
  EXPECT_EQ(j["opponent"], "beginner");

  const Result b = run(kMatch);
  EXPECT_EQ(b.exit_code, 0);
  EXPECT_EQ(a.out, b.out);
  const Result c = run(with(kMatch, "--seed", "4"));
  EXPECT_EQ(c.exit_code, 0);
  EXPECT_NE(json::parse(c.out)["event_hash"], j["event_hash"]);
}

TEST_F(Cli, MatchPrintsAHumanSummaryWithoutJson) {
  std::vector<std::string> args = kMatch;
  args.erase(args.begin() + 9);  // --json
  const Result r = run(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wins"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("event hash"), std::string::npos) << r.out;
}

TEST_F(Cli, MatchRejectsBadArgumentsNamingTheField) {
  const Result s = run(with(kMatch, "--strategy", "nope"));
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_NE(s.err.find("strategy"), std::string::npos) << s.err;
  EXPECT_EQ(s.out, "");
  const Result o = run(with(kMatch, "--opponent", "nope"));
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("opponent"), std::string::npos) << o.err;
  const Result b = run(with(kMatch, "--best-of", "4"));
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("best_of"), std::string::npos) << b.err;
  std::vector<std::string> params = kMatch;
  params.insert(params.begin() + 3, {"--strategy-params", R"({"margin": 7})"});
  const Result p = run(params);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.err.find("params.margin"), std::string::npos) << p.err;
  const Result q = run(with(kMatch, "--preset", "fast"));
  EXPECT_EQ(q.exit_code, 2);
  EXPECT_NE(q.err.find("preset"), std::string::npos) << q.err;
}

TEST_F(Cli, MatchPlaysTheWristByDefaultOrTheNamedOrDescribedRobot) {
  const Result wrist = run(kMatch);
  ASSERT_EQ(wrist.exit_code, 0) << wrist.err;
  EXPECT_EQ(json::parse(wrist.out)["robot"], "wrist");
  std::vector<std::string> named = kMatch;
  named.insert(named.end(), {"--robot", "wrist"});
  EXPECT_EQ(run(named).out, wrist.out);  // the default is the wrist, bit for bit
  const Result paper = run(with(named, "--robot", "paper"));
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_EQ(json::parse(paper.out)["robot"], "paper");
  EXPECT_NE(json::parse(paper.out)["event_hash"], json::parse(wrist.out)["event_hash"]);
  const Result custom =
      run(with(named, "--robot", std::string(PINGPONG_EXAMPLES_DIR) + "/robot_slow_wrist.json"));
  ASSERT_EQ(custom.exit_code, 0) << custom.err;
  EXPECT_EQ(json::parse(custom.out)["robot"], "slow wrist");
  // The human summary names the robot too.
  std::vector<std::string> human = with(named, "--robot", "paper");
  human.erase(human.begin() + 9);  // --json
  EXPECT_NE(run(human).out.find("robot paper"), std::string::npos);
}

TEST_F(Cli, MatchAndTrainRefuseABadRobotNamingTheField) {
  std::vector<std::string> args = kMatch;
  args.insert(args.end(), {"--robot", "scara"});
  Result r = run(args);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: robot: "), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  const fs::path bad = file("robot.json", R"({"base": "wrist", "wrist": {"yaw": {"limit": 1.4}}})");
  r = run(with(args, "--robot", bad.string()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("robot.wrist.yaw.limit: must be in (0, 1.3963]"), std::string::npos)
      << r.err;
  const fs::path broken = file("broken.json", R"({"base": )");
  r = run(with(args, "--robot", broken.string()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("robot: invalid JSON"), std::string::npos) << r.err;
  const std::string drill = std::string(PINGPONG_EXAMPLES_DIR) + "/drill_forehand_backhand.json";
  r = run({"train", "--drill", drill, "--strategy", "random", "--robot", bad.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("robot.wrist.yaw.limit"), std::string::npos) << r.err;
  r = run({"train", "--drill", drill, "--strategy", "random", "--robot",
           (dir_ / "missing.json").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error: robot: "), std::string::npos) << r.err;
}

TEST_F(Cli, MatchAcceptsAnOpponentProfileFile) {
  const fs::path profile = file("opponent.json", R"({"base_profile": "advanced", "reach": 0.5})");
  const Result r = run(with(kMatch, "--opponent", profile.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(json::parse(r.out).contains("winner"));
}

}  // namespace

namespace {

// `pingpong train`: a drill session from a JSON program (in the same fixture: same child-process
// helper).
TEST_F(Cli, TrainPlaysTheExampleDrillAndReplaysFromItsSeed) {
  const std::string drill = std::string(PINGPONG_EXAMPLES_DIR) + "/drill_forehand_backhand.json";
  const std::vector<std::string> args = {"train", "--drill", drill, "--strategy", "random",
                                         "--seed", "2", "--json", "--preset", "paper"};
  const Result a = run(args);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const json j = json::parse(a.out);
  EXPECT_EQ(j["drill"], "forehand-backhand");
  EXPECT_EQ(j["balls"].size(), 10u);  // 5 + 5 programmed
  int returned = 0;
  for (const auto& b : j["balls"]) returned += b["returned"].get<bool>() ? 1 : 0;
  EXPECT_EQ(j["returned"].get<int>(), returned);
  int mapped = 0;
  for (const auto& row : j["landing_map"]["counts"]) {
    for (const auto& n : row) mapped += n.get<int>();
  }
  EXPECT_EQ(mapped, returned);
  EXPECT_EQ(run(args).out, a.out);
  EXPECT_NE(run(with(args, "--seed", "3")).out, a.out);
  EXPECT_EQ(j["robot"], "wrist");  // the default
  std::vector<std::string> paper = args;
  paper.insert(paper.end(), {"--robot", "paper"});
  const Result p = run(paper);
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(json::parse(p.out)["robot"], "paper");
}

TEST_F(Cli, TrainBadInputExitsTwoNamingTheField) {
  const fs::path bad = file("bad.json", R"({"balls": [{"placement": [0, -0.5], "speed": 5, "repeat": 0}]})");
  Result r = run({"train", "--drill", bad.string(), "--strategy", "random"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("drill.balls[0].repeat"), std::string::npos) << r.err;
  r = run({"train", "--strategy", "random"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("drill"), std::string::npos) << r.err;
  r = run({"train", "--drill", bad.string(), "--strategy", "nope"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("strategy"), std::string::npos) << r.err;
}

}  // namespace
