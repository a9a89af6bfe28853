// Attribution through the REST API (issue 18): a realtime match whose strategy the coach sets
// mid-match (the service's set_strategy, as the WebSocket's coach command calls it): GET
// /api/matches/{id}/rallies says what played each rally, GET /api/stats counts its rallies under
// that strategy; /api/stats' from / to, and a bad one is a 400 naming the field.
#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "tests/server/http/server_fixture.hpp"

namespace pingpong::testing {
namespace {

using nlohmann::json;

class AttributionHttpTest : public ServerFixture {
 protected:
  // Polls the match until it has `n` rallies stored or is over; its last answer.
  json wait_for_rallies(const std::string& match, int n) {
    json m;
    for (int i = 0; i < 600; ++i) {
      m = body_of(get(match));
      if (m["rallies"].get<int>() >= n || m["status"] != "running") return m;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return m;
  }
};

TEST_F(AttributionHttpTest, RalliesAndStatsFollowAMidMatchSetStrategy) {
  const auto created = post("/api/matches", R"({"strategy": "corner", "opponent": "beginner",
      "best_of": 5, "seed": 9, "pace": "realtime", "sensing": "state"})");
  ASSERT_EQ(created.result_int(), 201u) << created.body();
  const json started = body_of(created);
  const auto id = started["id"].get<std::int64_t>();
  const std::string match = "/api/matches/" + std::to_string(id);
  ASSERT_GE(wait_for_rallies(match, 1)["rallies"].get<int>(), 1);
  const int from =
      matches_->set_strategy(id, api::json{{"strategy", "random"}, {"params", {{"margin", 0.05}}}});
  const json before_stop = wait_for_rallies(match, from + 1);
  ASSERT_EQ(before_stop["status"], "running") << "the match ended before a rally after the change";
  ASSERT_EQ(post(match + "/stop", "").result_int(), 200u);

  const auto listed = get(match + "/rallies?page_size=200");
  ASSERT_EQ(listed.result_int(), 200u) << listed.body();
  const json rallies = body_of(listed)["rallies"];
  ASSERT_GE(static_cast<int>(rallies.size()), from + 1);
  int corner = 0, random = 0;
  for (const json& r : rallies) {
    ASSERT_TRUE(r["objectives"].is_array()) << r.dump();
    if (r["index"].get<int>() < from) {
      ++corner;
      EXPECT_EQ(r["strategy"], "corner");
      EXPECT_EQ(r["params"], started["params"]);
    } else {
      ++random;
      EXPECT_EQ(r["strategy"], "random");
      EXPECT_EQ(r["params"]["margin"], 0.05);
    }
  }
  EXPECT_GT(corner, 0);
  EXPECT_GT(random, 0);

  const auto histogram_rallies = [](const json& s) {
    int n = 0;
    for (const json& h : s["rally_length_histogram"]) n += h["rallies"].get<int>();
    return n;
  };
  const json today = body_of(get(match));
  const std::string day = today["started_at"].get<std::string>().substr(0, 10);
  const auto stats = get("/api/stats?by=strategy&from=" + day + "&to=" + day);
  ASSERT_EQ(stats.result_int(), 200u) << stats.body();
  const json by = body_of(stats)["by_strategy"];
  ASSERT_EQ(by.size(), 2u) << by.dump();
  EXPECT_EQ(by[0]["key"], "corner");
  EXPECT_EQ(by[0]["matches"], 1);
  EXPECT_EQ(histogram_rallies(by[0]), corner);
  EXPECT_EQ(by[1]["key"], "random");
  EXPECT_EQ(by[1]["matches"], 0);
  EXPECT_EQ(histogram_rallies(by[1]), random);
  // Outside the range: nothing.
  const json none = body_of(get("/api/stats?from=2999-01-01"));
  EXPECT_EQ(none["by_strategy"], json::array());
  EXPECT_EQ(none["by_opponent"], json::array());
  const json until = body_of(get("/api/stats?to=2000-01-01T00:00:00Z"));
  EXPECT_EQ(until["by_opponent"], json::array());
}

TEST_F(AttributionHttpTest, StatsRefusesABadFromOrToNamingIt) {
  EXPECT_TRUE(is_problem(get("/api/stats?from=yesterday"), 400, "from"));
  EXPECT_TRUE(is_problem(get("/api/stats?to=2026-13-01"), 400, "to"));
  EXPECT_TRUE(is_problem(get("/api/stats?from=2026-12-05&to=2026-12-01"), 400, "to"));
  EXPECT_TRUE(is_problem(get("/api/stats?since=2026-12-01"), 400, "since"));
  EXPECT_EQ(get("/api/stats?from=2026-12-01T05:44Z&to=2026-12-31").result_int(), 200u);
}

}  // namespace
}  // namespace pingpong::testing
