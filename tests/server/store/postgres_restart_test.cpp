// A store on PostgreSQL while the server restarts (issue 20): the throw-away server
// (tests/support/postgres_server.hpp) is stopped as an operator's restart does (pg_ctl stop -m
// fast) and started again on the same data and socket, under a store writing a match. The
// writes made while it is down fail saying why (or, within outage_wait, wait for it), the status
// updates are kept and written once it is back, the next rallies succeed on a new connection,
// the read pool drops the connections the restart closed, /health's answer follows, and no
// rally, part of the stream or total is written twice; a connection lost during COMMIT never
// makes a write twice; a sweep's lost COMMIT is reported once, by its replay or, made only after
// that, by a later sweep; and after an outage longer than the lease, a server gives the others a
// lease to renew before it sweeps.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/store/database/connection.hpp"
#include "server/store/database/postgres.hpp"
#include "server/store/match_writer.hpp"
#include "server/store/store.hpp"
#include "tests/support/blackhole_proxy.hpp"
#include "tests/support/log_capture.hpp"
#include "tests/support/postgres_server.hpp"

// libpqxx 6.4 (Debian 12's) leaks a libpq result when the connection is lost while a prepared
// statement runs: connection_base::exec_prepared gets the PGresult from libpq, then asks for the
// client encoding to wrap it, which throws "Could not obtain client encoding: not connected"
// before the result is owned. This test loses connections on purpose, so LeakSanitizer's report
// of that result (allocated by PQmakeEmptyPGresult) is the library's, not the store's, and is
// suppressed here, in this test binary only. LeakSanitizer asks for this hook at exit; in a
// build without it the function is simply unused.
extern "C" const char* __lsan_default_suppressions() { return "leak:PQmakeEmptyPGresult\n"; }

namespace pingpong::store {
namespace {

using std::chrono::milliseconds;

class PostgresRestart : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = std::make_unique<pingpong::testing::PostgresServer>(); }
  static void TearDownTestSuite() { server_.reset(); }
  void SetUp() override {
    ASSERT_NE(server_, nullptr) << "the throw-away PostgreSQL could not be set up";
    ASSERT_TRUE(server_->available()) << server_->why_not();
    static int n = 0;
    name_ = "restart_" + std::to_string(++n);
    server_->create_database(name_);
    url_ = server_->url(name_);
  }
  void TearDown() override {
    // Whatever the test did, the next one finds the server up.
    if (!server_->available()) return;
    try {
      database::open_postgres(server_->url());
    } catch (const std::exception&) {
      server_->start();
    }
  }
  std::int64_t count(const std::string& sql) const {
    return database::query_int(*database::open_postgres(url_), sql);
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
  // Polls `f` until it is true or `within` has passed.
  template <class F>
  static bool eventually(F f, std::chrono::seconds within = std::chrono::seconds(10)) {
    const auto deadline = std::chrono::steady_clock::now() + within;
    while (std::chrono::steady_clock::now() < deadline) {
      if (f()) return true;
      std::this_thread::sleep_for(milliseconds(20));
    }
    return false;
  }

  // Ends the sessions running a statement on this test's database that wait for `event`
  // (pg_stat_activity's wait_event: "relation" for a lock, "SyncRep"), once one does; how many.
  std::int64_t end_sessions_waiting_for(const std::string& event) const {
    std::int64_t ended = 0;
    eventually([&] {
      ended =
          count("SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity WHERE datname = '" +
                name_ + "' AND wait_event = '" + event + "' AND pid <> pg_backend_pid()");
      return ended > 0;
    });
    return ended;
  }

  // Every commit that asks for it waits for a synchronous standby (that does not exist), once
  // the reload is seen (pg_reload_conf only signals the postmaster, which signals the sessions:
  // a sweep sent before that would commit without waiting). Reset with
  // ALTER SYSTEM RESET synchronous_standby_names.
  void ask_for_a_standby(database::Connection& admin) const {
    admin.exec("ALTER SYSTEM SET synchronous_standby_names = 'nobody'");
    admin.exec("SELECT pg_reload_conf()");
    eventually([&] {
      return count(
                 "SELECT count(*) FROM pg_settings WHERE name = 'synchronous_standby_names' "
                 "AND setting = 'nobody'") == 1;
    });
  }

  // The sessions opened from now on commit locally, without asking for a standby (the stores'
  // sweeps at open among them): before opening the stores of a test that uses the next helper.
  void commit_locally() const {
    database::open_postgres(url_)->exec("ALTER DATABASE " + name_ +
                                        " SET synchronous_commit = local");
  }
  // Until the answer is destroyed, the COMMIT of a transaction that fires `trigger` (named
  // `name`; e.g. "AFTER INSERT ON matches FOR EACH ROW") waits for a synchronous standby that
  // does not exist: its transaction alone asks for one (the others commit locally, once
  // commit_locally() was called), and the test ends its session while it waits
  // (end_sessions_waiting_for("SyncRep")): committed, and the connection lost during COMMIT.
  struct WaitingCommits {
    std::string url;
    ~WaitingCommits() {  // on a connection of its own: the test may have restarted the server
      try {
        auto db = database::open_postgres(url);
        db->exec("ALTER SYSTEM RESET synchronous_standby_names");
        db->exec("SELECT pg_reload_conf()");
      } catch (const std::exception& e) {
        ADD_FAILURE() << "the server still waits for a standby: " << e.what();
      }
    }
  };
  std::unique_ptr<WaitingCommits> commits_wait_for_a_standby(const std::string& name,
                                                             const std::string& trigger) const {
    auto admin = database::open_postgres(url_);
    admin->exec(
        "CREATE OR REPLACE FUNCTION wait_for_standby() RETURNS trigger LANGUAGE plpgsql AS $$ "
        "BEGIN PERFORM set_config('synchronous_commit', 'on', true); RETURN NULL; END $$; "
        "CREATE TRIGGER " +
        name + " " + trigger + " EXECUTE FUNCTION wait_for_standby()");
    auto waits = std::make_unique<WaitingCommits>(WaitingCommits{url_});
    ask_for_a_standby(*admin);
    return waits;
  }

  // How many sessions of this test's database wait for `event` (pg_stat_activity's wait_event).
  std::int64_t waiting_for(const std::string& event) const {
    return count("SELECT count(*) FROM pg_stat_activity WHERE datname = '" + name_ +
                 "' AND wait_event = '" + event + "'");
  }

  // The two servers of a sweep whose COMMIT is lost: A, whose clock stands still at t0 (its
  // lease of a second has expired once B's clock moves on) and which sweeps when `a_sweeps`,
  // with one running match; B, whose clock is t0 plus `later` seconds (0 until the test moves
  // it), with `b_lease`, on `b_url` (a proxy's) when given. Every session commits locally,
  // except a transaction that aborts a running match: it waits for a standby
  // (commits_wait_for_a_standby) until this is destroyed.
  struct Sweepers {
    std::atomic<int> later{0};  // seconds; declared first, so it outlives the stores' clocks
    std::unique_ptr<Store> a, b;
    std::int64_t match = 0;
    std::unique_ptr<WaitingCommits> waits;  // destroyed first: the server commits freely again
  };
  std::unique_ptr<Sweepers> sweepers(bool a_sweeps, milliseconds b_lease,
                                     const std::string& b_url = "") const {
    const auto t0 = std::chrono::system_clock::time_point(std::chrono::seconds(1797000000));
    commit_locally();
    auto p = std::make_unique<Sweepers>();
    StoreOptions oa;
    oa.clock = [t0] { return t0; };
    oa.lease = milliseconds(1000);
    oa.sweep = a_sweeps;
    p->a = Store::open_target(url_, oa);
    p->match = p->a->create_match(info());
    StoreOptions ob;
    ob.clock = [t0, later = &p->later] { return t0 + std::chrono::seconds(later->load()); };
    ob.lease = b_lease;
    p->b = Store::open_target(b_url.empty() ? url_ : b_url, ob);
    p->waits = commits_wait_for_a_standby(
        "sweep_waits",
        "AFTER UPDATE ON matches FOR EACH ROW WHEN (NEW.status = 'aborted' AND OLD.status = "
        "'running')");
    return p;
  }

  static std::unique_ptr<pingpong::testing::PostgresServer> server_;
  std::string name_;
  std::string url_;
};
std::unique_ptr<pingpong::testing::PostgresServer> PostgresRestart::server_;

TEST_F(PostgresRestart, WritesFailSayingWhyWhileItIsDownAndSucceedOnceOnANewConnectionAfter) {
  StoreOptions o;
  o.outage_wait = milliseconds(300);  // the outage below outlasts it: writes fail
  auto s = Store::open_target(url_, o);
  const auto id = s->create_match(info());
  const auto other = s->create_match(info());
  EventBuffer events;
  auto w = s->match_writer(id, &events);
  std::int64_t seq = 0;
  rally(*w, events, 0, seq);
  ASSERT_EQ(s->match_status(id), "running");  // a read: the pool holds an idle connection
  ASSERT_TRUE(s->healthy());

  server_->stop();
  try {
    rally(*w, events, 1, seq);
    ADD_FAILURE() << "a rally written while the database was down";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rally 1"), std::string::npos) << what;
    EXPECT_NE(what.find("the database is unavailable"), std::string::npos) << what;
  }
  EXPECT_FALSE(s->healthy());
  s->mark_match(other, "stopped");  // kept for the database
  try {
    s->flush();
    ADD_FAILURE() << "flush did not report the kept write";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("1 write(s) wait for the database"), std::string::npos)
        << e.what();
  }

  server_->start();
  // The read pool's connection was closed by the restart: dropped, a new one answers.
  EXPECT_EQ(s->match_status(id), "running");
  EXPECT_TRUE(eventually([&] { return s->healthy(); })) << "/health still says error";
  rally(*w, events, 2, seq);
  EXPECT_NO_THROW(s->flush());
  EXPECT_EQ(s->match_status(other), "stopped") << "the kept status update was written";

  const std::string mine = " WHERE match_id = " + std::to_string(id);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine), 2);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine + " AND idx IN (0, 2)"), 2);
  EXPECT_EQ(count("SELECT rallies FROM matches WHERE id = " + std::to_string(id)), 2);
  EXPECT_EQ(count("SELECT count(*) FROM match_events" + mine), 2);
  EXPECT_EQ(count("SELECT count(*) FROM match_events" + mine + " AND rally = 1"), 0);
}

TEST_F(PostgresRestart, AWriteMadeWhileItRestartsWaitsForItAndIsWrittenOnce) {
  StoreOptions o;
  o.outage_wait = milliseconds(60000);
  auto s = Store::open_target(url_, o);
  const auto id = s->create_match(info());
  EventBuffer events;
  auto w = s->match_writer(id, &events);
  std::int64_t seq = 0;
  rally(*w, events, 0, seq);

  server_->stop();
  auto written = std::async(std::launch::async, [&] { rally(*w, events, 1, seq); });
  EXPECT_EQ(written.wait_for(milliseconds(300)), std::future_status::timeout)
      << "the rally did not wait for the database";
  server_->start();
  EXPECT_NO_THROW(written.get());
  rally(*w, events, 2, seq);
  s->mark_match(id, "stopped");
  EXPECT_NO_THROW(s->flush());

  const std::string mine = " WHERE match_id = " + std::to_string(id);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine), 3);
  EXPECT_EQ(count("SELECT count(DISTINCT idx) FROM rallies" + mine), 3);
  EXPECT_EQ(count("SELECT rallies FROM matches WHERE id = " + std::to_string(id)), 3);
  EXPECT_EQ(count("SELECT score_robot FROM matches WHERE id = " + std::to_string(id)), 3);
  EXPECT_EQ(count("SELECT count(*) FROM match_events" + mine), 3);
  EXPECT_EQ(s->match_status(id), "stopped");
}

// The connection lost during COMMIT, for real: a deferred trigger ends its own session when
// the transaction commits, once (a sequence, which no rollback undoes, says when). The rally's
// outcome is then unknown to the writer; replayed, it looks for its key (match, rally) and is
// written exactly once, and on_point succeeds. A new match lost the same way (nothing was
// committed) is looked up by its id, not found, and inserted: once.
TEST_F(PostgresRestart, AWriteWhoseConnectionIsLostDuringItsCommitIsNeverWrittenTwice) {
  auto s = Store::open_target(url_);
  const auto id = s->create_match(info());
  EventBuffer events;
  auto w = s->match_writer(id, &events);
  std::int64_t seq = 0;
  auto db = database::open_postgres(url_);
  db->exec(
      "CREATE SEQUENCE lose_once; "
      "CREATE FUNCTION lose_at_commit() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN "
      "IF nextval('lose_once') = 1 THEN PERFORM pg_terminate_backend(pg_backend_pid()); END IF; "
      "RETURN NULL; END $$; "
      "CREATE CONSTRAINT TRIGGER lose_rally AFTER INSERT ON rallies DEFERRABLE INITIALLY "
      "DEFERRED FOR EACH ROW EXECUTE FUNCTION lose_at_commit()");
  EXPECT_NO_THROW(rally(*w, events, 0, seq));
  const std::string mine = " WHERE match_id = " + std::to_string(id);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine), 1);
  EXPECT_EQ(count("SELECT rallies FROM matches WHERE id = " + std::to_string(id)), 1);
  EXPECT_EQ(count("SELECT count(*) FROM match_events" + mine), 1);
  EXPECT_EQ(count("SELECT last_value FROM lose_once"), 2) << "the trigger did not fire twice";

  db->exec(
      "DROP TRIGGER lose_rally ON rallies; ALTER SEQUENCE lose_once RESTART; "
      "CREATE CONSTRAINT TRIGGER lose_match AFTER INSERT ON matches DEFERRABLE INITIALLY "
      "DEFERRED FOR EACH ROW EXECUTE FUNCTION lose_at_commit()");
  const auto before = count("SELECT count(*) FROM matches");
  std::int64_t created = 0;
  EXPECT_NO_THROW(created = s->create_match(info()));
  EXPECT_EQ(count("SELECT count(*) FROM matches"), before + 1) << "replayed into a duplicate";
  EXPECT_EQ(count("SELECT count(*) FROM matches WHERE status = 'running' AND id = " +
                  std::to_string(created)),
            1);
  EXPECT_EQ(count("SELECT last_value FROM lose_once"), 2) << "the trigger did not fire twice";
  EXPECT_NO_THROW(s->create_match(info()));  // the writer carries on
  EXPECT_NO_THROW(s->flush());
}

// A new match whose COMMIT was made but whose answer was lost (its commit waits for a standby,
// and its session is ended meanwhile): the replay finds the row by the id the store took from
// the sequence before the insert, running and this server's, and create_match answers it: the
// match goes on (its rallies are written), once, not left running with nobody playing it.
TEST_F(PostgresRestart, ANewMatchWhoseCommitIsInDoubtIsFoundByItsIdAndGoesOn) {
  commit_locally();
  StoreOptions o;
  o.sweep = false;
  auto s = Store::open_target(url_, o);
  const auto before = count("SELECT count(*) FROM matches");
  const auto waits =
      commits_wait_for_a_standby("start_waits", "AFTER INSERT ON matches FOR EACH ROW");
  auto created = std::async(std::launch::async, [&] { return s->create_match(info()); });
  EXPECT_EQ(end_sessions_waiting_for("SyncRep"), 1);
  std::int64_t id = 0;
  ASSERT_NO_THROW(id = created.get()) << "the written match was not resolved";
  EXPECT_EQ(count("SELECT count(*) FROM matches"), before + 1) << "written twice, or not at all";
  EXPECT_EQ(count("SELECT count(*) FROM matches WHERE id = " + std::to_string(id) +
                  " AND status = 'running' AND server_id = '" + s->server_id() + "'"),
            1);
  EventBuffer events;
  auto w = s->match_writer(id, &events);
  std::int64_t seq = 0;
  EXPECT_NO_THROW(rally(*w, events, 0, seq)) << "the match did not go on";
  EXPECT_EQ(count("SELECT count(*) FROM rallies WHERE match_id = " + std::to_string(id)), 1);
  EXPECT_NO_THROW(s->flush());
}

// The same in-doubt start, but the database stops while the COMMIT waits (its session ended, the
// commit made) and is not back within outage_wait: create_match fails as unavailable (the coach
// may start again), and the row its lost COMMIT wrote is marked aborted once the database is
// back, not left running under a live server until it restarts.
TEST_F(PostgresRestart, ANewMatchInDoubtWhileTheDatabaseStaysDownIsAbortedOnceItIsBack) {
  commit_locally();
  StoreOptions o;
  o.sweep = false;
  o.outage_wait = milliseconds(300);
  auto s = Store::open_target(url_, o);
  const auto waits =
      commits_wait_for_a_standby("start_waits", "AFTER INSERT ON matches FOR EACH ROW");
  auto created = std::async(std::launch::async, [&] { return s->create_match(info()); });
  EXPECT_TRUE(eventually([&] {
    return count("SELECT count(*) FROM pg_stat_activity WHERE datname = '" + name_ +
                 "' AND wait_event = 'SyncRep'") == 1;
  })) << "the insert's commit did not wait";
  server_->stop();
  try {
    created.get();
    ADD_FAILURE() << "a match started while the database was down";
  } catch (const StoreUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("the database is unavailable"), std::string::npos)
        << e.what();
  }
  server_->start();
  EXPECT_EQ(count("SELECT count(*) FROM matches"), 1) << "the lost COMMIT was not made";
  EXPECT_TRUE(eventually([&] {
    s->healthy();  // a job for the writer: it reconnects, and writes what it kept
    return count(
               "SELECT count(*) FROM matches WHERE status = 'aborted' AND finished_at IS NOT "
               "NULL") == 1;
  })) << "the match written in doubt stays running";
  EXPECT_EQ(count("SELECT count(*) FROM matches WHERE status = 'running'"), 0);
  EXPECT_NO_THROW(s->flush());
}

// An outage longer than the lease: every server lost the database and none could renew. Once it
// is back, the first to reconnect must give the others a lease to renew before it judges theirs.
// A stands for a server that has not renewed yet: from the outage on, its clock runs a minute
// behind, so its renewals leave it expired. For most of a lease after the database is back, B's
// heartbeats leave A's match running; after that B sweeps it, as it should. The window is
// measured from just before the database starts (B cannot reconnect earlier), 2.5 s of a 4 s
// lease, so that a slow restart or a slow create_match (behind the heartbeat's reconnection)
// leaves a margin of 1.5 s. Without the guard B sweeps in the heartbeat that reconnects, before
// create_match returns, so the first check fails (when the restart took under 2.5 s).
TEST_F(PostgresRestart, AfterAnOutageAServerGivesTheOthersALeaseToRenewBeforeItSweeps) {
  std::atomic<int> behind{0};  // seconds
  StoreOptions oa;
  oa.lease = milliseconds(4000);
  oa.outage_wait = milliseconds(60000);
  oa.clock = [&behind] {
    return std::chrono::system_clock::now() - std::chrono::seconds(behind.load());
  };
  StoreOptions ob;
  ob.lease = milliseconds(4000);
  ob.outage_wait = milliseconds(60000);
  auto a = Store::open_target(url_, oa);
  auto b = Store::open_target(url_, ob);
  const auto id = a->create_match(info());
  server_->stop();
  behind = 60;
  std::this_thread::sleep_for(milliseconds(4500));  // the outage itself: past the leases
  const auto starting = std::chrono::steady_clock::now();
  server_->start();
  b->create_match(info());  // B is connected again (by a waiting heartbeat, or by this write)
  while (std::chrono::steady_clock::now() < starting + milliseconds(2500)) {
    ASSERT_EQ(b->match_status(id), "running") << "swept before A could renew";
    std::this_thread::sleep_for(milliseconds(50));
  }
  EXPECT_TRUE(
      eventually([&] { return b->match_status(id) == "aborted"; }, std::chrono::seconds(60)))
      << "B never judged A's lease after the outage";
}

// A read whose pooled connection breaks mid-query: the read waits for a lock another session
// holds, and its session is ended meanwhile. The read fails as StoreUnavailable (REST: 503 with
// Retry-After, a retry may succeed; not the 500 of a failed statement), and the broken
// connection is not used again: the next read answers.
TEST_F(PostgresRestart, AReadWhoseConnectionBreaksMidQueryIsUnavailableAndTheNextReadAnswers) {
  StoreOptions o;
  o.sweep = false;  // a heartbeat's sweep would wait for the same lock, and be ended too
  auto s = Store::open_target(url_, o);
  const auto id = s->create_match(info());
  ASSERT_EQ(s->match_status(id), "running");  // the pool holds an idle connection now
  auto lock = database::open_postgres(url_);
  lock->exec("BEGIN; LOCK TABLE matches IN ACCESS EXCLUSIVE MODE");
  auto read = std::async(std::launch::async, [&] { return s->match_status(id); });
  EXPECT_EQ(end_sessions_waiting_for("relation"), 1);
  lock->exec("ROLLBACK");
  try {
    read.get();
    ADD_FAILURE() << "a read on a connection ended mid-query answered";
  } catch (const StoreUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("lost"), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not StoreUnavailable (a 500, not a 503): " << e.what();
  }
  EXPECT_EQ(s->match_status(id), "running");
  EXPECT_EQ(s->match_status(id), "running");
}

// A sweep whose COMMIT was made but whose answer was lost: replayed (in doubt), it marks nothing
// more, and must still report the matches it aborted, or no server ends their streams (their
// watchers' match_over). Its commit waits for a synchronous standby that does not exist (its
// transaction alone asks for one, in a trigger on the abort), and its session is ended while it
// waits: committed, and the connection lost during COMMIT.
TEST_F(PostgresRestart, ASweepWhoseCommitIsInDoubtStillReportsTheMatchesItAborted) {
  const auto p = sweepers(true, milliseconds(60000));  // no heartbeat of B's during the test
  ASSERT_EQ(p->b->aborted_at_open(), 0);
  std::vector<std::int64_t> reported;
  p->b->on_leases_expired([&](const std::vector<std::int64_t>& ids) {
    reported.insert(reported.end(), ids.begin(), ids.end());
  });
  p->later = 60;
  auto swept = std::async(std::launch::async, [&] { return p->b->sweep_expired_leases(); });
  EXPECT_EQ(end_sessions_waiting_for("SyncRep"), 1);
  EXPECT_EQ(swept.get(), 1);
  EXPECT_EQ(reported, std::vector<std::int64_t>{p->match}) << "the aborted match not reported";
  p->b->on_leases_expired({});
  EXPECT_EQ(p->b->match_status(p->match), "aborted");
}

// The same lost COMMIT in the sweep real servers run, the heartbeat's: B's heartbeat sweeps A's
// expired match, and its session is ended while the COMMIT waits for the standby. The heartbeat
// is replayed just after the reconnection, when a server back from an outage does not sweep;
// the rows its lost COMMIT marked are aborted, so no later sweep finds them, and the match must
// be reported then, and logged as the sweep whose COMMIT is answered logs it.
TEST_F(PostgresRestart, AHeartbeatWhoseSweepsCommitIsInDoubtStillReportsTheMatchesItAborted) {
  pingpong::testing::LogCapture log;  // before the stores, whose threads log: it outlives them
  // A does not sweep; B's heartbeat renews and sweeps every half second.
  const auto p = sweepers(false, milliseconds(1500));
  std::mutex mutex;
  std::vector<std::int64_t> reported;
  p->b->on_leases_expired([&](const std::vector<std::int64_t>& ids) {
    std::lock_guard lock(mutex);
    reported.insert(reported.end(), ids.begin(), ids.end());
  });
  p->later = 60;  // A's lease has expired, B's has not
  EXPECT_EQ(end_sessions_waiting_for("SyncRep"), 1);
  EXPECT_TRUE(eventually(
      [&] {
        std::lock_guard lock(mutex);
        return !reported.empty();
      },
      std::chrono::seconds(5)))
      << "the match the heartbeat's sweep aborted was never reported";
  p->b->on_leases_expired({});
  EXPECT_EQ(reported, std::vector<std::int64_t>{p->match});
  EXPECT_EQ(p->b->match_status(p->match), "aborted");
  EXPECT_EQ(log.count("store: 1 match(es) or session(s) of a server whose lease expired marked "
                      "aborted"),
            1u)
      << "the replayed sweep's abort was not logged";
}

// The matches a store's on_leases_expired reports, from its threads (the callback cleared at
// the end: the store may outlive this).
class Reported {
 public:
  explicit Reported(Store& s) : store_(s) {
    s.on_leases_expired([this](const std::vector<std::int64_t>& ids) {
      std::lock_guard lock(mutex_);
      ids_.insert(ids_.end(), ids.begin(), ids.end());
    });
  }
  ~Reported() { store_.on_leases_expired({}); }
  Reported(const Reported&) = delete;
  Reported& operator=(const Reported&) = delete;
  std::vector<std::int64_t> seen() {
    std::lock_guard lock(mutex_);
    return ids_;
  }

 private:
  Store& store_;
  std::mutex mutex_;
  std::vector<std::int64_t> ids_;
};

// A sweep's lost COMMIT still running when its replay runs, made only after that. B reaches the
// database through a proxy (tests/support/blackhole_proxy.hpp) that ends B's side of its
// connection while the COMMIT waits for the standby: the session goes on with that COMMIT, its
// locks held, and B reconnects at once. The replay in doubt does not sweep again (it would wait
// for the match's row up to its lock_timeout and fail) and finds nothing by the mark; then the
// COMMIT is let through, and a later sweep must find its rows by that mark and report the match,
// once (not one whose look-up a table lock holds up: it keeps the mark for the next).
TEST_F(PostgresRestart, ASweepsLostCommitMadeAfterItsReplayIsReportedByALaterSweepOnce) {
  pingpong::testing::LogCapture log;  // before the stores, whose threads log: it outlives them
  pingpong::testing::BlackholeProxy proxy(server_->socket_path());  // outlives the stores
  // No heartbeat of B's during the test; A does not sweep.
  const auto p = sweepers(false, milliseconds(60000), proxy.url(name_));
  Reported reported(*p->b);
  auto seen = [&] { return reported.seen(); };
  p->later = 60;
  auto swept = std::async(std::launch::async, [&] { return p->b->sweep_expired_leases(); });
  ASSERT_TRUE(eventually([&] { return waiting_for("SyncRep") == 1; }))
      << "the sweep's COMMIT did not wait for the standby";
  proxy.abandon_open_connections();
  EXPECT_EQ(swept.get(), 0) << "the replay found the lost COMMIT's rows: it was not pending";
  EXPECT_EQ(log.count("store: the sweep of expired leases failed"), 0u)
      << "the replay swept again, and waited for the lost COMMIT's row";
  EXPECT_EQ(waiting_for("SyncRep"), 1) << "the lost COMMIT is not pending any more";
  EXPECT_TRUE(seen().empty());
  p->waits.reset();  // no standby asked for any more: the lost COMMIT is made
  const std::string aborted =
      "SELECT count(*) FROM matches WHERE status = 'aborted' AND id = " + std::to_string(p->match);
  ASSERT_TRUE(eventually([&] { return count(aborted) == 1; })) << "the lost COMMIT was not made";
  {
    // A sweep while an operator locks the table (an ALTER TABLE, a VACUUM FULL): its look-up of
    // the mark gives up at lock_timeout and keeps the mark, rather than fail the sweep's job
    // (whose own marks were committed: they would go unreported).
    auto lock = database::open_postgres(url_);
    lock->begin();
    lock->exec("LOCK TABLE matches IN ACCESS EXCLUSIVE MODE");
    EXPECT_NO_THROW(EXPECT_EQ(p->b->sweep_expired_leases(), 0));
    EXPECT_TRUE(seen().empty()) << "reported although its look-up could not be made";
    lock->rollback();
  }
  EXPECT_EQ(p->b->sweep_expired_leases(), 0) << "it marks nothing itself";
  EXPECT_EQ(seen(), std::vector<std::int64_t>{p->match})
      << "the match the lost COMMIT aborted was not reported by the next sweep";
  EXPECT_EQ(log.count("'s lost COMMIT was made after its replay looked: 1 row(s)"), 1u);
  p->b->sweep_expired_leases();
  p->b->on_leases_expired({});
  EXPECT_EQ(seen(), std::vector<std::int64_t>{p->match}) << "reported twice, or never";
}

// The same in the heartbeat's sweep: its replay in doubt, just after the reconnection, looks its
// mark up without waiting and finds nothing while the lost COMMIT still runs; the heartbeats
// after it (past a lease from the reconnection: sweeps that leave the row the COMMIT holds, and
// log it at the second) find nothing either, until the COMMIT is let through: then the next
// heartbeat reports the match, logged as a sweep logs it, and no later sweep reports it again.
TEST_F(PostgresRestart, AHeartbeatsLostCommitMadeAfterItsReplayIsReportedByALaterHeartbeatOnce) {
  pingpong::testing::LogCapture log;  // before the stores, whose threads log: it outlives them
  pingpong::testing::BlackholeProxy proxy(server_->socket_path());  // outlives the stores
  // A does not sweep; B's heartbeat renews and sweeps every half second.
  const auto p = sweepers(false, milliseconds(1500), proxy.url(name_));
  Reported reported(*p->b);
  auto seen = [&] { return reported.seen(); };
  p->later = 60;  // A's lease has expired, B's has not
  ASSERT_TRUE(eventually([&] { return waiting_for("SyncRep") == 1; }))
      << "the heartbeat's sweep did not wait for the standby";
  proxy.abandon_open_connections();
  EXPECT_TRUE(eventually([&] {
    return log.count("of a server whose lease expired still held by another transaction") == 1;
  })) << "no heartbeat swept after the replay while the lost COMMIT held the row";
  EXPECT_EQ(waiting_for("SyncRep"), 1) << "the lost COMMIT is not pending any more";
  EXPECT_TRUE(seen().empty());
  p->waits.reset();  // no standby asked for any more: the lost COMMIT is made
  EXPECT_TRUE(eventually([&] { return !seen().empty(); }, std::chrono::seconds(5)))
      << "the match the heartbeat's lost COMMIT aborted was never reported";
  p->b->sweep_expired_leases();  // a later sweep, after the heartbeat that reported it
  p->b->on_leases_expired({});
  EXPECT_EQ(seen(), std::vector<std::int64_t>{p->match});
  EXPECT_EQ(p->b->match_status(p->match), "aborted");
  EXPECT_EQ(log.count("store: 1 match(es) or session(s) of a server whose lease expired marked "
                      "aborted"),
            1u)
      << "the abort found late was not logged as a sweep's";
}

// A match's end whose COMMIT was made but whose answer was lost (the same standby trick, on the
// status update): replayed in doubt, the fenced UPDATE finds the row ended already, by this
// write's own commit, and the end of the stream kept after it (its match_over, with the notice
// the other servers end their watchers' streams with) is still written, not dropped as if
// another server had aborted the match.
TEST_F(PostgresRestart, AMatchEndWhoseCommitIsInDoubtStillWritesTheKeptEndOfItsStream) {
  commit_locally();
  StoreOptions o;
  o.sweep = false;
  auto s = Store::open_target(url_, o);
  const auto id = s->create_match(info());
  const auto waits = commits_wait_for_a_standby(
      "end_waits",
      "AFTER UPDATE ON matches FOR EACH ROW WHEN (NEW.status = 'stopped' AND OLD.status = "
      "'running')");
  s->mark_match(id, "stopped");
  EventRecord over;
  over.first_seq = 0;
  over.last_seq = 0;
  over.envelopes = "[{\"type\":\"match_over\",\"seq\":0}]";
  s->keep_events(id, over, "event", "match_over");
  EXPECT_EQ(end_sessions_waiting_for("SyncRep"), 1);
  EXPECT_NO_THROW(s->flush());
  EXPECT_EQ(s->match_status(id), "stopped");
  EXPECT_EQ(count("SELECT count(*) FROM match_events WHERE match_id = " + std::to_string(id)), 1)
      << "the kept end of the stream was dropped";
}

// A connection lost while a store opens (its session ended while the open's sweep, then a
// migration, waits for a lock another session holds) is StoreUnavailable naming the database,
// and a migration's says that it was rolled back and at which version the database stays.
TEST_F(PostgresRestart, AConnectionLostWhileItOpensSaysWhereAndWhatWasRolledBack) {
  Store::open_target(url_);  // migrated, and closed
  auto admin = database::open_postgres(url_);
  auto opening = [&] {
    try {
      Store::open_target(url_);
      ADD_FAILURE() << "opened on a connection ended meanwhile";
    } catch (const StoreUnavailable& e) {
      return std::string(e.what());
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not StoreUnavailable: " << e.what();
    }
    return std::string();
  };
  admin->exec("BEGIN; LOCK TABLE matches IN ACCESS EXCLUSIVE MODE");
  auto swept = std::async(std::launch::async, opening);
  EXPECT_EQ(end_sessions_waiting_for("relation"), 1);
  admin->exec("ROLLBACK");
  const std::string sweep = swept.get();
  EXPECT_EQ(sweep.rfind(url_ + ": ", 0), 0u) << sweep;
  EXPECT_NE(sweep.find("lost"), std::string::npos) << sweep;

  // Back at schema version 8: 0009 is applied again, and waits for the lock.
  admin->exec(
      "ALTER TABLE matches DROP COLUMN aborted_by; ALTER TABLE training_sessions DROP COLUMN "
      "aborted_by; UPDATE pingpong_schema_version SET version = 8");
  admin->exec("BEGIN; LOCK TABLE matches IN ACCESS EXCLUSIVE MODE");
  auto migrated = std::async(std::launch::async, opening);
  EXPECT_EQ(end_sessions_waiting_for("relation"), 1);
  admin->exec("ROLLBACK");
  const std::string migration = migrated.get();
  EXPECT_EQ(migration.rfind(url_ + ": migration postgresql/0009", 0), 0u) << migration;
  EXPECT_NE(migration.find("(rolled back; the database stays at schema version 8)"),
            std::string::npos)
      << migration;
  EXPECT_EQ(count("SELECT version FROM pingpong_schema_version"), 8);
}

}  // namespace
}  // namespace pingpong::store
