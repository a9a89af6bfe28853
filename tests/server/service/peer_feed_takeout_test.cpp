// The take-out of a rally whose COMMIT is in doubt past the outage wait (issue 20; the last test
// of peer_feed_outage_test.cpp stops the database, so its lost COMMIT has landed before the
// take-out runs). Here server A reaches the database through a proxy
// (tests/support/blackhole_proxy.hpp) that ends A's side of its connections while rally 1's
// COMMIT waits for a synchronous standby that does not exist, and refuses new ones past
// --db-outage-wait: the database's session goes on with that COMMIT, its locks held. Then:
//  - the COMMIT is still pending when the take-out runs, and lands after its first statement:
//    the take-out waits for it (the match row's lock) and takes out what it wrote (and the failed
//    rally's line says why its replay failed);
//  - the take-out fails (a trigger refuses its DELETE): the match's later stream parts replace
//    what the lost COMMIT stored from their first seq on, so the stored stream is still the one
//    A's watchers got, each seq once, and the failure is logged.
#include <numeric>

#include "tests/server/service/peer_feed_support.hpp"
#include "tests/support/blackhole_proxy.hpp"
#include "tests/support/log_capture.hpp"

// As peer_feed_outage_test: libpqxx 6.4 leaks a libpq result when a connection is lost while a
// prepared statement runs (postgres_restart_test.cpp), which these tests do on purpose.
extern "C" const char* __lsan_default_suppressions() { return "leak:PQmakeEmptyPGresult\n"; }

namespace pingpong::service {
namespace {

class PeerFeedTakeOutTest : public PeerFeedTest {
 protected:
  void SetUp() override {
    PeerFeedTest::SetUp();
    if (HasFatalFailure()) return;
    count("SELECT 0");  // opens the test's own connection (count()'s), on the socket
    admin_->exec("ALTER DATABASE " + name_ + " SET synchronous_commit = local");  // the stores'
    // Rally 1's transaction asks for a synchronous standby at its COMMIT, and says it ran.
    admin_->exec(
        "CREATE TABLE rallies_written (match_id BIGINT, idx INT); "
        "CREATE FUNCTION wait_for_standby() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN "
        "PERFORM set_config('synchronous_commit', 'on', true); "
        "INSERT INTO rallies_written VALUES (NEW.match_id, NEW.idx); RETURN NULL; END $$");
    proxy_ = std::make_unique<pingpong::testing::BlackholeProxy>(pg_->socket_path());
    store::StoreOptions o;
    o.lease = std::chrono::seconds(60);  // no heartbeat: the tests reconnect A (healthy())
    o.outage_wait = std::chrono::milliseconds(300);
    a_ = store::Store::open_target(
        "postgresql://pingpong@127.0.0.1:" + std::to_string(proxy_->port()) + "/" + name_, o);
    hub_.subscribe_all(mine_);
    id_ = a_->create_match(info());
    admin_->exec(
        "CREATE TRIGGER rally_waits AFTER INSERT ON rallies FOR EACH ROW WHEN (NEW.idx = 1) "
        "EXECUTE FUNCTION wait_for_standby()");
    standby_wait(true);
  }
  void TearDown() override {
    try {  // whatever happened, the server commits without a standby again
      standby_wait(false);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "synchronous_standby_names not reset: " << e.what();
    }
    if (proxy_) proxy_->refuse(false);  // A's last writes (its servers row) go through
  }

  // A COMMIT that asks for a synchronous standby waits for one (on), or they all go on (off).
  void standby_wait(bool on) {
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
  // Sessions of the test's database waiting for `event` (pg_stat_activity's wait_event).
  std::int64_t waiting(const std::string& column, const std::string& event) {
    return count("SELECT count(*) FROM pg_stat_activity WHERE datname = '" + name_ + "' AND " +
                 column + " = '" + event + "'");
  }

  // Rally 0 committed, rally 1's COMMIT lost while it waits for the standby, the database out of
  // reach past the outage wait: rally 1 is not played and the match fails (aborted, as its
  // callers mark it). What A's watchers got of the match, its match_over last.
  std::vector<json> rally_in_doubt() {
    {
      MatchRecorder recorder(*a_, id_, match_payload(*a_, id_), &hub_);
      EXPECT_THROW(play_one_rally(recorder,
                                  [&] {
                                    Joining cutter;  // cuts A off while rally 1's COMMIT waits
                                    cutter.thread = std::thread([&] {
                                      EXPECT_TRUE(eventually([&] {
                                        return waiting("wait_event", "SyncRep") == 1;
                                      })) << "rally 1's COMMIT did not wait";
                                      proxy_->refuse(true);
                                      proxy_->abandon_open_connections();
                                    });
                                    recorder.on_rally_started(1, match::Player::kOpponent);
                                    match::PointEvent point;
                                    point.rally_index = 1;
                                    point.winner = match::Player::kRobot;
                                    point.reason_text = "net";
                                    point.score = {2, 0};
                                    EXPECT_THROW(recorder.on_point(point), store::StoreError);
                                    cutter.thread.join();
                                    recorder.mark("aborted");
                                    recorder.finish();
                                    throw std::runtime_error("the match failed");
                                  }),
                   std::runtime_error);
    }
    const std::vector<json> here = of(id_, mine_->wait_for(7));
    EXPECT_FALSE(here.empty());
    if (here.empty()) return here;
    const json& over = here.back();
    EXPECT_EQ(over["type"], "match_over") << over;
    EXPECT_EQ(over["payload"]["status"], "aborted") << over;
    EXPECT_EQ(over["payload"]["rallies"], 1) << over;
    std::vector<std::int64_t> all(static_cast<std::size_t>(over["seq"].get<std::int64_t>() + 1));
    std::iota(all.begin(), all.end(), 0);
    EXPECT_EQ(seqs(here), all) << "A's watchers";
    return here;
  }

  // The stored stream's envelopes of the match, part after part, in order.
  std::vector<json> stored_envelopes() const {
    std::vector<json> out;
    for (const auto& r : a_->list_events_after(id_, -1, 200).records) {
      for (const json& e : json::parse(r.envelopes)) out.push_back(e);
    }
    return out;
  }

  pingpong::testing::LogCapture log_;  // before the store, whose threads log: it outlives them
  std::unique_ptr<pingpong::testing::BlackholeProxy> proxy_;  // outlives the store
  std::unique_ptr<store::Store> a_;
  hub::Hub hub_;
  std::shared_ptr<Inbox> mine_ = std::make_shared<Inbox>();
  std::int64_t id_ = 0;
};

// The lost COMMIT is still waiting for the standby when A is back and runs the take-out: the
// take-out waits for it (a session of the database waits on a lock while the COMMIT still waits
// for the standby), the COMMIT is let go and lands, and what it wrote is taken out all the same:
// the stored row is A's match_over field for field, rally 1 is not in the rallies table, and the
// stored stream is the one A's watchers got, each seq once, rally 1's point in neither.
TEST_F(PeerFeedTakeOutTest, ALostCommitStillPendingWhenTheTakeOutRunsIsTakenOutOnceItLands) {
  const std::vector<json> here = rally_in_doubt();
  ASSERT_FALSE(here.empty());
  const json over = here.back();
  EXPECT_EQ(count("SELECT count(*) FROM rallies_written"), 0) << "the lost COMMIT landed already";
  proxy_->refuse(false);
  ASSERT_TRUE(eventually([&] {
    a_->healthy();  // reconnects A's writer, which writes what it kept, the take-out first
    return waiting("wait_event_type", "Lock") == 1;
  })) << "nothing of A waits for the lost COMMIT's locks";
  EXPECT_EQ(waiting("wait_event", "SyncRep"), 1) << "the lost COMMIT is not pending any more";
  EXPECT_EQ(count("SELECT count(*) FROM rallies_written"), 0) << "the lost COMMIT landed already";
  standby_wait(false);  // the COMMIT lands
  ASSERT_TRUE(eventually([&] { return count("SELECT count(*) FROM rallies_written") == 1; }))
      << "the lost COMMIT did not write rally 1: not in doubt";
  EXPECT_NO_THROW(a_->flush());
  EXPECT_EQ(a_->match_status(id_), "aborted");
  EXPECT_EQ(over["payload"], match_payload(*a_, id_)) << "not the stored row";
  const std::string mine_only = " WHERE match_id = " + std::to_string(id_);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine_only), 1);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine_only + " AND idx = 1"), 0)
      << "the rally its match_over says was not played is stored";
  EXPECT_EQ(stored_seqs(*a_, id_), seqs(here)) << "the stored stream";
  EXPECT_EQ(stored_envelopes(), here) << "the stored stream is not what A's watchers got";
  const std::string rally_1 = "match " + std::to_string(id_) + " rally 1: ";
  EXPECT_EQ(log_.count(rally_1 + "the connection was lost during its commit, and its replay did "
                                 "not reach the database: "),
            1u)
      << "the failed rally's line does not say why its replay failed";
  EXPECT_EQ(log_.count(rally_1 + "its lost COMMIT had written it; taken out"), 1u);
}

// The take-out fails (a trigger refuses its DELETE, once the lost COMMIT has landed): it is
// logged as not made, and the match's later writes go on: its end, and the rest of its stream,
// whose first part replaces what the lost COMMIT stored from its first seq on (rally 1's part,
// its point included), so the stored stream is still the one A's watchers got, each seq once,
// without a duplicate key. The rally the lost COMMIT wrote stays in the rallies table (the log
// says so).
TEST_F(PeerFeedTakeOutTest, ATakeOutThatFailsLeavesTheStreamAsAnnounced) {
  const std::vector<json> here = rally_in_doubt();
  ASSERT_FALSE(here.empty());
  standby_wait(false);  // the lost COMMIT lands before A is back
  ASSERT_TRUE(eventually([&] { return count("SELECT count(*) FROM rallies_written") == 1; }))
      << "the lost COMMIT did not write rally 1: not in doubt";
  admin_->exec(
      "CREATE FUNCTION refuse_delete() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN "
      "RAISE EXCEPTION 'the test refuses the take-out'; END $$; "
      "CREATE TRIGGER take_out_fails BEFORE DELETE ON rallies FOR EACH ROW "
      "EXECUTE FUNCTION refuse_delete()");
  proxy_->refuse(false);
  ASSERT_TRUE(eventually([&] { return a_->healthy(); }));
  try {
    a_->flush();
    ADD_FAILURE() << "the take-out did not fail";
  } catch (const store::StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("the test refuses the take-out"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(log_.count("duplicate key"), 0u) << "a later write stored a key twice";
  EXPECT_EQ(a_->match_status(id_), "aborted");
  EXPECT_EQ(stored_seqs(*a_, id_), seqs(here)) << "the stored stream";
  EXPECT_EQ(stored_envelopes(), here) << "the stored stream is not what A's watchers got";
  EXPECT_EQ(count("SELECT count(*) FROM rallies WHERE match_id = " + std::to_string(id_) +
                  " AND idx = 1"),
            1);
  EXPECT_EQ(log_.count("match " + std::to_string(id_) + " rally 1: not taken out"), 1u)
      << "the failed take-out is not logged";
}

}  // namespace
}  // namespace pingpong::service
