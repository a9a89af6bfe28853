// Drills from JSON: the example decodes, bad programs name the field.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "server/api/drill_api.hpp"

namespace pingpong::api {
namespace {

std::string field_of(const char* text) {
  try {
    decode_drill(json::parse(text));
  } catch (const FieldError& e) {
    return e.field();
  }
  return "<no error>";
}

TEST(DrillApi, TheExampleDecodes) {
  std::ifstream in(std::string(PINGPONG_EXAMPLES_DIR) + "/drill_forehand_backhand.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const match::Drill d = decode_drill(parse_json(ss.str()));
  EXPECT_EQ(d.name, "forehand-backhand");
  ASSERT_EQ(d.balls.size(), 2u);
  EXPECT_EQ(d.balls[0].spin, match::SpinKind::kTopspin);
  EXPECT_EQ(d.balls[0].repeat, 5);
  EXPECT_DOUBLE_EQ(d.balls[0].placement_spread.y(), 0.05);
  EXPECT_EQ(d.balls[1].spin, match::SpinKind::kBackspin);
}

TEST(DrillApi, BadProgramsNameTheField) {
  EXPECT_EQ(field_of(R"({})"), "drill.balls");
  EXPECT_EQ(field_of(R"({"balls": []})"), "drill.balls");
  EXPECT_EQ(field_of(R"({"balls": [{"speed": 5}]})"), "drill.balls[0].placement");
  EXPECT_EQ(field_of(R"({"balls": [{"placement": [0, -0.5]}]})"), "drill.balls[0].speed");
  EXPECT_EQ(field_of(R"({"balls": [{"placement": [0, -0.5], "speed": 5, "spin": "curl"}]})"),
            "drill.balls[0].spin");
  EXPECT_EQ(field_of(R"({"balls": [{"placement": [0, -0.5], "speed": 5, "repeat": 0}]})"),
            "drill.balls[0].repeat");
  EXPECT_EQ(field_of(R"({"balls": [{"placement": [0, 0.5], "speed": 5}]})"),
            "drill.balls[0].placement");
  EXPECT_EQ(field_of(R"({"balls": [{"placement": [0, -0.5], "speed": 5, "colour": 1}]})"),
            "drill.balls[0].colour");
  EXPECT_EQ(field_of(R"({"feeder": [0, 0.2, 0.3], "balls": [{"placement": [0, -0.5], "speed": 5}]})"),
            "drill.feeder");
  EXPECT_EQ(field_of(R"({"balls": [{"placement": [0, -0.5], "speed": 5}], "x": 1})"), "drill.x");
}

TEST(DrillApi, ResultEncodingAddsUp) {
  match::Drill d;
  d.balls.push_back(match::DrillBall{});
  match::DrillResult r;
  match::DrillRecord rec;
  rec.fed = true;
  rec.returned = true;
  rec.hit = true;
  rec.landed = true;
  rec.landing = match::Vec2(0.1, 0.5);
  r.records.push_back(rec);
  match::DrillRecord net = rec;  // hit into the net: it never came down
  net.returned = false;
  net.landed = false;
  net.landing = match::Vec2::Zero();
  r.records.push_back(net);
  r.fed = 1;
  r.returned = 1;
  r.return_rate = 1.0;
  r.landing_map[1][3] = 1;
  const json j = encode_drill_result(d, r);
  EXPECT_EQ(j.at("fed"), 1);
  EXPECT_EQ(j.at("balls").size(), 2u);
  EXPECT_EQ(j.at("landing_map").at("counts")[1][3], 1);
  EXPECT_TRUE(j.at("balls")[0].contains("landing"));
  EXPECT_FALSE(j.at("balls")[1].contains("landing"));
  EXPECT_FALSE(j.at("balls")[1].contains("error"));
}

}  // namespace
}  // namespace pingpong::api
