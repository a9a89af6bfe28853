// The pure request decoders of server/service/requests.hpp: the match request, the training
// request and the WebSocket set_strategy payload (no store, no settings, no threads).
#include "server/service/requests.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <utility>

#include "tests/support/field_error.hpp"

namespace pingpong {
namespace {

using api::json;

json with(json request, const std::string& key, json value) {
  request[key] = std::move(value);
  return request;
}

json without(json request, const std::string& key) {
  request.erase(key);
  return request;
}

const json kDrill = json::parse(R"({
  "name": "forehand",
  "feeder": [0.0, 1.6, 0.3],
  "balls": [{"placement": [0.35, -0.9], "speed": 5.5, "spin": "topspin", "spin_amount": 30,
             "interval": 1.5, "repeat": 2}]
})");

TEST(MatchRequestTest, ValidRequestDecodes) {
  const auto r = service::decode_match_request(json::parse(R"({
    "strategy": "corner", "params": {"margin": 0.1}, "opponent": "advanced", "best_of": 3,
    "seed": 42, "pace": "realtime", "preset": "paper"
  })"));
  EXPECT_EQ(r.strategy, "corner");
  ASSERT_TRUE(r.params);
  EXPECT_EQ(*r.params, json({{"margin", 0.1}}));
  EXPECT_EQ(r.opponent_value, "advanced");
  EXPECT_EQ(r.opponent.name, "advanced");
  EXPECT_EQ(r.best_of, 3);
  ASSERT_TRUE(r.seed);
  EXPECT_EQ(*r.seed, 42u);
  EXPECT_EQ(r.pace, "realtime");
  EXPECT_EQ(r.preset, "paper");
  EXPECT_EQ(r.robot.name, "wrist") << "absent: the wrist";
}

TEST(MatchRequestTest, DefaultsWhenOptionalMembersAreAbsent) {
  const auto r =
      service::decode_match_request(json{{"strategy", "random"}, {"opponent", "beginner"}});
  EXPECT_EQ(r.strategy, "random");
  EXPECT_FALSE(r.params) << "absent: the service uses the stored config";
  EXPECT_EQ(r.best_of, 5);
  EXPECT_FALSE(r.seed) << "absent: drawn by the service";
  EXPECT_EQ(r.pace, "fast");
  EXPECT_EQ(r.preset, "default");
  EXPECT_EQ(r.robot.name, "wrist");
  EXPECT_TRUE(r.robot.model == robot::wrist_robot());
  // An explicit null is kept (the registry takes it as {}), not replaced by the stored config.
  const auto n = service::decode_match_request(
      json{{"strategy", "random"}, {"opponent", "beginner"}, {"params", nullptr}});
  ASSERT_TRUE(n.params);
  EXPECT_TRUE(n.params->is_null());
  // The largest seed: any unsigned 64-bit integer.
  const auto big = service::decode_match_request(
      json{{"strategy", "random"}, {"opponent", "beginner"}, {"seed", UINT64_MAX}});
  EXPECT_EQ(*big.seed, UINT64_MAX);
}

TEST(MatchRequestTest, CustomOpponentKeepsTheRawValue) {
  const json custom{{"base_profile", "intermediate"}, {"name", "Lin"}, {"reach", 1.1}};
  const auto r = service::decode_match_request(json{{"strategy", "corner"}, {"opponent", custom}});
  EXPECT_EQ(r.opponent_value, custom);
  EXPECT_EQ(r.opponent.name, "Lin");
}

TEST(MatchRequestTest, TheRobotIsANamedRobotOrADescription) {
  const json good{{"strategy", "corner"}, {"opponent", "beginner"}};
  const auto paper = service::decode_match_request(with(good, "robot", "paper"));
  EXPECT_EQ(paper.robot.name, "paper");
  EXPECT_FALSE(paper.robot.model.has_wrist);
  const auto custom = service::decode_match_request(with(
      good, "robot", json{{"base", "wrist"}, {"name", "slow wrist"},
                          {"wrist", {{"yaw", {{"max_rate", 2.0}}}}}}));
  EXPECT_EQ(custom.robot.name, "slow wrist");
  EXPECT_EQ(custom.robot.model.wrist.yaw.max_rate, 2.0);
  auto decode = [](const json& r) { service::decode_match_request(r); };
  testing::expect_field_error(decode, with(good, "robot", "scara"), "robot", "unknown robot");
  testing::expect_field_error(decode, with(good, "robot", json{{"base", "paper"}, {"wrist", {}}}),
                              "robot.wrist", "a wrist on the paper robot");
  testing::expect_field_error(
      decode, with(good, "robot", json{{"base", "wrist"}, {"wrist", {{"pitch", {{"limit", 2}}}}}}),
      "robot.wrist.pitch.limit", "a limit over 80°");
}

TEST(MatchRequestTest, BadMembersNameTheField) {
  auto decode = [](const json& r) { service::decode_match_request(r); };
  const json good{{"strategy", "corner"}, {"opponent", "beginner"}};
  testing::expect_field_error(decode, json::array(), "request", "not an object");
  testing::expect_field_error(decode, json("corner"), "request", "a string");
  testing::expect_field_error(decode, without(good, "strategy"), "strategy", "strategy missing");
  testing::expect_field_error(decode, with(good, "strategy", 3), "strategy", "not a string");
  testing::expect_field_error(decode, without(good, "opponent"), "opponent", "opponent missing");
  testing::expect_field_error(decode, with(good, "opponent", "grandmaster"), "opponent",
                              "unknown opponent");
  testing::expect_field_error(
      decode, with(good, "opponent", json{{"base_profile", "beginner"}, {"reach", "far"}}),
      "opponent.reach", "custom profile, bad member");
  testing::expect_field_error(decode, with(good, "best_of", "5"), "best_of", "not an integer");
  testing::expect_field_error(decode, with(good, "best_of", 100), "best_of", "out of range");
  testing::expect_field_error(decode, with(good, "best_of", -1), "best_of", "negative");
  testing::expect_field_error(decode, with(good, "best_of", 2.5), "best_of", "fractional");
  testing::expect_field_error(decode, with(good, "seed", -1), "seed", "negative seed");
  testing::expect_field_error(decode, with(good, "seed", "x"), "seed", "seed a string");
  testing::expect_field_error(decode, with(good, "pace", "slow"), "pace", "unknown pace");
  testing::expect_field_error(decode, with(good, "pace", 1), "pace", "pace a number");
  testing::expect_field_error(decode, with(good, "preset", "fastest"), "preset", "unknown preset");
  testing::expect_field_error(decode, with(good, "colour", "red"), "colour", "unknown member");
  testing::expect_field_error(decode, with(good, "", 1), "request", "a member named \"\"");
}

TEST(MatchRequestTest, UnknownStrategyListsTheKnownOnes) {
  try {
    service::decode_match_request(json{{"strategy", "nope"}, {"opponent", "beginner"}});
    ADD_FAILURE() << "no error";
  } catch (const api::FieldError& e) {
    EXPECT_EQ(e.field(), "strategy");
    EXPECT_EQ(e.reason(), "unknown strategy \"nope\"; one of corner, random, spin-heavy");
  }
}

TEST(MatchRequestTest, TheFirstBadMemberInReadingOrderIsReported) {
  // strategy before opponent, opponent before best_of, the unknown members last.
  auto decode = [](const json& r) { service::decode_match_request(r); };
  testing::expect_field_error(decode, json{{"opponent", "nobody"}, {"strategy", 1}}, "strategy",
                              "strategy first");
  testing::expect_field_error(decode,
                              json{{"strategy", "corner"}, {"best_of", 0.5}, {"opponent", 1}},
                              "opponent", "opponent before best_of");
  testing::expect_field_error(
      decode, json{{"x", 1}, {"strategy", "corner"}, {"opponent", "beginner"}, {"preset", "?"}},
      "preset", "unknown members last");
}

TEST(TrainingRequestTest, ValidRequestDecodes) {
  const auto r = service::decode_training_request(json{{"drill", kDrill},
                                                       {"strategy", "spin-heavy"},
                                                       {"params", json::object()},
                                                       {"seed", 7},
                                                       {"preset", "paper"}});
  EXPECT_EQ(r.drill_value, kDrill);
  EXPECT_EQ(r.drill.name, "forehand");
  ASSERT_EQ(r.drill.balls.size(), 1u);
  EXPECT_EQ(r.drill.balls[0].repeat, 2);
  EXPECT_EQ(r.strategy, "spin-heavy");
  ASSERT_TRUE(r.params);
  EXPECT_EQ(*r.params, json::object());
  ASSERT_TRUE(r.seed);
  EXPECT_EQ(*r.seed, 7u);
  EXPECT_EQ(r.preset, "paper");

  const auto d = service::decode_training_request(json{{"drill", kDrill}, {"strategy", "corner"}});
  EXPECT_FALSE(d.params);
  EXPECT_FALSE(d.seed);
  EXPECT_EQ(d.preset, "default");
  EXPECT_EQ(d.robot.name, "wrist") << "absent: the wrist";
  const auto p = service::decode_training_request(
      json{{"drill", kDrill}, {"strategy", "corner"}, {"robot", "paper"}});
  EXPECT_EQ(p.robot.name, "paper");
}

TEST(TrainingRequestTest, BadMembersNameTheField) {
  auto decode = [](const json& r) { service::decode_training_request(r); };
  const json good{{"drill", kDrill}, {"strategy", "corner"}};
  testing::expect_field_error(decode, json(3), "request", "not an object");
  testing::expect_field_error(decode, without(good, "drill"), "drill", "no drill");
  testing::expect_field_error(decode, with(good, "drill", json::array()), "drill",
                              "drill not an object");
  json bad_ball = kDrill;
  bad_ball["balls"][0]["speed"] = "fast";
  testing::expect_field_error(decode, with(good, "drill", bad_ball), "drill.balls[0].speed",
                              "a drill's member");
  testing::expect_field_error(decode, without(good, "strategy"), "strategy", "no strategy");
  testing::expect_field_error(decode, with(good, "strategy", json::object()), "strategy",
                              "strategy not a string");
  testing::expect_field_error(decode, with(good, "seed", -2), "seed", "negative seed");
  testing::expect_field_error(decode, with(good, "seed", 1.5), "seed", "fractional seed");
  testing::expect_field_error(decode, with(good, "preset", "best"), "preset", "unknown preset");
  testing::expect_field_error(decode, with(good, "pace", "fast"), "pace",
                              "pace is not a training member");
  testing::expect_field_error(decode, with(good, "robot", 3), "robot", "robot a number");
  testing::expect_field_error(decode, with(good, "robot", json{{"base", "wrist"}, {"arm", 1}}),
                              "robot.arm", "robot: unknown member");
  testing::expect_field_error(decode, with(good, "", 1), "request", "a member named \"\"");
  try {
    decode(with(good, "strategy", "nope"));
    ADD_FAILURE() << "no error";
  } catch (const api::FieldError& e) {
    EXPECT_EQ(e.field(), "strategy");
    EXPECT_EQ(e.reason(), "unknown strategy \"nope\"");
  }
}

TEST(StrategyChangeTest, ValidPayloadDecodes) {
  const auto c =
      service::decode_strategy_change(json{{"strategy", "corner"}, {"params", {{"margin", 0.2}}}});
  EXPECT_EQ(c.strategy, "corner");
  ASSERT_TRUE(c.params);
  EXPECT_EQ(*c.params, json({{"margin", 0.2}}));
  EXPECT_FALSE(service::decode_strategy_change(json{{"strategy", "random"}}).params);
}

TEST(StrategyChangeTest, BadMembersArePrefixedWithPayload) {
  auto decode = [](const json& p) { service::decode_strategy_change(p); };
  testing::expect_field_error(decode, json::array({1}), "payload", "not an object");
  testing::expect_field_error(decode, json::object(), "payload.strategy", "no strategy");
  testing::expect_field_error(decode, json{{"strategy", true}}, "payload.strategy", "not a string");
  testing::expect_field_error(decode, json{{"strategy", "corner"}, {"colour", 1}}, "payload.colour",
                              "unknown member");
  try {
    decode(json{{"strategy", "nope"}});
    ADD_FAILURE() << "no error";
  } catch (const api::FieldError& e) {
    EXPECT_EQ(e.field(), "payload.strategy");
    EXPECT_EQ(e.reason(), "unknown strategy \"nope\"");
  }
}


// ---- the robot's eyes (issue 16): "sensing" and "camera" ----

TEST(SensingRequestTest, CamerasByDefaultOrAsAsked) {
  const json good{{"strategy", "corner"}, {"opponent", "beginner"}};
  const match::SensingConfig engine;  // the engine's defaults
  const auto d = service::decode_match_request(good);
  EXPECT_EQ(d.sensing.mode, match::Sensing::kCamera);
  EXPECT_EQ(d.sensing.camera.rate, 200.0);
  EXPECT_EQ(d.sensing.camera.sigma, 0.002);
  EXPECT_EQ(d.sensing.camera.latency, 0.010);
  EXPECT_EQ(d.sensing.commit_time, engine.commit_time);
  const auto state = service::decode_match_request(with(good, "sensing", "state"));
  EXPECT_EQ(state.sensing.mode, match::Sensing::kState);
  // Each camera member optional: the others keep their defaults.
  const auto fast = service::decode_match_request(
      with(with(good, "sensing", "camera"), "camera", json{{"hz", 500}}));
  EXPECT_EQ(fast.sensing.camera.rate, 500.0);
  EXPECT_EQ(fast.sensing.camera.sigma, 0.002);
  const auto all = service::decode_match_request(
      with(good, "camera", json{{"hz", 120.5}, {"sigma", 0.01}, {"latency", 0.025}}));
  EXPECT_EQ(all.sensing.mode, match::Sensing::kCamera);
  EXPECT_EQ(all.sensing.camera.rate, 120.5);
  EXPECT_EQ(all.sensing.camera.sigma, 0.01);
  EXPECT_EQ(all.sensing.camera.latency, 0.025);
  const auto empty = service::decode_match_request(with(good, "camera", json::object()));
  EXPECT_EQ(empty.sensing.camera.rate, 200.0);
  // Training requests read the same members.
  const auto t = service::decode_training_request(
      json{{"drill", kDrill}, {"strategy", "corner"}, {"sensing", "camera"},
           {"camera", {{"sigma", 0.004}}}});
  EXPECT_EQ(t.sensing.mode, match::Sensing::kCamera);
  EXPECT_EQ(t.sensing.camera.sigma, 0.004);
  EXPECT_EQ(service::decode_training_request(
                json{{"drill", kDrill}, {"strategy", "corner"}, {"sensing", "state"}})
                .sensing.mode,
            match::Sensing::kState);
}

TEST(SensingRequestTest, BadSensingOrCameraNamesTheField) {
  const json match_good{{"strategy", "corner"}, {"opponent", "beginner"}};
  const json drill_good{{"drill", kDrill}, {"strategy", "corner"}};
  auto decode_match = [](const json& r) { service::decode_match_request(r); };
  auto decode_drill = [](const json& r) { service::decode_training_request(r); };
  for (const auto& [good, decode] :
       {std::pair{match_good, std::function<void(const json&)>(decode_match)},
        std::pair{drill_good, std::function<void(const json&)>(decode_drill)}}) {
    const auto camera = [&](json c) { return with(good, "camera", std::move(c)); };
    testing::expect_field_error(decode, camera({{"hz", 0}}), "camera.hz", "a rate of 0");
    testing::expect_field_error(decode, camera({{"hz", -50}}), "camera.hz", "a negative rate");
    testing::expect_field_error(decode, camera({{"hz", 1e6}}), "camera.hz", "a rate too high");
    testing::expect_field_error(decode, camera({{"hz", "200"}}), "camera.hz", "a string");
    testing::expect_field_error(decode, camera({{"sigma", -0.001}}), "camera.sigma",
                                "a negative sigma");
    testing::expect_field_error(decode, camera({{"sigma", 1.0}}), "camera.sigma",
                                "a sigma of a metre");
    testing::expect_field_error(decode, camera({{"latency", 1.0}}), "camera.latency",
                                "a latency longer than the flight");
    testing::expect_field_error(decode, camera({{"latency", -0.01}}), "camera.latency",
                                "a negative latency");
    testing::expect_field_error(decode, camera({{"latency", nullptr}}), "camera.latency",
                                "null");
    testing::expect_field_error(decode, camera({{"fps", 30}}), "camera.fps", "unknown member");
    testing::expect_field_error(decode, camera("fast"), "camera", "not an object");
    testing::expect_field_error(decode, camera(json::array({200, 0.002, 0.01})), "camera",
                                "an array");
    testing::expect_field_error(decode, with(good, "sensing", "eyes"), "sensing",
                                "unknown sensing");
    testing::expect_field_error(decode, with(good, "sensing", true), "sensing", "not a string");
    testing::expect_field_error(decode, with(with(good, "sensing", "state"), "camera",
                                             json{{"hz", 100}}),
                                "camera", "a camera with state sensing");
  }
  // The reasons say what is wrong, not only where.
  try {
    service::decode_match_request(with(match_good, "camera", json{{"hz", 0}}));
    ADD_FAILURE() << "hz 0 accepted";
  } catch (const api::FieldError& e) {
    EXPECT_NE(e.reason().find("> 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pingpong
