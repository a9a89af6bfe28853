// Two `pingpong serve` children on one throw-away PostgreSQL (issue 20; tests/support/
// postgres_server.hpp): a match started on A is watched on A and on B with the same stream
// (every envelope, in seq order), and both answer the same history over REST; a coach connected
// to B changes the objectives of A's running match, and A applies them from its next rally; a
// strategy configuration saved on B is what A reads; after `kill -9` of A, B marks A's running
// match aborted once A's lease has expired, and B's watcher gets its match_over; and when A only
// stalls past its lease (SIGSTOP, then SIGCONT once B has aborted its match), A's match is
// fenced: it ends on A, and nothing more of it is written.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/server/http/http_client.hpp"
#include "tests/server/http/serve_child.hpp"
#include "tests/server/http/ws_watcher.hpp"
#include "tests/support/cli_fixture.hpp"
#include "tests/support/postgres_server.hpp"

namespace pingpong::testing {
namespace {

using nlohmann::json;

constexpr const char* kToken = "two-servers-token";

// One `pingpong serve` child, its output in files of `dir`.
class ServeChild {
 public:
  ServeChild(const fs::path& dir, const std::string& name, std::vector<std::string> args)
      : out_(dir / (name + ".out")), err_(dir / (name + ".err")) {
    pid_ = spawn_serve(PINGPONG_BIN, args, out_, err_);
  }
  ~ServeChild() { kill9(); }
  ServeChild(const ServeChild&) = delete;
  ServeChild& operator=(const ServeChild&) = delete;

  // The port from the dashboard line (0 if none came within 30 s).
  unsigned short port() {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string out = read_file(out_);
      std::smatch m;
      if (std::regex_search(out, m, std::regex(R"(dashboard: http://127\.0\.0\.1:(\d+)/)"))) {
        return static_cast<unsigned short>(std::stoi(m[1].str()));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "no dashboard line; standard error: " << read_file(err_);
    return 0;
  }
  void kill9() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  std::string log() const { return read_file(err_); }
  void signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
  }

 private:
  fs::path out_, err_;
  pid_t pid_ = -1;
};

class TwoServers : public CliFixture {
 protected:
  static void SetUpTestSuite() { pg_ = std::make_unique<PostgresServer>(); }
  static void TearDownTestSuite() { pg_.reset(); }
  void SetUp() override {
    CliFixture::SetUp();
    ASSERT_NE(pg_, nullptr);
    ASSERT_TRUE(pg_->available()) << pg_->why_not();
    static int n = 0;
    const std::string name = "two_" + std::to_string(++n);
    pg_->create_database(name);
    url_ = pg_->url(name);
  }
  std::unique_ptr<ServeChild> serve(const std::string& name, const std::string& lease = "2") {
    return std::make_unique<ServeChild>(
        dir_, name,
        std::vector<std::string>{"--port", "0", "--db", url_, "--web", "", "--threads", "2",
                                 "--coach-token", kToken, "--db-lease", lease,
                                 // A restart of the database on a slow machine may take longer
                                 // than the default 10 s: writes wait for it.
                                 "--db-outage-wait", "60"});
  }
  static std::vector<std::pair<std::string, std::string>> coach() {
    return {{"Authorization", std::string("Bearer ") + kToken}};
  }
  // The watcher's messages of match `id` until its match_over (or 60 s of silence).
  static std::vector<json> until_over(Watcher& w, std::int64_t id) {
    std::vector<json> got;
    while (auto m = w.read()) {
      if (!m->contains("match") || (*m)["match"] != id) continue;
      got.push_back(*m);
      if ((*m)["type"] == "match_over") break;
    }
    return got;
  }
  // A and B, both listening; with serve_two_playing, A's realtime match.
  struct Servers {
    std::unique_ptr<ServeChild> a, b;
    unsigned short pa = 0, pb = 0;
    std::int64_t id = -1;
  };
  void serve_two(Servers& s, const std::string& lease = "2") {
    s.a = serve("a", lease);
    s.b = serve("b", lease);
    s.pa = s.a->port();
    s.pb = s.b->port();
    ASSERT_NE(s.pa, 0);
    ASSERT_NE(s.pb, 0);
  }
  // serve_two, then a realtime best-of-7 match (random, against the beginner) started on A.
  void serve_two_playing(Servers& s, int seed, const std::string& lease = "2") {
    ASSERT_NO_FATAL_FAILURE(serve_two(s, lease));
    s.id = start_match(s.pa, R"({"strategy": "random", "opponent": "beginner", "best_of": 7, )"
                             R"("pace": "realtime", "seed": )" +
                                 std::to_string(seed) + "}");
    ASSERT_GE(s.id, 0);
  }
  // A match the coach starts on the server at `port` (`fields`: the request's body): its id, or
  // -1 (a failure added) when it is not created.
  static std::int64_t start_match(unsigned short port, const std::string& fields) {
    const auto created = http_request(port, bhttp::verb::post, "/api/matches", fields, coach());
    EXPECT_EQ(created.result_int(), 201u) << created.body();
    if (created.result_int() != 201u) return -1;
    return json::parse(created.body())["id"].get<std::int64_t>();
  }
  // The watcher's first message of `type` (none after `limit` of silence).
  static std::optional<json> first_of(Watcher& w, const std::string& type,
                                      std::chrono::milliseconds limit = std::chrono::seconds(30)) {
    while (auto m = w.read(limit)) {
      if ((*m)["type"] == type) return m;
    }
    return std::nullopt;
  }
  // A match's whole stored stream, every page of it, from the server at `port`.
  static std::vector<json> stored_stream(unsigned short port, const std::string& match_path) {
    std::vector<json> stored;
    std::string token;
    do {
      const auto page = json::parse(http_request(port, bhttp::verb::get,
                                                 match_path + "/events?page_size=200" +
                                                     (token.empty() ? "" : "&page_token=" + token))
                                        .body());
      for (const json& e : page["events"]) stored.push_back(e);
      token = page["next_page_token"].is_string() ? page["next_page_token"].get<std::string>() : "";
    } while (!token.empty());
    return stored;
  }
  static void subscribe(Watcher& w, const json& match) {
    w.send({{"type", "subscribe"}, {"match", match}, {"token", kToken}});
    const auto m = w.read();
    ASSERT_TRUE(m.has_value());
    ASSERT_EQ((*m)["type"], "subscribed") << m->dump();
  }

  static std::unique_ptr<PostgresServer> pg_;
  std::string url_;
};
std::unique_ptr<PostgresServer> TwoServers::pg_;

TEST_F(TwoServers, AMatchOnAIsWatchedOnBWithTheSameStreamAndTheSameHistory) {
  Servers servers;
  ASSERT_NO_FATAL_FAILURE(serve_two(servers));
  auto &a = servers.a, &b = servers.b;
  const unsigned short pa = servers.pa, pb = servers.pb;
  Watcher on_a(pa), on_b(pb);
  subscribe(on_a, "all");
  subscribe(on_b, "all");
  // A strategy configuration saved on B is the one A plays with.
  const auto put = http_request(pb, bhttp::verb::put, "/api/strategies/corner/config",
                                R"({"params": {"margin": 0.3}})", coach());
  ASSERT_EQ(put.result_int(), 200u) << put.body();
  json on_a_config;
  for (int i = 0; i < 100; ++i) {  // B's notice reaches A within moments
    on_a_config = json::parse(http_request(pa, bhttp::verb::get, "/api/strategies/corner").body());
    if (on_a_config["config"]["margin"] == 0.3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(on_a_config["config"]["margin"], 0.3) << on_a_config.dump();

  const auto id =
      start_match(pa, R"({"strategy": "corner", "opponent": "beginner", "best_of": 1, "seed": 5,)"
                      R"( "preset": "paper"})");
  ASSERT_GE(id, 0);
  const std::vector<json> seen_a = until_over(on_a, id);
  const std::vector<json> seen_b = until_over(on_b, id);
  ASSERT_GT(seen_a.size(), 5u) << a->log();
  ASSERT_EQ(seen_a.back()["type"], "match_over");
  EXPECT_EQ(seen_a.back()["payload"]["status"], "finished");
  EXPECT_EQ(seen_a.front()["seq"], 0);
  // Nothing after the match_over on either.
  EXPECT_FALSE(on_a.read(std::chrono::milliseconds(500)).has_value());
  EXPECT_FALSE(on_b.read(std::chrono::milliseconds(500)).has_value());
  // B got every envelope A's own watcher got, in the same order, as the same JSON.
  ASSERT_EQ(seen_b.size(), seen_a.size()) << b->log();
  for (std::size_t i = 0; i < seen_a.size(); ++i) {
    EXPECT_EQ(seen_b[i], seen_a[i]) << "envelope " << i;
    EXPECT_EQ(seen_b[i]["seq"], static_cast<std::int64_t>(i));
  }
  // REST on either server answers the same history.
  for (const std::string& path :
       std::vector<std::string>{"/api/matches/" + std::to_string(id), "/api/matches", "/api/stats",
                                "/api/matches/" + std::to_string(id) + "/events?page_size=200",
                                "/api/matches/" + std::to_string(id) + "/rallies"}) {
    const auto ra = http_request(pa, bhttp::verb::get, path);
    const auto rb = http_request(pb, bhttp::verb::get, path);
    ASSERT_EQ(ra.result_int(), 200u) << path << ": " << ra.body();
    EXPECT_EQ(json::parse(rb.body()), json::parse(ra.body())) << path;
  }
  // The stored stream is the one both watchers got.
  const auto events =
      json::parse(http_request(pb, bhttp::verb::get,
                               "/api/matches/" + std::to_string(id) + "/events?page_size=200")
                      .body());
  ASSERT_EQ(events["events"].size(), seen_a.size());
  for (std::size_t i = 0; i < seen_a.size(); ++i) EXPECT_EQ(events["events"][i], seen_a[i]);
}

TEST_F(TwoServers, ACoachOnBSteersAsMatchAndBAbortsItAfterAIsKilled) {
  Servers servers;
  ASSERT_NO_FATAL_FAILURE(serve_two_playing(servers, 3));
  auto &a = servers.a, &b = servers.b;
  const unsigned short pb = servers.pb;
  const std::int64_t id = servers.id;
  Watcher on_b(pb);
  subscribe(on_b, id);
  // A coach on B: the command is checked on B (a bad one is B's 400) and applied on A.
  on_b.send({{"type", "set_objectives"},
             {"match", id},
             {"payload", {{"objectives", json::array({{{"quantity", "nope"}}})}}}});
  auto bad = on_b.read();
  while (bad && (*bad)["type"] != "error") bad = on_b.read();
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ((*bad)["payload"]["status"], 400) << bad->dump();
  const json objectives =
      json::array({{{"quantity", "landing_speed"}, {"goal", "max"}, {"weight", 0.25}}});
  on_b.send({{"type", "set_objectives"}, {"match", id}, {"payload", {{"objectives", objectives}}}});
  std::optional<json> ack, changed;
  std::int64_t last_seq = -1;
  bool ordered = true;
  while (!changed) {
    auto m = on_b.read();
    ASSERT_TRUE(m.has_value()) << "B's watcher went silent; A: " << a->log() << "\nB: " << b->log();
    if ((*m)["type"] == "ack") ack = m;
    if (m->contains("seq")) {  // from the first one B hands out, every seq in turn
      if (last_seq >= 0 && (*m)["seq"].get<std::int64_t>() != last_seq + 1) ordered = false;
      last_seq = (*m)["seq"].get<std::int64_t>();
    }
    if ((*m)["type"] == "objectives_changed") changed = m;
    if ((*m)["type"] == "match_over") break;
  }
  ASSERT_TRUE(ack.has_value());
  EXPECT_EQ((*ack)["payload"]["forwarded"], true) << ack->dump();
  ASSERT_TRUE(changed.has_value()) << "A did not apply B's objectives";
  EXPECT_EQ((*changed)["payload"]["objectives"][0]["quantity"], "landing_speed");
  EXPECT_TRUE(ordered);
  // A dies; B marks its match aborted once A's 2 s lease has expired, and tells its watcher.
  a->kill9();
  const auto killed = std::chrono::steady_clock::now();
  std::optional<json> over;
  while (auto m = on_b.read()) {
    if (m->contains("seq")) {
      if ((*m)["seq"].get<std::int64_t>() != last_seq + 1) ordered = false;
      last_seq = (*m)["seq"].get<std::int64_t>();
    }
    if ((*m)["type"] == "match_over") {
      over = m;
      break;
    }
  }
  ASSERT_TRUE(over.has_value()) << b->log();
  EXPECT_TRUE(ordered);
  EXPECT_EQ((*over)["payload"]["status"], "aborted");
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  // Not before A's lease ran out: its last heartbeat was at most a third of the 2 s lease ago.
  EXPECT_GT(waited, 1.0);
  EXPECT_LT(waited, 20.0);
  // One match_over, and nothing after it.
  EXPECT_FALSE(on_b.read(std::chrono::milliseconds(1500)).has_value());
  const auto row =
      json::parse(http_request(pb, bhttp::verb::get, "/api/matches/" + std::to_string(id)).body());
  EXPECT_EQ(row["status"], "aborted");
  // The stored stream ends with that match_over too.
  const std::vector<json> stored = stored_stream(pb, "/api/matches/" + std::to_string(id));
  ASSERT_FALSE(stored.empty());
  EXPECT_EQ(stored.back(), *over);
}

// A stalls (SIGSTOP) past its 2 s lease; B sweeps its realtime match aborted and ends the stream.
// A, continued, finds the match no longer its own at its next rally (fenced): the match ends on
// A with one log line, A's watchers (of the match, of all) get one match_over with the stored
// (aborted) match, and the
// history stays as B left it: no rally and no envelope stored after B's match_over.
TEST_F(TwoServers, AStalledServersMatchAbortedByTheOtherIsFencedWhenItWakes) {
  Servers servers;
  ASSERT_NO_FATAL_FAILURE(serve_two_playing(servers, 4));
  auto &a = servers.a, &b = servers.b;
  const unsigned short pa = servers.pa, pb = servers.pb;
  const std::int64_t id = servers.id;
  const std::string match_path = "/api/matches/" + std::to_string(id);
  Watcher on_a(pa), on_b(pb), all_on_a(pa);
  subscribe(on_a, id);
  subscribe(on_b, id);
  subscribe(all_on_a, "all");
  const std::optional<json> point = first_of(on_b, "point");  // a rally stored first
  ASSERT_TRUE(point.has_value()) << a->log() << b->log();
  {
    // Announced after its rally's commit: the point is in the stored stream, as B got it.
    const std::vector<json> stored = stored_stream(pb, match_path);
    EXPECT_NE(std::find(stored.begin(), stored.end(), *point), stored.end()) << *point;
  }
  a->signal(SIGSTOP);
  const std::optional<json> over = first_of(on_b, "match_over");
  ASSERT_TRUE(over.has_value()) << b->log();
  EXPECT_EQ((*over)["payload"]["status"], "aborted");
  const json swept = json::parse(http_request(pb, bhttp::verb::get, match_path).body());
  a->signal(SIGCONT);
  // A's watcher gets one match_over, the aborted match (B's, relayed by A's feed, or A's own).
  const std::optional<json> a_over = first_of(on_a, "match_over", std::chrono::seconds(60));
  ASSERT_TRUE(a_over.has_value()) << a->log();
  EXPECT_EQ((*a_over)["payload"]["status"], "aborted");
  // A's next rally is fenced: the match ends there (the line comes at that rally's point).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (a->log().find("is no longer this server's") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_NE(a->log().find("is no longer this server's"), std::string::npos) << a->log();
  EXPECT_NE(a->log().find("this server's lease had expired"), std::string::npos) << a->log();
  EXPECT_FALSE(on_a.read(std::chrono::milliseconds(500)).has_value()) << "after its match_over";
  // A watcher of every match on A gets one match_over of it too (not B's and then A's own).
  int overs = 0;
  while (auto m = all_on_a.read(std::chrono::milliseconds(500))) {
    if ((*m)["type"] == "match_over" && (*m)["match"] == id) ++overs;
  }
  EXPECT_EQ(overs, 1);
  const auto health = json::parse(http_request(pa, bhttp::verb::get, "/api/health").body());
  EXPECT_EQ(health["matches_running"], 0) << health.dump();
  // The history as B's sweep left it, on either server.
  for (const unsigned short port : {pa, pb}) {
    EXPECT_EQ(json::parse(http_request(port, bhttp::verb::get, match_path).body()), swept);
  }
  const auto events =
      json::parse(http_request(pb, bhttp::verb::get, match_path + "/events?page_size=200").body());
  ASSERT_FALSE(events["events"].empty());
  EXPECT_FALSE(events["next_page_token"].is_string()) << "more than a page: longer than expected";
  EXPECT_EQ(events["events"].back(), *over) << "stored after B's match_over";
}

// The database restarts (pg_ctl stop -m fast, start) under two servers while A plays a realtime
// match watched on A and on B: A's /api/health says the database is in error while it is down
// (and a read answers 503) and ok once A has reconnected; the match goes on (its rally waited for
// the database); and, once stopped, the stored stream, A's watcher and B's watcher (whose feed
// reconnected and caught up) hold the same envelopes in seq order with no gap or repeat, and the
// rallies are stored once each, numbered in turn.
TEST_F(TwoServers, BothServersCarryOnThroughARestartOfTheDatabase) {
  Servers servers;  // a lease longer than the restart: B must not sweep A meanwhile
  ASSERT_NO_FATAL_FAILURE(serve_two_playing(servers, 6, "15"));
  auto &a = servers.a, &b = servers.b;
  const unsigned short pa = servers.pa, pb = servers.pb;
  const std::int64_t id = servers.id;
  const std::string match_path = "/api/matches/" + std::to_string(id);
  Watcher on_a(pa), on_b(pb);
  subscribe(on_a, id);
  subscribe(on_b, id);
  std::vector<json> seen_a;
  const auto read_points = [&](int points) {
    while (points > 0) {
      auto m = on_a.read();
      ASSERT_TRUE(m.has_value()) << a->log();
      seen_a.push_back(*m);
      ASSERT_NE((*m)["type"], "match_over") << a->log();
      if ((*m)["type"] == "point") --points;
    }
  };
  read_points(1);
  const auto database = [&] {
    const auto r = http_request(pa, bhttp::verb::get, "/api/health");
    return json::parse(r.body()).value("database", std::string());
  };
  pg_->stop();
  EXPECT_EQ(database(), "error");
  const auto list = http_request(pa, bhttp::verb::get, "/api/matches");  // a read meanwhile
  EXPECT_EQ(list.result_int(), 503u) << list.body();
  EXPECT_EQ(list[bhttp::field::retry_after], "1");
  EXPECT_NE(list.body().find("the database is unavailable"), std::string::npos) << list.body();
  EXPECT_EQ(list.body().find("postgresql://"), std::string::npos) << "the URL sent to a client";
  pg_->start();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (database() != "ok" && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(database(), "ok") << a->log();
  read_points(2);  // the match goes on
  const auto stop = http_request(pa, bhttp::verb::post, match_path + "/stop", "", coach());
  ASSERT_EQ(stop.result_int(), 200u) << stop.body();
  for (const json& m : until_over(on_a, id)) seen_a.push_back(m);
  const std::vector<json> seen_b = until_over(on_b, id);
  ASSERT_EQ(seen_a.back()["type"], "match_over");
  EXPECT_EQ(seen_a.back()["payload"]["status"], "stopped") << a->log();
  // The stored stream, whole, in seq order; each watcher's from where it started.
  const std::vector<json> stored = stored_stream(pb, match_path);
  for (std::size_t i = 0; i < stored.size(); ++i) {
    ASSERT_EQ(stored[i]["seq"], static_cast<std::int64_t>(i)) << "a gap or a repeat stored";
  }
  const std::vector<const std::vector<json>*> watchers = {&seen_a, &seen_b};
  for (const std::vector<json>* seen : watchers) {
    ASSERT_FALSE(seen->empty());
    const std::size_t first = (*seen)[0]["seq"].template get<std::size_t>();
    ASSERT_EQ(first + seen->size(), stored.size()) << (seen == &seen_a ? a->log() : b->log());
    for (std::size_t i = 0; i < seen->size(); ++i) EXPECT_EQ((*seen)[i], stored[first + i]);
  }
  const auto rallies =
      json::parse(http_request(pb, bhttp::verb::get, match_path + "/rallies?page_size=200").body());
  int points = 0;
  for (const json& e : stored) points += e["type"] == "point" ? 1 : 0;
  ASSERT_EQ(rallies["rallies"].size(), static_cast<std::size_t>(points));
  for (std::size_t i = 0; i < rallies["rallies"].size(); ++i) {
    EXPECT_EQ(rallies["rallies"][i]["index"], static_cast<int>(i));
  }
}

}  // namespace
}  // namespace pingpong::testing
