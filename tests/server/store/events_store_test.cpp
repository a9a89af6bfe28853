// The event stream of a match in the store (issue 18, Replay; schema/0004_events.sql): a rally's
// envelopes are committed with the rally, in its transaction (both or neither), the other parts
// by append_events, and list_events pages them by seq. On both backends (store_backends.hpp).
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/api/errors.hpp"
#include "server/api/json_util.hpp"
#include "server/store/store.hpp"
#include "tests/server/store/store_backends.hpp"

namespace pingpong {
namespace {

using store::EventBuffer;
using store::Store;

std::string envelope(std::int64_t seq, const std::string& type) {
  return R"({"match":1,"payload":{},"seq":)" + std::to_string(seq) + R"(,"type":")" + type + "\"}";
}

class EventsStoreTest : public store::testing::BackendTest {
 protected:
  std::int64_t new_match(Store& s) {
    store::MatchInfo info;
    info.strategy = "corner";
    info.opponent = "beginner";
    return s.create_match(info);
  }
  static match::PointEvent point(int rally) {
    match::PointEvent p;
    p.rally_index = rally;
    p.winner = match::Player::kRobot;
    p.reason_text = "net";
    p.score = {rally + 1, 0};
    return p;
  }
  long long rows(const std::string& sql) const { return count(sql); }
};

TEST(EventBufferTest, TheBufferJoinsTheEnvelopesAsSentAndRefusesAGapInSeq) {
  EventBuffer b;
  EXPECT_TRUE(b.empty());
  EXPECT_THROW(b.take(std::nullopt), std::logic_error);
  b.append(4, envelope(4, "rally_started"));
  b.append(5, envelope(5, "point"));
  EXPECT_THROW(b.append(7, envelope(7, "point")), std::logic_error);
  const store::EventRecord part = b.take(2);
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(part.rally, 2);
  EXPECT_EQ(part.first_seq, 4);
  EXPECT_EQ(part.last_seq, 5);
  EXPECT_EQ(part.envelopes, "[" + envelope(4, "rally_started") + "," + envelope(5, "point") + "]");
  const auto parsed = api::json::parse(part.envelopes);
  ASSERT_EQ(parsed.size(), 2u);
  EXPECT_EQ(parsed[1]["seq"], 5);
  b.append(9, envelope(9, "game_over"));  // a new part may start anywhere
  EXPECT_EQ(b.take(std::nullopt).first_seq, 9);
}

// peek() is take() without emptying; withdraw_last takes back the last envelope appended (one
// never sent), once, so that its seq is the next one's.
TEST(EventBufferTest, PeekKeepsThePartAndWithdrawLastTakesBackTheLastEnvelopeOnly) {
  EventBuffer b;
  EXPECT_THROW(b.peek(std::nullopt), std::logic_error);
  EXPECT_THROW(b.withdraw_last(0), std::logic_error);
  b.append(4, envelope(4, "rally_started"));
  b.append(5, envelope(5, "ball_incoming"));
  b.append(6, envelope(6, "point"));
  const store::EventRecord seen = b.peek(1);
  EXPECT_FALSE(b.empty());
  EXPECT_THROW(b.withdraw_last(5), std::logic_error) << "not the last";
  b.withdraw_last(6);
  EXPECT_THROW(b.withdraw_last(5), std::logic_error) << "once between appends";
  b.append(6, envelope(6, "match_over"));  // the withdrawn seq is the next envelope's
  const store::EventRecord part = b.take(1);
  EXPECT_EQ(seen.envelopes, "[" + envelope(4, "rally_started") + "," +
                                envelope(5, "ball_incoming") + "," + envelope(6, "point") + "]");
  EXPECT_EQ(part.envelopes, "[" + envelope(4, "rally_started") + "," +
                                envelope(5, "ball_incoming") + "," + envelope(6, "match_over") +
                                "]");
  EXPECT_EQ(part.first_seq, 4);
  EXPECT_EQ(part.last_seq, 6);
  b.append(7, envelope(7, "point"));
  b.withdraw_last(7);  // the only one: the buffer is empty, and a new part may start anywhere
  EXPECT_TRUE(b.empty());
  b.append(7, envelope(7, "match_over"));
  b.clear();
  EXPECT_TRUE(b.empty());
}

// When on_point returns, the rally and its envelopes are both visible to another connection
// (no flush); and when the events cannot be written the rally is not written either.
TEST_P(EventsStoreTest, ARallysEventsAreCommittedInTheRallysTransaction) {
  auto s = open();
  const auto id = new_match(*s);
  EventBuffer events;
  auto w = s->match_writer(id, &events);
  events.append(0, envelope(0, "match_started"));
  s->append_events(id, events.take(std::nullopt));
  w->on_rally_started(0, match::Player::kRobot);
  events.append(1, envelope(1, "rally_started"));
  events.append(2, envelope(2, "point"));
  w->on_point(point(0));
  EXPECT_TRUE(events.empty()) << "the writer takes the rally's envelopes";
  const std::string mine = " WHERE match_id = " + std::to_string(id);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM rallies" + mine), 1);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM match_events" + mine +
                 " AND rally = 0 AND first_seq = 1 "
                 "AND last_seq = 2"),
            1);

  // A part already holds seq 3: the next rally's events (3, 4) cannot be inserted, so the rally
  // is rolled back with them and on_point throws.
  store::EventRecord clash{std::nullopt, 3, 3, "[" + envelope(3, "game_over") + "]"};
  s->append_events(id, clash);
  w->on_rally_started(1, match::Player::kOpponent);
  events.append(3, envelope(3, "rally_started"));
  events.append(4, envelope(4, "point"));
  EXPECT_THROW(w->on_point(point(1)), store::StoreError);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM rallies" + mine), 1);
  EXPECT_EQ(rows("SELECT rallies FROM matches WHERE id = " + std::to_string(id)), 1);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM match_events" + mine + " AND rally = 1"), 0);
  EXPECT_NO_THROW(s->flush());
}

// A rally whose write fails (here a trigger refuses it; in play, the database away past
// outage_wait) leaves its envelopes in the buffer, as they were: they are the caller's to store
// with the next part written (issue 20), so the stored stream has no gap where the rally was.
// The next rally committed stores them with its own, in order, as its part.
TEST_P(EventsStoreTest, ARallyWhoseWriteFailsLeavesItsEnvelopesBufferedAndTheStreamHasNoGap) {
  auto s = open();
  const auto id = new_match(*s);
  if (postgres()) {
    exec(
        "CREATE FUNCTION refuse_rally() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN RAISE "
        "EXCEPTION 'rally refused by the test'; END $$; CREATE TRIGGER no_rally_1 BEFORE INSERT "
        "ON rallies FOR EACH ROW WHEN (NEW.idx = 1) EXECUTE FUNCTION refuse_rally()");
  } else {
    exec(
        "CREATE TRIGGER no_rally_1 BEFORE INSERT ON rallies WHEN NEW.idx = 1 BEGIN "
        "SELECT RAISE(ABORT, 'rally refused by the test'); END");
  }
  EventBuffer events;
  auto w = s->match_writer(id, &events);
  events.append(0, envelope(0, "match_started"));
  s->append_events(id, events.take(std::nullopt));
  std::int64_t seq = 1;
  const auto play = [&](int r) {
    w->on_rally_started(r, match::Player::kRobot);
    events.append(seq, envelope(seq, "rally_started"));
    ++seq;
    events.append(seq, envelope(seq, "point"));
    ++seq;
    w->on_point(point(r));
  };
  play(0);
  EXPECT_TRUE(events.empty());
  EXPECT_THROW(play(1), store::StoreError);
  ASSERT_FALSE(events.empty()) << "the failed rally's envelopes were dropped";
  const store::EventRecord kept = events.peek(1);
  EXPECT_EQ(kept.first_seq, 3);
  EXPECT_EQ(kept.last_seq, 4);
  EXPECT_EQ(kept.envelopes, "[" + envelope(3, "rally_started") + "," + envelope(4, "point") + "]");
  play(2);
  EXPECT_TRUE(events.empty()) << "stored with the next rally";
  const std::string mine = " WHERE match_id = " + std::to_string(id);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM rallies" + mine), 2);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM match_events" + mine +
                 " AND rally = 2 AND first_seq = 3 AND last_seq = 6"),
            1);
  const store::EventPage page = s->list_events_after(id, -1, 100);
  std::vector<std::int64_t> stored;
  for (const auto& part : page.records) {
    for (const auto& e : api::json::parse(part.envelopes)) stored.push_back(e["seq"]);
  }
  EXPECT_EQ(stored, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_NO_THROW(s->flush());
}

TEST_P(EventsStoreTest, PagesCountEnvelopesAcrossPartsAndFilterByRally) {
  auto s = open();
  const auto id = new_match(*s);
  // match_started (0), rally 0 (1–4), rally 1 (5–9) with a game_over (10), match_over (11).
  const auto add = [&](std::optional<int> rally, std::int64_t first, std::int64_t last) {
    EventBuffer b;
    for (auto q = first; q <= last; ++q) b.append(q, envelope(q, "x"));
    s->append_events(id, b.take(rally));
  };
  add(std::nullopt, 0, 0);
  add(0, 1, 4);
  add(1, 5, 9);
  add(1, 10, 10);
  add(std::nullopt, 11, 11);

  std::vector<std::int64_t> seen;
  store::PageRequest page{5, ""};
  for (int pages = 0;; ++pages) {
    ASSERT_LT(pages, 10);
    const store::EventPage p = s->list_events(id, page);
    EXPECT_LE(p.last_seq - p.after_seq, 5);
    for (const auto& r : p.records) {
      for (auto q = std::max(r.first_seq, p.after_seq + 1); q <= std::min(r.last_seq, p.last_seq);
           ++q) {
        seen.push_back(q);
      }
    }
    if (!p.next_page_token) break;
    page.page_token = *p.next_page_token;
  }
  ASSERT_EQ(seen.size(), 12u);
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], static_cast<std::int64_t>(i));

  const store::EventPage one = s->list_events(id, {200, ""}, 1);
  ASSERT_EQ(one.records.size(), 2u) << "rally 1 and the game_over it ended the game with";
  EXPECT_EQ(one.records[0].first_seq, 5);
  EXPECT_EQ(one.records[1].first_seq, 10);
  EXPECT_FALSE(one.next_page_token);
  EXPECT_TRUE(s->list_events(id, {200, ""}, 7).records.empty());

  EXPECT_THROW(s->list_events(id + 1, {50, ""}), store::NotFound);  // 404 at the edge
  EXPECT_THROW(s->list_events(id, {0, ""}), store::BadQuery);
  EXPECT_THROW(s->list_events(id, {50, "zz"}), store::BadPageToken);
}

PINGPONG_ON_EVERY_BACKEND(EventsStoreTest);

}  // namespace
}  // namespace pingpong
