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
// And the replay in doubt (PeerFeedReplayInDoubtTest): A is back within --db-outage-wait while
// the lost COMMIT (a rally's, a game's, a stream part's, a match's start, a training session's
// finish) is still pending, so the write is replayed then: it waits for that COMMIT and finds it
// written, no duplicate key.
// A sweeper's part too (another server's, through the proxy as A is), whose lost COMMIT holds
// only its foreign key check's FOR KEY SHARE on the match row.
// And what a take-out not made says stays, per cause: dropped at the stop (with the kept writes
// after it) or dropped alone, its connection lost too often (and the failed rally's line then
// says that its replay lost its connection too often).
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
    proxy_ = std::make_unique<pingpong::testing::BlackholeProxy>(pg_->socket_path());
    store::StoreOptions o;
    o.lease = std::chrono::seconds(60);  // no heartbeat: the tests reconnect A (healthy())
    o.outage_wait = outage_wait_;
    a_ = store::Store::open_target(proxy_->url(name_), o);
    hub_.subscribe_all(mine_);
    id_ = a_->create_match(info());
    rally_1_waits_for_a_standby(*admin_);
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

  // Rally 0 committed, rally 1's COMMIT lost while it waits for the standby, the database out of
  // reach past the outage wait: rally 1 is not played and the match fails (aborted, as its
  // callers mark it). What A's watchers got of the match, its match_over last.
  std::vector<json> rally_in_doubt() {
    {
      MatchRecorder recorder(*a_, id_, match_payload(*a_, id_), &hub_);
      fail_rally_1_in_doubt(recorder, [&] {  // cuts A off
        proxy_->refuse(true);
        proxy_->abandon_open_connections();
      });
    }
    const std::vector<json> here = of(id_, mine_->wait_for(7));
    EXPECT_FALSE(here.empty());
    if (here.empty()) return here;
    const json& over = here.back();
    EXPECT_EQ(over["type"], "match_over") << over;
    EXPECT_EQ(over["payload"]["status"], "aborted") << over;
    EXPECT_EQ(over["payload"]["rallies"], 1) << over;
    EXPECT_EQ(seqs(here), seqs_up_to(over["seq"].get<std::int64_t>())) << "A's watchers";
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

  // A's: past it a write in doubt is not replayed (the take-out's tests), or long enough for the
  // replay to run while the lost COMMIT is still pending (PeerFeedReplayInDoubtTest).
  std::chrono::milliseconds outage_wait_{300};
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

// What a take-out not made says stays depends on why (docs/operations.md): dropped with the kept
// writes after it (here the stop: A stops while the database is still out of reach, so none of
// its kept writes is made), the match's later writes may be dropped too, leaving rally 1's point
// in the stored stream, never announced, no match_over and the row running until a sweep; only a
// take-out dropped alone (its statement failed, its connection lost too often) can say that the
// later parts store the stream as it was sent.
TEST_F(PeerFeedTakeOutTest, ATakeOutDroppedAtTheStopSaysTheMatchsLaterWritesMayBeDroppedToo) {
  ASSERT_FALSE(rally_in_doubt().empty());
  a_.reset();  // the stop, the database out of reach: the take-out and what was kept after it
  const std::string not_taken_out = "match " + std::to_string(id_) + " rally 1: not taken out (";
  EXPECT_EQ(log_.count(not_taken_out + "the database was unavailable until the stop ("), 1u)
      << "the take-out dropped at the stop is not logged as such";
  EXPECT_EQ(log_.count(not_taken_out), 1u);
  EXPECT_EQ(log_.count("; the match's later writes kept with it may be dropped too, its stream "
                       "then stored with that rally's point, never announced, and without the "
                       "match's end, the row left running until a sweep marks it aborted"),
            1u)
      << "the line does not say what a take-out dropped with the later writes leaves";
  EXPECT_EQ(log_.count("its stream is stored as it was sent"), 0u)
      << "a take-out dropped with the later writes says the stream is stored as sent";
}

// The replay in doubt (issue 20): A's connection ends while a COMMIT of its match waits for the
// standby, and A reaches the database again at once, within --db-outage-wait, so the write is
// replayed while that COMMIT is still pending on the server: its rows are not visible yet, and
// the replay's lookup by key finds nothing. The replay must wait for it (the match row's lock,
// taken first) and find it written once it lands, instead of writing it again, which waits on
// the key's unique index and fails with a duplicate key once the COMMIT lands.
class PeerFeedReplayInDoubtTest : public PeerFeedTakeOutTest {
 protected:
  PeerFeedReplayInDoubtTest() { outage_wait_ = std::chrono::seconds(30); }

  // On its own thread: once a COMMIT waits for the standby, ends A's side of its connections
  // (its session goes on, the COMMIT pending); once a session of A waits on a lock (the replay)
  // while the COMMIT still waits, lets the COMMIT land.
  void cut_and_release(Joining& cutter) {
    cutter.thread = std::thread([this] {
      if (!eventually([&] { return waiting("wait_event", "SyncRep") == 1; })) {
        ADD_FAILURE() << "the COMMIT did not wait for the standby";
        return;
      }
      proxy_->abandon_open_connections();  // new connections go through: A is back at once
      EXPECT_TRUE(eventually([&] { return waiting("wait_event_type", "Lock") == 1; }))
          << "A's replay does not wait for the lost COMMIT's locks";
      EXPECT_EQ(waiting("wait_event", "SyncRep"), 1) << "the lost COMMIT is not pending any more";
      EXPECT_EQ(count("SELECT count(*) FROM rallies_written"), 0) << "it landed already";
      standby_wait(false);  // the lost COMMIT lands
    });
  }
  // The match as A's watchers got it (`n` messages): each seq once, in order, the stored stream
  // the same.
  std::vector<json> stream_as_announced(std::size_t n) {
    const std::vector<json> here = of(id_, mine_->wait_for(n));
    EXPECT_FALSE(here.empty());
    if (here.empty()) return here;
    EXPECT_EQ(here.back()["type"], "match_over") << here.back();
    EXPECT_EQ(seqs(here), seqs_up_to(here.back()["seq"].get<int>())) << "A's watchers";
    EXPECT_EQ(stored_seqs(*a_, id_), seqs(here)) << "the stored stream";
    EXPECT_EQ(stored_envelopes(), here) << "the stored stream is not what A's watchers got";
    return here;
  }
  static std::string what(const std::exception_ptr& error) {
    if (!error) return "none";
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      return e.what();
    }
  }
  std::int64_t rows(const std::string& table, const std::string& where = "") {
    return count("SELECT count(*) FROM " + table + " WHERE match_id = " + std::to_string(id_) +
                 where);
  }
  // The transaction that inserts a row into `table` that satisfies `when` (a condition on NEW, or
  // none) asks for a synchronous standby at its COMMIT, and notes `noted` (two values from the
  // row: columns or constants) in rallies_written. On the test's own session, which began before
  // the database's SET: its own COMMITs wait for no standby from the SET here on.
  void insert_waits_for_a_standby(const std::string& table, const std::string& when,
                                  const std::string& noted) {
    const std::string function = table + "_waits_for_standby()";
    admin_->exec("SET synchronous_commit = local; CREATE FUNCTION " + function +
                 " RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN "
                 "PERFORM set_config('synchronous_commit', 'on', true); "
                 "INSERT INTO rallies_written VALUES (" +
                 noted + "); RETURN NULL; END $$; CREATE TRIGGER " + table +
                 "_waits AFTER INSERT ON " + table + " FOR EACH ROW" +
                 (when.empty() ? "" : " WHEN (" + when + ")") + " EXECUTE FUNCTION " + function);
  }
  // A's match, whose write after the deciding rally that insert_waits_for_a_standby names (its
  // game, the game_over's part) has its COMMIT lost and pending when it is replayed: the match
  // finishes with no store error, the lost COMMIT landed. The stream as A's watchers got it.
  std::vector<json> play_with_a_later_commit_lost() {
    {
      MatchRecorder recorder(*a_, id_, match_payload(*a_, id_), &hub_);
      Joining cutter;
      play_one_rally(recorder, [&] { cut_and_release(cutter); });  // before the game's writes
      cutter.thread.join();
      EXPECT_EQ(recorder.store_error(), nullptr)
          << "a write of the match failed: " << what(recorder.store_error());
    }
    const std::vector<json> here = stream_as_announced(7);
    if (here.empty()) return here;
    EXPECT_EQ(count("SELECT count(*) FROM rallies_written"), 1) << "the lost COMMIT did not land";
    EXPECT_EQ(a_->match_status(id_), "finished");
    return here;
  }
  // Ends a session of the test's database that waits on a lock (a write of A's, waiting for the
  // lost COMMIT's locks) and is not one of `ended`, to which it is added: A sees its connection
  // lost under the write, which reached the database. Whether one came within 30 s.
  bool end_a_session_waiting_on_a_lock(std::vector<std::int64_t>& ended) const {
    std::int64_t pid = 0;
    if (!eventually(
            [&] {
              std::string sql =
                  "SELECT coalesce(min(pid), 0) FROM pg_stat_activity WHERE "
                  "datname = '" +
                  name_ + "' AND wait_event_type = 'Lock'";
              for (const std::int64_t p : ended) sql += " AND pid <> " + std::to_string(p);
              pid = count(sql);
              return pid != 0;
            },
            std::chrono::seconds(30))) {
      return false;
    }
    ended.push_back(pid);  // the call waits (5 s at most) until its session has ended
    return count("SELECT pg_terminate_backend(" + std::to_string(pid) + ", 5000)::int") == 1;
  }
};

// Rally 1's COMMIT is pending when its replay runs: the replay waits for it, finds rally 1
// written once it lands, and on_point returns: the point is announced, the match goes on and
// finishes, rally 1 is stored once (by the lost COMMIT), nothing is taken out, no duplicate key.
TEST_F(PeerFeedReplayInDoubtTest, ARallyWhoseLostCommitIsPendingWhenItsReplayRunsIsPlayed) {
  {
    MatchRecorder recorder(*a_, id_, match_payload(*a_, id_), &hub_);
    play_one_rally(recorder, [&] {
      Joining cutter;
      cut_and_release(cutter);
      EXPECT_NO_THROW(recorder.on_point(start_rally_1(recorder)))
          << "the rally its lost COMMIT wrote failed";
      cutter.thread.join();
    });
    EXPECT_EQ(recorder.store_error(), nullptr) << what(recorder.store_error());
  }
  const std::vector<json> here = stream_as_announced(9);  // rally 1's start and point included
  ASSERT_FALSE(here.empty());
  EXPECT_EQ(count("SELECT count(*) FROM rallies_written"), 1) << "the lost COMMIT did not land";
  int points = 0;
  for (const json& m : here) points += m["type"] == "point" ? 1 : 0;
  EXPECT_EQ(points, 2) << "rally 1's point was not announced";
  EXPECT_EQ(a_->match_status(id_), "finished");
  EXPECT_EQ(rows("rallies"), 2);
  EXPECT_EQ(rows("rallies", " AND idx = 1"), 1);
  EXPECT_EQ(log_.count("duplicate key"), 0u) << "the replay wrote rally 1 again";
  EXPECT_EQ(log_.count("taken out"), 0u);
  EXPECT_EQ(log_.count("the connection was lost during its commit"), 0u);
}

// The same for a game: its write (asynchronous, replayed in doubt) finds the game its lost
// COMMIT wrote once that lands, instead of failing with a duplicate key: the match finishes with
// no store error, the game stored once.
TEST_F(PeerFeedReplayInDoubtTest, AGameWhoseLostCommitIsPendingWhenItsReplayRunsIsWrittenOnce) {
  insert_waits_for_a_standby("games", "NEW.idx = 0", "NEW.match_id, NEW.idx");
  const std::vector<json> here = play_with_a_later_commit_lost();
  ASSERT_FALSE(here.empty());
  EXPECT_EQ(rows("games"), 1);
  EXPECT_EQ(here.back()["payload"], match_payload(*a_, id_)) << "not the stored row";
  EXPECT_EQ(log_.count("duplicate key"), 0u) << "the replay wrote the game again";
}

// The same for a part of the stream the player stores on its own (the game_over's, by
// append_events): its replay finds the part its lost COMMIT wrote once that lands, instead of
// failing with a duplicate key (logged, the part's replay lost): the stored stream is the one
// A's watchers got.
TEST_F(PeerFeedReplayInDoubtTest,
       AStreamPartWhoseLostCommitIsPendingWhenItsReplayRunsIsWrittenOnce) {
  insert_waits_for_a_standby("match_events", "position('\"game_over\"' in NEW.envelopes) > 0",
                             "NEW.match_id, NEW.first_seq");
  ASSERT_FALSE(play_with_a_later_commit_lost().empty());
  EXPECT_EQ(log_.count("duplicate key"), 0u) << "the replay wrote the part again";
  EXPECT_EQ(log_.count("cannot store its events"), 0u);
}

// A match's start (create_match, a call replayed in doubt) whose lost COMMIT is pending when its
// replay runs: the row is not visible yet, so a lookup by id finds nothing and the INSERT waits on
// the primary key, then fails with a duplicate key once the COMMIT lands. Its replay must wait for
// it and find the row written: the match starts, running and A's.
TEST_F(PeerFeedReplayInDoubtTest, AMatchWhoseLostInsertIsPendingWhenItsReplayRunsStarts) {
  insert_waits_for_a_standby("matches", "", "NEW.id, 0");
  std::int64_t started = 0;
  {
    Joining cutter;
    cut_and_release(cutter);
    try {
      started = a_->create_match(info());
    } catch (const std::exception& e) {
      ADD_FAILURE() << "the match whose lost COMMIT wrote it did not start: " << e.what();
    }
    cutter.thread.join();
  }
  EXPECT_EQ(count("SELECT count(*) FROM rallies_written"), 1) << "the lost COMMIT did not land";
  ASSERT_NE(started, 0);
  EXPECT_EQ(
      count("SELECT count(*) FROM rallies_written WHERE match_id = " + std::to_string(started)), 1)
      << "not the row the lost COMMIT wrote";
  EXPECT_EQ(a_->match_status(started), "running");
  EXPECT_EQ(count("SELECT count(*) FROM matches WHERE id > " + std::to_string(id_)), 1);
  EXPECT_EQ(log_.count("duplicate key"), 0u) << "the replay wrote the match again";
  EXPECT_EQ(log_.count("match " + std::to_string(started) +
                       ": the connection was lost during its insert's commit; it was written"),
            1u);
}

// A training session's finish (posted, replayed in doubt) whose lost COMMIT is pending when its
// replay runs: the session is not seen finished yet, and the balls' INSERT would wait on their key
// (session_id, idx), then fail with a duplicate key once it lands. Its replay must wait for it
// (the session row's lock) and find it finished: no error, each ball once.
TEST_F(PeerFeedReplayInDoubtTest, ATrainingSessionWhoseLostFinishIsPendingWhenItsReplayRunsIsDone) {
  store::TrainingInfo t;
  t.drill_name = "two";
  t.strategy = "corner";
  const std::int64_t session = a_->create_training_session(t);
  insert_waits_for_a_standby("training_balls", "NEW.idx = 0", "NEW.session_id, NEW.idx");
  match::DrillResult result;
  result.fed = 2;
  result.records.resize(2);
  result.records[1].index = 1;
  {
    Joining cutter;
    cut_and_release(cutter);
    a_->finish_training_session(session, result);
    try {
      a_->flush();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "the finish its lost COMMIT wrote failed: " << e.what();
    }
    cutter.thread.join();
  }
  EXPECT_EQ(count("SELECT count(*) FROM rallies_written"), 1) << "the lost COMMIT did not land";
  const std::string mine = std::to_string(session);
  EXPECT_EQ(count("SELECT count(*) FROM training_balls WHERE session_id = " + mine), 2);
  EXPECT_EQ(count("SELECT count(*) FROM training_sessions WHERE id = " + mine +
                  " AND status = 'finished' AND fed = 2"),
            1);
  EXPECT_EQ(log_.count("duplicate key"), 0u) << "the replay wrote the balls again";
  EXPECT_EQ(log_.count("no longer this server's"), 0u);
}

// A sweeper's part (PeerFeed::end_expired: the match_over a server writes, by
// Appender::kSweeper, into another server's match its sweep aborted) whose lost COMMIT is pending
// when its replay runs. That transaction holds only the FOR KEY SHARE of its INSERT's foreign key
// check on the match row, which a FOR NO KEY UPDATE does not wait for: the replay would find
// nothing, and its INSERT wait on the key (match_id, first_seq) and fail with a duplicate key once
// the COMMIT lands. It must wait for that COMMIT (FOR UPDATE) and find the part written: the
// call returns, the part stored once.
TEST_F(PeerFeedReplayInDoubtTest,
       ASweepersPartWhoseLostCommitIsPendingWhenItsReplayRunsIsWrittenOnce) {
  // Server C, stalled an hour ago: its heartbeats stand still then, its lease long expired.
  store::StoreOptions stalled;
  const auto then = std::chrono::system_clock::now() - std::chrono::hours(1);
  stalled.clock = [then] { return then; };
  stalled.lease = std::chrono::milliseconds(1000);
  auto c = store::Store::open_target(url_, stalled);
  const std::int64_t theirs = c->create_match(info());
  c->append_events(theirs, part({envelope("match_started", theirs, 0)}, 0));
  // The sweeper, through the proxy as A is: its sweep at open aborts C's match (not A's, whose
  // lease runs), and it ends the match's stream as its feed does.
  store::StoreOptions o;
  o.lease = std::chrono::seconds(60);
  o.outage_wait = outage_wait_;
  auto sweeper = store::Store::open_target(proxy_->url(name_), o);
  ASSERT_EQ(sweeper->aborted_at_open(), 1);
  ASSERT_EQ(sweeper->match_status(theirs), "aborted");
  insert_waits_for_a_standby("match_events", "position('\"match_over\"' in NEW.envelopes) > 0",
                             "NEW.match_id, NEW.first_seq");
  const std::string over =
      api::dump_json(api::event_message("match_over", theirs, 1, match_payload(*sweeper, theirs)));
  {
    Joining cutter;
    cut_and_release(cutter);
    try {
      sweeper->append_events(theirs, part({over}, 1), store::Store::Appender::kSweeper);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "the sweeper's part its lost COMMIT wrote failed: " << e.what();
    }
    cutter.thread.join();
  }
  EXPECT_EQ(count("SELECT count(*) FROM rallies_written"), 1) << "the lost COMMIT did not land";
  EXPECT_EQ(count("SELECT count(*) FROM match_events WHERE match_id = " + std::to_string(theirs) +
                  " AND first_seq = 1"),
            1);
  EXPECT_EQ(stored_seqs(*sweeper, theirs), (std::vector<std::int64_t>{0, 1}));
  EXPECT_EQ(json::parse(sweeper->list_events_after(theirs, 0, 10).records.at(0).envelopes),
            json::array({json::parse(over)}));
  EXPECT_EQ(log_.count("duplicate key"), 0u) << "the replay wrote the part again";
}

// Rally 1's replay in doubt reaches the database and loses its connection there until the writer
// gives up (3 losses, its lost COMMIT's included: the replay's session is ended each time it
// waits for that COMMIT's lock), and so does its take-out. The rally's line says its replay lost
// its connection too often, not that it did not reach the database; the take-out, dropped alone,
// says that the match's later parts store its stream as it was sent (and they do), not that they
// may be dropped with it.
TEST_F(PeerFeedReplayInDoubtTest, ARallyAndATakeOutThatLoseTheirConnectionTooOftenSaySo) {
  {
    MatchRecorder recorder(*a_, id_, match_payload(*a_, id_), &hub_);
    Joining cutter;  // until the match's end is written (finish() waits for the take-out)
    EXPECT_THROW(
        play_one_rally(recorder,
                       [&] {
                         cutter.thread = std::thread([&] {
                           if (!eventually([&] { return waiting("wait_event", "SyncRep") == 1; })) {
                             ADD_FAILURE() << "rally 1's COMMIT did not wait for the standby";
                             return;
                           }
                           proxy_->abandon_open_connections();  // the rally's first loss
                           // The rally's replay twice, then its take-out 3 times.
                           std::vector<std::int64_t> ended;
                           for (int k = 0; k < 5; ++k) {
                             if (!end_a_session_waiting_on_a_lock(ended)) {
                               ADD_FAILURE() << "no write of A waits for the lost COMMIT: " << k;
                               break;
                             }
                           }
                           EXPECT_EQ(waiting("wait_event", "SyncRep"), 1)
                               << "the lost COMMIT is not pending any more";
                           standby_wait(false);  // it lands: the match's later writes go on
                         });
                         const match::PointEvent point = start_rally_1(recorder);
                         EXPECT_THROW(recorder.on_point(point), store::StoreError) << "played";
                         recorder.mark("aborted");  // what the callers do when play_match throws
                         recorder.finish();
                         throw std::runtime_error("the match failed");
                       }),
        std::runtime_error);
  }
  const std::string rally_1 = "match " + std::to_string(id_) + " rally 1: ";
  EXPECT_EQ(log_.count(rally_1 + "the connection was lost during its commit, and its replay lost "
                                 "its connection too often: "),
            1u)
      << "the failed rally's line does not say its replay lost its connection too often";
  EXPECT_EQ(log_.count("its replay did not reach the database"), 0u);
  EXPECT_EQ(log_.count(rally_1 + "not taken out ("), 1u) << "the take-out was made";
  std::size_t lost = 0;  // the take-out's line, with why it was not made
  for (const std::string& line : log_.lines()) {
    lost += line.find(rally_1 + "not taken out (") != std::string::npos &&
            line.find("the connection was lost 3 times under one write") != std::string::npos;
  }
  EXPECT_EQ(lost, 1u) << "the take-out was not dropped for its lost connections";
  EXPECT_EQ(log_.count("(docs/operations.md); its stream is stored as it was sent"), 1u)
      << "the take-out dropped alone does not say the stream is stored as sent";
  EXPECT_EQ(log_.count("may be dropped too"), 0u)
      << "a take-out dropped alone says the later writes may be dropped with it";
  const std::vector<json> here = of(id_, mine_->wait_for(7));
  ASSERT_FALSE(here.empty());
  EXPECT_EQ(here.back()["payload"]["status"], "aborted") << here.back();
  EXPECT_EQ(a_->match_status(id_), "aborted");
  EXPECT_EQ(rows("rallies", " AND idx = 1"), 1) << "taken out";
  EXPECT_EQ(stored_seqs(*a_, id_), seqs(here)) << "the stored stream";
  EXPECT_EQ(stored_envelopes(), here) << "the stored stream is not what A's watchers got";
}

}  // namespace
}  // namespace pingpong::service
