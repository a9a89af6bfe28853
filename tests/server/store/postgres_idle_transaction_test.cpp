// The store's PostgreSQL sessions end a transaction left idle (issue 20): each connection sets
// idle_in_transaction_session_timeout (postgres.hpp, idle_transaction_timeout: 3 times the answer
// wait, at least 5 s; 30 s by default) unless the server, the database, the role or the URL set
// it. The gap it closes: a rally's statement lost on a path that goes silent (a proxy that
// acknowledges and answers nothing) is freed by the answer watchdog and replayed on a new
// connection, but the old session, whose client socket the database never sees close, stays idle
// in the rally's transaction, holding its row locks: without the timeout the replay waits for them
// for as long as the silent path holds that session (in this test: for ever). Through
// tests/support/blackhole_proxy.hpp, whose silence_open_connections() silences the connections
// open at the time and forwards new ones. Also: the value in effect on a connection the store
// opens (at most INT_MAX ms), a value set elsewhere kept (one of 0 warned of), a live session ended
// by the timeout (FATAL 25P03) a lost connection like any other, never taken for a committed write,
// and the stats' snapshot, idle between its statements for longer than a short timeout, answered.
#include <gtest/gtest.h>

#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "server/store/database/connection.hpp"
#include "server/store/database/postgres.hpp"
#include "server/store/match_writer.hpp"
#include "server/store/store.hpp"
#include "tests/support/blackhole_proxy.hpp"
#include "tests/support/log_capture.hpp"
#include "tests/support/postgres_server.hpp"

// As postgres_network_test: libpqxx 6.4 leaks a libpq result when a connection is lost while a
// prepared statement runs, which this test does on purpose.
extern "C" const char* __lsan_default_suppressions() { return "leak:PQmakeEmptyPGresult\n"; }

namespace pingpong::store {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

// The proxy URL's timeouts, and the idle timeout they give: 3 × 2000 ms.
constexpr seconds kConnectTimeout{2};
constexpr milliseconds kUserTimeout{2000};
constexpr milliseconds kIdleTimeout{6000};
// Slack for the machine (a loaded CI runner, the sanitizers) on top of each bound.
constexpr seconds kSlack{4};

class PostgresIdleTransaction : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = std::make_unique<pingpong::testing::PostgresServer>(); }
  static void TearDownTestSuite() { server_.reset(); }
  void SetUp() override {
    ASSERT_NE(server_, nullptr) << "the throw-away PostgreSQL could not be set up";
    ASSERT_TRUE(server_->available()) << server_->why_not();
    static int n = 0;
    name_ = "idle_" + std::to_string(++n);
    server_->create_database(name_);
    proxy_ = std::make_unique<pingpong::testing::BlackholeProxy>(server_->socket_path());
  }
  // The test's database through the proxy, with the timeouts above.
  std::string proxied() const {
    return "postgresql://pingpong@127.0.0.1:" + std::to_string(proxy_->port()) + "/" + name_ +
           "?connect_timeout=" + std::to_string(kConnectTimeout.count()) +
           "&tcp_user_timeout=" + std::to_string(kUserTimeout.count());
  }
  // Straight to the socket, `extra` appended to the URL's query.
  std::string direct(const std::string& extra = "") const { return server_->url(name_) + extra; }
  std::int64_t count(const std::string& sql) const {
    return database::query_int(*database::open_postgres(direct()), sql);
  }
  static std::string setting(database::Connection& c, const std::string& name) {
    database::Statement q(c, "SELECT current_setting('" + name + "')");
    return q.step() ? q.column(0).as_text() : std::string();
  }
  static StoreOptions options() {
    StoreOptions o;
    o.sweep = false;
    o.lease = seconds(60);        // no heartbeat during the test
    o.outage_wait = seconds(10);  // the replay's new connection is made at once
    return o;
  }
  static MatchInfo info() {
    MatchInfo i;
    i.strategy = "random";
    i.opponent = "beginner";
    return i;
  }
  // Rally `r` of the writer's match, its two envelopes in the stream from `seq` on.
  static void rally(MatchWriter& w, EventBuffer& events, int r, std::int64_t& seq) {
    w.on_rally_started(r, match::Player::kRobot);
    for (const char* type : {"rally_started", "point"}) {
      events.append(seq,
                    "{\"type\":\"" + std::string(type) + "\",\"seq\":" + std::to_string(seq) + "}");
      ++seq;
    }
    match::PointEvent p;
    p.rally_index = r;
    p.winner = match::Player::kRobot;
    p.reason_text = "net";
    p.score = {r + 1, 0};
    w.on_point(p);
  }
  // Waits up to `bound` for `sql` (a count) to reach `want`.
  bool eventually(const std::string& sql, std::int64_t want, Clock::duration bound) const {
    for (const auto end = Clock::now() + bound; Clock::now() < end;) {
      if (count(sql) == want) return true;
      std::this_thread::sleep_for(milliseconds(50));
    }
    return count(sql) == want;
  }
  // Waits up to 10 s for the session of `pid` to end (gone from pg_stat_activity).
  bool ended(std::int64_t pid) const {
    return eventually("SELECT count(*) FROM pg_stat_activity WHERE pid = " + std::to_string(pid), 0,
                      seconds(10));
  }

  static std::unique_ptr<pingpong::testing::PostgresServer> server_;
  std::unique_ptr<pingpong::testing::BlackholeProxy> proxy_;
  std::string name_;
};
std::unique_ptr<pingpong::testing::PostgresServer> PostgresIdleTransaction::server_;

TEST(IdleTransactionTimeout, IsThreeAnswerWaitsAtLeastFiveSecondsAndThirtyWithoutAWait) {
  using database::idle_transaction_timeout;
  EXPECT_EQ(idle_transaction_timeout("postgresql://u@h/d?tcp_user_timeout=10000"), seconds(30));
  EXPECT_EQ(idle_transaction_timeout("postgresql://u@h/d?tcp_user_timeout=2000"), seconds(6));
  EXPECT_EQ(idle_transaction_timeout("postgresql://u@h/d?tcp_user_timeout=1000"), seconds(5));
  EXPECT_EQ(idle_transaction_timeout("postgresql://u@h/d?tcp_user_timeout=0"), seconds(30));
  EXPECT_EQ(idle_transaction_timeout(database::with_connection_defaults("postgresql://u@h/d")),
            seconds(30));
  // The setting is an int of ms: 3 × 715,827,882 is INT_MAX - 1, one more ms would overflow it.
  EXPECT_EQ(idle_transaction_timeout("postgresql://u@h/d?tcp_user_timeout=715827882"),
            milliseconds(2147483646));
  EXPECT_EQ(idle_transaction_timeout("postgresql://u@h/d?tcp_user_timeout=715827883"),
            milliseconds(INT_MAX));
  EXPECT_EQ(idle_transaction_timeout("postgresql://u@h/d?tcp_user_timeout=2147483647"),
            milliseconds(INT_MAX));
}

// What a connection the store opens (open_postgres: its writer's, its readers', its listener's)
// has in effect: the timeout from its URL's tcp_user_timeout; statement_timeout untouched (a long
// statement the database runs is legitimate); a value the URL's options or the database's
// settings give kept, 0 included.
TEST_F(PostgresIdleTransaction, TheStoresConnectionsHaveTheTimeoutUnlessSetElsewhere) {
  auto proxied_connection = database::open_postgres(proxied());
  EXPECT_EQ(setting(*proxied_connection, "idle_in_transaction_session_timeout"), "6s");
  EXPECT_EQ(setting(*proxied_connection, "statement_timeout"), "0");
  EXPECT_EQ(setting(*database::open_postgres(direct()), "idle_in_transaction_session_timeout"),
            "30s")
      << "the defaults' tcp_user_timeout=10000";
  EXPECT_EQ(setting(*database::open_postgres(direct("&tcp_user_timeout=0")),
                    "idle_in_transaction_session_timeout"),
            "30s");
  EXPECT_EQ(setting(*database::open_postgres(
                        direct("&options=-c%20idle_in_transaction_session_timeout%3D0")),
                    "idle_in_transaction_session_timeout"),
            "0")
      << "the URL's options";
  EXPECT_EQ(setting(*database::open_postgres(
                        direct("&options=-c%20idle_in_transaction_session_timeout%3D90s")),
                    "idle_in_transaction_session_timeout"),
            "90s");
  // 3 × tcp_user_timeout past INT_MAX ms (set_config would refuse it, and the connection with it):
  // the setting's largest value.
  std::unique_ptr<database::Connection> huge;
  ASSERT_NO_THROW(huge = database::open_postgres(direct("&tcp_user_timeout=715827883")));
  EXPECT_EQ(setting(*huge, "idle_in_transaction_session_timeout"), "2147483647ms");
  database::open_postgres(direct())->exec("ALTER DATABASE " + name_ +
                                          " SET idle_in_transaction_session_timeout = '2min'");
  EXPECT_EQ(setting(*database::open_postgres(direct()), "idle_in_transaction_session_timeout"),
            "2min")
      << "ALTER DATABASE … SET";
}

// A timeout turned off where the store leaves it alone (the database's settings here; the server's
// configuration file or a role alike) is said once per URL, naming where it was set: the store's
// connections to that database are opened again after every loss. One the URL turns off is said
// too; a value set elsewhere that is not 0, and the store's own, are not.
TEST_F(PostgresIdleTransaction, ATimeoutTurnedOffElsewhereIsWarnedOfOncePerURL) {
  const std::string phrase = "idle_in_transaction_session_timeout is 0 (off)";
  {
    pingpong::testing::LogCapture log;
    database::open_postgres(direct());
    database::open_postgres(direct("&options=-c%20idle_in_transaction_session_timeout%3D90s"));
    EXPECT_EQ(log.count(phrase), 0u) << "the store's own value, and 90 s set by the URL";
  }
  database::open_postgres(direct())->exec("ALTER DATABASE " + name_ +
                                          " SET idle_in_transaction_session_timeout = 0");
  {
    pingpong::testing::LogCapture log;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(setting(*database::open_postgres(direct("&application_name=off_by_database")),
                        "idle_in_transaction_session_timeout"),
                "0")
          << "kept";
    }
    EXPECT_EQ(log.count(phrase), 1u) << "once for the URL, however often it connects";
    EXPECT_EQ(log.count("set by its database"), 1u) << "naming where it was set";
    database::open_postgres(direct(
        "&application_name=off_by_url&options=-c%20idle_in_transaction_session_timeout%3D0"));
    EXPECT_EQ(log.count(phrase), 2u) << "another URL";
    EXPECT_EQ(log.count("set by its client"), 1u) << "the URL's options";
  }
}

// The query that sets the timeout names the catalog's pg_settings and set_config by their
// schema: a search_path (here the URL's) that puts a schema with a pg_settings of its own first,
// which says the timeout is 0 and set by the configuration file, neither keeps the store from
// setting its own nor has it warn of a 0 that is not there.
TEST_F(PostgresIdleTransaction, ASearchPathThatShadowsTheCatalogDoesNotMisleadTheTimeout) {
  auto control = database::open_postgres(direct());
  control->exec("CREATE SCHEMA shadow");
  control->exec(
      "CREATE VIEW shadow.pg_settings AS SELECT 'idle_in_transaction_session_timeout'::text AS "
      "name, '0'::text AS setting, 'configuration file'::text AS source");
  const std::string shadowed = direct("&options=-c%20search_path%3Dshadow%2Cpg_catalog");
  pingpong::testing::LogCapture log;
  auto c = database::open_postgres(shadowed);
  {
    database::Statement q(*c, "SELECT count(*) FROM pg_settings");
    ASSERT_TRUE(q.step());
    ASSERT_EQ(q.column(0).as_int64(), 1) << "the URL's search_path not in effect";
  }
  EXPECT_EQ(setting(*c, "idle_in_transaction_session_timeout"), "30s")
      << "the store's own value, as without the shadowing view";
  EXPECT_EQ(log.count("idle_in_transaction_session_timeout is 0 (off)"), 0u);
}

// The gap: a rally's UPDATE of its match waits, on the server, for a row lock a session of the
// test's holds; meanwhile the path of the store's connections goes silent (new connections get
// through). The lock released, the rally's transaction has its rally inserted and its match
// updated, and its answer goes nowhere: the session is idle in that transaction. The watchdog
// frees the statement (no answer for the wait; the check, on a new connection, finds the session
// idle), the writer replays the rally on a new connection, and the replay waits for the old
// session's locks, which only its end releases: the timeout ends it kIdleTimeout after it went
// idle, and the rally is written, once. Without the timeout the old session stays as long as the
// silent path holds it, and the replay with it: the test fails at its bound, then ends the old
// session itself so that the rally's thread ends.
TEST_F(PostgresIdleTransaction, ARallyReplayedPastAnOldSessionLeftIdleInItsTransactionIsWritten) {
  auto s = Store::open_target(proxied(), options());
  const auto id = s->create_match(info());
  const std::string match = std::to_string(id);
  EventBuffer events;
  auto w = s->match_writer(id, &events);
  std::int64_t seq = 0;
  rally(*w, events, 0, seq);
  auto blocker = database::open_postgres(direct());
  blocker->begin();
  ASSERT_EQ(database::query_int(
                *blocker, "SELECT id FROM matches WHERE id = " + match + " FOR NO KEY UPDATE"),
            id);
  auto done = std::async(std::launch::async, [&] { rally(*w, events, 1, seq); });
  const std::string waiting =
      "SELECT count(*) FROM pg_stat_activity WHERE datname = current_database() AND "
      "wait_event_type = 'Lock'";
  const bool blocked = eventually(waiting, 1, seconds(10));
  proxy_->silence_open_connections();
  const auto silent = Clock::now();
  blocker->commit();  // the rally's UPDATE goes on, on the server, and its answer goes nowhere
  EXPECT_TRUE(blocked) << "the rally's UPDATE never waited for the test's lock";
  const auto bound = kIdleTimeout + kUserTimeout + 2 * kConnectTimeout + kSlack;
  if (done.wait_for(bound) != std::future_status::ready) {
    ADD_FAILURE() << "the replayed rally still waits "
                  << std::chrono::duration_cast<milliseconds>(bound).count()
                  << " ms after the path went silent: the old session, idle in its transaction, "
                     "still holds its locks";
    count(
        "SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity WHERE datname = "
        "current_database() AND state = 'idle in transaction'");
    if (done.wait_for(seconds(30)) != std::future_status::ready) {
      std::fprintf(stderr, "FAILED: the rally still waits 30 s after the old session ended\n");
      std::_Exit(EXIT_FAILURE);
    }
  }
  const auto took = Clock::now() - silent;
  EXPECT_NO_THROW(done.get()) << "the rally, replayed";
  // It could not commit before the old session ended: it did wait for it.
  EXPECT_GE(took, kIdleTimeout - milliseconds(100));
  EXPECT_EQ(count("SELECT count(*) FROM pg_stat_activity WHERE datname = current_database() AND "
                  "state LIKE 'idle in transaction%'"),
            0);
  EXPECT_NO_THROW(rally(*w, events, 2, seq)) << "the next rally";
  EXPECT_NO_THROW(s->flush());
  const std::string mine = " WHERE match_id = " + match;
  // A second copy of a row would be refused (UNIQUE (match_id, idx), match_events' primary key):
  // these check that none is missing, and that the match's running total counted each once.
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine + " AND idx IN (0, 1, 2)"), 3)
      << "rallies 0, 1 (the one replayed) and 2 all written";
  EXPECT_EQ(count("SELECT rallies FROM matches WHERE id = " + match), 3)
      << "the match's count of rallies, the replayed rally's update applied once";
  EXPECT_EQ(count("SELECT count(*) FROM match_events" + mine), 3)
      << "each rally's envelopes stored (one part a rally)";
}

// A live session the timeout ends (FATAL 25P03: the client stalled inside a transaction) is a
// lost connection: the next statement fails as ConnectionLost, not in doubt (nothing of the
// transaction was committed: the store's writer replays it on a new connection), and a COMMIT
// sent then is in doubt, as any COMMIT whose answer is lost (the writer looks the write up by its
// natural key before writing it again). Never an Error taken for a failed statement, nor a
// success.
TEST_F(PostgresIdleTransaction, ALiveSessionTheTimeoutEndsIsALostConnection) {
  const std::string short_timeout = "&options=-c%20idle_in_transaction_session_timeout%3D500";
  for (const bool committing : {false, true}) {
    SCOPED_TRACE(committing ? "COMMIT" : "a statement");
    auto c = database::open_postgres(direct(short_timeout));
    c->exec("CREATE TABLE IF NOT EXISTS t (v INTEGER)");
    const auto pid = database::query_int(*c, "SELECT pg_backend_pid()");
    c->begin();
    c->exec("INSERT INTO t (v) VALUES (1)");
    ASSERT_TRUE(ended(pid)) << "the session outlived its 500 ms timeout by 10 s";
    try {
      if (committing) {
        c->commit();
      } else {
        database::query_int(*c, "SELECT 2");
      }
      ADD_FAILURE() << "the session ended by the timeout answered";
    } catch (const database::ConnectionLost& e) {
      EXPECT_EQ(e.in_doubt(), committing) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a lost connection: " << e.what();
    }
    EXPECT_TRUE(c->broken());
    EXPECT_FALSE(c->alive());
  }
  EXPECT_EQ(count("SELECT count(*) FROM t"), 0) << "nothing of the ended transactions";
}

// Found before anything is sent: a connection whose session the timeout ended while the client
// held it idle is not alive(), so the writer replaces it before its next write.
TEST_F(PostgresIdleTransaction, ASessionEndedWhileItsClientWaitedIsNotAlive) {
  auto c =
      database::open_postgres(direct("&options=-c%20idle_in_transaction_session_timeout%3D500"));
  const auto pid = database::query_int(*c, "SELECT pg_backend_pid()");
  c->begin();
  ASSERT_TRUE(ended(pid)) << "the session outlived its 500 ms timeout by 10 s";
  // The session leaves pg_stat_activity a moment before its process exits and closes its socket
  // (the client may read the FATAL before the end of the stream): alive() asked again until then.
  for (const auto end = Clock::now() + seconds(10); c->alive() && Clock::now() < end;) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_FALSE(c->alive()) << "still alive() 10 s after its session ended";
}

// The stats' REPEATABLE READ snapshot reads every strike of its range between its statements
// (once per grouping: by strategy, by opponent): on a large history its session is idle in the
// transaction for longer than the timeout, which would end it (every /api/stats a lost connection)
// did the snapshot not turn it off for itself (store_stats.cpp). Here kStrikes strikes and a
// timeout of 50 ms (the store's URL's options; its other transactions idle for well under 1 ms
// between statements), against about 250 ms to read them once on a quiet machine: the stats are
// answered, whole, and again, and no session is left idle in a transaction.
TEST_F(PostgresIdleTransaction, StatsOverALargeHistoryOutlastAShortTimeout) {
  constexpr int kRallies = 1000;
  constexpr int kPerRally = 300;
  constexpr std::int64_t kStrikes = std::int64_t{kRallies} * kPerRally;
  {
    auto writer = Store::open_target(direct(), options());
    writer->create_match(info());
    writer->flush();
  }
  auto c = database::open_postgres(direct());
  const std::string last_rally = std::to_string(kRallies - 1);
  const std::string last_strike = std::to_string(kPerRally - 1);
  // The match's (the database's only one) rallies, each kPerRally executed returns that landed on
  // the opponent's half, the k-th's error k mm.
  c->exec(
      "INSERT INTO rallies (match_id, idx, game, server, winner, reason, score_robot, "
      "score_opponent, strategy) SELECT (SELECT id FROM matches), i, 0, 'robot', 'robot', "
      "'net', 0, 0, 'random' FROM generate_series(0, " +
      last_rally + ") AS i");
  c->exec(
      "INSERT INTO strikes (rally_id, idx, serve, observed, truth, lead_time, target_x, "
      "target_y, objectives, feasible, t, vx, vy, vz, world_x, world_y, error, evaluations, "
      "plan_time, replanned, executed, on_opponent_half) SELECT r.id, k, 0, '{}', '{}', 0, 0, "
      "0, '[]', 1, 0, 0, 0, 0, 0.5, 0.1, k * 0.001, 1, 0, 0, 1, 1 FROM rallies r, "
      "generate_series(0, " +
      last_strike + ") AS k");
  ASSERT_EQ(count("SELECT count(*) FROM strikes"), kStrikes);
  auto s = Store::open_target(direct("&options=-c%20idle_in_transaction_session_timeout%3D50"),
                              options());
  StatsRecords stats;
  ASSERT_NO_THROW(stats = s->stats()) << "the stats' session, idle in its snapshot, was ended";
  for (const auto* group : {&stats.by_strategy, &stats.by_opponent}) {
    ASSERT_TRUE(group->has_value());
    ASSERT_EQ((*group)->size(), 1U);
    const StatsRecord& r = (**group)[0];
    SCOPED_TRACE(r.key);
    EXPECT_EQ(r.matches, 1);
    std::int64_t heat = 0;
    for (const auto& row : r.heat) {
      for (const int n : row) heat += n;
    }
    EXPECT_EQ(heat, kStrikes) << "every strike read";
    ASSERT_TRUE(r.median_landing_error.has_value());
    EXPECT_NEAR(*r.median_landing_error, 0.001 * (kPerRally - 1) / 2.0, 1e-9);
    ASSERT_EQ(r.rally_length_histogram.size(), 1U);
    EXPECT_EQ(r.rally_length_histogram[0], std::make_pair(kPerRally, kRallies));
  }
  EXPECT_EQ((*stats.by_strategy)[0].robot_strikes, kStrikes);
  EXPECT_EQ(count("SELECT count(*) FROM pg_stat_activity WHERE datname = current_database() AND "
                  "state LIKE 'idle in transaction%'"),
            0)
      << "the snapshot ended with the stats";
  EXPECT_NO_THROW(s->stats()) << "the stats again";
}

// migrate-db's copy between two PostgreSQL databases idles on each side while the other works
// (the source's snapshot while the target inserts a table, the target's transaction while the
// source reads one): it turns the timeout off in both. Here both stores' sessions have a timeout
// of 1 s (their URLs' options), and each side is held up for longer by a lock of the test's (the
// source's rallies: its SELECT waits, the target idles; then the target's match_events: its
// INSERT waits, the source idles): the copy still succeeds, whole.
TEST_F(PostgresIdleTransaction, ACopyBetweenTwoDatabasesOutlastsAShortTimeout) {
  const std::string short_timeout = "&options=-c%20idle_in_transaction_session_timeout%3D1000";
  const std::string to = name_ + "_to";
  server_->create_database(to);
  const std::string to_url = server_->url(to);
  auto source = Store::open_target(direct(short_timeout), options());
  auto target = Store::open_target(to_url + short_timeout, options());
  const auto id = source->create_match(info());
  {
    EventBuffer events;
    auto w = source->match_writer(id, &events);
    std::int64_t seq = 0;
    for (int r = 0; r < 3; ++r) rally(*w, events, r, seq);
  }
  source->flush();
  const auto hold = [](const std::string& url, const char* table, milliseconds for_) {
    auto c = database::open_postgres(url);
    c->begin();
    c->exec(std::string("LOCK TABLE ") + table + " IN ACCESS EXCLUSIVE MODE");
    return std::async(std::launch::async, [c = std::move(c), for_]() mutable {
      std::this_thread::sleep_for(for_);
      c->commit();
    });
  };
  auto source_held = hold(direct(), "rallies", milliseconds(2500));
  auto target_held = hold(to_url, "match_events", milliseconds(5000));
  std::vector<std::pair<std::string, std::int64_t>> copied;
  EXPECT_NO_THROW(copied = source->copy_history_into(*target));
  source_held.get();
  target_held.get();
  std::int64_t rallies = -1, parts = -1;
  for (const auto& [table, rows] : copied) {
    if (table == "rallies") rallies = rows;
    if (table == "match_events") parts = rows;
  }
  EXPECT_EQ(rallies, 3);
  EXPECT_EQ(parts, 3);
  EXPECT_EQ(database::query_int(*database::open_postgres(to_url), "SELECT count(*) FROM rallies"),
            3);
}

}  // namespace
}  // namespace pingpong::store
