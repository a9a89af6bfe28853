// Custom opponent profiles from JSON: built-in names, overrides, full profiles, and bad input
// naming the field.
#include <gtest/gtest.h>

#include "engine/core/random.hpp"
#include "server/api/opponent_api.hpp"

namespace pingpong::api {
namespace {

std::string field_of(const json& j) {
  try {
    decode_opponent(j);
  } catch (const FieldError& e) {
    return e.field();
  }
  return "<no error>";
}

TEST(OpponentApi, BuiltInNames) {
  EXPECT_EQ(decode_opponent(json("beginner")).name, match::beginner().name);
  EXPECT_EQ(decode_opponent(json("advanced")).reach, match::advanced().reach);
  EXPECT_EQ(field_of(json("expert")), "opponent");
}

TEST(OpponentApi, OverridesABuiltInProfile) {
  const auto p = decode_opponent(
      json::parse(R"({"base_profile": "intermediate", "name": "Lin", "reach": 1.1})"));
  EXPECT_EQ(p.name, "Lin");
  EXPECT_DOUBLE_EQ(p.reach, 1.1);
  EXPECT_DOUBLE_EQ(p.base, match::intermediate().base);
  EXPECT_EQ(p.repertoire.size(), match::intermediate().repertoire.size());
}

TEST(OpponentApi, AFullCustomProfileRoundTripsAndPlays) {
  const json j = json::parse(R"({
    "name": "chopper", "reach": 0.8, "reaction": 0.2, "base": 0.95, "speed_coefficient": 0.04,
    "spin_coefficient": 0.001, "distance_coefficient": 0.5, "placement_error": 0.05,
    "stance": [0.0, 2.0, 0.2],
    "repertoire": [{"kind": "backspin", "speed_min": 4, "speed_max": 6, "spin_min": 60,
                    "spin_max": 120, "weight": 3}, {"kind": "flat", "speed_min": 5,
                    "speed_max": 7}]})");
  const auto p = decode_opponent(j);
  EXPECT_EQ(p.repertoire.size(), 2u);
  EXPECT_EQ(p.repertoire[0].kind, match::SpinKind::kBackspin);
  const auto again = decode_opponent(encode_opponent(p));
  EXPECT_EQ(encode_opponent(again).dump(), encode_opponent(p).dump());
  // It plays: its shots are drawn from its repertoire's ranges.
  Rng rng(3);
  for (int i = 0; i < 50; ++i) {
    const auto aim = match::choose_shot(p, rng);
    EXPECT_GE(aim.speed, 4.0);
    EXPECT_LE(aim.speed, 7.0);
  }
}

TEST(OpponentApi, BadInputNamesTheField) {
  EXPECT_EQ(field_of(json::parse(R"({"base_profile": "advanced", "reach": -1})")),
            "opponent.reach");
  EXPECT_EQ(field_of(json::parse(R"({"base_profile": "advanced", "base": 1.5})")),
            "opponent.base");
  EXPECT_EQ(field_of(json::parse(R"({"base_profile": "pro"})")), "opponent.base_profile");
  EXPECT_EQ(field_of(json::parse(R"({"base_profile": "advanced", "speed": 3})")),
            "opponent.speed");
  EXPECT_EQ(field_of(json::parse(R"({"reach": 0.5})")), "opponent.repertoire");
  EXPECT_EQ(field_of(json::parse(R"({"base_profile": "advanced", "repertoire": []})")),
            "opponent.repertoire");
  EXPECT_EQ(field_of(json::parse(
                R"({"repertoire": [{"kind": "curve", "speed_min": 4, "speed_max": 5}]})")),
            "opponent.repertoire[0].kind");
  EXPECT_EQ(field_of(json::parse(
                R"({"repertoire": [{"kind": "flat", "speed_min": 6, "speed_max": 5}]})")),
            "opponent.repertoire[0].speed_max");
  EXPECT_EQ(field_of(json::parse(R"({"base_profile": "advanced", "stance": [0, -1, 0.2]})")),
            "opponent.stance");
  EXPECT_EQ(field_of(json::parse(R"({"base_profile": "advanced", "stance": [0, 1]})")),
            "opponent.stance");
  EXPECT_EQ(field_of(json(3)), "opponent");
}

}  // namespace
}  // namespace pingpong::api
