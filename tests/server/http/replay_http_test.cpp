// The replay through the REST API (issue 18): GET /api/matches/{id}/events answers, envelope for
// envelope and seq for seq, what a watcher attached to the hub got (a finished match; a realtime
// one steered with set_objectives and stopped mid-match), paged by any size, by rally; and the
// errors: 404, 400 naming page_size, page_token, rally or an unknown parameter.
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/api/json_util.hpp"
#include "tests/server/http/server_fixture.hpp"

namespace pingpong::testing {
namespace {

using api::json;  // ordered: members in the order the server wrote them
using namespace std::chrono_literals;

// A watcher of "all": every message's text as the hub handed it out, by match.
class Watcher : public hub::Subscriber {
 public:
  void deliver(std::int64_t match_id, const hub::Message& message) override {
    std::lock_guard lock(mutex_);
    texts_[match_id].push_back(*message);
    if (json::parse(*message).at("type") == "match_over") ended_[match_id] = true;
    cv_.notify_all();
  }
  bool wait_over(std::int64_t id, std::chrono::seconds timeout = 120s) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return ended_[id]; });
  }
  // Waits until the match has sent `n` messages of `type`.
  bool wait_count(std::int64_t id, const std::string& type, int n) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, 120s, [&] {
      int k = 0;
      for (const auto& t : texts_[id]) k += json::parse(t).at("type") == type ? 1 : 0;
      return k >= n || ended_[id];
    });
  }
  std::vector<std::string> texts(std::int64_t id) {
    std::lock_guard lock(mutex_);
    return texts_[id];
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::int64_t, std::vector<std::string>> texts_;
  std::map<std::int64_t, bool> ended_;
};

class ReplayHttpTest : public ServerFixture {
 protected:
  void SetUp() override {
    ServerFixture::SetUp();
    watcher_ = std::make_shared<Watcher>();
    hub_.subscribe_all(watcher_);
  }

  std::int64_t start(const std::string& body) {
    const auto res = post("/api/matches", body);
    EXPECT_EQ(res.result_int(), 201u) << res.body();
    return answer(res).at("id").get<std::int64_t>();
  }

  // Every event of `query` ("" or "rally=N&"), page by page of `page_size`.
  json all_events(std::int64_t id, int page_size, const std::string& query = "",
                  int* pages_out = nullptr) {
    json out = json::array();
    std::string token;
    int pages = 0;
    for (;;) {
      const std::string target = "/api/matches/" + std::to_string(id) + "/events?" + query +
                                 "page_size=" + std::to_string(page_size) +
                                 (token.empty() ? "" : "&page_token=" + token);
      const auto res = get(target);
      EXPECT_EQ(res.result_int(), 200u) << target << ": " << res.body();
      if (res.result_int() != 200u) break;
      EXPECT_EQ(res[bhttp::field::content_type], "application/json");
      const json page = answer(res);
      EXPECT_LE(page.at("events").size(), static_cast<std::size_t>(page_size));
      for (const auto& e : page["events"]) out.push_back(e);
      ++pages;
      if (page["next_page_token"].is_null()) break;
      EXPECT_EQ(page["events"].size(), static_cast<std::size_t>(page_size)) << "a full page";
      token = page["next_page_token"].get<std::string>();
      if (pages > 10000) {
        ADD_FAILURE() << "no end to the pages";
        break;
      }
    }
    if (pages_out) *pages_out = pages;
    return out;
  }

  // The stored stream is the watcher's, envelope for envelope: the same JSON, the same text
  // once printed as the server prints, seq 0, 1, … without gaps.
  void expect_replay_is_what_the_watcher_saw(std::int64_t id) {
    const std::vector<std::string> seen = watcher_->texts(id);
    ASSERT_GT(seen.size(), 10u);
    int pages = 0;
    const json stored = all_events(id, 200, "", &pages);
    ASSERT_EQ(stored.size(), seen.size());
    EXPECT_EQ(pages, static_cast<int>((seen.size() + 199) / 200));
    for (std::size_t i = 0; i < seen.size(); ++i) {
      EXPECT_EQ(stored[i], json::parse(seen[i])) << "envelope " << i;
      EXPECT_EQ(api::dump_json(stored[i]), seen[i]) << "envelope " << i;
      EXPECT_EQ(stored[i].at("seq"), i);
      EXPECT_EQ(stored[i].at("match"), id);
    }
    EXPECT_EQ(stored.front().at("type"), "match_started");
    EXPECT_EQ(stored.back().at("type"), "match_over");
  }

  // The answer's JSON, its members in the order they were sent.
  static json answer(const HttpResponse& res) { return json::parse(res.body()); }

  std::shared_ptr<Watcher> watcher_;
};

TEST_F(ReplayHttpTest, AFinishedMatchReplaysWhatItsWatcherSawInPagesOfAnySize) {
  const auto id = start(R"({"strategy": "corner", "opponent": "beginner", "best_of": 3,
      "seed": 5, "sensing": "state"})");
  ASSERT_TRUE(watcher_->wait_over(id));
  expect_replay_is_what_the_watcher_saw(id);
  const json whole = all_events(id, 200);
  int pages = 0;
  EXPECT_EQ(all_events(id, 7, "", &pages), whole);
  EXPECT_EQ(pages, static_cast<int>((whole.size() + 6) / 7));
  EXPECT_EQ(all_events(id, 1).size(), whole.size());
  // The default page is 50.
  const json first = answer(get("/api/matches/" + std::to_string(id) + "/events"));
  EXPECT_EQ(first["events"].size(), std::min<std::size_t>(50, whole.size()));

  // By rally: match_started, then each rally's events (its game_over with it), then match_over
  // are the whole stream; each rally's part is its own, from rally_started to point.
  json joined = json::array({whole.front()});
  int games = 0;
  const int rallies = answer(get("/api/matches/" + std::to_string(id)))["rallies"].get<int>();
  ASSERT_GT(rallies, 3);
  for (int r = 0; r < rallies; ++r) {
    const json part = all_events(id, 9, "rally=" + std::to_string(r) + "&");
    ASSERT_GE(part.size(), 2u) << "rally " << r;
    EXPECT_EQ(part.front()["type"], "rally_started") << "rally " << r;
    for (const auto& e : part) {
      if (e["type"] == "game_over") {
        ++games;
        continue;
      }
      EXPECT_EQ(e["payload"]["rally"], r) << e.dump().substr(0, 200);
    }
    EXPECT_TRUE(part.back()["type"] == "point" || part.back()["type"] == "game_over");
    for (const auto& e : part) joined.push_back(e);
  }
  joined.push_back(whole.back());
  EXPECT_EQ(joined, whole);
  EXPECT_GE(games, 2);
  EXPECT_EQ(answer(get("/api/matches/" + std::to_string(id) + "/events?rally=" +
                        std::to_string(rallies)))["events"],
            json::array());
}

// A realtime match steered mid-match and stopped mid-way: the objectives_changed and the
// events of the rally cut short are stored as they were sent.
TEST_F(ReplayHttpTest, ASteeredAndStoppedMatchReplaysWhatItsWatcherSaw) {
  const auto id = start(R"({"strategy": "corner", "opponent": "beginner", "best_of": 5,
      "seed": 8, "pace": "realtime", "sensing": "state"})");
  ASSERT_TRUE(watcher_->wait_count(id, "point", 2));
  const json objectives = {{"objectives", json::array({json{{"quantity", "max_height"},
                                                            {"goal", "min"},
                                                            {"weight", 0.5}}})}};
  const int from = matches_->set_objectives(id, objectives);
  ASSERT_TRUE(watcher_->wait_count(id, "ball_incoming", 2 * from + 3));
  matches_->stop(id);
  ASSERT_TRUE(watcher_->wait_over(id, 10s));
  expect_replay_is_what_the_watcher_saw(id);
  const json part = all_events(id, 200, "rally=" + std::to_string(from) + "&");
  ASSERT_FALSE(part.empty());
  EXPECT_EQ(part.front()["type"], "objectives_changed");
  EXPECT_EQ(part.front()["payload"]["from_rally"], from);
}

TEST_F(ReplayHttpTest, ErrorsNameTheParameter) {
  const auto id = start(R"({"strategy": "corner", "opponent": "beginner", "best_of": 1,
      "seed": 2, "sensing": "state"})");
  ASSERT_TRUE(watcher_->wait_over(id));
  const std::string events = "/api/matches/" + std::to_string(id) + "/events";
  EXPECT_TRUE(is_problem(get("/api/matches/999999/events"), 404));
  EXPECT_TRUE(is_problem(get("/api/matches/abc/events"), 404));
  EXPECT_TRUE(is_problem(get(events + "?page_token=nope"), 400, "page_token"));
  // A token of another list is not one of this list's.
  const json rallies = answer(get("/api/matches/" + std::to_string(id) + "/rallies?page_size=1"));
  ASSERT_TRUE(rallies["next_page_token"].is_string());
  EXPECT_TRUE(is_problem(
      get(events + "?page_token=" + rallies["next_page_token"].get<std::string>()), 400,
      "page_token"));
  EXPECT_TRUE(is_problem(get(events + "?page_size=0"), 400, "page_size"));
  EXPECT_TRUE(is_problem(get(events + "?page_size=201"), 400, "page_size"));
  EXPECT_TRUE(is_problem(get(events + "?page_size=ten"), 400, "page_size"));
  EXPECT_TRUE(is_problem(get(events + "?rally=-1"), 400, "rally"));
  EXPECT_TRUE(is_problem(get(events + "?rally=one"), 400, "rally"));
  EXPECT_TRUE(is_problem(get(events + "?rally="), 400, "rally"));
  EXPECT_TRUE(is_problem(get(events + "?seq=3"), 400, "seq"));
  // A good token still works after the errors.
  const json page = answer(get(events + "?page_size=3"));
  ASSERT_TRUE(page["next_page_token"].is_string());
  const json next =
      answer(get(events + "?page_size=3&page_token=" + page["next_page_token"].get<std::string>()));
  EXPECT_EQ(next["events"][0]["seq"], 3);
}

}  // namespace
}  // namespace pingpong::testing
