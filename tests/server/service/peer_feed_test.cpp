// The PeerFeed (issue 20) against a throw-away PostgreSQL (tests/support/postgres_server.hpp):
// server A's notices, crafted here, reach server B's hub in seq order with no gap and no repeat
// (a notice without its envelope, a gap, a repeat, something after the match_over), a
// match_over numbered below what was handed out is still sent, numbered next, and the match of
// a server whose lease expired is ended for B's watchers, its match_over stored.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <mutex>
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

// One test here stops the database under two stores, whose connection may be lost while a
// prepared statement runs: libpqxx 6.4 then leaks a libpq result (postgres_restart_test.cpp
// says how), which LeakSanitizer would report; the library's, suppressed in this binary only.
extern "C" const char* __lsan_default_suppressions() { return "leak:PQmakeEmptyPGresult\n"; }

namespace pingpong::service {
namespace {

using api::json;
namespace database = store::database;

// Polls `done` until it is true or `within` has passed; whether it became true.
template <class F>
bool eventually(F done, std::chrono::milliseconds within = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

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

std::string envelope(const std::string& type, std::int64_t match, std::uint64_t seq) {
  return api::dump_json(api::event_message(type, match, seq, json::object()));
}

store::EventRecord part(std::vector<std::string> envelopes, std::int64_t first) {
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

  // The messages of match `id` among `got`.
  static std::vector<json> of(std::int64_t id, const std::vector<json>& got) {
    std::vector<json> out;
    for (const json& m : got) {
      if (m["match"] == id) out.push_back(m);
    }
    return out;
  }
  std::int64_t count(const std::string& sql) const {
    return database::query_int(*database::open_postgres(url_), sql);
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

  static std::unique_ptr<pingpong::testing::PostgresServer> pg_;
  std::string name_, url_;
};
std::unique_ptr<pingpong::testing::PostgresServer> PeerFeedTest::pg_;

TEST_F(PeerFeedTest, HandsOutAnotherServersEnvelopesInOrderWithoutGapOrRepeat) {
  auto a = store::Store::open_target(url_);
  Watching b(url_);
  auto& inbox = b.inbox;
  const auto id = a->create_match(info());
  const std::string e0 = envelope("match_started", id, 0);
  const std::string e1 = envelope("rally_started", id, 1);
  const std::string e2 = envelope("ball_incoming", id, 2);
  const std::string e3 = envelope("point", id, 3);
  a->send_notice("event", event_notice(id, 0, false, e0));
  a->send_notice("event", event_notice(id, 0, false, e0));  // a repeat: dropped
  a->append_events(id, part({e1}, 1));                      // stored, announced without itself
  a->send_notice("event", event_notice(id, 1, false, ""));
  EXPECT_EQ(seqs(inbox->wait_for(2)), (std::vector<std::int64_t>{0, 1}));
  a->send_notice("event", event_notice(id, 3, false, e3));  // a gap: 2 is nowhere yet
  a->flush();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(inbox->wait_for(0).size(), 2u) << "3 handed out before 2";
  a->append_events(id, part({e2, e3}, 2));  // the rally's commit: both stored
  a->send_notice("event", event_notice(id, 3, false, e3));
  EXPECT_EQ(seqs(inbox->wait_for(4)), (std::vector<std::int64_t>{0, 1, 2, 3}));
  a->send_notice("event", event_notice(id, 4, true, envelope("match_over", id, 4)));
  a->send_notice("event", event_notice(id, 5, false, envelope("point", id, 5)));  // after the end
  a->flush();
  const auto got = inbox->wait_for(5);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(seqs(inbox->wait_for(0)), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[2], json::parse(e2));  // the stored envelope as it was sent
  EXPECT_EQ(got[4]["type"], "match_over");
  // A's own notices never come back to A.
  hub::Hub hub_a;
  auto inbox_a = std::make_shared<Inbox>();
  hub_a.subscribe_all(inbox_a);
  PeerFeed feed_a(*a, &hub_a, nullptr, nullptr);
  feed_a.start();
  const auto other = a->create_match(info());
  a->send_notice("event", event_notice(other, 0, false, envelope("match_started", other, 0)));
  a->flush();
  EXPECT_EQ(seqs(inbox->wait_for(6)).back(), 0);  // B got it
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(inbox_a->wait_for(0).empty());
}

TEST_F(PeerFeedTest, AMatchOverNumberedBelowWhatWasHandedOutIsStillSentNumberedNext) {
  auto a = store::Store::open_target(url_);
  Watching b(url_);
  auto& inbox = b.inbox;
  const auto id = a->create_match(info());
  for (std::uint64_t s = 0; s < 3; ++s) {
    a->send_notice("event", event_notice(id, static_cast<std::int64_t>(s), false,
                                         envelope("rally_started", id, s)));
  }
  // A sweeper that heard only up to seq 0 ends the match at seq 1.
  a->send_notice("event", event_notice(id, 1, true, envelope("match_over", id, 1)));
  const auto got = inbox->wait_for(4);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(seqs(got), (std::vector<std::int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(got[3]["type"], "match_over");
}

// A watcher on B subscribes to A's match after notices B's feed did not hear (sent while it
// reconnected: here stored and never announced). follow() hands out the last stored envelope at
// once and, from there, everything later in seq order: what was stored unannounced is caught up
// when the next notice shows the gap, with no repeat; a second follow() changes nothing; a match
// that ended unheard gets its stored match_over at once.
TEST_F(PeerFeedTest, AMatchFollowedOnSubscribeIsCaughtUpFromTheStoredStream) {
  auto a = store::Store::open_target(url_);
  auto b = store::Store::open_target(url_);
  hub::Hub hub;
  auto watcher = std::make_shared<Inbox>();
  PeerFeed feed(*b, &hub, nullptr, nullptr);
  feed.start();
  const auto id = a->create_match(info());
  const std::string e0 = envelope("match_started", id, 0);
  const std::string e1 = envelope("rally_started", id, 1);
  const std::string e2 = envelope("point", id, 2);
  a->append_events(id, part({e0}, 0));  // announced while B's feed was away: never heard
  a->append_events(id, part({e1, e2}, 1));
  ASSERT_FALSE(hub.subscribe(id, watcher));
  feed.follow(id);
  const auto first = watcher->wait_for(1);
  ASSERT_EQ(seqs(first), (std::vector<std::int64_t>{2}));
  EXPECT_EQ(first[0], json::parse(e2));
  feed.follow(id);  // followed already: nothing again
  // Rally 1 (3, 4) stored unheard, then a live notice of 5: 3 and 4 from the stored stream first.
  a->append_events(id, part({envelope("rally_started", id, 3), envelope("point", id, 4)}, 3));
  a->send_notice("event", event_notice(id, 5, false, envelope("rally_started", id, 5)));
  EXPECT_EQ(seqs(watcher->wait_for(4)), (std::vector<std::int64_t>{2, 3, 4, 5}));

  // A match that ended while B heard nothing: its match_over at once, and the hub knows it ended.
  const auto over = a->create_match(info());
  a->append_events(over,
                   part({envelope("match_started", over, 0), envelope("match_over", over, 1)}, 0));
  auto late = std::make_shared<Inbox>();
  ASSERT_FALSE(hub.subscribe(over, late));
  feed.follow(over);
  const auto got = late->wait_for(1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0]["type"], "match_over");
  auto later = std::make_shared<Inbox>();
  EXPECT_TRUE(hub.subscribe(over, later)) << "the hub did not record the end";
  // The first match's next envelope comes next: no repeat of what the watcher had.
  a->send_notice("event", event_notice(id, 6, false, envelope("ball_incoming", id, 6)));
  EXPECT_EQ(seqs(watcher->wait_for(5)), (std::vector<std::int64_t>{2, 3, 4, 5, 6}));
}

TEST_F(PeerFeedTest, TheMatchOfAServerWhoseLeaseExpiredIsEndedAndTheEndStored) {
  using std::chrono::milliseconds;
  const auto t0 = std::chrono::system_clock::time_point(std::chrono::seconds(1797000000));
  store::StoreOptions dead;
  dead.clock = [t0] { return t0; };  // A's heartbeats stand still at t0
  dead.lease = milliseconds(1000);
  auto a = store::Store::open_target(url_, dead);
  const auto id = a->create_match(info());
  a->append_events(id, part({envelope("match_started", id, 0)}, 0));
  store::StoreOptions later;
  later.clock = [t0] { return t0 + std::chrono::seconds(60); };
  Watching watching(url_, later);  // sweeps at open: A's lease is long gone
  store::Store* b = watching.store.get();
  ASSERT_EQ(b->aborted_at_open(), 1);
  const auto got = watching.inbox->wait_for(1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0]["type"], "match_over");
  EXPECT_EQ(got[0]["seq"], 1);
  EXPECT_EQ(got[0]["payload"]["status"], "aborted");
  EXPECT_EQ(b->last_event_seq(id), 1);
  const auto stored = b->list_events_after(id, 0, 10);
  ASSERT_EQ(stored.records.size(), 1u);
  EXPECT_EQ(json::parse(stored.records[0].envelopes)[0], got[0]);
}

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
json alike(json payload) {
  for (const char* key : {"id", "started_at", "finished_at"}) payload.erase(key);
  return payload;
}

// A match that ends during an outage longer than outage_wait: its deciding rally is committed,
// then the database stops, and its game, end and the rest of its stream wait for it. A's
// watchers get the match_over as it will be stored (finished, the robot's), not a made-up abort:
// field for field the row read once the database is back (finished_at, the medians, the event
// hash and the losses included), and what the same match ended with the database up carries.
// Once the database is back the end, the stream's last parts and the notice are written in that
// order, so the row and the stored stream say the same, and B's watchers get that match_over.
TEST_F(PeerFeedTest, AMatchThatEndsDuringAnOutageEndsAsItIsStoredOnBothServers) {
  using std::chrono::milliseconds;
  store::StoreOptions o;
  o.lease = milliseconds(3000);  // A's kept writes go with its first heartbeat once it is back
  o.outage_wait = milliseconds(300);
  auto a = store::Store::open_target(url_, o);
  Watching b(url_, o);
  hub::Hub hub_a;
  auto mine = std::make_shared<Inbox>();
  hub_a.subscribe_all(mine);
  // The same match, ended with the database up: what a normal end announces.
  const auto normal_id = a->create_match(info());
  {
    MatchRecorder recorder(*a, normal_id, match_payload(*a, normal_id), &hub_a);
    play_one_rally(recorder, [] {});
  }
  const auto normal = mine->wait_for(7);
  ASSERT_EQ(normal.size(), 7u);
  const json normal_over = normal.back();
  ASSERT_EQ(normal_over["type"], "match_over");
  EXPECT_EQ(normal_over["payload"], match_payload(*b.store, normal_id));
  EXPECT_TRUE(normal_over["payload"]["finished_at"].is_string()) << normal_over;

  const auto id = a->create_match(info());
  Outage down{*pg_};
  {
    MatchRecorder recorder(*a, id, match_payload(*a, id), &hub_a);
    play_one_rally(recorder, [&] {
      const auto heard = b.inbox->wait_for(7 + 5);
      ASSERT_EQ(heard.size(), 7u + 5u);
      EXPECT_EQ(heard.back()["seq"], 4) << "the rally's point";
      down.stop();
    });
  }
  std::vector<json> here;
  for (const json& m : mine->wait_for(7 + 7)) {
    if (m["match"] == id) here.push_back(m);
  }
  ASSERT_EQ(seqs(here), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6}));
  const json over = here.back();
  EXPECT_EQ(over["type"], "match_over");
  EXPECT_EQ(over["payload"]["status"], "finished") << "announced, not what will be stored";
  EXPECT_EQ(over["payload"]["winner"], "robot");
  EXPECT_EQ(alike(over["payload"]), alike(normal_over["payload"]))
      << "the kept end is not what a normal end announces";
  EXPECT_TRUE(over["payload"]["finished_at"].is_string()) << over;
  down.end();
  std::vector<json> there;
  for (const json& m : b.inbox->wait_for(7 + 7)) {
    if (m["match"] == id) there.push_back(m);
  }
  ASSERT_EQ(seqs(there), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6}))
      << "B's watchers: no end";
  EXPECT_EQ(there.back(), over);
  EXPECT_EQ(there[5], here[5]);  // the game_over, from the stored stream
  EXPECT_NO_THROW(a->flush());
  EXPECT_EQ(b.store->match_status(id), "finished");
  // Field for field what is stored (REST's match without its games_detail), on either server.
  EXPECT_EQ(over["payload"], match_payload(*b.store, id));
  EXPECT_EQ(over["payload"], match_payload(*a, id));
  const auto stored = b.store->list_events_after(id, 5, 10);
  ASSERT_EQ(stored.records.size(), 1u);
  EXPECT_EQ(json::parse(stored.records[0].envelopes)[0], over);
}

// A match stopped during an outage, after a rally whose return did not land: its kept
// match_over says what the row will (stopped, no winner, the score of the last rally, no
// game, and a null mean landing error, though the summary's mean is 0), field for field.
TEST_F(PeerFeedTest, AMatchStoppedDuringAnOutageAnnouncesTheRowItWillStore) {
  using std::chrono::milliseconds;
  store::StoreOptions o;
  o.lease = milliseconds(3000);
  o.outage_wait = milliseconds(300);
  auto a = store::Store::open_target(url_, o);
  hub::Hub hub_a;
  auto mine = std::make_shared<Inbox>();
  hub_a.subscribe_all(mine);
  const auto id = a->create_match(info());
  Outage down{*pg_};
  {
    MatchRecorder recorder(*a, id, match_payload(*a, id), &hub_a);
    recorder.on_match_started(match::MatchConfig{});
    recorder.on_rally_started(0, match::Player::kRobot);
    planner::StrikePlan plan;
    plan.feasible = true;
    plan.strike << 0.31, 1.5, 4.25, 0.5, 0.0, 0.0;
    match::StrikePlanInfo info;
    recorder.on_strike_planned(plan, match::ShotIntent{}, info);
    match::StrikeExecuted strike;
    strike.hit = true;  // into the net: it never landed
    strike.hit_net = true;
    recorder.on_strike_executed(strike);
    match::PointEvent point;
    point.winner = match::Player::kOpponent;
    point.reason_text = "net";
    point.score = {0, 1};
    recorder.on_point(point);  // committed
    down.stop();
    match::MatchSummary summary;
    summary.stopped = true;
    summary.winner = match::Player::kOpponent;  // the leader
    summary.rallies = 1;
    summary.robot_strikes = 1;
    summary.robot_losses.net = 1;
    summary.median_plans = 1.0;
    summary.opponent_points = 1;
    summary.event_hash = 0xfedcba9876543210ULL;
    recorder.on_match_over(summary);
    recorder.finish();
  }
  const std::vector<json> here = of(id, mine->wait_for(6));
  ASSERT_EQ(seqs(here), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5}));
  const json over = here.back();
  ASSERT_EQ(over["type"], "match_over");
  EXPECT_EQ(over["payload"]["status"], "stopped");
  EXPECT_TRUE(over["payload"]["mean_landing_error"].is_null()) << over;
  EXPECT_EQ(over["payload"]["score"], json::array({0, 1})) << over;
  down.end();
  // The kept end and the stream's last part go with A's first heartbeat once it is back.
  ASSERT_TRUE(eventually(
      [&] {
        try {
          return a->match_status(id) == "stopped" && a->last_event_seq(id) == 5;
        } catch (const std::exception&) {
          return false;  // not reconnected yet
        }
      },
      std::chrono::seconds(30)));
  EXPECT_NO_THROW(a->flush());
  EXPECT_EQ(over["payload"], match_payload(*a, id));
}

// A match end whose COMMIT is in doubt (postgres_restart_test's technique): a trigger on the
// UPDATE that ends the match makes its COMMIT wait for a synchronous standby that does not exist
// (the database's other sessions commit locally), and the test ends A's session while it waits:
// committed, the answer lost. A replays the end in doubt, finds the row ended by its own commit,
// and writes the rest of the stream; B, listening, gets exactly one match_over, after the rest
// of the match in seq order, and it is the stored row. With `outage`, the database is stopped
// after the deciding rally: the end is kept, and its match_over's notice goes in the final
// part's transaction, written after the end's replay once the database is back.
void PeerFeedTest::end_in_doubt(bool outage) {
  using std::chrono::milliseconds;
  auto admin = database::open_postgres(url_);
  admin->exec("ALTER DATABASE " + name_ + " SET synchronous_commit = local");  // the stores'
  store::StoreOptions o;
  o.lease = milliseconds(3000);  // kept writes go with A's first heartbeat once it is back
  o.outage_wait = milliseconds(300);
  auto a = store::Store::open_target(url_, o);
  Watching b(url_, o);
  hub::Hub hub_a;
  auto mine = std::make_shared<Inbox>();
  hub_a.subscribe_all(mine);
  const auto id = a->create_match(info());
  admin->exec(
      "CREATE FUNCTION wait_for_standby() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN "
      "PERFORM set_config('synchronous_commit', 'on', true); RETURN NULL; END $$; "
      "CREATE TRIGGER end_waits AFTER UPDATE ON matches FOR EACH ROW WHEN (NEW.status = "
      "'finished' AND OLD.status = 'running') EXECUTE FUNCTION wait_for_standby()");
  struct Reset {  // whatever happens, the server commits without a standby again
    std::string url;
    ~Reset() {
      auto db = database::open_postgres(url);  // its own: the database may have restarted
      db->exec("ALTER SYSTEM RESET synchronous_standby_names");
      db->exec("SELECT pg_reload_conf()");
    }
  } reset{url_};
  admin->exec("ALTER SYSTEM SET synchronous_standby_names = 'nobody'");
  admin->exec("SELECT pg_reload_conf()");
  ASSERT_TRUE(eventually([&] {
    return count(
               "SELECT count(*) FROM pg_settings WHERE name = 'synchronous_standby_names' AND "
               "setting = 'nobody'") == 1;
  }));
  Outage down{*pg_};  // destroyed before `reset`: the database is up for it
  std::int64_t ended = 0;
  {
    std::thread ender;
    if (!outage) ender = std::thread([&] { ended = end_sessions_waiting_for_a_standby(); });
    MatchRecorder recorder(*a, id, match_payload(*a, id), &hub_a);
    play_one_rally(recorder, [&] {
      EXPECT_EQ(seqs(of(id, b.inbox->wait_for(5))), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
      if (outage) down.stop();
    });
    if (ender.joinable()) ender.join();
  }
  if (outage) {
    down.end();
    ended = end_sessions_waiting_for_a_standby();
  }
  EXPECT_EQ(ended, 1) << "the end's COMMIT never waited: not in doubt";
  const std::vector<std::int64_t> all_seqs{0, 1, 2, 3, 4, 5, 6};
  EXPECT_EQ(seqs(of(id, b.inbox->wait_for(7))), all_seqs);
  std::this_thread::sleep_for(milliseconds(500));  // nothing more comes
  const std::vector<json> there = of(id, b.inbox->wait_for(0));
  ASSERT_EQ(seqs(there), all_seqs) << "B's watchers";
  int ends = 0;
  for (const json& m : there) ends += m["type"] == "match_over" ? 1 : 0;
  EXPECT_EQ(ends, 1);
  const json over = there.back();
  EXPECT_EQ(over["type"], "match_over");
  EXPECT_NO_THROW(a->flush());
  EXPECT_EQ(b.store->match_status(id), "finished");
  EXPECT_EQ(over["payload"], match_payload(*b.store, id)) << "not the stored row";
  EXPECT_EQ(of(id, mine->wait_for(7)), there) << "A's watchers and B's";
  EXPECT_EQ(b.store->last_event_seq(id), 6);
  const auto stored = b.store->list_events_after(id, 5, 10);
  ASSERT_EQ(stored.records.size(), 1u);
  EXPECT_EQ(json::parse(stored.records[0].envelopes), json::array({over}));
}

TEST_F(PeerFeedTest, AMatchEndWhoseCommitIsInDoubtEndsOnceForTheOtherServersWatchers) {
  end_in_doubt(false);
}

TEST_F(PeerFeedTest, AKeptMatchEndWhoseCommitIsInDoubtEndsOnceForTheOtherServersWatchers) {
  end_in_doubt(true);
}

// A command's notice sent again (the writer replays a NOTIFY whose connection was lost during
// its commit) is applied once. B plays a realtime match; a coach's set_objectives forwarded from
// A reaches it, then the very same notice again, and rallies pass: one objectives_changed for
// it. A second command (another id) is applied as usual.
TEST_F(PeerFeedTest, ACommandsNoticeSentAgainIsAppliedOnce) {
  auto a = store::Store::open_target(url_);
  auto c = store::Store::open_target(url_);
  const auto spy = c->notice_feed();  // C hears what A sends
  auto on_b = store::Store::open_target(url_);
  Settings settings(on_b.get());
  hub::Hub hub;
  auto inbox = std::make_shared<Inbox>();
  hub.subscribe_all(inbox);
  MatchServiceOptions options;
  options.workers = 1;
  options.time_scale = 0.05;
  MatchService matches(*on_b, settings, &hub, options);
  PeerFeed feed(*on_b, &hub, &settings, &matches);
  feed.start();
  const auto id = matches
                      .start(json{{"strategy", "corner"},
                                  {"opponent", "beginner"},
                                  {"best_of", 7},
                                  {"pace", "realtime"}})
                      .at("id")
                      .get<std::int64_t>();
  auto objectives = [](double weight) {
    return json{
        {"objectives",
         json::array({{{"quantity", "landing_speed"}, {"goal", "max"}, {"weight", weight}}})}};
  };
  // How many of B's envelopes of the match are of `type` (with objectives of `weight`).
  auto count = [&](const std::string& type, double weight = -1.0) {
    int n = 0;
    for (const json& m : inbox->wait_for(0)) {
      if (m["match"] != id || m["type"] != type) continue;
      if (weight < 0 || m["payload"]["objectives"][0]["weight"] == weight) ++n;
    }
    return n;
  };
  ASSERT_TRUE(eventually([&] { return count("rally_started") > 0; }));
  forward_command(*a, id, "set_objectives", objectives(0.25));
  std::string sent;
  ASSERT_TRUE(eventually([&] {
    for (const store::Notice& n : spy->wait(std::chrono::milliseconds(0))) {
      if (n.topic == "command") sent = n.body;
    }
    return !sent.empty();
  })) << "A's command not heard";
  ASSERT_TRUE(eventually([&] { return count("objectives_changed", 0.25) == 1; }));
  a->send_notice("command", sent);  // the same notice again
  const int rallies = count("rally_started");
  ASSERT_TRUE(eventually([&] { return count("rally_started") >= rallies + 2; }));
  forward_command(*a, id, "set_objectives", objectives(0.75));
  ASSERT_TRUE(eventually([&] { return count("objectives_changed", 0.75) == 1; }));
  EXPECT_EQ(count("objectives_changed", 0.25), 1) << "a command applied twice";
  EXPECT_NE(json::parse(sent).value("id", std::string()), "") << sent;
  matches.stop(id);
}

}  // namespace
}  // namespace pingpong::service
