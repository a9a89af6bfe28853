// A store on PostgreSQL behind a network that goes silent (issue 20): the store reaches the
// throw-away server (tests/support/postgres_server.hpp) through a TCP proxy
// (tests/support/blackhole_proxy.hpp) that the test switches to a blackhole: the connections stay
// open, no byte goes through either way, and new ones are accepted but never answered. The URL
// sets short timeouts (connect_timeout=2, tcp_user_timeout=3000, libpq's names), so a read on a
// pooled connection, a rally and a new connection made meanwhile fail as the database being
// unavailable within a bound those timeouts give, never hang (without connect_timeout too: the
// watchdog's check has a deadline of its own); once the proxy forwards again, the next read and
// the next rally succeed. Long statements the database runs (tracked or not) outlast the answer
// wait: the watchdog does not take them for a silent path. A listener idle on the silent path
// finds it dead by its probe.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <string>

#include "server/store/database/connection.hpp"
#include "server/store/database/postgres.hpp"
#include "server/store/match_writer.hpp"
#include "server/store/store.hpp"
#include "tests/support/blackhole_proxy.hpp"
#include "tests/support/postgres_server.hpp"

// As postgres_restart_test: libpqxx 6.4 leaks a libpq result when a connection is lost while a
// prepared statement runs, which this test does on purpose.
extern "C" const char* __lsan_default_suppressions() { return "leak:PQmakeEmptyPGresult\n"; }

namespace pingpong::store {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

// The URL's timeouts.
constexpr seconds kConnectTimeout{2};
constexpr milliseconds kUserTimeout{3000};
// Slack for the machine (a loaded CI runner, the sanitizers) on top of each bound.
constexpr seconds kSlack{3};

class PostgresNetwork : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = std::make_unique<pingpong::testing::PostgresServer>(); }
  static void TearDownTestSuite() { server_.reset(); }
  void SetUp() override {
    ASSERT_NE(server_, nullptr) << "the throw-away PostgreSQL could not be set up";
    ASSERT_TRUE(server_->available()) << server_->why_not();
    static int n = 0;
    name_ = "network_" + std::to_string(++n);
    server_->create_database(name_);
    proxy_ = std::make_unique<pingpong::testing::BlackholeProxy>(server_->socket_path());
    url_ = url(kConnectTimeout, kUserTimeout);
  }
  // The test's database through the proxy, with these timeouts.
  std::string url(seconds connect_timeout, milliseconds user_timeout) const {
    return "postgresql://pingpong@127.0.0.1:" + std::to_string(proxy_->port()) + "/" + name_ +
           "?connect_timeout=" + std::to_string(connect_timeout.count()) +
           "&tcp_user_timeout=" + std::to_string(user_timeout.count());
  }
  void TearDown() override {
    if (proxy_) proxy_->blackhole(false);
  }
  static StoreOptions options() {
    StoreOptions o;
    o.sweep = false;
    o.lease = seconds(60);       // no heartbeat while the network is silent
    o.outage_wait = seconds(0);  // a write fails at the first connection attempt that fails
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
  std::int64_t count(const std::string& sql) const {  // through the socket, not the proxy
    return database::query_int(*database::open_postgres(server_->url(name_)), sql);
  }
  // Runs `f` (which must throw) on a thread of its own while the proxy is a blackhole, and
  // answers its error's message and how long it took; a failure when it has not ended within
  // `bound` (the proxy then forwards again, so that it ends) or did not throw `E`.
  template <class E, class F>
  std::string fails_within(F f, Clock::duration bound, Clock::duration* took) {
    proxy_->blackhole(true);
    const auto start = Clock::now();
    auto done = std::async(std::launch::async, [f] {
      try {
        f();
      } catch (const E& e) {
        return std::string(e.what());
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not the expected error: " << e.what();
        return std::string();
      }
      ADD_FAILURE() << "it succeeded while the network was silent";
      return std::string();
    });
    if (done.wait_for(bound) != std::future_status::ready) {
      ADD_FAILURE() << "still waiting after "
                    << std::chrono::duration_cast<milliseconds>(bound).count()
                    << " ms: it hangs on a silent network";
      proxy_->blackhole(false);
      // Forwarding again, it ends at once; if not, it never will: the test fails now rather
      // than at ctest's timeout (the thread still refers to the test's objects).
      if (done.wait_for(seconds(30)) != std::future_status::ready) {
        std::fprintf(stderr, "FAILED: still waiting 30 s after the network is back\n");
        std::_Exit(EXIT_FAILURE);
      }
    }
    const std::string what = done.get();
    *took = Clock::now() - start;
    proxy_->blackhole(false);
    return what;
  }

  static std::unique_ptr<pingpong::testing::PostgresServer> server_;
  std::unique_ptr<pingpong::testing::BlackholeProxy> proxy_;
  std::string name_;
  std::string url_;
};
std::unique_ptr<pingpong::testing::PostgresServer> PostgresNetwork::server_;

// A read on a connection of the pool (REST's): its statement gets no answer for tcp_user_timeout,
// then a second connection to check it cannot reach the database within connect_timeout: the
// connection is taken as lost, and the read is StoreUnavailable (REST: 503, Retry-After).
TEST_F(PostgresNetwork, AReadWhileTheNetworkIsSilentIsUnavailableWithinItsTimeoutsThenAnswers) {
  auto s = Store::open_target(url_, options());
  const auto id = s->create_match(info());
  ASSERT_EQ(s->match_status(id), "running");  // the pool holds an idle connection now
  Clock::duration took{};
  const std::string what = fails_within<StoreUnavailable>(
      [&] { s->match_status(id); }, kUserTimeout + kConnectTimeout + kSlack, &took);
  EXPECT_NE(what.find("lost"), std::string::npos) << what;
  EXPECT_GE(took, kUserTimeout) << "given up before tcp_user_timeout: " << what;
  EXPECT_EQ(s->match_status(id), "running") << "the read after the network is back";
  EXPECT_TRUE(s->healthy());
}

// A rally: the writer's statement gets no answer (as the read's), the connection is lost, and
// one attempt to connect again (outage_wait 0) gives up after connect_timeout: the rally fails
// saying the database is unavailable. Once the network is back the next rally is written on a
// new connection, and the failed one never was.
TEST_F(PostgresNetwork, ARallyWhileTheNetworkIsSilentFailsWithinItsTimeoutsAndTheNextIsWritten) {
  auto s = Store::open_target(url_, options());
  const auto id = s->create_match(info());
  EventBuffer events;
  auto w = s->match_writer(id, &events);
  std::int64_t seq = 0;
  rally(*w, events, 0, seq);
  Clock::duration took{};
  const std::string what = fails_within<StoreError>(
      [&] { rally(*w, events, 1, seq); }, kUserTimeout + 2 * kConnectTimeout + kSlack, &took);
  EXPECT_NE(what.find("rally 1"), std::string::npos) << what;
  EXPECT_NE(what.find("the database is unavailable"), std::string::npos) << what;
  EXPECT_GE(took, kUserTimeout) << what;
  EXPECT_NO_THROW(rally(*w, events, 2, seq)) << "the rally after the network is back";
  EXPECT_NO_THROW(s->flush());
  const std::string mine = " WHERE match_id = " + std::to_string(id);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine + " AND idx IN (0, 2)"), 2);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine), 2);
  EXPECT_EQ(count("SELECT rallies FROM matches WHERE id = " + std::to_string(id)), 2);
}

// A new connection while the network is silent (a store opening, the pool's first read) is
// accepted and never answered: it gives up after connect_timeout, StoreUnavailable naming the
// database; once the network is back a store opens.
TEST_F(PostgresNetwork, ANewConnectionWhileTheNetworkIsSilentGivesUpAfterConnectTimeout) {
  Store::open_target(url_, options());  // migrated
  const int before = proxy_->accepted();
  Clock::duration took{};
  const std::string what = fails_within<StoreUnavailable>(
      [&] { Store::open_target(url_, options()); }, kConnectTimeout + kSlack, &took);
  EXPECT_EQ(what.rfind(url_ + ": ", 0), 0u) << what;
  EXPECT_GT(proxy_->accepted(), before) << "the connection never reached the proxy";
  // libpq counts connect_timeout in whole seconds of the wall clock: up to 1 s early.
  EXPECT_GE(took, kConnectTimeout - seconds(1)) << what;
  EXPECT_NO_THROW(Store::open_target(url_, options()));
}

// A long statement the database is running is no silent path: with an answer wait of 2 s,
// `SELECT pg_sleep(5)` is checked (twice) and found running, and it succeeds. A watchdog that
// took every long statement for a lost connection fails here.
TEST_F(PostgresNetwork, ALongStatementTheDatabaseRunsOutlastsItsAnswerWait) {
  auto c = database::open_postgres(url(kConnectTimeout, milliseconds(2000)));
  const auto start = Clock::now();
  EXPECT_NO_THROW(c->exec("SELECT pg_sleep(5)"));
  EXPECT_GE(Clock::now() - start, seconds(5));
  EXPECT_FALSE(c->broken());
  EXPECT_EQ(database::query_int(*c, "SELECT 7"), 7) << "the connection after the long statement";
}

// With track_activities off, pg_stat_activity says 'disabled' of the session's state: that says
// nothing of whether it runs a statement, so its long statement is waited for (review finding 2:
// 'disabled' was counted as not running, and the statement killed). An answer wait of 2 s, as
// above: a check's budget is at most the wait, and 1 s through the proxy on a loaded machine may
// be too short for it, the healthy connection then ended as unreachable.
TEST_F(PostgresNetwork, ALongStatementOfASessionThatIsNotTrackedOutlastsItsAnswerWait) {
  auto c = database::open_postgres(url(kConnectTimeout, milliseconds(2000)));
  c->exec("SET track_activities = off");  // the test's role is a superuser
  EXPECT_NO_THROW(c->exec("SELECT pg_sleep(5)"));
  EXPECT_FALSE(c->broken());
}

// Without connect_timeout (0: libpq waits for ever), a check's connection on a silent path would
// never be made: the check gives up at its own cap (at most the answer wait), so the statement
// is still freed within its bound (review finding 1: PQconnectdb blocked the watchdog for ever).
TEST_F(PostgresNetwork, WithoutConnectTimeoutAStatementOnASilentPathIsStillFreed) {
  const milliseconds wait{2000};
  auto c = database::open_postgres(url(seconds(0), wait));
  ASSERT_EQ(database::query_int(*c, "SELECT 1"), 1);
  Clock::duration took{};
  const std::string what = fails_within<database::ConnectionLost>(
      [&] { database::query_int(*c, "SELECT 2"); }, wait + wait + kSlack, &took);
  EXPECT_NE(what.find("no answer for 2000 ms"), std::string::npos) << what;
  EXPECT_GE(took, wait) << what;
  EXPECT_TRUE(c->broken());
  // And the watchdog is free for the next one.
  auto d = database::open_postgres(url(seconds(0), wait));
  ASSERT_EQ(database::query_int(*d, "SELECT 1"), 1);
  const std::string again = fails_within<database::ConnectionLost>(
      [&] { database::query_int(*d, "SELECT 2"); }, wait + wait + kSlack, &took);
  EXPECT_NE(again.find("no answer for 2000 ms"), std::string::npos) << again;
}

// A listener (another server's notices, store_notices.cpp) idles between notifications, so no
// statement of its own meets a path gone silent, and the proxy's side of the TCP connection
// answers the keepalives: only its probe (a `SELECT 1` after 10 s without a notification, watched
// like any statement) finds the path dead. Its wait then fails within the probe's delay, the
// answer wait and the check's connect timeout, and a new listener hears what is sent after it.
TEST_F(PostgresNetwork, AListenerWhosePathGoesSilentFailsWithinItsProbeThenANewOneHears) {
  constexpr seconds kProbeAfter{10};  // database/postgres.cpp's PgListener::kProbeAfter
  auto notify = [&](const std::string& payload) {  // through the socket, not the proxy
    database::open_postgres(server_->url(name_))->exec("NOTIFY peers, '" + payload + "'");
  };
  auto heard = [](database::Listener& l, const std::string& payload) {
    const auto until = Clock::now() + seconds(10);
    while (Clock::now() < until) {
      for (const std::string& p : l.wait(milliseconds(200))) {
        if (p == payload) return true;
      }
    }
    return false;
  };
  auto listener = database::listen_postgres(url_, "peers");
  notify("before");
  ASSERT_TRUE(heard(*listener, "before"));
  Clock::duration took{};
  const std::string what = fails_within<database::Error>(
      [&] {
        for (;;) listener->wait(milliseconds(200));
      },
      kProbeAfter + kUserTimeout + kConnectTimeout + kSlack + kSlack, &took);
  EXPECT_NE(what.find("the connection to the database was lost: no answer for 3000 ms"),
            std::string::npos)
      << what;  // the probe, freed by the watchdog, not a connection found closed
  EXPECT_GE(took, kProbeAfter - seconds(1)) << what;  // found by the probe, not sooner
  auto again = database::listen_postgres(url_, "peers");
  notify("after");
  EXPECT_TRUE(heard(*again, "after"));
}

}  // namespace
}  // namespace pingpong::store
