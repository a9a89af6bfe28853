// The robot's eyes on the command line (issue 16): `pingpong match` and `pingpong train` with
// --sensing, --camera-hz, --camera-sigma and --camera-latency (child processes): cameras by
// default, what the robot knew in the JSON summary, the same seed the same match, and bad
// settings refused with exit status 2 naming the flag and the reason.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_fixture.hpp"

#ifndef PINGPONG_EXAMPLES_DIR
#error "PINGPONG_EXAMPLES_DIR must name the examples folder"
#endif

namespace {

using json = nlohmann::ordered_json;
using pingpong::testing::Result;
using Cli = pingpong::testing::CliFixture;

const std::vector<std::string> kMatch = {"match",    "--strategy", "corner", "--opponent",
                                         "beginner", "--best-of",  "1",      "--seed",
                                         "5",        "--json"};

std::vector<std::string> plus(std::vector<std::string> args, std::vector<std::string> more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

std::string drill() { return std::string(PINGPONG_EXAMPLES_DIR) + "/drill_forehand_backhand.json"; }

TEST_F(Cli, AMatchSeesThroughCamerasByDefaultAndReportsWhatTheRobotKnew) {
  const Result a = run(kMatch);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const json j = json::parse(a.out);
  EXPECT_EQ(j["sensing"], "camera");
  EXPECT_EQ(j["camera"], json({{"hz", 200.0}, {"sigma", 0.002}, {"latency", 0.01}}));
  // robot_losses: counts of the robot's rally points lost, never more than the points it lost.
  const json& l = j["robot_losses"];
  ASSERT_TRUE(l.is_object()) << a.out;
  int lost = 0;
  for (const char* key : {"infeasible", "missed", "out", "net"}) {
    ASSERT_TRUE(l[key].is_number_integer()) << key;
    EXPECT_GE(l[key].get<int>(), 0) << key;
    lost += l[key].get<int>();
  }
  EXPECT_LE(lost, j["opponent_points"].get<int>());
  // The estimate came from noisy frames: a small error, not none.
  const json& e = j["median_estimate_error"];
  ASSERT_TRUE(e.is_object()) << a.out;
  EXPECT_GT(e["position"].get<double>(), 0.0);
  EXPECT_LT(e["position"].get<double>(), 0.05);
  EXPECT_GT(e["velocity"].get<double>(), 0.0);
  EXPECT_GE(e["spin"].get<double>(), 0.0);
  EXPECT_GE(j["median_plans"].get<double>(), 1.0);

  // The same seed, the same match, bit for bit; the flags at their defaults change nothing.
  EXPECT_EQ(run(kMatch).out, a.out);
  const Result d = run(plus(kMatch, {"--sensing", "camera", "--camera-hz", "200", "--camera-sigma",
                                     "0.002", "--camera-latency", "0.010"}));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_EQ(d.out, a.out);
  // Other cameras, another match (the robot sees different frames).
  const Result slow = run(plus(kMatch, {"--camera-hz", "100", "--camera-sigma", "0.01"}));
  ASSERT_EQ(slow.exit_code, 0) << slow.err;
  const json s = json::parse(slow.out);
  EXPECT_EQ(s["camera"], json({{"hz", 100.0}, {"sigma", 0.01}, {"latency", 0.01}}));
  EXPECT_NE(s["event_hash"], j["event_hash"]);
  EXPECT_EQ(run(plus(kMatch, {"--camera-hz", "100", "--camera-sigma", "0.01"})).out, slow.out);
}

TEST_F(Cli, AMatchWithStateSensingHasNoCamera) {
  const Result a = run(plus(kMatch, {"--sensing", "state"}));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const json j = json::parse(a.out);
  EXPECT_EQ(j["sensing"], "state");
  EXPECT_TRUE(j["camera"].is_null());
  EXPECT_TRUE(j["robot_losses"].is_object());
  EXPECT_EQ(run(plus(kMatch, {"--sensing", "state"})).out, a.out);
  EXPECT_NE(j["event_hash"], json::parse(run(kMatch).out)["event_hash"]);
}

TEST_F(Cli, TheHumanSummaryNamesTheSensingAndTheLosses) {
  std::vector<std::string> args = kMatch;
  args.pop_back();  // --json
  const Result r = run(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("sensing: camera 200 Hz"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rally points lost"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("estimate error"), std::string::npos) << r.out;
  const Result s = run(plus(args, {"--sensing", "state"}));
  EXPECT_NE(s.out.find("sensing: state"), std::string::npos) << s.out;
}

// Each bad setting: exit 2, nothing on standard output, one line naming the flag and saying why.
void expect_refused(const Result& r, const std::string& flag, const std::string& reason = "") {
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("error: " + flag + ": ", 0), 0u) << r.err;
  if (!reason.empty()) {
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
  }
}

TEST_F(Cli, BadCameraSettingsAreRefusedNamingTheFlag) {
  expect_refused(run(plus(kMatch, {"--camera-hz", "0"})), "--camera-hz", "> 0");
  expect_refused(run(plus(kMatch, {"--camera-hz=-200"})), "--camera-hz");
  expect_refused(run(plus(kMatch, {"--camera-hz", "100000"})), "--camera-hz");
  expect_refused(run(plus(kMatch, {"--camera-sigma=-0.002"})), "--camera-sigma");
  expect_refused(run(plus(kMatch, {"--camera-sigma", "2"})), "--camera-sigma");
  expect_refused(run(plus(kMatch, {"--camera-latency", "1"})), "--camera-latency");
  expect_refused(run(plus(kMatch, {"--camera-latency=-0.01"})), "--camera-latency");
  expect_refused(run(plus(kMatch, {"--sensing", "eyes"})), "--sensing", "camera or state");
  expect_refused(run(plus(kMatch, {"--sensing", "state", "--camera-hz", "100"})), "--camera-hz",
                 "only with --sensing camera");
  // Not a number: the command line's own parser refuses it (exit status non-zero).
  const Result nan = run(plus(kMatch, {"--camera-hz", "fast"}));
  EXPECT_NE(nan.exit_code, 0);
  EXPECT_NE(nan.err.find("--camera-hz"), std::string::npos) << nan.err;
  EXPECT_EQ(nan.out, "");
}

TEST_F(Cli, TrainTakesTheSameFlags) {
  const std::vector<std::string> train = {"train",  "--drill", drill(), "--strategy",
                                          "corner", "--seed",  "2",     "--json"};
  const Result a = run(train);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const json j = json::parse(a.out);
  EXPECT_EQ(j["sensing"], "camera");
  EXPECT_EQ(j["camera"]["hz"], 200.0);
  ASSERT_TRUE(j["median_estimate_error"].is_object()) << a.out;
  int seen = 0;
  for (const auto& b : j["balls"]) {
    ASSERT_TRUE(b.contains("frames") && b.contains("plans") && b.contains("estimate_error"));
    if (b["feasible"].get<bool>()) {
      EXPECT_GT(b["frames"].get<int>(), 0);
      EXPECT_GE(b["plans"].get<int>(), 1);
      EXPECT_TRUE(b["estimate_error"].is_object());
      ++seen;
    }
  }
  EXPECT_GT(seen, 0);
  EXPECT_EQ(run(train).out, a.out);
  const Result s = run(plus(train, {"--sensing", "state"}));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const json sj = json::parse(s.out);
  EXPECT_EQ(sj["sensing"], "state");
  EXPECT_TRUE(sj["camera"].is_null());
  for (const auto& b : sj["balls"]) EXPECT_EQ(b["frames"], 0);
  expect_refused(run(plus(train, {"--camera-hz", "0"})), "--camera-hz");
  expect_refused(run(plus(train, {"--camera-latency", "1"})), "--camera-latency");
  expect_refused(run(plus(train, {"--camera-sigma=-1"})), "--camera-sigma");
}

}  // namespace
