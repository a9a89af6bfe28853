// The PeerFeed (issue 20) against a throw-away PostgreSQL (tests/support/postgres_server.hpp):
// server A's notices, crafted here, reach server B's hub in seq order with no gap and no repeat
// (a notice without its envelope, a gap, a repeat, something after the match_over), a
// match_over numbered below what was handed out is still sent, numbered next, the match of a
// server whose lease expired is ended for B's watchers, its match_over stored, and a command's
// notice sent again is applied once. The outages: peer_feed_outage_test.cpp.
#include "tests/server/service/peer_feed_support.hpp"

namespace pingpong::service {
namespace {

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
