// Tests of the command-line program (server/main.cpp), run as a child process: `pingpong
// simulate` and `pingpong plan [--jsonl]` from a file and from standard input, their exit
// status, standard output and standard error; `plan --jsonl` through a pipe held open.
#include <fcntl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_fixture.hpp"
#include "tests/support/pipe_child.hpp"

#ifndef PINGPONG_BIN
#error "PINGPONG_BIN must name the pingpong program"
#endif
#ifndef PINGPONG_EXAMPLES_DIR
#error "PINGPONG_EXAMPLES_DIR must name the examples directory"
#endif

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

using pingpong::testing::Result;
using pingpong::testing::read_file;
using Cli = pingpong::testing::CliFixture;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

const std::string kSimulateRequest =
    R"({"ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0],)"
    R"( "spin": [10.0, 10.0, 10.0]}, "model": "planner", "duration": 1.5,)"
    R"( "times": [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]})";

const std::string kPlanRequest =
    R"({"ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0],)"
    R"( "spin": [10.0, 10.0, 10.0]}, "target": [-0.3, 1.0],)"
    R"( "objectives": [{"quantity": "landing_speed", "goal": "max", "weight": 0.5}],)"
    R"( "planner": {"preset": "paper", "seed": 1}})";

const std::string kOtherPlanRequest =
    R"({"ball": {"position": [0.3, -0.5, 0.0], "velocity": [-0.4, -4.0, 3.5]},)"
    R"( "target": [0.4, 0.9], "planner": {"preset": "default", "seed": 5}})";

// One line of JSON, nothing else.
json single_json_line(const std::string& out) {
  EXPECT_FALSE(out.empty());
  EXPECT_EQ(out.back(), '\n');
  EXPECT_EQ(lines_of(out).size(), 1u) << out;
  return json::parse(out);
}

// The answer without its wall time, which differs from run to run.
json without_elapsed(json answer) {
  answer.erase("elapsed_us");
  return answer;
}

// A failed run: exit 2, nothing on stdout, one line "error: <field>: <reason>" on stderr.
void expect_bad_input(const Result& r, const std::string& field) {
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(r.err.back(), '\n');
  const std::string prefix = "error: " + field + ": ";
  EXPECT_EQ(lines[0].substr(0, prefix.size()), prefix) << lines[0];
  EXPECT_GT(lines[0].size(), prefix.size()) << "no reason given";
}

// ---------------------------------------------------------------------------------------------
// simulate

TEST_F(Cli, SimulateFromAFileAndFromStandardInputAgree) {
  const fs::path request = file("simulate.json", kSimulateRequest);
  const Result from_file = run({"simulate", request.string()});
  EXPECT_EQ(from_file.exit_code, 0) << from_file.err;
  EXPECT_EQ(from_file.err, "");
  const json answer = single_json_line(from_file.out);
  ASSERT_EQ(answer.at("states").size(), 9u);
  EXPECT_EQ(answer.at("model"), "planner");
  EXPECT_TRUE(answer.at("events").is_array());
  EXPECT_EQ(answer["states"][3]["time"].get<double>(), 0.3);

  const Result from_stdin = run({"simulate"}, kSimulateRequest);
  EXPECT_EQ(from_stdin.exit_code, 0) << from_stdin.err;
  EXPECT_EQ(from_stdin.err, "");
  EXPECT_EQ(from_stdin.out, from_file.out);

  const Result dash = run({"simulate", "-"}, kSimulateRequest);
  EXPECT_EQ(dash.exit_code, 0) << dash.err;
  EXPECT_EQ(dash.out, from_file.out);
}

TEST_F(Cli, SimulateExampleFileRuns) {
  const Result r = run({"simulate", std::string(PINGPONG_EXAMPLES_DIR) + "/case1_ball.json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(single_json_line(r.out).at("states").size(), 9u);
}

TEST_F(Cli, NumbersArePrintedInTheShortestFormThatReadsBack) {
  const Result r = run({"simulate"}, kSimulateRequest);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The initial position −0.2, −0.4 printed as given (not −0.20000000000000001), and read back
  // bit for bit.
  EXPECT_NE(r.out.find("[-0.2,-0.4,0"), std::string::npos) << r.out.substr(0, 300);
  EXPECT_NE(r.out.find("\"time\":0.1,"), std::string::npos);
  EXPECT_EQ(r.out.find("00000000000"), std::string::npos) << "no 17-digit noise";
  const json answer = json::parse(r.out);
  EXPECT_EQ(answer["states"][0]["position"][0].get<double>(), -0.2);
  EXPECT_EQ(answer["states"][0]["velocity"][1].get<double>(), -5.0);
}

TEST_F(Cli, SimulateBadInputExitsTwoNamingTheField) {
  struct Case {
    std::string input;
    std::string field;
  };
  const std::vector<Case> cases = {
      {R"({"duration": 1.0})", "ball"},
      {R"({"ball": {"position": [0, -0.5, 0.2], "velocity": [0, 1]}})", "ball.velocity"},
      {R"({"ball": {"position": [0, -0.5, 0.2], "velocity": [0, 1, 200]}})", "ball.velocity"},
      {R"({"ball": {"position": [0, -0.5, 0.2], "velocity": [0, 1, 1], "foo": 1}})", "ball.foo"},
      {R"({"ball": {"position": [0, -0.5, 0.2], "velocity": [0, 1, 1]}, "foo": 1})", "foo"},
      {R"({"ball": {"position": [0, -0.5, 0.2], "velocity": [0, 1, 1]}, "duration": -1})",
       "duration"},
      {R"({"ball": {"position": [0, -0.5, 0.2], "velocity": [0, 1, 1]}, "duration": 61})",
       "duration"},
      {R"({"ball": {"position": [0, -0.5, 0.2], "velocity": [0, 1, 1]}, "times": [0, 9]})",
       "times[1]"},
      {R"({"ball": {"position": [1e999, -0.5, 0.2], "velocity": [0, 1, 1]}})", "request"},
      {R"({"ball": )", "request"},
      {"", "request"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.input);
    expect_bad_input(run({"simulate"}, c.input), c.field);
  }
  // The same through a file.
  expect_bad_input(run({"simulate", file("bad.json", cases[1].input).string()}), "ball.velocity");
}

TEST_F(Cli, MissingInputFileExitsTwo) {
  const Result r = run({"simulate", (dir_ / "no_such_file.json").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  ASSERT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("no_such_file.json"), std::string::npos) << r.err;
}

TEST_F(Cli, NoSubcommandIsAnError) {
  const Result r = run({});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, -1);
}

// ---------------------------------------------------------------------------------------------
// plan

TEST_F(Cli, PlanOnTheCase1ExampleIsFeasible) {
  const Result r = run({"plan", std::string(PINGPONG_EXAMPLES_DIR) + "/case1_plan.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json answer = single_json_line(r.out);
  EXPECT_EQ(answer.at("feasible"), true) << r.out;
  EXPECT_EQ(answer.at("target_valid"), true);
  EXPECT_EQ(answer.at("preset"), "paper");
  EXPECT_EQ(answer.at("evaluations"), 210);
  EXPECT_TRUE(answer.contains("strike"));
  EXPECT_TRUE(answer.contains("predicted"));
  EXPECT_EQ(answer.at("predicted").at("landing").size(), 2u);
  EXPECT_EQ(answer.at("objectives").at(0).at("quantity"), "landing_speed");

  // Standard input gives the same plan (the same seed: bit for bit, but for the wall time).
  const Result again = run({"plan"}, read_file(fs::path(PINGPONG_EXAMPLES_DIR) / "case1_plan.json"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(without_elapsed(json::parse(again.out)), without_elapsed(answer));
}

TEST_F(Cli, PlanBadInputExitsTwoNamingTheField) {
  expect_bad_input(run({"plan"}, R"({"ball": {"position": [0, -0.5, 0], "velocity": [0, -3, 3]}})"),
                   "target");
  expect_bad_input(
      run({"plan"},
          R"({"ball": {"position": [0, -0.5, 0], "velocity": [0, -3, 3]}, "target": [0, 1],)"
          R"( "objectives": [{"quantity": "spin", "goal": "most", "weight": 1}]})"),
      "objectives[0].goal");
  expect_bad_input(
      run({"plan"},
          R"({"ball": {"position": [0, -0.5, 0], "velocity": [0, -3, 3]}, "target": [0, 1],)"
          R"( "planner": {"swarm": 0}})"),
      "planner.swarm");
  expect_bad_input(run({"plan"}, "not json"), "request");
}

TEST_F(Cli, JsonlAnswersEachLineInOrder) {
  const std::string bad =
      R"({"ball": {"position": [0, -0.5, 0], "velocity": [0, -3, 3]}, "target": [0, 1],)"
      R"( "planner": {"preset": "fastest"}})";
  const std::string input = kPlanRequest + "\n" + bad + "\n" + kOtherPlanRequest + "\n";
  const Result r = run({"plan", "--jsonl"}, input);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;

  const json first = json::parse(lines[0]);
  const json second = json::parse(lines[1]);
  const json third = json::parse(lines[2]);
  EXPECT_EQ(first.at("feasible"), true);
  EXPECT_EQ(first.at("preset"), "paper");
  ASSERT_TRUE(second.is_object());
  EXPECT_EQ(second.size(), 2u) << lines[1];
  EXPECT_EQ(second.at("field"), "planner.preset");
  const std::string error = second.at("error").get<std::string>();
  EXPECT_EQ(error.rfind("planner.preset: ", 0), 0u) << error;
  EXPECT_EQ(third.at("feasible"), true);
  EXPECT_EQ(third.at("preset"), "default");

  // Each answer is the one the single request gets.
  const Result single1 = run({"plan"}, kPlanRequest);
  const Result single3 = run({"plan"}, kOtherPlanRequest);
  ASSERT_EQ(single1.exit_code, 0);
  ASSERT_EQ(single3.exit_code, 0);
  EXPECT_EQ(without_elapsed(first), without_elapsed(json::parse(single1.out)));
  EXPECT_EQ(without_elapsed(third), without_elapsed(json::parse(single3.out)));

  // The same from a file.
  const Result from_file = run({"plan", "--jsonl", file("requests.jsonl", input).string()});
  EXPECT_EQ(from_file.exit_code, 0);
  const auto file_lines = lines_of(from_file.out);
  ASSERT_EQ(file_lines.size(), 3u);
  EXPECT_EQ(json::parse(file_lines[1]), second);
}

TEST_F(Cli, JsonlSyntaxErrorNamesTheLine) {
  const std::string input = kOtherPlanRequest + "\n{\"ball\": \n" + kOtherPlanRequest + "\n";
  const Result r = run({"plan", "--jsonl"}, input);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  const json second = json::parse(lines[1]);
  EXPECT_EQ(second.at("field"), "line 2");
  EXPECT_EQ(json::parse(lines[0]).at("feasible"), true);
  EXPECT_EQ(json::parse(lines[2]).at("feasible"), true);
}

// A controller keeps one `plan --jsonl` open and waits for each answer before it sends the next
// request: every answer must come while the pipe is still open (it used to read all of standard
// input first, and such a controller waited for ever). Reads are bounded: a regression fails.
TEST_F(Cli, JsonlAnswersEachLineBeforeTheNextIsWritten) {
  constexpr std::chrono::seconds kBound{60};
  pingpong::testing::PipeChild child({PINGPONG_BIN, "plan", "--jsonl"}, dir_ / "stderr.txt");
  ASSERT_TRUE(child.started());
  const Result single = run({"plan"}, kPlanRequest);
  ASSERT_EQ(single.exit_code, 0) << single.err;

  ASSERT_TRUE(child.write(kPlanRequest + "\n"));
  const auto first = child.read_line(kBound);
  ASSERT_TRUE(first.has_value()) << "no answer to the first line while the pipe is open";
  EXPECT_EQ(without_elapsed(json::parse(*first)), without_elapsed(json::parse(single.out)));

  ASSERT_TRUE(child.write("{\"ball\": \n"));
  const auto second = child.read_line(kBound);
  ASSERT_TRUE(second.has_value()) << "no answer to the second line while the pipe is open";
  EXPECT_EQ(json::parse(*second).at("field"), "line 2");

  ASSERT_TRUE(child.write(kOtherPlanRequest + "\n"));
  const auto third = child.read_line(kBound);
  ASSERT_TRUE(third.has_value()) << "no answer to the third line while the pipe is open";
  EXPECT_EQ(json::parse(*third).at("preset"), "default");

  child.close_stdin();
  const auto rest = child.read_to_end(kBound);
  ASSERT_TRUE(rest.has_value()) << "standard output not closed after the end of the input";
  EXPECT_EQ(*rest, "");
  EXPECT_EQ(child.wait(kBound), 0);
  EXPECT_EQ(read_file(dir_ / "stderr.txt"), "");
}

}  // namespace
