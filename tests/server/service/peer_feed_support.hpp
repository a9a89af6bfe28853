// What the PeerFeed tests share (peer_feed_test.cpp, peer_feed_outage_test.cpp,
// peer_feed_takeout_test.cpp): a throw-away PostgreSQL per test binary and a database per test,
// server B watching (Watching), an inbox of a hub's messages, crafted envelopes and parts, an
// outage of the database, a one-rally match, and a rally whose COMMIT waits for a synchronous
// standby that does not exist (lost while it waits: in doubt).
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "server/api/event_api.hpp"
#include "server/api/json_util.hpp"
#include "server/hub/hub.hpp"
#include "server/service/match_recorder.hpp"
#include "server/service/match_service.hpp"
#include "server/service/peer_feed.hpp"
#include "server/service/settings.hpp"
#include "server/store/database/connection.hpp"
#include "server/store/database/postgres.hpp"
#include "server/store/store.hpp"
#include "tests/support/postgres_server.hpp"

namespace pingpong::service {
namespace {

using api::json;
namespace database = store::database;

// Polls `done` every 20 ms until it is true or `within` has passed; whether it became true.
template <class F>
bool eventually(F done, std::chrono::milliseconds within = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// A thread joined whatever happens (a failed assertion, an exception) before it is destroyed.
struct Joining {
  std::thread thread;
  ~Joining() {
    if (thread.joinable()) thread.join();
  }
};

class Inbox : public hub::Subscriber {
 public:
  void deliver(std::int64_t, const hub::Message& m) override {
    std::lock_guard lock(mutex_);
    got_.push_back(json::parse(*m));
  }
  // The messages once there are `n` (or after 30 s, whatever came).
  std::vector<json> wait_for(std::size_t n) {
    eventually(
        [&] {
          std::lock_guard lock(mutex_);
          return got_.size() >= n;
        },
        std::chrono::seconds(30));
    std::lock_guard lock(mutex_);
    return got_;
  }

 private:
  std::mutex mutex_;
  std::vector<json> got_;
};

inline std::string envelope(const std::string& type, std::int64_t match, std::uint64_t seq) {
  return api::dump_json(api::event_message(type, match, seq, json::object()));
}

inline store::EventRecord part(std::vector<std::string> envelopes, std::int64_t first) {
  store::EventRecord r;
  r.first_seq = first;
  r.last_seq = first + static_cast<std::int64_t>(envelopes.size()) - 1;
  r.envelopes = "[";
  for (std::size_t i = 0; i < envelopes.size(); ++i) {
    r.envelopes += (i ? "," : "") + envelopes[i];
  }
  r.envelopes += "]";
  return r;
}

// Server B: its store, a hub with one subscriber to every match, its feed (started).
struct Watching {
  explicit Watching(const std::string& url, store::StoreOptions options = {})
      : store(store::Store::open_target(url, std::move(options))),
        inbox(std::make_shared<Inbox>()),
        feed(*store, &hub, nullptr, nullptr) {
    hub.subscribe_all(inbox);
    feed.start();
  }
  std::unique_ptr<store::Store> store;
  hub::Hub hub;
  std::shared_ptr<Inbox> inbox;
  PeerFeed feed;
};

// Rally 1 started (the opponent serving after play_one_rally's deciding rally) and the point
// that ends it (the robot's, 2-0), for the recorder's on_point.
inline match::PointEvent start_rally_1(MatchRecorder& recorder) {
  recorder.on_rally_started(1, match::Player::kOpponent);
  match::PointEvent point;
  point.rally_index = 1;
  point.winner = match::Player::kRobot;
  point.reason_text = "net";
  point.score = {2, 0};
  return point;
}

// play_one_rally, below.
template <class F>
void play_one_rally(MatchRecorder& recorder, F before_the_game);

class PeerFeedTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { pg_ = std::make_unique<pingpong::testing::PostgresServer>(); }
  static void TearDownTestSuite() { pg_.reset(); }
  void SetUp() override {
    ASSERT_NE(pg_, nullptr);
    ASSERT_TRUE(pg_->available()) << pg_->why_not();
    static int n = 0;
    name_ = "feed_" + std::to_string(++n);
    pg_->create_database(name_);
    url_ = pg_->url(name_);
  }
  static store::MatchInfo info() {
    store::MatchInfo i;
    i.strategy = "random";
    i.opponent = "beginner";
    return i;
  }
  static std::vector<std::int64_t> seqs(const std::vector<json>& got) {
    std::vector<std::int64_t> out;
    for (const auto& m : got) out.push_back(m.at("seq").get<std::int64_t>());
    return out;
  }

  // The seqs of match `id`'s stored stream, in order, page after page.
  static std::vector<std::int64_t> stored_seqs(const store::Store& s, std::int64_t id) {
    std::vector<std::int64_t> out;
    std::int64_t after = -1;
    for (;;) {
      const store::EventPage page = s.list_events_after(id, after, 100);
      for (const auto& part : page.records) {
        for (const json& e : json::parse(part.envelopes)) {
          const auto seq = e.at("seq").get<std::int64_t>();
          if (seq > after && seq <= page.last_seq) out.push_back(seq);
        }
      }
      if (!page.next_page_token) return out;
      after = page.last_seq;
    }
  }

  // The messages of match `id` among `got`.
  static std::vector<json> of(std::int64_t id, const std::vector<json>& got) {
    std::vector<json> out;
    for (const json& m : got) {
      if (m["match"] == id) out.push_back(m);
    }
    return out;
  }
  // On one connection of the test's own, opened again when it was lost (the database restarted).
  std::int64_t count(const std::string& sql) const {
    if (admin_) {
      try {
        return database::query_int(*admin_, sql);
      } catch (const std::exception&) {
        admin_.reset();
      }
    }
    admin_ = database::open_postgres(url_);
    return database::query_int(*admin_, sql);
  }
  // Ends the sessions of this test's database waiting for a synchronous standby (a COMMIT
  // asked for one), once one does (within 30 s); how many.
  std::int64_t end_sessions_waiting_for_a_standby() const {
    std::int64_t ended = 0;
    eventually(
        [&] {
          ended = count(
              "SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity WHERE datname = '" +
              name_ + "' AND wait_event = 'SyncRep' AND pid <> pg_backend_pid()");
          return ended > 0;
        },
        std::chrono::seconds(30));
    return ended;
  }
  void end_in_doubt(bool outage);
  // Sessions of the test's database waiting for `event` (pg_stat_activity's `column`: wait_event,
  // wait_event_type).
  std::int64_t waiting(const std::string& column, const std::string& event) const {
    return count("SELECT count(*) FROM pg_stat_activity WHERE datname = '" + name_ + "' AND " +
                 column + " = '" + event + "'");
  }
  // A COMMIT that asks for a synchronous standby waits for one (on), or they all go on (off).
  void standby_wait(bool on) const {
    count("SELECT 0");
    admin_->exec(on ? "ALTER SYSTEM SET synchronous_standby_names = 'nobody'"
                    : "ALTER SYSTEM RESET synchronous_standby_names");
    admin_->exec("SELECT pg_reload_conf()");
    ASSERT_TRUE(eventually([&] {
      return count(std::string("SELECT count(*) FROM pg_settings WHERE name = "
                               "'synchronous_standby_names' AND setting ") +
                   (on ? "= 'nobody'" : "= ''")) == 1;
    }));
  }
  // On `db`: rally 1's transaction (a match's rally of index 1) asks for a synchronous standby at
  // its COMMIT (standby_wait), and says it ran in rallies_written (match_id, idx), which its
  // transaction writes too: committed, the row is there.
  static void rally_1_waits_for_a_standby(database::Connection& db) {
    db.exec(
        "CREATE TABLE rallies_written (match_id BIGINT, idx INT); "
        "CREATE FUNCTION wait_for_standby() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN "
        "PERFORM set_config('synchronous_commit', 'on', true); "
        "INSERT INTO rallies_written VALUES (NEW.match_id, NEW.idx); RETURN NULL; END $$; "
        "CREATE TRIGGER rally_waits AFTER INSERT ON rallies FOR EACH ROW WHEN (NEW.idx = 1) "
        "EXECUTE FUNCTION wait_for_standby()");
  }
  // The deciding rally of play_one_rally committed, rally 1 (2-0 for the robot: not a point of
  // the best of one) fails, its COMMIT in doubt: `cut` runs on its own thread once that COMMIT
  // waits for a synchronous standby (rally_1_waits_for_a_standby, standby_wait) and makes it lost
  // (the database stopped, the connection ended). The match fails as play_match does (throws),
  // marked aborted as its callers do.
  template <class Cut>
  void fail_rally_1_in_doubt(MatchRecorder& recorder, Cut cut) const {
    EXPECT_THROW(
        play_one_rally(recorder,
                       [&] {
                         Joining cutter;  // while rally 1's COMMIT waits
                         cutter.thread = std::thread([&] {
                           EXPECT_TRUE(eventually([&] {
                             return waiting("wait_event", "SyncRep") == 1;
                           })) << "rally 1's COMMIT did not wait";
                           cut();
                         });
                         const match::PointEvent point = start_rally_1(recorder);
                         EXPECT_THROW(recorder.on_point(point), store::StoreError)
                             << "not in doubt";
                         cutter.thread.join();
                         // What the callers do when play_match throws, and its end.
                         recorder.mark("aborted");
                         recorder.finish();
                         throw std::runtime_error("the match failed");
                       }),
        std::runtime_error);
  }
  // The seqs 0 to `last`: a stream without gap.
  static std::vector<std::int64_t> seqs_up_to(std::int64_t last) {
    std::vector<std::int64_t> all(static_cast<std::size_t>(last + 1));
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  // Server B's options where it only watches: a long lease (A does not find it expired after an
  // outage) and no sweep (B does not abort A's match when A's 3 s lease passed meanwhile).
  static store::StoreOptions watcher_options(store::StoreOptions o) {
    o.lease = std::chrono::seconds(30);
    o.sweep = false;
    return o;
  }

  inline static std::unique_ptr<pingpong::testing::PostgresServer> pg_;
  std::string name_, url_;
  mutable std::unique_ptr<database::Connection> admin_;  // count()'s
};

// The database stopped and started again; whatever happens, the next test finds it up.
struct Outage {
  pingpong::testing::PostgresServer& pg;
  bool down = false;
  void stop() {
    pg.stop();
    down = true;
  }
  void end() {
    if (down) pg.start();
    down = false;
  }
  ~Outage() { end(); }
};

// A best-of-one match the robot wins in one rally, with a return that landed, its game and its
// summary (the losses, medians and event hash an end stores); `before_the_game` runs after the
// deciding rally's commit (an outage starts there).
template <class F>
void play_one_rally(MatchRecorder& recorder, F before_the_game) {
  recorder.on_match_started(match::MatchConfig{});
  recorder.on_rally_started(0, match::Player::kRobot);
  planner::StrikePlan plan;
  plan.feasible = true;
  plan.strike << 0.31, 1.5, 4.25, 0.5, 0.125, -0.0625;
  match::ShotIntent intent;
  intent.target = {0.75, 0.25};
  match::StrikePlanInfo info;
  info.plans = 2;
  recorder.on_strike_planned(plan, intent, info);
  match::StrikeExecuted strike;
  strike.hit = true;
  strike.landed = true;
  strike.on_opponent_half = true;
  strike.landing = {0.875, 0.25};
  strike.target = intent.target;
  recorder.on_strike_executed(strike);
  match::PointEvent point;
  point.winner = match::Player::kRobot;
  point.reason_text = "net";
  point.score = {1, 0};
  point.games = {1, 0};
  recorder.on_point(point);  // the deciding rally (best of one, to one), committed
  before_the_game();
  match::GameOver game;
  game.score = {1, 0};
  game.games = {1, 0};
  recorder.on_game_over(game);
  match::MatchSummary summary;
  summary.winner = match::Player::kRobot;
  summary.games = {{1, 0}};
  summary.rallies = 1;
  summary.robot_strikes = 1;
  summary.robot_returns_on_table = 1;
  summary.mean_landing_error = 0.125;
  summary.robot_losses = {1, 0, 2, 0};
  summary.median_estimate_error = {0.015625, 0.25, 3.5};
  summary.median_plans = 2.0;
  summary.robot_points = 1;
  summary.event_hash = 0x00c0ffee12345678ULL;  // its text keeps the leading zeros
  recorder.on_match_over(summary);
  recorder.finish();
}

// A match's payload without what differs between two matches played alike.
inline json alike(json payload) {
  for (const char* key : {"id", "started_at", "finished_at"}) payload.erase(key);
  return payload;
}

}  // namespace
}  // namespace pingpong::service
