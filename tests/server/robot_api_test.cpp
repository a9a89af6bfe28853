// Tests of the plan API with the racket's state (issue 4, MODEL §6 rule 5): decode_plan's
// "racket" member (every field, its defaults, and every kind of bad input, each a FieldError
// naming the exact field), run_plan's "motion" (sampled every ≤ 5 ms from 0 through a sample
// exactly at the strike time to the stop at rest) and "robot_limit" members, and the CLI
// (build/bin/pingpong as a child process) on examples/case1_plan_racket.json.
#include <fcntl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/field_error.hpp"

#include "tests/support/cli_fixture.hpp"

#include "server/api/json_util.hpp"
#include "server/api/plan_api.hpp"

#ifndef PINGPONG_BIN
#error "PINGPONG_BIN must name the pingpong program"
#endif
#ifndef PINGPONG_EXAMPLES_DIR
#error "PINGPONG_EXAMPLES_DIR must name the examples directory"
#endif

namespace pingpong::api {
namespace {

namespace fs = std::filesystem;

// Case 1 of the paper with the racket at rest at the ready pose, 0.3 s before t = 0.
json racket_request() {
  return json::parse(R"({
    "ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0], "spin": [10, 10, 10]},
    "target": [-0.3, 1.0],
    "objectives": [{"quantity": "landing_speed", "goal": "max", "weight": 0.5}],
    "racket": {"position": [0.0, -1.45, 0.25], "velocity": [0.0, 0.0, 0.0], "lead_time": 0.3},
    "planner": {"preset": "default", "seed": 1}
  })");
}

void expect_field_error(const json& request, const std::string& field, const std::string& what) {
  pingpong::testing::expect_field_error([](const json& j) { (void)decode_plan(j); }, request, field,
                                        what);
}

struct BadInput {
  std::string what;
  std::function<void(json&)> change;
  std::string field;
};

double at(const json& v, std::size_t i) { return v.at(i).get<double>(); }

// The shape and content of an answer's "motion" member for the plan in `answer`, the racket
// having started at `position`, `velocity`, `lead_time` seconds before t = 0.
void expect_motion_member(const json& answer, const std::vector<double>& position,
                          const std::vector<double>& velocity, double lead_time) {
  ASSERT_TRUE(answer.contains("motion")) << answer.dump().substr(0, 400);
  const json& m = answer.at("motion");
  for (const char* key :
       {"strike_time", "stop_time", "ready_time", "times", "position", "velocity", "acceleration"}) {
    EXPECT_TRUE(m.contains(key)) << key;
  }
  const double strike_time = m.at("strike_time").get<double>();
  const double stop_time = m.at("stop_time").get<double>();
  const double ready_time = m.at("ready_time").get<double>();
  EXPECT_EQ(strike_time, lead_time + answer.at("strike").at("time").get<double>());
  EXPECT_LE(strike_time, stop_time);
  EXPECT_LE(stop_time, ready_time);

  const json& times = m.at("times");
  const json& pos = m.at("position");
  const json& vel = m.at("velocity");
  const json& acc = m.at("acceleration");
  ASSERT_TRUE(times.is_array());
  ASSERT_GE(times.size(), 2u);
  EXPECT_EQ(pos.size(), times.size());
  EXPECT_EQ(vel.size(), times.size());
  EXPECT_EQ(acc.size(), times.size());
  ASSERT_TRUE(pos.size() == times.size() && vel.size() == times.size() &&
              acc.size() == times.size());
  EXPECT_EQ(at(times, 0), 0.0);
  EXPECT_EQ(times.back().get<double>(), stop_time);
  std::size_t strike_index = times.size();
  double max_step = 0.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    ASSERT_EQ(pos[i].size(), 3u) << i;
    ASSERT_EQ(vel[i].size(), 3u) << i;
    ASSERT_EQ(acc[i].size(), 3u) << i;
    if (at(times, i) == strike_time) strike_index = i;
    if (i > 0) {
      EXPECT_GT(at(times, i), at(times, i - 1)) << i;
      max_step = std::max(max_step, at(times, i) - at(times, i - 1));
    }
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(at(vel[i], k)), 4.0 + 1e-9) << i << " " << k;
      EXPECT_LE(std::abs(at(acc[i], k)), 40.0 + 1e-9) << i << " " << k;
    }
  }
  EXPECT_LE(max_step, 0.005 + 1e-12);
  ASSERT_LT(strike_index, times.size()) << "no sample exactly at the strike time " << strike_time;
  // The first sample is the racket's given state; the strike sample the planned strike state.
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(at(pos[0], k), position[k], 1e-9) << k;
    EXPECT_NEAR(at(vel[0], k), velocity[k], 1e-9) << k;
    EXPECT_NEAR(at(pos[strike_index], k), at(answer["strike"]["position"], k), 1e-9) << k;
    EXPECT_NEAR(at(vel[strike_index], k), at(answer["strike"]["racket_velocity"], k), 1e-9) << k;
    // The last sample: at rest.
    EXPECT_EQ(at(vel.back(), k), 0.0) << k;
  }
}

// ---------------------------------------------------------------------------------------------
// decode_plan: the racket member

TEST(DecodePlanRacket, EveryFieldIsRead) {
  json request = racket_request();
  request["racket"] = json::parse(
      R"({"position": [0.1, -1.5, 0.3], "velocity": [0.5, -1.0, 2.0], "lead_time": 0.25})");
  const PlanJob job = decode_plan(request);
  ASSERT_TRUE(job.request.robot.has_value());
  EXPECT_EQ(job.request.robot->racket.position, physics::Vec3(0.1, -1.5, 0.3));
  EXPECT_EQ(job.request.robot->racket.velocity, physics::Vec3(0.5, -1.0, 2.0));
  EXPECT_EQ(job.request.robot->lead_time, 0.25);
}

TEST(DecodePlanRacket, AbsentOptionalFieldsTakeTheirDefaults) {
  json request = racket_request();
  request["racket"] = json::parse(R"({"position": [0.0, -1.45, 0.25]})");
  const PlanJob job = decode_plan(request);
  ASSERT_TRUE(job.request.robot.has_value());
  EXPECT_EQ(job.request.robot->racket.position, physics::Vec3(0.0, -1.45, 0.25));
  EXPECT_EQ(job.request.robot->racket.velocity, physics::Vec3::Zero());
  EXPECT_EQ(job.request.robot->lead_time, 0.0);

  request.erase("racket");
  EXPECT_FALSE(decode_plan(request).request.robot.has_value());
}

TEST(DecodePlanRacket, LeadTimeBoundsAreInclusive) {
  json request = racket_request();
  request["racket"]["lead_time"] = 0;
  EXPECT_EQ(decode_plan(request).request.robot->lead_time, 0.0);
  request["racket"]["lead_time"] = 10;
  EXPECT_EQ(decode_plan(request).request.robot->lead_time, 10.0);
  request["racket"]["velocity"] = {57.0, 57.0, 57.0};  // speed 98.7 m/s: within the sanity limit
  EXPECT_NO_THROW((void)decode_plan(request));
}

TEST(DecodePlanRacket, BadInputNamesTheField) {
  const std::vector<BadInput> cases = {
      {"racket not an object", [](json& j) { j["racket"] = json::array({0, -1.45, 0.25}); },
       "racket"},
      {"racket null", [](json& j) { j["racket"] = nullptr; }, "racket"},
      {"missing racket.position", [](json& j) { j["racket"].erase("position"); },
       "racket.position"},
      {"position of 2", [](json& j) { j["racket"]["position"] = {0.0, -1.45}; },
       "racket.position"},
      {"position of 4", [](json& j) { j["racket"]["position"] = {0.0, -1.45, 0.25, 1.0}; },
       "racket.position"},
      {"position not an array", [](json& j) { j["racket"]["position"] = 0.25; },
       "racket.position"},
      {"position element not a number", [](json& j) { j["racket"]["position"][1] = "a"; },
       "racket.position[1]"},
      {"position far away", [](json& j) { j["racket"]["position"] = {0.0, -25.0, 0.25}; },
       "racket.position"},
      {"velocity of 2", [](json& j) { j["racket"]["velocity"] = {0.0, 0.0}; },
       "racket.velocity"},
      {"velocity element not a number", [](json& j) { j["racket"]["velocity"][0] = true; },
       "racket.velocity[0]"},
      {"velocity element null", [](json& j) { j["racket"]["velocity"][2] = nullptr; },
       "racket.velocity[2]"},
      {"speed over 100 m/s", [](json& j) { j["racket"]["velocity"] = {60.0, 60.0, 60.0}; },
       "racket.velocity"},
      {"unknown racket field", [](json& j) { j["racket"]["foo"] = 1; }, "racket.foo"},
      {"misspelt lead time", [](json& j) { j["racket"]["leadtime"] = 0.3; }, "racket.leadtime"},
      {"lead_time −1", [](json& j) { j["racket"]["lead_time"] = -1; }, "racket.lead_time"},
      {"lead_time 11", [](json& j) { j["racket"]["lead_time"] = 11; }, "racket.lead_time"},
      {"lead_time just below 0", [](json& j) { j["racket"]["lead_time"] = -1e-9; },
       "racket.lead_time"},
      {"lead_time not a number", [](json& j) { j["racket"]["lead_time"] = "0.3"; },
       "racket.lead_time"},
  };
  for (const auto& c : cases) {
    json request = racket_request();
    c.change(request);
    expect_field_error(request, c.field, c.what);
  }
}

// ---------------------------------------------------------------------------------------------
// run_plan: the motion and the robot's limit

TEST(RunPlanRacket, FeasibleAnswerCarriesTheSampledMotion) {
  const json answer = run_plan(decode_plan(racket_request()));
  ASSERT_EQ(answer.at("feasible"), true) << answer.dump().substr(0, 400);
  EXPECT_FALSE(answer.contains("robot_limit"));
  EXPECT_FALSE(answer.contains("reason"));
  expect_motion_member(answer, {0.0, -1.45, 0.25}, {0.0, 0.0, 0.0}, 0.3);

  // Printed in the shortest round-trip form and read back: still a sample exactly at the strike time.
  const json back = json::parse(dump_json(answer));
  const double strike_time = back.at("motion").at("strike_time").get<double>();
  const json& times = back.at("motion").at("times");
  EXPECT_TRUE(std::any_of(times.begin(), times.end(),
                          [&](const json& t) { return t.get<double>() == strike_time; }));
}

TEST(RunPlanRacket, MovingRacketWithDefaultsGivesAMotionFromItsState) {
  json request = racket_request();
  request["racket"] = json::parse(R"({"position": [0.2, -1.4, 0.3], "velocity": [-0.5, 0.5, 0]})");
  request["racket"]["lead_time"] = 0.4;
  const json answer = run_plan(decode_plan(request));
  ASSERT_EQ(answer.at("feasible"), true) << answer.dump().substr(0, 400);
  expect_motion_member(answer, {0.2, -1.4, 0.3}, {-0.5, 0.5, 0.0}, 0.4);
}

TEST(RunPlanRacket, WithoutARacketThereIsNoMotion) {
  json request = racket_request();
  request.erase("racket");
  const json answer = run_plan(decode_plan(request));
  ASSERT_EQ(answer.at("feasible"), true);
  EXPECT_FALSE(answer.contains("motion"));
  EXPECT_FALSE(answer.contains("robot_limit"));
}

TEST(RunPlanRacket, RacketOverItsSpeedLimitGivesTheRobotLimit) {
  json request = racket_request();
  request["racket"]["velocity"] = {5.0, 0.0, 0.0};
  const json answer = run_plan(decode_plan(request));
  EXPECT_EQ(answer.at("feasible"), false);
  EXPECT_FALSE(answer.contains("motion"));
  EXPECT_FALSE(answer.contains("strike"));
  const std::string reason = answer.at("reason").get<std::string>();
  EXPECT_NE(reason.find("robot"), std::string::npos) << reason;
  EXPECT_NE(reason.find("x axis"), std::string::npos) << reason;
  EXPECT_NE(reason.find("velocity"), std::string::npos) << reason;
  ASSERT_TRUE(answer.contains("robot_limit")) << answer.dump();
  const json& limit = answer.at("robot_limit");
  ASSERT_TRUE(limit.at("axis").is_string()) << limit.dump();
  ASSERT_TRUE(limit.at("limit").is_string()) << limit.dump();
  EXPECT_EQ(limit.at("axis"), "x");
  EXPECT_EQ(limit.at("limit"), "velocity");
  EXPECT_NEAR(limit.at("violation").get<double>(), 1.0, 1e-12);

}

TEST(RunPlanRacket, RacketOutsideTheXTravelGivesTheWorkspaceLimit) {
  json request = racket_request();
  request["racket"]["position"] = {1.2, -1.45, 0.25};  // 18.75 cm beyond the x travel
  const json answer = run_plan(decode_plan(request));
  EXPECT_EQ(answer.at("feasible"), false);
  EXPECT_FALSE(answer.contains("motion"));
  ASSERT_TRUE(answer.contains("robot_limit")) << answer.dump();
  EXPECT_EQ(answer.at("robot_limit").at("axis"), "x");
  EXPECT_EQ(answer.at("robot_limit").at("limit"), "workspace");
  EXPECT_NEAR(answer.at("robot_limit").at("violation").get<double>(), 1.2 - 1.0125, 1e-12);
  const std::string reason = answer.at("reason").get<std::string>();
  EXPECT_NE(reason.find("x axis"), std::string::npos) << reason;
  EXPECT_NE(reason.find("workspace"), std::string::npos) << reason;
}

// Regression: a racket state that makes every strike impossible on z (|v_z| = 4.5 m/s now) was
// reported on y with a hair's violation, because the swarm chased the first failing axis.
// plan_strike now refuses strike-independent robot states up front, naming the axis.
TEST(RunPlanRacket, RacketStateImpossibleOnZIsReportedOnZ) {
  json request = racket_request();
  request["racket"]["velocity"] = {0.0, 0.0, -4.5};
  const json z = run_plan(decode_plan(request));
  EXPECT_EQ(z.at("feasible"), false);
  ASSERT_TRUE(z.contains("robot_limit")) << z.dump();
  EXPECT_EQ(z.at("robot_limit").at("axis"), "z");
  EXPECT_EQ(z.at("robot_limit").at("limit"), "velocity");
  EXPECT_NEAR(z.at("robot_limit").at("violation").get<double>(), 0.5, 1e-12);

  request = racket_request();
  request["racket"]["position"] = {0.0, -1.45, 1.0};  // 24 cm above the robot's travel
  const json answer = run_plan(decode_plan(request));
  EXPECT_EQ(answer.at("feasible"), false);
  ASSERT_TRUE(answer.contains("robot_limit")) << answer.dump();
  EXPECT_EQ(answer.at("robot_limit").at("axis"), "z");
  EXPECT_EQ(answer.at("robot_limit").at("limit"), "workspace");
  EXPECT_NEAR(answer.at("robot_limit").at("violation").get<double>(), 0.24, 1e-12);
  const std::string reason = answer.at("reason").get<std::string>();
  EXPECT_NE(reason.find("z axis"), std::string::npos) << reason;
}

// ---------------------------------------------------------------------------------------------
// The CLI on examples/case1_plan_racket.json (tests/support/cli_fixture.hpp runs the program)

using pingpong::testing::Result;
const auto& read_text = pingpong::testing::read_file;
using RobotCli = pingpong::testing::CliFixture;

TEST_F(RobotCli, PlanOnTheRacketExampleExitsZeroWithAMotion) {
  const fs::path example = fs::path(PINGPONG_EXAMPLES_DIR) / "case1_plan_racket.json";
  const Result r = run({"plan", example.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.back(), '\n');
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out.substr(0, 400);
  const json answer = json::parse(r.out);
  ASSERT_EQ(answer.at("feasible"), true) << r.out.substr(0, 400);
  ASSERT_TRUE(answer.contains("motion"));
  const json request = json::parse(read_text(example));
  const json& racket = request.at("racket");
  expect_motion_member(answer, racket.at("position").get<std::vector<double>>(),
                       racket.at("velocity").get<std::vector<double>>(),
                       racket.at("lead_time").get<double>());

  // The library gives the same answer (the same seed), but for the wall time.
  json direct = json::parse(dump_json(run_plan(decode_plan(request))));
  json printed = answer;
  direct.erase("elapsed_us");
  printed.erase("elapsed_us");
  EXPECT_EQ(printed, direct);
}

TEST_F(RobotCli, BadRacketInputExitsTwoNamingTheField) {
  json request = racket_request();
  request["racket"]["lead_time"] = 11;
  const Result r = run({"plan"}, request.dump());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  const std::string prefix = "error: racket.lead_time: ";
  EXPECT_EQ(r.err.substr(0, prefix.size()), prefix) << r.err;
}

}  // namespace
}  // namespace pingpong::api
