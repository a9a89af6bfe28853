// Tests of robot descriptions from JSON (server/api/robot_api, issue 15): the named robots, a
// named robot with overrides (every field), the full description read back to the same robot
// bit for bit, GET /api/robots' list, and every kind of bad description refused with a
// FieldError naming the exact field.
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/api/json_util.hpp"
#include "server/api/robot_api.hpp"
#include "tests/support/field_error.hpp"

namespace pingpong::api {
namespace {

RobotChoice decode(const json& value) { return decode_robot(value, "robot"); }

TEST(RobotDescription, NamedRobotsAreTheEnginesOwn) {
  const RobotChoice paper = decode(json("paper"));
  EXPECT_EQ(paper.name, "paper");
  EXPECT_FALSE(paper.model.has_wrist);
  EXPECT_TRUE(paper.model == robot::paper_robot());
  const RobotChoice wrist = decode(json("wrist"));
  EXPECT_EQ(wrist.name, "wrist");
  EXPECT_TRUE(wrist.model.has_wrist);
  EXPECT_TRUE(wrist.model == robot::wrist_robot());
  EXPECT_FALSE(paper.model == wrist.model);
  // The request defaults: plan on the paper's robot, matches and drills on the wrist.
  EXPECT_EQ(named_robot(kPlanRobot).name, "paper");
  EXPECT_EQ(named_robot(kMatchRobot).name, "wrist");
  EXPECT_THROW(named_robot("scara"), std::invalid_argument);
}

TEST(RobotDescription, ABaseAloneIsThatRobotNamedCustom) {
  for (const char* base : {"paper", "wrist"}) {
    const RobotChoice r = decode(json{{"base", base}});
    EXPECT_EQ(r.name, "custom");
    EXPECT_TRUE(r.model == named_robot(base).model) << base;
  }
}

TEST(RobotDescription, EveryOverrideIsApplied) {
  const RobotChoice r = decode(json::parse(R"({
    "base": "wrist", "name": "long arm",
    "workspace": {"lower": [-1.5, -2.0, 0.02], "upper": [1.5, -0.1, 0.9]},
    "max_velocity": [5, 4.5, 3.5], "max_acceleration": [50, 45, 35], "ready": [0.1, -1.6, 0.3],
    "wrist": {"yaw": {"limit": 0.6, "max_rate": 12, "max_acceleration": 160, "error": 0.004},
              "pitch": {"limit": 0.4, "max_rate": 8, "max_acceleration": 120, "error": 0.006},
              "settle_time": 0.03}
  })"));
  EXPECT_EQ(r.name, "long arm");
  const robot::RobotModel& m = r.model;
  EXPECT_EQ(m.workspace.lower, robot::Vec3(-1.5, -2.0, 0.02));
  EXPECT_EQ(m.workspace.upper, robot::Vec3(1.5, -0.1, 0.9));
  EXPECT_EQ(m.max_velocity, robot::Vec3(5, 4.5, 3.5));
  EXPECT_EQ(m.max_acceleration, robot::Vec3(50, 45, 35));
  EXPECT_EQ(m.ready, robot::Vec3(0.1, -1.6, 0.3));
  EXPECT_TRUE(m.has_wrist);
  EXPECT_EQ(m.wrist.yaw.limit, 0.6);
  EXPECT_EQ(m.wrist.yaw.max_rate, 12.0);
  EXPECT_EQ(m.wrist.yaw.max_acceleration, 160.0);
  EXPECT_EQ(m.wrist.yaw.error, 0.004);
  EXPECT_EQ(m.wrist.pitch.limit, 0.4);
  EXPECT_EQ(m.wrist.pitch.max_rate, 8.0);
  EXPECT_EQ(m.wrist.pitch.max_acceleration, 120.0);
  EXPECT_EQ(m.wrist.pitch.error, 0.006);
  EXPECT_EQ(m.wrist.settle_time, 0.03);
}

TEST(RobotDescription, APartialOverrideKeepsTheBasesOtherFields) {
  const RobotChoice r = decode(json::parse(R"({"base": "wrist",
      "workspace": {"upper": [1.2, 0, 0.8]}, "wrist": {"pitch": {"limit": 0.2}}})"));
  robot::RobotModel want = robot::wrist_robot();
  want.workspace.upper = robot::Vec3(1.2, 0.0, 0.8);
  want.wrist.pitch.limit = 0.2;
  EXPECT_TRUE(r.model == want);
  // The limits' edges are allowed: 80°, a settle time of 0 and of 0.2 s, an error of 0.
  EXPECT_EQ(decode(json{{"base", "wrist"}, {"wrist", {{"yaw", {{"limit", kMaxWristLimit}}}}}})
                .model.wrist.yaw.limit,
            kMaxWristLimit);
  for (double settle : {0.0, 0.2}) {
    EXPECT_EQ(decode(json{{"base", "wrist"}, {"wrist", {{"settle_time", settle}}}})
                  .model.wrist.settle_time,
              settle);
  }
  EXPECT_EQ(decode(json{{"base", "wrist"}, {"wrist", {{"pitch", {{"error", 0}}}}}})
                .model.wrist.pitch.error,
            0.0);
}

TEST(RobotDescription, TheFullDescriptionReadsBackToTheSameRobot) {
  RobotChoice odd = named_robot("wrist");
  odd.name = "odd";
  odd.model.workspace.lower = robot::Vec3(-0.1 / 3.0, -1.0 - 1e-9, 1.0 / 7.0);
  odd.model.ready = robot::Vec3(0.0, -0.5, 0.3 + 1e-12);
  odd.model.wrist.yaw.limit = std::nextafter(0.5, 1.0);
  odd.model.wrist.pitch.max_rate = 1.0 / 3.0;
  odd.model.wrist.settle_time = 0.1 / 7.0;
  for (const RobotChoice& r : {named_robot("paper"), named_robot("wrist"), odd}) {
    const json text = json::parse(dump_json(encode_robot(r)));
    const RobotChoice back = decode(text);
    EXPECT_EQ(back.name, r.name);
    EXPECT_TRUE(back.model == r.model) << text.dump();
    EXPECT_EQ(text["base"], r.model.has_wrist ? "wrist" : "paper");
    EXPECT_EQ(text.contains("wrist"), r.model.has_wrist);
  }
  const json paper = encode_robot(named_robot("paper"));
  EXPECT_EQ(paper["workspace"]["lower"], json::array({-1.0125, -1.62, 0.05}));
  EXPECT_EQ(paper["max_velocity"], json::array({4.0, 4.0, 4.0}));
  const json wrist = encode_robot(named_robot("wrist"));
  EXPECT_EQ(wrist["wrist"]["yaw"]["limit"].get<double>(), 30.0 * robot::kDegree);
  EXPECT_EQ(wrist["wrist"]["settle_time"].get<double>(), 0.020);
}

TEST(RobotDescription, TheListHasBothNamedRobotsAndTheDefaults) {
  const json list = encode_robot_list();
  ASSERT_EQ(list["robots"].size(), 2u);
  EXPECT_EQ(list["robots"][0], encode_robot(named_robot("paper")));
  EXPECT_EQ(list["robots"][1], encode_robot(named_robot("wrist")));
  EXPECT_EQ(list["defaults"], json::parse(R"({"plan": "paper", "match": "wrist",
                                              "training": "wrist"})"));
}

struct BadRobot {
  std::string what;
  json value;
  std::string field;
};

json wrist_with(const json& wrist) { return json{{"base", "wrist"}, {"wrist", wrist}}; }
json axis(const char* name, const char* key, const json& v) {
  return wrist_with(json{{name, json{{key, v}}}});
}

TEST(RobotDescription, EveryBadFieldIsRefusedNamingIt) {
  const std::vector<BadRobot> cases = {
      {"a number", 5, "robot"},
      {"an unknown name", "scara", "robot"},
      {"an array", json::array(), "robot"},
      {"null", nullptr, "robot"},
      {"no base", json::object(), "robot.base"},
      {"base a number", {{"base", 3}}, "robot.base"},
      {"base unknown", {{"base", "scara"}}, "robot.base"},
      {"an unknown member", {{"base", "paper"}, {"colour", "red"}}, "robot.colour"},
      {"an empty member name", {{"base", "paper"}, {"", 1}}, "robot"},
      {"name empty", {{"base", "paper"}, {"name", ""}}, "robot.name"},
      {"name a number", {{"base", "paper"}, {"name", 7}}, "robot.name"},
      {"name too long", {{"base", "paper"}, {"name", std::string(65, 'a')}}, "robot.name"},
      {"a named robot's name, other limits",
       {{"base", "wrist"}, {"name", "wrist"}, {"max_velocity", {3, 3, 3}}},
       "robot.name"},
      {"the other named robot's name", {{"base", "wrist"}, {"name", "paper"}}, "robot.name"},
      // workspace
      {"workspace a number", {{"base", "paper"}, {"workspace", 1}}, "robot.workspace"},
      {"workspace unknown member",
       {{"base", "paper"}, {"workspace", {{"middle", {0, 0, 0}}}}},
       "robot.workspace.middle"},
      {"workspace.lower two numbers",
       {{"base", "paper"}, {"workspace", {{"lower", {0, 0}}}}},
       "robot.workspace.lower"},
      {"workspace.lower a string in it",
       {{"base", "paper"}, {"workspace", {{"lower", {0, "a", 0}}}}},
       "robot.workspace.lower[1]"},
      {"workspace.upper too far",
       {{"base", "paper"}, {"workspace", {{"upper", {6, 0, 0.7}}}}},
       "robot.workspace.upper[0]"},
      {"workspace.lower too far",
       {{"base", "paper"}, {"workspace", {{"lower", {-1, -5.5, 0}}}}},
       "robot.workspace.lower[1]"},
      {"workspace lower ≥ upper in x",
       {{"base", "paper"}, {"workspace", {{"lower", {1.1, -1.6, 0.05}}}}},
       "robot.workspace.upper[0]"},
      {"workspace lower = upper in z",
       {{"base", "paper"}, {"workspace", {{"lower", {-1, -1.6, 0.76}}}}},
       "robot.workspace.upper[2]"},
      {"workspace over the net",
       {{"base", "wrist"}, {"workspace", {{"upper", {1, 0.3, 0.7}}}}},
       "robot.workspace.upper[1]"},
      {"workspace below the table",
       {{"base", "wrist"}, {"workspace", {{"lower", {-1, -1.6, -0.1}}}}},
       "robot.workspace.lower[2]"},
      // ready
      {"ready outside the workspace",
       {{"base", "paper"}, {"ready", {0, -1.7, 0.25}}},
       "robot.ready"},
      {"workspace shrunk past the ready pose",
       {{"base", "wrist"}, {"workspace", {{"upper", {1, -0.1, 0.2}}}}},
       "robot.ready"},
      {"ready a string in it", {{"base", "paper"}, {"ready", {0, "y", 0.25}}}, "robot.ready[1]"},
      {"ready too far", {{"base", "paper"}, {"ready", {0, -1.45, 9}}}, "robot.ready[2]"},
      // linear limits
      {"max_velocity a string",
       {{"base", "paper"}, {"max_velocity", "fast"}},
       "robot.max_velocity"},
      {"max_velocity two numbers",
       {{"base", "paper"}, {"max_velocity", {4, 4}}},
       "robot.max_velocity"},
      {"max_velocity 0", {{"base", "paper"}, {"max_velocity", {0, 4, 4}}}, "robot.max_velocity[0]"},
      {"max_velocity negative",
       {{"base", "paper"}, {"max_velocity", {4, -4, 4}}},
       "robot.max_velocity[1]"},
      {"max_velocity too high",
       {{"base", "paper"}, {"max_velocity", {4, 4, 21}}},
       "robot.max_velocity[2]"},
      {"max_velocity a string in it",
       {{"base", "paper"}, {"max_velocity", {4, 4, "4"}}},
       "robot.max_velocity[2]"},
      {"max_acceleration 0",
       {{"base", "wrist"}, {"max_acceleration", {40, 40, 0}}},
       "robot.max_acceleration[2]"},
      {"max_acceleration too high",
       {{"base", "wrist"}, {"max_acceleration", {401, 40, 40}}},
       "robot.max_acceleration[0]"},
      // the wrist
      {"a wrist on the paper base", {{"base", "paper"}, {"wrist", json::object()}}, "robot.wrist"},
      {"wrist a number", wrist_with(1), "robot.wrist"},
      {"wrist unknown member", wrist_with({{"roll", json::object()}}), "robot.wrist.roll"},
      {"yaw a string", wrist_with({{"yaw", "fast"}}), "robot.wrist.yaw"},
      {"yaw unknown member", axis("yaw", "speed", 1), "robot.wrist.yaw.speed"},
      {"yaw.limit 0", axis("yaw", "limit", 0), "robot.wrist.yaw.limit"},
      {"yaw.limit negative", axis("yaw", "limit", -0.1), "robot.wrist.yaw.limit"},
      {"yaw.limit over 80°", axis("yaw", "limit", 1.4), "robot.wrist.yaw.limit"},
      {"yaw.limit a string", axis("yaw", "limit", "30"), "robot.wrist.yaw.limit"},
      {"pitch.limit over 80°", axis("pitch", "limit", 2), "robot.wrist.pitch.limit"},
      {"yaw.max_rate 0", axis("yaw", "max_rate", 0), "robot.wrist.yaw.max_rate"},
      {"pitch.max_rate too high", axis("pitch", "max_rate", 101), "robot.wrist.pitch.max_rate"},
      {"yaw.max_acceleration negative", axis("yaw", "max_acceleration", -150),
       "robot.wrist.yaw.max_acceleration"},
      {"pitch.max_acceleration too high", axis("pitch", "max_acceleration", 1e5),
       "robot.wrist.pitch.max_acceleration"},
      {"yaw.error negative", axis("yaw", "error", -0.001), "robot.wrist.yaw.error"},
      {"pitch.error too high", axis("pitch", "error", 0.2), "robot.wrist.pitch.error"},
      {"pitch.error null", axis("pitch", "error", nullptr), "robot.wrist.pitch.error"},
      {"settle_time negative", wrist_with({{"settle_time", -0.01}}), "robot.wrist.settle_time"},
      {"settle_time over 0.2 s", wrist_with({{"settle_time", 0.21}}), "robot.wrist.settle_time"},
      {"settle_time a string", wrist_with({{"settle_time", "1"}}), "robot.wrist.settle_time"},
  };
  for (const auto& c : cases) {
    testing::expect_field_error([](const json& v) { (void)decode(v); }, c.value, c.field, c.what);
  }
}

TEST(RobotDescription, TheReasonSaysWhatIsAllowed) {
  try {
    (void)decode(axis("yaw", "limit", 1.4));
    ADD_FAILURE() << "no error";
  } catch (const FieldError& e) {
    EXPECT_EQ(std::string(e.what()), "robot.wrist.yaw.limit: must be in (0, 1.3963], got 1.4");
  }
  try {
    (void)decode(json{{"base", "paper"}, {"wrist", json::object()}});
    ADD_FAILURE() << "no error";
  } catch (const FieldError& e) {
    EXPECT_NE(e.reason().find("no wrist"), std::string::npos) << e.what();
  }
  try {
    (void)decode(json{{"base", "paper"}, {"ready", {0, -1.7, 0.25}}});
    ADD_FAILURE() << "no error";
  } catch (const FieldError& e) {
    EXPECT_EQ(e.reason(), "must lie inside the workspace: its y (-1.7) is outside [-1.62, 0]");
  }
}

// A description nested in a request names its field from the request's root.
TEST(RobotDescription, TheFieldPathStartsAtTheCallersField) {
  testing::expect_field_error([](const json& v) { (void)decode_robot(v, "payload.robot"); },
                              axis("pitch", "limit", 0), "payload.robot.wrist.pitch.limit",
                              "nested");
}

}  // namespace
}  // namespace pingpong::api
