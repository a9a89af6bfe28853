// The PeerFeed and the match recorder (issue 20) when the database goes away under a match
// (tests/server/service/peer_feed_support.hpp's Outage): the match_over announced while its end
// is kept is the row stored once the database is back, however the match ended (over, stopped,
// failed, stopped before it began), an end whose COMMIT is in doubt ends once for the other
// server's watchers, and a rally whose COMMIT is in doubt past outage_wait is not stored.
#include <algorithm>
#include <numeric>

#include "tests/server/service/peer_feed_support.hpp"

// One test here stops the database under two stores, whose connection may be lost while a
// prepared statement runs: libpqxx 6.4 then leaks a libpq result (postgres_restart_test.cpp
// says how), which LeakSanitizer would report; the library's, suppressed in this binary only.
extern "C" const char* __lsan_default_suppressions() { return "leak:PQmakeEmptyPGresult\n"; }

namespace pingpong::service {
namespace {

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
  Watching b(url_, watcher_options(o));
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

// A match stopped during an outage, after a rally whose serve landed (a serve is not a return:
// not a landing of the row) and whose return did not, and a rally cut short by the stop after
// its return landed (never committed): its kept match_over says what the row will (stopped, no
// winner, the score of the last committed rally, no game, and a null mean landing error though
// the summary's mean is not 0), field for field.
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
    match::StrikePlanInfo serve;
    serve.serve = true;
    recorder.on_strike_planned(plan, match::ShotIntent{}, serve);
    match::StrikeExecuted served;  // the serve, landed
    served.hit = true;
    served.landed = true;
    served.landing = {0.5, 0.5};
    recorder.on_strike_executed(served);
    match::StrikePlanInfo info;
    info.strike_in_rally = 1;
    recorder.on_strike_planned(plan, match::ShotIntent{}, info);
    match::StrikeExecuted strike;
    strike.strike_in_rally = 1;
    strike.hit = true;  // into the net: it never landed
    strike.hit_net = true;
    recorder.on_strike_executed(strike);
    match::PointEvent point;
    point.winner = match::Player::kOpponent;
    point.reason_text = "net";
    point.score = {0, 1};
    recorder.on_point(point);  // committed
    down.stop();
    recorder.on_rally_started(1, match::Player::kRobot);
    recorder.on_strike_planned(plan, match::ShotIntent{}, info);
    match::StrikeExecuted landed;  // stopped after this return landed
    landed.rally_index = 1;
    landed.strike_in_rally = 1;
    landed.hit = true;
    landed.landed = true;
    landed.on_opponent_half = true;
    landed.landing = {0.25, 0.5};
    recorder.on_strike_executed(landed);
    match::MatchSummary summary;
    summary.stopped = true;
    summary.winner = match::Player::kOpponent;  // the leader
    summary.rallies = 1;
    summary.robot_strikes = 2;
    summary.robot_returns_on_table = 1;
    summary.mean_landing_error = 0.25;
    summary.robot_losses.net = 1;
    summary.median_plans = 1.0;
    summary.opponent_points = 1;
    summary.event_hash = 0xfedcba9876543210ULL;
    recorder.on_match_over(summary);
    recorder.finish();
  }
  const std::vector<json> here = of(id, mine->wait_for(11));
  ASSERT_EQ(seqs(here), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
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
          return a->match_status(id) == "stopped" && a->last_event_seq(id) == 10;
        } catch (const std::exception&) {
          return false;  // not reconnected yet
        }
      },
      std::chrono::seconds(30)));
  EXPECT_NO_THROW(a->flush());
  EXPECT_EQ(over["payload"], match_payload(*a, id));
}

// A match that fails during an outage (its next rally's write fails: play_match throws, and the
// caller marks it aborted through the recorder): its kept match_over is the row it will store,
// aborted at the mark's time, with the committed rally's score, totals and running mean, not
// the failed rally's score nor a row as created.
TEST_F(PeerFeedTest, AMatchThatFailsDuringAnOutageAnnouncesTheRowItWillStore) {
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
    EXPECT_THROW(
        play_one_rally(recorder,
                       [&] {
                         down.stop();
                         const match::PointEvent point = start_rally_1(recorder);
                         EXPECT_THROW(recorder.on_point(point), store::StoreError)
                             << "written during the outage";
                         recorder.mark("aborted");  // what the callers do when play_match throws
                         recorder.finish();
                         throw std::runtime_error(
                             "the match failed");  // play_match's end: not the game nor more
                       }),
        std::runtime_error);
  }
  const std::vector<json> here = of(id, mine->wait_for(7));
  ASSERT_FALSE(here.empty());
  const json over = here.back();
  ASSERT_EQ(over["type"], "match_over") << over;
  EXPECT_EQ(over["payload"]["status"], "aborted");
  EXPECT_TRUE(over["payload"]["finished_at"].is_string()) << over;
  EXPECT_EQ(over["payload"]["score"], json::array({1, 0})) << over;
  EXPECT_EQ(over["payload"]["rallies"], 1) << over;
  EXPECT_EQ(over["payload"]["robot_strikes"], 1) << over;
  EXPECT_EQ(over["payload"]["robot_returns_on_table"], 1) << over;
  EXPECT_EQ(over["payload"]["mean_landing_error"], 0.125) << over;
  down.end();
  ASSERT_TRUE(eventually(
      [&] {
        try {
          return a->match_status(id) == "aborted" &&
                 a->last_event_seq(id) == over["seq"].get<std::int64_t>();
        } catch (const std::exception&) {
          return false;  // not reconnected yet
        }
      },
      std::chrono::seconds(30)));
  EXPECT_NO_THROW(a->flush());
  EXPECT_EQ(over["payload"], match_payload(*a, id));
  // Nothing of the stream is lost and it has no gap (another server's feed reads it in seq
  // order): the failed rally's envelopes the watchers got are stored, and its point, never
  // announced, has no seq (the match_over took it).
  const std::vector<std::int64_t> all = seqs_up_to(over["seq"].get<std::int64_t>());
  EXPECT_EQ(seqs(here), all) << "A's watchers";
  EXPECT_EQ(stored_seqs(*a, id), all) << "the stored stream";
  const auto points =
      std::count_if(here.begin(), here.end(), [](const json& m) { return m["type"] == "point"; });
  EXPECT_EQ(points, 1) << "the failed rally's point was announced";
}

// A match stopped before it began (queued behind another on the one worker) while the
// database is away: the service marks it through its recorder, and the match_over says what
// the row will (stopped, at the mark's time), not an abort.
TEST_F(PeerFeedTest, AMatchStoppedBeforeItBeganDuringAnOutageAnnouncesTheRowItWillStore) {
  using std::chrono::milliseconds;
  store::StoreOptions o;
  o.lease = milliseconds(3000);
  o.outage_wait = milliseconds(300);
  auto a = store::Store::open_target(url_, o);
  Settings settings(a.get());
  hub::Hub hub;
  auto inbox = std::make_shared<Inbox>();
  hub.subscribe_all(inbox);
  MatchServiceOptions options;
  options.workers = 1;
  options.time_scale = 0.05;
  MatchService matches(*a, settings, &hub, options);
  const json request{
      {"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 7}, {"pace", "realtime"}};
  const auto playing = matches.start(request).at("id").get<std::int64_t>();
  const auto queued = matches.start(request).at("id").get<std::int64_t>();
  ASSERT_TRUE(eventually([&] { return !of(playing, inbox->wait_for(0)).empty(); }));
  Outage down{*pg_};
  down.stop();
  matches.stop(queued);
  const std::vector<json> got = of(queued, inbox->wait_for(0));
  ASSERT_EQ(got.size(), 1u);
  const json over = got.back();
  ASSERT_EQ(over["type"], "match_over") << over;
  EXPECT_EQ(over["payload"]["status"], "stopped") << over;
  EXPECT_TRUE(over["payload"]["finished_at"].is_string()) << over;
  down.end();  // the playing match failed meanwhile, or ends with the service
  ASSERT_TRUE(eventually(
      [&] {
        try {
          return a->match_status(queued) == "stopped" && a->last_event_seq(queued) == 0;
        } catch (const std::exception&) {
          return false;  // not reconnected yet
        }
      },
      std::chrono::seconds(30)));
  EXPECT_EQ(over["payload"], match_payload(*a, queued));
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
  Watching b(url_, watcher_options(o));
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
      try {
        auto db = database::open_postgres(url);  // its own: the database may have restarted
        db->exec("ALTER SYSTEM RESET synchronous_standby_names");
        db->exec("SELECT pg_reload_conf()");
      } catch (const std::exception& e) {
        ADD_FAILURE() << "synchronous_standby_names not reset: " << e.what();
      }
    }
  } reset{url_};
  ASSERT_NO_FATAL_FAILURE(standby_wait(true));
  // The raw notices A sends, as any other server hears them (the feed drops repeats by seq: a
  // second end would not reach B's watchers, but it would be here).
  auto spy = b.store->notice_feed();
  Outage down{*pg_};  // destroyed before `reset`: the database is up for it
  std::int64_t ended = 0;
  {
    Joining ender;
    if (!outage) ender.thread = std::thread([&] { ended = end_sessions_waiting_for_a_standby(); });
    MatchRecorder recorder(*a, id, match_payload(*a, id), &hub_a);
    play_one_rally(recorder, [&] {
      EXPECT_EQ(seqs(of(id, b.inbox->wait_for(5))), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
      if (outage) down.stop();
    });
  }
  if (outage) {
    down.end();
    spy = b.store->notice_feed();  // the first one's connection went with the database; the
                                   // end's notice is sent after the end's COMMIT, ended below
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
  // What B's watchers got is the row play_one_rally leaves, read on B.
  const store::MatchRecord row = b.store->get_match(id);
  const json& got = over["payload"];
  EXPECT_EQ(got["status"], "finished");
  EXPECT_EQ(got["winner"], "robot");
  ASSERT_TRUE(row.finished_at.has_value());
  EXPECT_EQ(got["finished_at"], *row.finished_at);
  EXPECT_EQ(got["games"], json::array({json::array({1, 0})}));
  EXPECT_EQ(got["score"], json::array({0, 0}));
  EXPECT_EQ(got["rallies"], 1);
  EXPECT_EQ(got["mean_landing_error"], 0.125);
  EXPECT_EQ(got["median_plans"], 2.0);
  EXPECT_EQ(got["event_hash"], "00c0ffee12345678");
  EXPECT_EQ(row.event_hash, std::optional<std::string>("00c0ffee12345678"));
  EXPECT_EQ(got, match_payload(*b.store, id)) << "not the stored row";
  EXPECT_EQ(of(id, mine->wait_for(7)), there) << "A's watchers and B's";
  EXPECT_EQ(b.store->last_event_seq(id), 6);
  const auto stored = b.store->list_events_after(id, 5, 10);
  ASSERT_EQ(stored.records.size(), 1u);
  EXPECT_EQ(json::parse(stored.records[0].envelopes), json::array({over}));
  // Ended once: one stored match_over in the whole stream, one last notice of the match.
  int stored_ends = 0;
  for (const auto& r : b.store->list_events_after(id, 0, 200).records) {
    for (const json& e : json::parse(r.envelopes)) stored_ends += e["type"] == "match_over";
  }
  EXPECT_EQ(stored_ends, 1);
  int last_notices = 0;
  const std::string last_of_this = std::to_string(id) + " ";
  const auto until = std::chrono::steady_clock::now() + milliseconds(500);
  while (std::chrono::steady_clock::now() < until) {
    for (const store::Notice& n : spy->wait(milliseconds(50))) {
      std::istringstream body(n.body);
      std::int64_t match = 0, seq = 0;
      int last = 0;
      if (n.topic == "event" && body >> match >> seq >> last && match == id && last == 1) {
        ++last_notices;
      }
    }
  }
  EXPECT_EQ(last_notices, 1) << "the match's end announced " << last_notices << " times";
}

TEST_F(PeerFeedTest, AMatchEndWhoseCommitIsInDoubtEndsOnceForTheOtherServersWatchers) {
  end_in_doubt(false);
}

TEST_F(PeerFeedTest, AKeptMatchEndWhoseCommitIsInDoubtEndsOnceForTheOtherServersWatchers) {
  end_in_doubt(true);
}

// A rally whose COMMIT is in doubt when the outage outlasts outage_wait (postgres_restart_test's
// technique: a trigger on its insert makes the COMMIT wait for a synchronous standby that does
// not exist, and the database is stopped meanwhile: committed, the answer lost). Its point is
// not announced and the match fails, so its match_over says the rally was not played; once the
// database is back, what the lost COMMIT wrote (the rally, its strikes, its part of the stream,
// its totals in the row) is taken out: the stored row is A's match_over field for field, the
// rallies table has the committed rally alone, and the stored stream is the one A's watchers
// got, each seq once, the in-doubt rally's point in neither.
TEST_F(PeerFeedTest, AMatchWhoseRallyCommitIsInDoubtPastTheOutageWaitStoresWhatItAnnounced) {
  using std::chrono::milliseconds;
  auto admin = database::open_postgres(url_);
  admin->exec("ALTER DATABASE " + name_ + " SET synchronous_commit = local");  // the stores'
  store::StoreOptions o;
  o.lease = milliseconds(3000);  // A's kept writes go with its first heartbeat once it is back
  o.outage_wait = milliseconds(300);
  auto a = store::Store::open_target(url_, o);
  hub::Hub hub_a;
  auto mine = std::make_shared<Inbox>();
  hub_a.subscribe_all(mine);
  const auto id = a->create_match(info());
  rally_1_waits_for_a_standby(*admin);
  struct Reset {  // whatever happens, the server commits without a standby again
    std::string url;
    ~Reset() {
      try {
        auto db = database::open_postgres(url);  // its own: the database restarted
        db->exec("ALTER SYSTEM RESET synchronous_standby_names");
        db->exec("SELECT pg_reload_conf()");
      } catch (const std::exception& e) {
        ADD_FAILURE() << "synchronous_standby_names not reset: " << e.what();
      }
    }
  } reset{url_};
  ASSERT_NO_FATAL_FAILURE(standby_wait(true));
  admin.reset();      // the database stops below
  Outage down{*pg_};  // destroyed before `reset`: the database is up for it
  {
    MatchRecorder recorder(*a, id, match_payload(*a, id), &hub_a);
    fail_rally_1_in_doubt(recorder, [&] { down.stop(); });  // stops the database meanwhile
  }
  const std::vector<json> here = of(id, mine->wait_for(7));
  ASSERT_FALSE(here.empty());
  const json over = here.back();
  ASSERT_EQ(over["type"], "match_over") << over;
  EXPECT_EQ(over["payload"]["status"], "aborted");
  EXPECT_EQ(over["payload"]["rallies"], 1) << over;
  EXPECT_EQ(over["payload"]["score"], json::array({1, 0})) << over;
  down.end();
  // Its trigger's row, in the rally's transaction (which nothing takes out): committed.
  EXPECT_EQ(count("SELECT count(*) FROM rallies_written"), 1)
      << "the lost COMMIT did not write rally 1: not in doubt";
  ASSERT_TRUE(eventually(
      [&] {
        try {
          return a->match_status(id) == "aborted" &&
                 a->last_event_seq(id) == over["seq"].get<std::int64_t>();
        } catch (const std::exception&) {
          return false;  // not reconnected yet
        }
      },
      std::chrono::seconds(30)));
  EXPECT_NO_THROW(a->flush());
  EXPECT_EQ(over["payload"], match_payload(*a, id)) << "not the stored row";
  const std::string mine_only = " WHERE match_id = " + std::to_string(id);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine_only), 1);
  EXPECT_EQ(count("SELECT count(*) FROM rallies" + mine_only + " AND idx = 1"), 0)
      << "the rally its match_over says was not played is stored";
  EXPECT_EQ(count("SELECT count(*) FROM strikes WHERE rally_id IN (SELECT id FROM rallies" +
                  mine_only + ")"),
            1);
  const std::vector<std::int64_t> all = seqs_up_to(over["seq"].get<std::int64_t>());
  EXPECT_EQ(seqs(here), all) << "A's watchers";
  EXPECT_EQ(stored_seqs(*a, id), all) << "the stored stream";
  int points = 0, stored_points = 0;
  for (const json& m : here) points += m["type"] == "point";
  for (const auto& r : a->list_events_after(id, -1, 200).records) {
    for (const json& e : json::parse(r.envelopes)) stored_points += e["type"] == "point";
  }
  EXPECT_EQ(points, 1) << "the in-doubt rally's point was announced";
  EXPECT_EQ(stored_points, 1) << "the in-doubt rally's point is stored";
}

}  // namespace
}  // namespace pingpong::service
