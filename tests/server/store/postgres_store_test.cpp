// The store on PostgreSQL (issue 20): the same history as on SQLite. One real match (seeded, so
// both play it alike), a stopped one, a strategy configuration and the coach's objectives are
// written into a SQLite file and into a throw-away PostgreSQL (tests/support/postgres_server.hpp)
// with the same clock, and the store's answers are compared as the REST API encodes them: the
// match with its rallies and strikes, the match list with its filters and pages, the rally and
// strike pages, the statistics, the settings, the event stream (paged, and by rally), a training
// session with its balls.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/match/drill.hpp"
#include "engine/match/match.hpp"
#include "server/api/drill_api.hpp"
#include "server/api/replay_api.hpp"
#include "server/store/database/connection.hpp"
#include "server/store/database/postgres.hpp"
#include "server/store/match_writer.hpp"
#include "server/store/store.hpp"
#include "strategies/registry.hpp"
#include "tests/server/store/store_json_view.hpp"
#include "tests/support/log_capture.hpp"
#include "tests/support/postgres_server.hpp"

namespace pingpong::store {
namespace {

using namespace pingpong::store::testing;

StoreOptions fixed_clock() {
  StoreOptions o;
  o.clock = [] { return std::chrono::system_clock::time_point(std::chrono::seconds(1797000000)); };
  return o;
}

// What the test writes, into either store.
void write_history(Store& s) {
  s.put_strategy_config("corner", json{{"aggression", 0.7}});
  s.put_objectives({{"landing_speed", "max", 0.5}});
  match::MatchConfig config;
  config.rules.best_of = 1;
  config.opponent = match::beginner();
  config.planner = match::match_planner_options(planner::Preset::kPaper);
  config.seed = 11;
  const auto strategy = strategies::Registry::global().create("random", nlohmann::json::object());
  MatchInfo info;
  info.strategy = "random";
  info.opponent = config.opponent.name;
  info.best_of = 1;
  info.seed = 11;
  info.preset = "paper";
  const auto id = s.create_match(info);
  // The match's rows, and a stream of envelopes stored per rally as the server's recorder does.
  EventBuffer events;
  auto writer = s.match_writer(id, &events);
  struct Stream : match::MatchObserver {
    MatchWriter* w;
    EventBuffer* events;
    std::int64_t seq = 0;
    void on_rally_started(int rally, match::Player server) override {
      w->on_rally_started(rally, server);
      add("rally_started");
    }
    void on_point(const match::PointEvent& point) override {
      add("point");
      w->on_point(point);
    }
    void on_match_over(const match::MatchSummary& summary) override { w->on_match_over(summary); }
    void on_match_started(const match::MatchConfig& c) override { w->on_match_started(c); }
    void before_rally(int rally, match::RallyControl& control) override {
      w->before_rally(rally, control);
    }
    void on_ball_incoming(const match::BallIncoming& ball) override { w->on_ball_incoming(ball); }
    void on_strike_planned(const planner::StrikePlan& plan, const match::ShotIntent& intent,
                           const match::StrikePlanInfo& info) override {
      w->on_strike_planned(plan, intent, info);
    }
    void on_strike_executed(const match::StrikeExecuted& e) override { w->on_strike_executed(e); }
    void on_ball_landed(const match::BallLanded& l) override { w->on_ball_landed(l); }
    void on_game_over(const match::GameOver& g) override { w->on_game_over(g); }
    void add(const std::string& type) {
      events->append(seq, "{\"type\":\"" + type + "\",\"seq\":" + std::to_string(seq) + "}");
      ++seq;
    }
  } stream;
  stream.w = writer.get();
  stream.events = &events;
  match::play_match(config, *strategy, &stream);
  // A second match, left running and then stopped (a status filter has two kinds to tell).
  info.seed = 12;
  const auto second = s.create_match(info);
  s.mark_match(second, "stopped");
  // A training session with its balls.
  const json drill_json = {
      {"name", "two"},
      {"balls", json::array({{{"placement", {0.3, -0.9}}, {"speed", 5.5}, {"repeat", 2}},
                             {{"placement", {-0.3, -0.8}}, {"speed", 5.0}, {"repeat", 1}}})}};
  match::DrillConfig drill;
  drill.drill = api::decode_drill(drill_json);
  drill.robot.planner = match::match_planner_options(planner::Preset::kPaper);
  drill.seed = 4;
  const auto corner = strategies::Registry::global().create("corner", nlohmann::json::object());
  TrainingInfo t;
  t.drill = drill_json;
  t.drill_name = "two";
  t.strategy = "corner";
  t.seed = 4;
  t.preset = "paper";
  const auto session = s.create_training_session(t);
  s.finish_training_session(session, match::run_drill(drill, *corner));
  s.flush();
}

class PostgresStore : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = std::make_unique<pingpong::testing::PostgresServer>(); }
  static void TearDownTestSuite() { server_.reset(); }
  void SetUp() override {
    ASSERT_NE(server_, nullptr) << "the throw-away PostgreSQL could not be set up";
    if (!server_->available()) GTEST_SKIP() << server_->why_not();
    static int n = 0;
    const std::string name = "store_test_" + std::to_string(++n);
    server_->create_database(name);
    url_ = server_->url(name);
    dir_ = std::filesystem::temp_directory_path() /
           ("pingpong_pg_store_test_" + std::to_string(::getpid()) + "_" + std::to_string(n));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ignored);
  }
  // The leases' tests: a store whose clock stands still at `t` (its heartbeats renew nothing).
  static StoreOptions at(std::chrono::system_clock::time_point t, std::chrono::milliseconds lease,
                         bool sweep = true) {
    StoreOptions o;
    o.clock = [t] { return t; };
    o.lease = lease;
    o.sweep = sweep;
    return o;
  }
  static MatchInfo a_match() {
    MatchInfo info;
    info.strategy = "random";
    info.opponent = "beginner";
    return info;
  }
  static constexpr std::chrono::system_clock::time_point kT0{std::chrono::seconds(1797000000)};
  // The fencing tests' two servers: A, stalled at kT0 with a 1 s lease, and B, a minute later,
  // which sweeps A's running matches and sessions at its open.
  std::unique_ptr<Store> stalled() const {
    return Store::open_target(url_, at(kT0, std::chrono::milliseconds(1000)));
  }
  std::unique_ptr<Store> sweeper() const {
    return Store::open_target(url_,
                              at(kT0 + std::chrono::minutes(1), std::chrono::milliseconds(60000)));
  }

  // The held rows' tests (a sweep that must not wait for a row or a table another session
  // holds): a store whose clock runs from kT0 + `from` (its heartbeats renew its lease).
  static StoreOptions running_from(std::chrono::milliseconds from,
                                   std::chrono::milliseconds lease) {
    StoreOptions o = at(kT0, lease);
    const auto start = std::chrono::steady_clock::now();
    o.clock = [from, start] {
      return kT0 + from +
             std::chrono::duration_cast<std::chrono::system_clock::duration>(
                 std::chrono::steady_clock::now() - start);
    };
    return o;
  }
  // Polls `done` (every 20 ms, up to 20 s) rather than sleeping a fixed time.
  static bool eventually(const std::function<bool()>& done) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!done()) {
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
  }
  // A session of the test's own, beside the stores (an administrator's psql).
  std::unique_ptr<database::Connection> admin() const { return database::open_postgres(url_); }
  // Server `id`'s expires_at ("" when it has no row), read on a connection of its own.
  std::string expires_at(const std::string& id) const {
    auto db = admin();
    database::Statement q(*db, "SELECT expires_at FROM servers WHERE id = ?");
    q.bind(1, id);
    return q.step() ? q.column(0).as_text() : std::string();
  }
  // `f` on a thread of its own, answered within 10 s; when it is not, `held` (a session whose
  // transaction holds what `f` would wait for) rolls back, so the test fails without hanging.
  template <class F>
  static auto promptly(F f, database::Connection& held) -> decltype(f()) {
    auto result = std::async(std::launch::async, std::move(f));
    if (result.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
      ADD_FAILURE() << "waited for a lock another session holds";
      held.rollback();
    }
    return result.get();
  }

  static std::unique_ptr<pingpong::testing::PostgresServer> server_;
  std::string url_;
  std::filesystem::path dir_;
};
std::unique_ptr<pingpong::testing::PostgresServer> PostgresStore::server_;

TEST_F(PostgresStore, MigratesOnceAndReopens) {
  auto s = Store::open_target(url_, fixed_clock());
  EXPECT_TRUE(s->healthy());
  EXPECT_EQ(s->count_matches("running"), 0);
  s.reset();
  auto again = Store::open_target(url_, fixed_clock());  // already at the version: nothing to do
  EXPECT_TRUE(again->healthy());
}

void expect_same_answers(Store& lite, Store& pg);

TEST_F(PostgresStore, AnswersEveryQueryAsTheSqliteStoreDoes) {
  auto lite = Store::open((dir_ / "store.db"), fixed_clock());
  auto pg = Store::open_target(url_, fixed_clock());
  write_history(*lite);
  write_history(*pg);
  expect_same_answers(*lite, *pg);
}

// `pingpong migrate-db` (Store::copy_history_into): a SQLite history moved into PostgreSQL
// answers every query as the file does, ids kept, the identity sequences continue after them;
// a second copy into the now full database is refused and changes nothing.
TEST_F(PostgresStore, AHistoryMovedFromSqliteAnswersAlike) {
  auto lite = Store::open((dir_ / "store.db"), fixed_clock());
  write_history(*lite);
  auto pg = Store::open_target(url_, fixed_clock());
  const auto copied = lite->copy_history_into(*pg);
  ASSERT_FALSE(copied.empty());
  EXPECT_EQ(copied.front().first, "matches");
  EXPECT_EQ(copied.front().second, 2);
  expect_same_answers(*lite, *pg);
  MatchInfo info;
  info.strategy = "random";
  info.opponent = "beginner";
  EXPECT_EQ(pg->create_match(info), 3);
  EXPECT_THROW(lite->copy_history_into(*pg), StoreError);
  EXPECT_EQ(pg->count_matches("running"), 1);
}

void expect_same_answers(Store& lite_store, Store& pg_store) {
  Store* lite = &lite_store;
  Store* pg = &pg_store;

  const json m = get_match_json(*lite, 1, true);
  ASSERT_EQ(m["status"], "finished");
  ASSERT_GT(m["rallies"].get<int>(), 0);
  EXPECT_EQ(get_match_json(*pg, 1, true), m);
  EXPECT_EQ(get_match_json(*pg, 2), get_match_json(*lite, 2));
  for (const std::string status : {"", "finished", "stopped", "running"}) {
    MatchFilter f;
    f.status = status;
    EXPECT_EQ(list_matches_json(*pg, f), list_matches_json(*lite, f)) << "status " << status;
  }
  MatchFilter page;
  page.page.page_size = 1;
  const json first = list_matches_json(*lite, page);
  EXPECT_EQ(list_matches_json(*pg, page), first);
  page.page.page_token = first["next_page_token"].get<std::string>();
  EXPECT_EQ(list_matches_json(*pg, page), list_matches_json(*lite, page));
  EXPECT_EQ(list_rallies_json(*pg, 1, {2, ""}), list_rallies_json(*lite, 1, {2, ""}));
  EXPECT_EQ(api::encode_strike_page(pg->list_strikes(1, {3, ""})),
            api::encode_strike_page(lite->list_strikes(1, {3, ""})));
  EXPECT_EQ(stats_json(*pg), stats_json(*lite));
  EXPECT_EQ(objectives_json(*pg), objectives_json(*lite));
  EXPECT_EQ(pg->strategy_configs(), lite->strategy_configs());
  const json events = api::encode_event_page(lite->list_events(1, {200, ""}));
  ASSERT_GT(events["events"].size(), 2u);
  EXPECT_EQ(api::encode_event_page(pg->list_events(1, {200, ""})), events);
  EXPECT_EQ(api::encode_event_page(pg->list_events(1, {3, ""}, 1)),
            api::encode_event_page(lite->list_events(1, {3, ""}, 1)));
  const json session = get_training_session_json(*lite, 1);
  ASSERT_EQ(session["status"], "finished");
  EXPECT_EQ(get_training_session_json(*pg, 1), session);
  EXPECT_EQ(list_training_sessions_json(*pg, {}), list_training_sessions_json(*lite, {}));
  EXPECT_EQ(api::encode_training_ball_page(pg->list_training_balls(1, {2, ""})),
            api::encode_training_ball_page(lite->list_training_balls(1, {2, ""})));
}

// Several servers on one database (schema/0007_leases.sql): a running match of a server whose
// heartbeat is within the lease stays running when another server opens; once the lease has
// expired (here: the other server's clock is two leases later), the next server to open, or to
// sweep, marks it aborted, and the expired server is forgotten. Clocks are injected, so nothing
// sleeps.
TEST_F(PostgresStore, ARunningMatchIsAbortedOnlyAfterItsServersLeaseExpires) {
  using std::chrono::milliseconds;
  const milliseconds lease(60000);
  auto a = Store::open_target(url_, at(kT0, lease));
  ASSERT_FALSE(a->server_id().empty());
  const auto id = a->create_match(a_match());
  // Another server, half a lease later: A is alive.
  auto b = Store::open_target(url_, at(kT0 + milliseconds(30000), lease));
  EXPECT_NE(b->server_id(), a->server_id());
  EXPECT_EQ(b->aborted_at_open(), 0);
  EXPECT_EQ(b->match_status(id), "running");
  EXPECT_EQ(b->sweep_expired_leases(), 0);
  // Two leases later A's heartbeat (still kT0: its clock stands still) has expired.
  auto c = Store::open_target(url_, at(kT0 + milliseconds(120000), lease));
  EXPECT_EQ(c->aborted_at_open(), 1);
  EXPECT_EQ(c->match_status(id), "aborted");
  EXPECT_EQ(a->match_status(id), "aborted");  // every server reads the same history
  EXPECT_EQ(c->sweep_expired_leases(), 0);    // nothing left to mark
}

// Each server's own lease (schema/0008_lease_expiry.sql): a server with a short lease does not
// abort the match of one with a long lease that is still within it; a store that does not sweep
// (the command line's) aborts nothing, even long after.
TEST_F(PostgresStore, EachServerIsJudgedByItsOwnLeaseAndOnlySweepersSweep) {
  using std::chrono::milliseconds;
  auto a = Store::open_target(url_, at(kT0, milliseconds(60000), true));
  const auto id = a->create_match(a_match());
  // 30 s later a server with a 1 s lease: A's own 60 s lease still holds.
  auto b = Store::open_target(url_, at(kT0 + milliseconds(30000), milliseconds(1000), true));
  EXPECT_EQ(b->aborted_at_open(), 0);
  EXPECT_EQ(b->sweep_expired_leases(), 0);
  EXPECT_EQ(b->match_status(id), "running");
  // Long after A's lease, a store that does not sweep leaves the match alone.
  auto cli = Store::open_target(url_, at(kT0 + milliseconds(600000), milliseconds(1000), false));
  EXPECT_EQ(cli->aborted_at_open(), 0);
  EXPECT_EQ(cli->sweep_expired_leases(), 0);
  EXPECT_EQ(cli->match_status(id), "running");
  // A sweeper then does, and reports the match to its callback (once).
  auto c = Store::open_target(url_, at(kT0 + milliseconds(61000), milliseconds(1000), true));
  EXPECT_EQ(c->aborted_at_open(), 1);
  std::vector<std::int64_t> reported;
  c->on_leases_expired([&](const std::vector<std::int64_t>& ids) {
    reported.insert(reported.end(), ids.begin(), ids.end());
  });
  EXPECT_EQ(reported, std::vector<std::int64_t>{id});
  c->on_leases_expired({});
  EXPECT_EQ(a->match_status(id), "aborted");
}

// Fencing (issue 20): server A stalled past its lease (its clock stands still, so its heartbeats
// renew nothing) and B swept its match aborted. A's next rally for that match is
// refused (MatchFenced, naming why) and writes nothing, and so do the match's later writes (its
// stream, a game, its end, a status): the row stays as B left it; a training session's results
// likewise. A's new matches are written.
TEST_F(PostgresStore, AStalledServersMatchThatAnotherAbortedIsFencedAndWritesNothingMore) {
  auto a = stalled();
  const auto id = a->create_match(a_match());
  auto w = a->match_writer(id);
  auto point = [](int r) {
    match::PointEvent p;
    p.rally_index = r;
    p.winner = match::Player::kRobot;
    p.reason_text = "net";
    p.score = {r + 1, 0};
    return p;
  };
  w->on_rally_started(0, match::Player::kRobot);
  w->on_point(point(0));
  TrainingInfo t;
  t.drill_name = "one";
  t.strategy = "corner";
  const auto session = a->create_training_session(t);

  auto b = sweeper();
  ASSERT_EQ(b->aborted_at_open(), 2);  // the match and the session
  const json swept = get_match_json(*b, id);
  ASSERT_EQ(swept["status"], "aborted");

  w->on_rally_started(1, match::Player::kRobot);
  try {
    w->on_point(point(1));
    ADD_FAILURE() << "a rally written into a match another server aborted";
  } catch (const MatchFenced& e) {
    EXPECT_NE(std::string(e.what()).find("no longer this server's"), std::string::npos) << e.what();
  }
  EventRecord late{std::nullopt, 5, 5, R"([{"type":"match_over","seq":5}])"};
  a->append_events(id, late);
  match::GameOver game;
  game.game_index = 0;
  game.score = {11, 0};
  w->on_game_over(game);
  match::MatchSummary summary;
  summary.rallies = 2;
  w->on_match_over(summary);
  a->mark_match(id, "aborted");
  match::DrillResult drilled;
  drilled.fed = 3;
  a->finish_training_session(session, drilled);  // the session is fenced the same way
  EXPECT_NO_THROW(a->flush());
  EXPECT_EQ(get_training_session_json(*b, session)["status"], "aborted");
  EXPECT_EQ(get_match_json(*b, id), swept) << "the row as the sweep left it";
  EXPECT_EQ(get_match_json(*b, id, true)["rallies_detail"].size(), 1u);
  EXPECT_EQ(b->last_event_seq(id), -1) << "nothing of A's stored after the sweep";

  // A's own later match is A's: written as usual.
  const auto next = a->create_match(a_match());
  auto w2 = a->match_writer(next);
  w2->on_rally_started(0, match::Player::kRobot);
  EXPECT_NO_THROW(w2->on_point(point(0)));
  EXPECT_EQ(get_match_json(*b, next)["rallies"], 1);
}

// The fence in SQL for a game and a match's end: A commits its deciding rally, then stalls past
// its lease, and B sweeps the match (aborted) before A's game and end are written. No rally of A
// was refused, so nothing told A in memory; the game's transaction and the end's UPDATE check
// that the match is still running and A's, and write nothing: the row and the stream stay as B
// left them, and A's match_over part that follows is not stored either.
TEST_F(PostgresStore, AGameAndAnEndWrittenAfterAnotherServerSweptTheMatchAreRefused) {
  auto a = stalled();
  const auto id = a->create_match(a_match());
  auto w = a->match_writer(id);
  w->on_rally_started(0, match::Player::kRobot);
  match::PointEvent p;
  p.rally_index = 0;
  p.winner = match::Player::kRobot;
  p.reason_text = "net";
  p.score = {11, 0};
  w->on_point(p);  // the deciding rally, committed before the stall

  auto b = sweeper();
  ASSERT_EQ(b->aborted_at_open(), 1);
  const json swept = get_match_json(*b, id);
  ASSERT_EQ(swept["status"], "aborted");

  match::GameOver game;
  game.game_index = 0;
  game.score = {11, 0};
  w->on_game_over(game);
  match::MatchSummary summary;
  summary.rallies = 1;
  summary.winner = match::Player::kRobot;
  w->on_match_over(summary);
  a->append_events(id, EventRecord{std::nullopt, 0, 0, R"([{"type":"match_over","seq":0}])"});
  EXPECT_NO_THROW(a->flush());
  const json after = get_match_json(*b, id);
  EXPECT_EQ(after["status"], "aborted");
  EXPECT_EQ(after, swept) << "A's game or end written over B's abort";
  EXPECT_EQ(b->last_event_seq(id), -1) << "A's match_over part stored after the sweep";
}

// mark_match the same: a match another server swept is not marked stopped over the abort.
TEST_F(PostgresStore, AStatusWrittenAfterAnotherServerSweptTheMatchIsRefused) {
  auto a = stalled();
  const auto id = a->create_match(a_match());
  auto b = sweeper();
  ASSERT_EQ(b->aborted_at_open(), 1);
  a->mark_match(id, "stopped");
  EXPECT_NO_THROW(a->flush());
  EXPECT_EQ(b->match_status(id), "aborted");
  const auto mine = a->create_match(a_match());  // A's own are marked as usual
  a->mark_match(mine, "stopped");
  EXPECT_NO_THROW(a->flush());
  EXPECT_EQ(b->match_status(mine), "stopped");
}

// A part of the stream appended before any fenced write of its match: B swept A's match, then
// A appends its match_started part. The append's own transaction finds the match aborted by a
// sweep and writes nothing, so nothing of A's follows B's abort; B's end of the stream (its
// PeerFeed's, a sweeper's) is written. A's own match takes its parts, the one after A's own end
// included, and no sweeper's.
TEST_F(PostgresStore, AStreamPartAppendedAfterAnotherServerSweptTheMatchIsRefused) {
  auto a = stalled();
  const auto id = a->create_match(a_match());
  auto b = sweeper();
  ASSERT_EQ(b->aborted_at_open(), 1);
  auto part = [](std::int64_t seq, const std::string& type) {
    return EventRecord{std::nullopt, seq, seq,
                       "[{\"type\":\"" + type + "\",\"seq\":" + std::to_string(seq) + "}]"};
  };
  a->append_events(id, part(0, "match_started"));
  EXPECT_EQ(b->last_event_seq(id), -1) << "A's part stored after B's sweep";
  b->append_events(id, part(0, "match_over"), Store::Appender::kSweeper);
  EXPECT_EQ(b->last_event_seq(id), 0);
  a->append_events(id, part(1, "match_over"));
  EXPECT_EQ(b->last_event_seq(id), 0) << "A's part stored after the sweeper's end";

  const auto mine = a->create_match(a_match());
  a->append_events(mine, part(0, "match_started"));
  a->mark_match(mine, "stopped");
  a->append_events(mine, part(1, "match_over"));  // after the writes queued before it
  EXPECT_EQ(b->last_event_seq(mine), 1) << "A's own match's parts not stored";
  b->append_events(mine, part(2, "match_over"), Store::Appender::kSweeper);
  EXPECT_EQ(b->last_event_seq(mine), 1) << "a sweeper's part in a match no sweep ended";
}

// A sweep never waits for a row another session holds (issue 20): a match row of an expired
// server locked by another transaction (here an administrator's FOR NO KEY UPDATE, as
// lock_match_row takes it: a dying server's lost COMMIT waiting for a synchronous standby, a long
// transaction) is left by the sweep, which marks the expired server's other rows; the sweeping
// server's heartbeat goes on renewing its lease and its writes are made (the writer is not stuck
// behind the sweep); the row is logged once, not at every heartbeat; once the lock is released a
// later sweep marks it, and each match is reported once.
TEST_F(PostgresStore, ASweepLeavesARowAnotherTransactionHoldsAndMarksItOnceReleased) {
  using std::chrono::milliseconds;
  pingpong::testing::LogCapture log;  // before the stores, whose threads log
  std::mutex reported_mutex;
  std::vector<std::int64_t> reported;
  // A, which does not sweep, alive until kT0 + 2 s (its clock stands still at kT0).
  auto a = Store::open_target(url_, at(kT0, milliseconds(2000), false));
  const auto held = a->create_match(a_match());
  const auto free = a->create_match(a_match());
  TrainingInfo t;
  t.drill_name = "one";
  t.strategy = "corner";
  const auto session = a->create_training_session(t);
  // Declared after the stores: destroyed first, so a failed assertion releases the row before a
  // store's destructor waits for its writer.
  auto lock = admin();
  lock->begin();
  {
    database::Statement q(*lock, "SELECT id FROM matches WHERE id = ? FOR NO KEY UPDATE");
    q.bind(1, held);
    ASSERT_TRUE(q.step());
  }
  // B, whose clock runs from kT0: A's lease expires for it 2 s from now, and B sweeps at each of
  // its heartbeats (every second). A lease of 3 s, not shorter: a heartbeat late by more than the
  // lease less a third (a loaded machine, the sanitizers) would have B's last sweep judge B's own
  // lease expired and mark its own match.
  auto b = Store::open_target(url_, running_from(milliseconds(0), milliseconds(3000)));
  b->on_leases_expired([&](const std::vector<std::int64_t>& ids) {
    std::lock_guard guard(reported_mutex);
    reported.insert(reported.end(), ids.begin(), ids.end());
  });
  const bool swept = eventually([&] { return b->match_status(free) == "aborted"; });
  if (!swept) lock->rollback();  // the sweep waits for the row: let it end before B's destructor
  ASSERT_TRUE(swept) << "B's sweep did not mark the free match while the other was held";
  EXPECT_EQ(get_training_session_json(*b, session)["status"], "aborted");
  EXPECT_EQ(b->match_status(held), "running") << "a held row marked";
  // Three renewals more of B's lease, each followed by a sweep that finds the row still held.
  for (int i = 0; i < 3; ++i) {
    const std::string before = expires_at(b->server_id());
    EXPECT_TRUE(eventually([&] { return expires_at(b->server_id()) > before; }))
        << "B's heartbeat no longer renews its lease";
  }
  const auto mine = promptly([&] { return b->create_match(a_match()); }, *lock);
  EXPECT_EQ(b->match_status(mine), "running");
  EXPECT_EQ(b->match_status(held), "running");
  EXPECT_EQ(log.count("still held by another transaction"), 1u) << "logged once, not at each sweep";

  lock->rollback();
  EXPECT_TRUE(eventually([&] { return b->match_status(held) == "aborted"; }))
      << "the released row was not marked by a later sweep";
  EXPECT_TRUE(eventually([&] {
    std::lock_guard guard(reported_mutex);
    return reported.size() >= 2;
  }));
  b->on_leases_expired({});
  std::sort(reported.begin(), reported.end());
  EXPECT_EQ(reported, (std::vector<std::int64_t>{held, free})) << "each match reported once";
  EXPECT_EQ(b->sweep_expired_leases(), 0);
}

// The expired server's own row held (its heartbeat's UPDATE whose COMMIT never ends, here an
// administrator's FOR NO KEY UPDATE): a server that starts then sweeps at its open without
// waiting for it, marks the expired server's match (it needs no row in `servers` to be found:
// a server_id that names no live server is expired), and a later sweep forgets that server once
// its row is free.
TEST_F(PostgresStore, ASweepLeavesAServersRowAnotherTransactionHoldsAndForgetsItLater) {
  using std::chrono::milliseconds;
  auto a = Store::open_target(url_, at(kT0, milliseconds(60000), false));
  const auto id = a->create_match(a_match());
  auto lock = admin();
  lock->begin();
  {
    database::Statement q(*lock, "SELECT id FROM servers WHERE id = ? FOR NO KEY UPDATE");
    q.bind(1, a->server_id());
    ASSERT_TRUE(q.step());
  }
  auto c = promptly(
      [&] {
        return Store::open_target(url_, at(kT0 + std::chrono::minutes(2), milliseconds(60000)));
      },
      *lock);
  EXPECT_EQ(c->aborted_at_open(), 1);
  EXPECT_EQ(c->match_status(id), "aborted");
  EXPECT_NE(expires_at(a->server_id()), "") << "a held row deleted";
  lock->rollback();
  EXPECT_EQ(c->sweep_expired_leases(), 0);
  EXPECT_EQ(expires_at(a->server_id()), "") << "the expired server not forgotten once free";
}

// A table another session locks (an operator's LOCK TABLE, ALTER TABLE, VACUUM FULL: no row to
// skip): the sweep's lock_timeout gives up on it, and the server opens and goes on, the failure
// logged once; once the table is free the next sweep marks the match.
TEST_F(PostgresStore, ASweepGivesUpOnATableAnotherTransactionLocksAndTheNextOneMarks) {
  using std::chrono::milliseconds;
  pingpong::testing::LogCapture log;
  auto a = Store::open_target(url_, at(kT0, milliseconds(60000), false));
  const auto id = a->create_match(a_match());
  auto lock = admin();
  lock->begin();
  lock->exec("LOCK TABLE matches IN SHARE MODE");
  // C's clock runs from two minutes later; its heartbeat every 100 ms, each with a sweep.
  auto c = promptly(
      [&] {
        return Store::open_target(url_, running_from(std::chrono::minutes(2), milliseconds(300)));
      },
      *lock);
  EXPECT_EQ(c->aborted_at_open(), 0);
  EXPECT_EQ(c->match_status(id), "running");
  for (int i = 0; i < 3; ++i) {  // three renewals, each followed by a sweep that gives up
    const std::string before = expires_at(c->server_id());
    EXPECT_TRUE(eventually([&] { return expires_at(c->server_id()) > before; }))
        << "C's heartbeat no longer renews its lease";
  }
  EXPECT_EQ(c->match_status(id), "running");
  EXPECT_EQ(log.count("the sweep of expired leases failed"), 1u) << "logged once, not each time";
  EXPECT_EQ(log.count("the heartbeat failed"), 0u) << "the heartbeat itself was renewed";
  lock->rollback();
  EXPECT_TRUE(eventually([&] { return c->match_status(id) == "aborted"; }));
  EXPECT_TRUE(
      eventually([&] { return log.count("the sweep of expired leases works again") == 1; }));
}

// Two servers sweeping at once (their locking reads skip what the other holds): each expired row
// is marked by exactly one of them, and each match reported once, whoever marked it.
TEST_F(PostgresStore, TwoServersSweepingAtOnceMarkEachRowOnce) {
  using std::chrono::milliseconds;
  pingpong::testing::LogCapture log;
  // Leases of 10 minutes: no heartbeat of B's or C's (each with a sweep) falls inside a round.
  const auto later = at(kT0 + std::chrono::minutes(2), std::chrono::minutes(10));
  auto b = Store::open_target(url_, later);
  auto c = Store::open_target(url_, later);
  auto a = Store::open_target(url_, at(kT0, milliseconds(60000), false));  // expired for B and C
  std::mutex reported_mutex;
  std::vector<std::int64_t> reported;
  auto report = [&](const std::vector<std::int64_t>& ids) {
    std::lock_guard guard(reported_mutex);
    reported.insert(reported.end(), ids.begin(), ids.end());
  };
  b->on_leases_expired(report);
  c->on_leases_expired(report);
  std::vector<std::int64_t> created;
  int marked = 0;
  TrainingInfo t;
  t.drill_name = "one";
  t.strategy = "corner";
  for (int round = 0; round < 5; ++round) {
    for (int i = 0; i < 20; ++i) created.push_back(a->create_match(a_match()));
    for (int i = 0; i < 5; ++i) a->create_training_session(t);
    std::promise<void> go;
    std::shared_future<void> started = go.get_future().share();
    auto sweep = [started](Store* s) {
      started.wait();
      return s->sweep_expired_leases();
    };
    auto by_b = std::async(std::launch::async, sweep, b.get());
    auto by_c = std::async(std::launch::async, sweep, c.get());
    go.set_value();
    const int n = by_b.get() + by_c.get();
    EXPECT_EQ(n, 25) << "round " << round;
    marked += n;
  }
  b->on_leases_expired({});
  c->on_leases_expired({});
  EXPECT_EQ(marked, 125);
  EXPECT_EQ(b->count_matches("running"), 0);
  std::sort(reported.begin(), reported.end());
  EXPECT_EQ(reported, created) << "a match reported twice, or not at all";
  // A row the other sweep held for a moment is no row held for long: not logged as one.
  EXPECT_EQ(log.count("still held by another transaction"), 0u);
}

}  // namespace
}  // namespace pingpong::store
