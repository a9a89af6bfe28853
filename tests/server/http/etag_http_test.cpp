// No lost updates (issue 18): GET /api/objectives and GET /api/strategies/{name} send a strong
// ETag, a PUT with a stale If-Match gets 412 problem+json with the current ETag, If-Match "*"
// and lists per RFC 9110, a PUT without If-Match still works, If-None-Match on a GET is 304;
// the tag survives a restart (it is the content's). And the coach token's bearer check as the
// router applies it (the same cases as the WebSocket upgrade's, tests/server/ws/ws_test.cpp).
// The router called directly.
#include <stdlib.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "server/http/router.hpp"
#include "server/service/settings.hpp"
#include "server/store/store.hpp"
#include "tests/server/auth/bearer_cases.hpp"
#include "tests/server/http/http_client.hpp"

namespace pingpong::testing {
namespace {

using bhttp::verb;
using nlohmann::json;

const std::string kCoach = "etag-test-coach-token";
const std::string kSpin = R"({"objectives": [{"quantity": "spin", "goal": "max", "weight": 0.5}]})";
const std::string kHeight =
    R"({"objectives": [{"quantity": "max_height", "goal": "min", "weight": 0.25}]})";

// FNV-1a 64 of the answer's body, written out again here: the ETag is the hash of the bytes sent.
std::string fnv_of_body(const http::Response& res) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : res.body()) {
    h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "\"%016llx\"", static_cast<unsigned long long>(h));
  return buf;
}

class EtagTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "pingpong_etag_test.XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    open_settings();
  }
  void open_settings() {
    settings_.reset();
    store_.reset();
    store_ = store::Store::open(dir_ / "etag.db");
    settings_ = std::make_unique<service::Settings>(store_.get());
    ctx_.store = store_.get();
    ctx_.settings = settings_.get();
    ctx_.coach_token = kCoach;
  }
  void TearDown() override {
    settings_.reset();
    store_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  http::Response call(verb method, const std::string& target, const std::string& body = {},
                      const Headers& headers = {}, bool token = true) {
    http::Request req{method, target, 11};
    req.set(bhttp::field::host, "127.0.0.1");
    if (token) req.set(bhttp::field::authorization, "Bearer " + kCoach);
    for (const auto& [name, value] : headers) req.set(name, value);
    req.body() = body;
    if (!body.empty()) req.prepare_payload();
    return http::handle(req, ctx_);
  }
  static std::string etag(const http::Response& res) {
    return std::string(res[bhttp::field::etag]);
  }

  std::filesystem::path dir_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<service::Settings> settings_;
  AppContext ctx_;
};

TEST_F(EtagTest, GetsCarryAStrongEtagOfTheirBody) {
  for (const std::string target : {"/api/objectives", "/api/strategies/corner"}) {
    const auto res = call(verb::get, target);
    ASSERT_EQ(res.result_int(), 200u) << target;
    const std::string tag = etag(res);
    EXPECT_EQ(tag.size(), 18u) << tag;  // "<16 hex digits>"
    EXPECT_EQ(tag.front(), '"');
    EXPECT_FALSE(tag.starts_with("W/"));
    EXPECT_EQ(tag, fnv_of_body(res)) << "the ETag is the content's";
    EXPECT_EQ(etag(call(verb::get, target)), tag) << "unchanged settings, the same tag";
    EXPECT_EQ(etag(call(verb::head, target)), tag) << "HEAD as GET";
  }
}

TEST_F(EtagTest, AStaleIfMatchGets412WithTheCurrentEtag) {
  const std::string first = etag(call(verb::get, "/api/objectives"));
  // Another coach saves with the current tag: 200 and a new tag, the one GET now gives.
  const auto other = call(verb::put, "/api/objectives", kSpin, {{"If-Match", first}});
  ASSERT_EQ(other.result_int(), 200u) << other.body();
  const std::string second = etag(other);
  EXPECT_NE(second, first);
  EXPECT_EQ(etag(call(verb::get, "/api/objectives")), second);
  // This coach saves with the tag read before: 412, nothing changed.
  const auto stale = call(verb::put, "/api/objectives", kHeight, {{"If-Match", first}});
  ASSERT_EQ(stale.result_int(), 412u) << stale.body();
  EXPECT_EQ(stale[bhttp::field::content_type], "application/problem+json");
  const json p = json::parse(stale.body());
  EXPECT_EQ(p.at("type"), "/problems/precondition-failed");
  EXPECT_EQ(p.at("title"), "Precondition Failed");
  EXPECT_EQ(p.at("status"), 412);
  EXPECT_NE(p.at("detail").get<std::string>().find("changed"), std::string::npos);
  EXPECT_EQ(p.at("etag"), second);
  EXPECT_EQ(etag(stale), second);
  const json now = json::parse(call(verb::get, "/api/objectives").body());
  EXPECT_EQ(now.at("objectives").at(0).at("quantity"), "spin") << "the other coach's change kept";
}

TEST_F(EtagTest, StrategyConfigTakesIfMatchOnTheStrategysEtag) {
  const auto got = call(verb::get, "/api/strategies/corner");
  const std::string first = etag(got);
  const json strategy = json::parse(got.body());
  const std::string name = strategy.at("parameters").at(0).at("name");
  const double lo = strategy.at("parameters").at(0).at("min");
  const double hi = strategy.at("parameters").at(0).at("max");
  const auto body = [&](double v) { return json{{"params", {{name, v}}}}.dump(); };
  const auto put1 = call(verb::put, "/api/strategies/corner/config", body(lo + 0.25 * (hi - lo)),
                         {{"If-Match", first}});
  ASSERT_EQ(put1.result_int(), 200u) << put1.body();
  EXPECT_NE(etag(put1), first);
  EXPECT_EQ(etag(put1), etag(call(verb::get, "/api/strategies/corner")));
  const auto stale = call(verb::put, "/api/strategies/corner/config", body(lo + 0.5 * (hi - lo)),
                          {{"If-Match", first}});
  ASSERT_EQ(stale.result_int(), 412u) << stale.body();
  EXPECT_EQ(json::parse(stale.body()).at("etag"), etag(put1));
  // Another strategy's tag does not change with corner's.
  EXPECT_EQ(call(verb::put, "/api/strategies/random/config", R"({"params": {}})",
                 {{"If-Match", etag(put1)}})
                .result_int(),
            412u);
  // 404 before the precondition; the precondition before the body.
  EXPECT_EQ(
      call(verb::put, "/api/strategies/nope/config", "{}", {{"If-Match", first}}).result_int(),
      404u);
  EXPECT_EQ(
      call(verb::put, "/api/strategies/corner/config", R"({"params": 1})", {{"If-Match", first}})
          .result_int(),
      412u);
}

TEST_F(EtagTest, IfMatchStarListsAndWeakTags) {
  const std::string tag = etag(call(verb::get, "/api/objectives"));
  EXPECT_EQ(call(verb::put, "/api/objectives", kSpin, {{"If-Match", "*"}}).result_int(), 200u);
  const std::string now = etag(call(verb::get, "/api/objectives"));
  // A list: any one of its tags will do.
  EXPECT_EQ(
      call(verb::put, "/api/objectives", kHeight, {{"If-Match", tag + ", " + now}}).result_int(),
      200u);
  const std::string later = etag(call(verb::get, "/api/objectives"));
  EXPECT_EQ(
      call(verb::put, "/api/objectives", kSpin, {{"If-Match", tag + ",  \"zz\""}}).result_int(),
      412u);
  // If-Match compares strongly: the current tag marked weak does not match; garbage neither.
  EXPECT_EQ(call(verb::put, "/api/objectives", kSpin, {{"If-Match", "W/" + later}}).result_int(),
            412u);
  EXPECT_EQ(call(verb::put, "/api/objectives", kSpin, {{"If-Match", "nonsense"}}).result_int(),
            412u);
  EXPECT_EQ(call(verb::put, "/api/objectives", kSpin, {{"If-Match", later}}).result_int(), 200u);
}

TEST_F(EtagTest, WithoutIfMatchAPutStillWorksAndAnswersTheNewEtag) {
  const auto res = call(verb::put, "/api/objectives", kSpin);
  ASSERT_EQ(res.result_int(), 200u) << res.body();
  EXPECT_EQ(etag(res), etag(call(verb::get, "/api/objectives")));
  EXPECT_EQ(etag(res), fnv_of_body(res));
}

TEST_F(EtagTest, IfNoneMatchGets304) {
  const std::string tag = etag(call(verb::get, "/api/strategies/corner"));
  auto res = call(verb::get, "/api/strategies/corner", {}, {{"If-None-Match", "\"x\", " + tag}});
  EXPECT_EQ(res.result_int(), 304u);
  EXPECT_TRUE(res.body().empty());
  EXPECT_EQ(etag(res), tag);
  res = call(verb::get, "/api/strategies/corner", {}, {{"If-None-Match", "W/" + tag}});
  EXPECT_EQ(res.result_int(), 304u) << "If-None-Match compares weakly";
  res = call(verb::get, "/api/strategies/corner", {}, {{"If-None-Match", "\"other\""}});
  EXPECT_EQ(res.result_int(), 200u);
}

TEST_F(EtagTest, TheEtagSurvivesARestart) {
  ASSERT_EQ(call(verb::put, "/api/objectives", kSpin).result_int(), 200u);
  const std::string objectives = etag(call(verb::get, "/api/objectives"));
  const std::string corner = etag(call(verb::get, "/api/strategies/corner"));
  open_settings();  // the settings read back from the store
  EXPECT_EQ(etag(call(verb::get, "/api/objectives")), objectives);
  EXPECT_EQ(etag(call(verb::get, "/api/strategies/corner")), corner);
  EXPECT_EQ(call(verb::put, "/api/objectives", kHeight, {{"If-Match", objectives}}).result_int(),
            200u);
}

TEST_F(EtagTest, TheOpenApiDocumentSaysSo) {
  const json doc = json::parse(call(verb::get, "/api/openapi.json").body());
  const json& paths = doc.at("paths");
  for (const auto& [path, method] :
       {std::pair{"/api/objectives", "put"}, {"/api/strategies/{name}/config", "put"}}) {
    const json& op = paths.at(path).at(method);
    EXPECT_TRUE(op.at("responses").contains("412")) << path;
    EXPECT_TRUE(op.at("responses").at("200").at("headers").contains("ETag")) << path;
    bool if_match = false;
    for (const auto& p : op.at("parameters")) {
      if_match = if_match || (p.at("name") == "If-Match" && p.at("in") == "header" &&
                              p.at("required") == false);
    }
    EXPECT_TRUE(if_match) << path;
  }
  for (const auto& path : {"/api/objectives", "/api/strategies/{name}"}) {
    const json& op = paths.at(path).at("get");
    EXPECT_TRUE(op.at("responses").contains("304")) << path;
    EXPECT_TRUE(op.at("responses").at("200").at("headers").contains("ETag")) << path;
  }
}

// The router's reading of Authorization: the same cases as the WebSocket upgrade's.
TEST_F(EtagTest, TheBearerTokenIsCheckedAsTheWebSocketChecksIt) {
  for (const auto& c : bearer_cases(kCoach)) {
    const auto res =
        call(verb::put, "/api/objectives", kSpin, {{"Authorization", c.authorization}}, false);
    if (c.coach) {
      EXPECT_EQ(res.result_int(), 200u) << c.authorization << ": " << res.body();
    } else {
      EXPECT_TRUE(res.result_int() == 401u || res.result_int() == 403u)
          << c.authorization << ": " << res.result_int();
    }
  }
}

}  // namespace
}  // namespace pingpong::testing
