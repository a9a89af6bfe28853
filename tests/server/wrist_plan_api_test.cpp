// The plan API's robot (issue 15, MODEL §8): "robot" on POST /api/plan and `pingpong plan`
// (default "paper"), the answer's racket_angles and racket_normal, the motion's angles and
// angular velocities, robot_limit on the wrist's axes, and the racket state's "angles". The
// paper robot's answer is the same with or without "robot": "paper".
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/api/json_util.hpp"
#include "server/api/plan_api.hpp"
#include "server/api/robot_api.hpp"
#include "tests/support/cli_fixture.hpp"
#include "tests/support/field_error.hpp"

#ifndef PINGPONG_BIN
#error "PINGPONG_BIN must name the pingpong program"
#endif

namespace pingpong::api {
namespace {

// Case 1 of the paper (README.md), the default preset.
json case1() {
  return json::parse(R"({
    "ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0], "spin": [10, 10, 10]},
    "target": [-0.3, 1.0],
    "objectives": [{"quantity": "landing_speed", "goal": "max", "weight": 0.5}],
    "planner": {"preset": "default", "seed": 1}
  })");
}

json with_racket(json request, const json& angles = nullptr) {
  request["racket"] =
      json::parse(R"({"position": [0.0, -1.45, 0.25], "velocity": [0, 0, 0], "lead_time": 0.3})");
  if (!angles.is_null()) request["racket"]["angles"] = angles;
  return request;
}

json plan(const json& request) { return json::parse(dump_json(run_plan(decode_plan(request)))); }

json without_time(json answer) {
  answer.erase("elapsed_us");
  return answer;
}

double at(const json& v, std::size_t i) { return v.at(i).get<double>(); }

TEST(WristPlanApi, ThePaperRobotIsTheDefaultAndItsFaceIsFixed) {
  const json answer = plan(case1());
  ASSERT_EQ(answer.at("feasible"), true);
  EXPECT_EQ(answer.at("robot"), "paper");
  EXPECT_EQ(answer.at("strike").at("racket_angles"), json::array({0.0, 0.0}));
  EXPECT_EQ(answer.at("strike").at("racket_normal"), json::array({0.0, 1.0, 0.0}));
  // Naming the paper's robot changes nothing; a description of it only the name.
  json named = case1();
  named["robot"] = "paper";
  EXPECT_EQ(without_time(plan(named)), without_time(answer));
  json described = case1();
  described["robot"] = json{{"base", "paper"}};
  json custom = without_time(plan(described));
  EXPECT_EQ(custom.at("robot"), "custom");
  custom["robot"] = "paper";
  EXPECT_EQ(custom, without_time(answer));
}

TEST(WristPlanApi, ThePaperRobotsMotionHasItsAnglesAtZero) {
  const json answer = plan(with_racket(case1()));
  ASSERT_EQ(answer.at("feasible"), true);
  const json& m = answer.at("motion");
  ASSERT_EQ(m.at("angles").size(), m.at("times").size());
  ASSERT_EQ(m.at("angular_velocity").size(), m.at("times").size());
  for (std::size_t i = 0; i < m.at("times").size(); ++i) {
    EXPECT_EQ(m["angles"][i], json::array({0.0, 0.0})) << i;
    EXPECT_EQ(m["angular_velocity"][i], json::array({0.0, 0.0})) << i;
  }
}

TEST(WristPlanApi, TheWristTiltsTheFaceWithinItsLimitsAndReportsItsNormal) {
  const robot::Wrist limits = robot::wrist_robot().wrist;
  for (const json& target :
       {json::array({-0.3, 1.0}), json::array({0.6, 1.1}), json::array({-0.65, 0.4})}) {
    json request = case1();
    request["target"] = target;
    request["robot"] = "wrist";
    const json answer = plan(request);
    SCOPED_TRACE(target.dump());
    ASSERT_EQ(answer.at("feasible"), true) << answer.dump().substr(0, 400);
    EXPECT_EQ(answer.at("robot"), "wrist");
    const json& strike = answer.at("strike");
    const double yaw = at(strike.at("racket_angles"), 0);
    const double pitch = at(strike.at("racket_angles"), 1);
    EXPECT_LE(std::abs(yaw), limits.yaw.limit);
    EXPECT_LE(std::abs(pitch), limits.pitch.limit);
    // n(ψ, θ) = (sin ψ cos θ, cos ψ cos θ, sin θ), a unit vector.
    const json& n = strike.at("racket_normal");
    EXPECT_NEAR(at(n, 0), std::sin(yaw) * std::cos(pitch), 1e-15);
    EXPECT_NEAR(at(n, 1), std::cos(yaw) * std::cos(pitch), 1e-15);
    EXPECT_NEAR(at(n, 2), std::sin(pitch), 1e-15);
    EXPECT_NEAR(std::hypot(at(n, 0), at(n, 1), at(n, 2)), 1.0, 1e-15);
  }
}

TEST(WristPlanApi, ATighterWristKeepsItsOwnLimit) {
  const double ten_degrees = 10.0 * robot::kDegree;
  json request = case1();
  request["target"] = json::array({0.6, 1.1});
  request["robot"] =
      json{{"base", "wrist"},
           {"wrist", {{"yaw", {{"limit", ten_degrees}}}, {"pitch", {{"limit", ten_degrees}}}}}};
  const json answer = plan(request);
  ASSERT_EQ(answer.at("feasible"), true) << answer.dump().substr(0, 400);
  EXPECT_LE(std::abs(at(answer["strike"]["racket_angles"], 0)), ten_degrees);
  EXPECT_LE(std::abs(at(answer["strike"]["racket_angles"], 1)), ten_degrees);
}

TEST(WristPlanApi, TheWristsMotionReachesItsAnglesAndRestsThereAtTheStrike) {
  const robot::Wrist limits = robot::wrist_robot().wrist;
  json request = with_racket(case1(), json::array({0.05, -0.1}));
  request["target"] = json::array({0.6, 1.1});
  request["robot"] = "wrist";
  const json answer = plan(request);
  ASSERT_EQ(answer.at("feasible"), true) << answer.dump().substr(0, 400);
  const json& m = answer.at("motion");
  const json& times = m.at("times");
  const json& angles = m.at("angles");
  const json& rates = m.at("angular_velocity");
  ASSERT_EQ(angles.size(), times.size());
  ASSERT_EQ(rates.size(), times.size());
  EXPECT_EQ(angles[0], json::array({0.05, -0.1}));  // the given state, at rest
  EXPECT_EQ(rates[0], json::array({0.0, 0.0}));
  const double strike_time = m.at("strike_time").get<double>();
  const json& strike_angles = answer.at("strike").at("racket_angles");
  bool at_strike = false;
  for (std::size_t i = 0; i < times.size(); ++i) {
    for (std::size_t k = 0; k < 2; ++k) {
      const double limit = k == 0 ? limits.yaw.limit : limits.pitch.limit;
      const double rate = k == 0 ? limits.yaw.max_rate : limits.pitch.max_rate;
      EXPECT_LE(std::abs(at(angles[i], k)), limit + 1e-12) << i;
      EXPECT_LE(std::abs(at(rates[i], k)), rate + 1e-9) << i;
    }
    // From settle_time before the strike to the strike: at rest at the strike's angles.
    const double t = at(times, i);
    if (t >= strike_time - limits.settle_time + 1e-9 && t <= strike_time) {
      for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_NEAR(at(angles[i], k), at(strike_angles, k), 1e-12) << i;
        EXPECT_NEAR(at(rates[i], k), 0.0, 1e-12) << i;
      }
    }
    if (t == strike_time) at_strike = true;
  }
  EXPECT_TRUE(at_strike);
}

TEST(WristPlanApi, ARacketPastTheWristsTravelIsReportedOnThatAxis) {
  for (const auto& [angles, axis] : std::vector<std::pair<json, std::string>>{
           {json::array({0.7, 0.0}), "yaw"}, {json::array({0.0, -0.7}), "pitch"}}) {
    json request = with_racket(case1(), angles);
    request["robot"] = "wrist";
    const json answer = plan(request);
    SCOPED_TRACE(axis);
    EXPECT_EQ(answer.at("feasible"), false);
    ASSERT_TRUE(answer.contains("robot_limit")) << answer.dump().substr(0, 400);
    EXPECT_EQ(answer.at("robot_limit").at("axis"), axis);
    EXPECT_EQ(answer.at("robot_limit").at("limit"), "workspace");
    EXPECT_NEAR(answer.at("robot_limit").at("violation").get<double>(),
                0.7 - robot::wrist_robot().wrist.yaw.limit, 1e-12);
  }
}

TEST(WristPlanApi, TheRacketsAnglesAreDecoded) {
  json request = with_racket(case1(), json::array({0.1, -0.2}));
  request["robot"] = "wrist";
  const PlanJob job = decode_plan(request);
  ASSERT_TRUE(job.request.robot.has_value());
  EXPECT_EQ(job.request.robot->racket.angles, robot::Vec2(0.1, -0.2));
  EXPECT_EQ(job.robot.name, "wrist");
  EXPECT_TRUE(job.robot.model.has_wrist);
  // Absent: at the ready pose's angles, 0; the paper's robot takes [0, 0] too.
  EXPECT_EQ(decode_plan(with_racket(case1())).request.robot->racket.angles, robot::Vec2::Zero());
  EXPECT_NO_THROW((void)decode_plan(with_racket(case1(), json::array({0, 0}))));
}

struct BadPlan {
  std::string what;
  std::function<void(json&)> change;
  std::string field;
};

TEST(WristPlanApi, BadRobotAndAnglesNameTheField) {
  const std::vector<BadPlan> cases = {
      {"an unknown robot", [](json& j) { j["robot"] = "scara"; }, "robot"},
      {"robot a number", [](json& j) { j["robot"] = 3; }, "robot"},
      {"a bad limit",
       [](json& j) {
         j["robot"] = {{"base", "wrist"}, {"wrist", {{"yaw", {{"limit", 0}}}}}};
       },
       "robot.wrist.yaw.limit"},
      {"a wrist on the paper robot",
       [](json& j) {
         j["robot"] = {{"base", "paper"}, {"wrist", {}}};
       },
       "robot.wrist"},
      {"angles on the paper robot",
       [](json& j) {
         j["racket"]["angles"] = {0.1, 0.0};
       },
       "racket.angles"},
      {"angles of 1",
       [](json& j) {
         j["robot"] = "wrist";
         j["racket"]["angles"] = {0.1};
       },
       "racket.angles"},
      {"angles a string",
       [](json& j) {
         j["robot"] = "wrist";
         j["racket"]["angles"] = "up";
       },
       "racket.angles"},
      {"an angle not a number",
       [](json& j) {
         j["robot"] = "wrist";
         j["racket"]["angles"] = {0.1, "x"};
       },
       "racket.angles[1]"},
      {"an angle past 90°",
       [](json& j) {
         j["robot"] = "wrist";
         j["racket"]["angles"] = {2.0, 0};
       },
       "racket.angles[0]"},
  };
  for (const auto& c : cases) {
    json request = with_racket(case1());
    c.change(request);
    pingpong::testing::expect_field_error([](const json& r) { (void)decode_plan(r); }, request,
                                          c.field, c.what);
  }
}

using pingpong::testing::Result;
using WristPlanCli = pingpong::testing::CliFixture;

TEST_F(WristPlanCli, PlanWithTheWristAnswersAsTheLibrary) {
  json request = with_racket(case1(), json::array({0.0, 0.1}));
  request["robot"] = "wrist";
  request["target"] = json::array({0.6, 1.1});
  const Result r = run({"plan"}, request.dump());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(without_time(json::parse(r.out)), without_time(plan(request)));
  request["robot"] = json{{"base", "wrist"}, {"wrist", {{"settle_time", 1}}}};
  const Result bad = run({"plan"}, request.dump());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err.rfind("error: robot.wrist.settle_time: ", 0), 0u) << bad.err;
}

}  // namespace
}  // namespace pingpong::api
