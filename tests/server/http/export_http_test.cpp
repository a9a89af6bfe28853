// The exports through the REST API (issue 18): GET /api/matches/{id}/strikes (JSON paged, all
// rows seen once, the Rally's Strike names; CSV of every strike read back by the tests' own
// RFC 4180 reader), GET /api/matches as CSV with its filters, a training session's balls as JSON
// and CSV, and the errors: 404, 406, and 400 naming the parameter.
#include <chrono>
#include <set>
#include <string>
#include <thread>
#include <utility>

#include <gtest/gtest.h>

#include "server/api/export_csv.hpp"
#include "tests/server/csv_reader.hpp"
#include "tests/server/http/server_fixture.hpp"

namespace pingpong::testing {
namespace {

using nlohmann::json;

const char* kDrill = R"({"name": "two", "balls": [{"placement": [0.3, -0.9], "speed": 5.5,
    "spin": "topspin", "spin_amount": 30, "repeat": 4}]})";

class ExportHttpTest : public ServerFixture {
 protected:
  void SetUp() override {
    ServerFixture::SetUp();
    const auto m = post("/api/matches", R"({"strategy": "corner", "opponent": "beginner",
        "best_of": 1, "seed": 4, "sensing": "state"})");
    ASSERT_EQ(m.result_int(), 201u) << m.body();
    match_ = "/api/matches/" + body_of(m)["id"].dump();
    wait_until_over(match_);
    const auto t =
        post("/api/training-sessions",
             std::string(R"({"strategy": "corner", "sensing": "state", "drill": )") + kDrill + "}");
    ASSERT_EQ(t.result_int(), 201u) << t.body();
    session_ = "/api/training-sessions/" + body_of(t)["id"].dump();
    wait_until_over(session_);
  }

  void wait_until_over(const std::string& target) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      if (body_of(get(target)).value("status", std::string()) != "running") return;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    FAIL() << target << " still running";
  }

  HttpResponse get_as(const std::string& target, const std::string& accept) {
    return http_request(port_, bhttp::verb::get, target, {}, {{"Accept", accept}});
  }

  // Every strike of the match as the rallies list it, each with its rally's index and game.
  json strikes_from_rallies() {
    json out = json::array();
    const json rallies = body_of(get(match_ + "/rallies?page_size=200"));
    EXPECT_TRUE(rallies["next_page_token"].is_null());
    for (const auto& r : rallies["rallies"]) {
      for (const auto& k : r["strikes"]) {
        json s = {{"rally", r["index"]}, {"game", r["game"]}};
        for (const auto& [name, value] : k.items()) s[name] = value;
        out.push_back(std::move(s));
      }
    }
    return out;
  }

  std::string match_, session_;
};

TEST_F(ExportHttpTest, StrikesArePagedAndEachSeenOnce) {
  const json expected = strikes_from_rallies();
  ASSERT_GT(expected.size(), 7u) << "the match should have more strikes than a page";
  json seen = json::array();
  std::string token;
  int pages = 0;
  for (;;) {
    const std::string target =
        match_ + "/strikes?page_size=7" + (token.empty() ? "" : "&page_token=" + token);
    const auto res = get(target);
    ASSERT_EQ(res.result_int(), 200u) << res.body();
    EXPECT_EQ(res[bhttp::field::content_type], "application/json");
    EXPECT_EQ(res[bhttp::field::vary], "Accept");
    const json page = body_of(res);
    ASSERT_LE(page["strikes"].size(), 7u);
    for (const auto& k : page["strikes"]) seen.push_back(k);
    ++pages;
    if (page["next_page_token"].is_null()) break;
    EXPECT_EQ(page["strikes"].size(), 7u);
    token = page["next_page_token"].get<std::string>();
    ASSERT_LT(pages, 100);
  }
  EXPECT_EQ(pages, static_cast<int>((expected.size() + 6) / 7));
  // Every strike once, in rally then strike order, with the Rally's Strike members and values.
  ASSERT_EQ(seen.size(), expected.size());
  std::set<std::pair<int, int>> keys;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(json::parse(seen[i].dump()), json::parse(expected[i].dump())) << i;
    keys.emplace(seen[i]["rally"].get<int>(), seen[i]["index"].get<int>());
  }
  EXPECT_EQ(keys.size(), seen.size());
  // The default page is 50; the whole list fits in one page of 200.
  const json all = body_of(get(match_ + "/strikes?page_size=200"));
  EXPECT_EQ(all["strikes"].size(), expected.size());
  EXPECT_TRUE(all["next_page_token"].is_null());
}

TEST_F(ExportHttpTest, StrikesCsvHasAHeaderAndEveryStrike) {
  const json expected = strikes_from_rallies();
  const auto res = get_as(match_ + "/strikes", "text/csv");
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  EXPECT_EQ(res[bhttp::field::content_type], "text/csv; charset=utf-8");
  const std::string id = match_.substr(match_.rfind('/') + 1);
  EXPECT_EQ(res[bhttp::field::content_disposition],
            "attachment; filename=\"match-" + id + "-strikes.csv\"");
  const auto records = read_csv(res.body());
  ASSERT_TRUE(records) << res.body().substr(0, 2000);
  ASSERT_EQ(records->size(), expected.size() + 1);  // the header and a row a strike
  const auto header = api::strike_csv_columns();
  EXPECT_EQ((*records)[0], header);
  const auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return std::size_t{0};
  };
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& row = (*records)[i + 1];
    ASSERT_EQ(row.size(), header.size()) << i;
    EXPECT_EQ(row[column("rally")], expected[i]["rally"].dump());
    EXPECT_EQ(row[column("index")], expected[i]["index"].dump());
    EXPECT_EQ(row[column("serve")], expected[i]["serve"].dump());
    // The objectives' JSON (commas and quotes) survives the quoting.
    EXPECT_EQ(json::parse(row[column("objectives")]), expected[i]["objectives"]);
    const json& landing = expected[i]["world_landing"];
    if (landing.is_null()) {
      EXPECT_EQ(row[column("world_landing_x")], "");
    } else {
      EXPECT_DOUBLE_EQ(std::stod(row[column("world_landing_x")]), landing[0].get<double>());
    }
  }
  // ?format=csv is the same (a link cannot set Accept); so is a preference by q.
  EXPECT_EQ(get(match_ + "/strikes?format=csv").body(), res.body());
  EXPECT_EQ(get_as(match_ + "/strikes", "application/json;q=0.5, text/csv").body(), res.body());
  EXPECT_EQ(get_as(match_ + "/strikes", "text/*").body(), res.body());
  // JSON for */*, application/json, and format=json whatever Accept says.
  for (const auto& accept : {"*/*", "application/json", "text/csv;q=0.2, */*;q=0.8"}) {
    EXPECT_EQ(get_as(match_ + "/strikes", accept)[bhttp::field::content_type], "application/json")
        << accept;
  }
  EXPECT_EQ(get_as(match_ + "/strikes?format=json", "text/csv")[bhttp::field::content_type],
            "application/json");
}

TEST_F(ExportHttpTest, MatchesCsvKeepsTheListsFilters) {
  const json list = body_of(get("/api/matches?strategy=corner"));
  const auto res = get_as("/api/matches?strategy=corner", "text/csv");
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  EXPECT_EQ(res[bhttp::field::content_disposition], "attachment; filename=\"matches.csv\"");
  const auto records = read_csv(res.body());
  ASSERT_TRUE(records) << res.body();
  ASSERT_EQ(records->size(), list["matches"].size() + 1);
  ASSERT_EQ(records->size(), 2u);
  EXPECT_EQ((*records)[0], api::match_csv_columns());
  const auto& row = (*records)[1];
  EXPECT_EQ(row[0], list["matches"][0]["id"].dump());
  EXPECT_EQ(row[2], "corner");
  EXPECT_EQ(json::parse(row[3]), list["matches"][0]["params"]);  // quoted JSON
  // A filter that keeps nothing: the header alone.
  const auto none = read_csv(get("/api/matches?strategy=random&format=csv").body());
  ASSERT_TRUE(none);
  EXPECT_EQ(none->size(), 1u);
  EXPECT_TRUE(is_problem(get("/api/matches?format=csv&status=done"), 400, "status"));
}

TEST_F(ExportHttpTest, TrainingBallsAsJsonAndCsv) {
  const json session = body_of(get(session_));
  const json& balls = session["balls"];
  ASSERT_EQ(balls.size(), 4u);
  const json first = body_of(get(session_ + "/balls?page_size=3"));
  ASSERT_EQ(first["balls"].size(), 3u);
  ASSERT_TRUE(first["next_page_token"].is_string());
  const json second = body_of(get(
      session_ + "/balls?page_size=3&page_token=" + first["next_page_token"].get<std::string>()));
  ASSERT_EQ(second["balls"].size(), 1u);
  EXPECT_TRUE(second["next_page_token"].is_null());
  json seen = first["balls"];
  seen.push_back(second["balls"][0]);
  for (std::size_t i = 0; i < balls.size(); ++i) {
    json b = seen[i];
    EXPECT_TRUE(b["evaluations"].is_number());
    b.erase("evaluations");
    EXPECT_EQ(json::parse(b.dump()), json::parse(balls[i].dump())) << i;
  }
  const auto res = get_as(session_ + "/balls", "text/csv");
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  const auto records = read_csv(res.body());
  ASSERT_TRUE(records);
  ASSERT_EQ(records->size(), balls.size() + 1);
  EXPECT_EQ((*records)[0], api::training_ball_csv_columns());
  for (std::size_t i = 1; i < records->size(); ++i) {
    EXPECT_EQ((*records)[i].size(), (*records)[0].size());
  }
  const std::string id = session_.substr(session_.rfind('/') + 1);
  EXPECT_EQ(res[bhttp::field::content_disposition],
            "attachment; filename=\"training-session-" + id + "-balls.csv\"");
}

TEST_F(ExportHttpTest, ErrorsAreProblems) {
  EXPECT_TRUE(is_problem(get("/api/matches/999/strikes"), 404));
  EXPECT_TRUE(is_problem(get("/api/matches/999/strikes?format=csv"), 404));
  EXPECT_TRUE(is_problem(get("/api/matches/x/strikes"), 404));
  EXPECT_TRUE(is_problem(get("/api/training-sessions/999/balls"), 404));
  EXPECT_TRUE(is_problem(get_as(match_ + "/strikes", "image/png"), 406));
  EXPECT_TRUE(is_problem(get_as(match_ + "/strikes", "text/csv;q=0, application/json;q=0"), 406));
  EXPECT_TRUE(is_problem(get_as("/api/matches", "image/png"), 406));
  EXPECT_TRUE(is_problem(get_as(session_ + "/balls", "text/html"), 406));
  EXPECT_TRUE(is_problem(get(match_ + "/strikes?page_size=0"), 400, "page_size"));
  EXPECT_TRUE(is_problem(get(match_ + "/strikes?page_size=201"), 400, "page_size"));
  EXPECT_TRUE(is_problem(get(match_ + "/strikes?page_size=ten"), 400, "page_size"));
  EXPECT_TRUE(is_problem(get(match_ + "/strikes?page_token=zz"), 400, "page_token"));
  // A token of another list is not one of this list's.
  const json rallies = body_of(get(match_ + "/rallies?page_size=1"));
  ASSERT_TRUE(rallies["next_page_token"].is_string());
  EXPECT_TRUE(is_problem(
      get(match_ + "/strikes?page_token=" + rallies["next_page_token"].get<std::string>()), 400,
      "page_token"));
  EXPECT_TRUE(is_problem(get(match_ + "/strikes?format=xml"), 400, "format"));
  EXPECT_TRUE(is_problem(get(match_ + "/strikes?format=csv&page_size=5"), 400, "page_size"));
  EXPECT_TRUE(is_problem(get("/api/matches?format=csv&page_token=abc"), 400, "page_token"));
  EXPECT_TRUE(is_problem(get(match_ + "/strikes?limit=5"), 400, "limit"));
  EXPECT_TRUE(is_problem(get(session_ + "/balls?page_size=0"), 400, "page_size"));
}

TEST_F(ExportHttpTest, TheOpenApiDocumentSaysCsv) {
  const json doc = body_of(get("/api/openapi.json"));
  for (const auto& path :
       {"/api/matches/{id}/strikes", "/api/matches", "/api/training-sessions/{id}/balls"}) {
    const json& op = doc["paths"][path]["get"];
    EXPECT_TRUE(op["responses"]["200"]["content"].contains("text/csv")) << path;
    EXPECT_TRUE(op["responses"]["200"]["content"].contains("application/json")) << path;
    EXPECT_TRUE(op["responses"].contains("406")) << path;
  }
  const json& strike = doc["components"]["schemas"]["MatchStrike"];
  // Every member a strike has is described, and required.
  const json one = body_of(get(match_ + "/strikes?page_size=1"))["strikes"][0];
  for (const auto& [name, value] : one.items()) {
    EXPECT_TRUE(strike["properties"].contains(name)) << name;
  }
  EXPECT_EQ(strike["required"].size(), one.size());
}

}  // namespace
}  // namespace pingpong::testing
