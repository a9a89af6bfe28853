// The event stream of every match (issue 18, Replay; event_rows.hpp): the parts written by the
// match writer (a rally's, in its transaction) and by append_events, and the paged reads.
#include <stdexcept>

#include "server/store/columns.hpp"
#include "server/store/page_tokens.hpp"
#include "server/store/store_impl.hpp"

namespace pingpong::store {

// ---- EventBuffer ----

void EventBuffer::append(std::int64_t seq, std::string_view envelope) {
  if (count_ > 0 && seq != last_seq_ + 1) {
    throw std::logic_error("EventBuffer: seq " + std::to_string(seq) + " after " +
                           std::to_string(last_seq_));
  }
  if (count_ == 0) {
    array_ = "[";
    first_seq_ = seq;
  } else {
    array_ += ',';
  }
  last_at_ = array_.size();
  array_ += envelope;
  last_seq_ = seq;
  ++count_;
}

EventRecord EventBuffer::take(std::optional<int> rally) {
  if (count_ == 0) throw std::logic_error("EventBuffer: nothing to take");
  EventRecord out;
  out.rally = rally;
  out.first_seq = first_seq_;
  out.last_seq = last_seq_;
  array_ += ']';
  out.envelopes = std::move(array_);
  clear();
  return out;
}

EventRecord EventBuffer::peek(std::optional<int> rally) const {
  if (count_ == 0) throw std::logic_error("EventBuffer: nothing to take");
  return {rally, first_seq_, last_seq_, array_ + ']'};
}

void EventBuffer::clear() {
  array_.clear();
  count_ = 0;
  last_at_ = std::string::npos;
}

void EventBuffer::withdraw_last(std::int64_t seq) {
  if (count_ == 0 || seq != last_seq_ || last_at_ == std::string::npos) {
    throw std::logic_error("EventBuffer: seq " + std::to_string(seq) +
                           " is not the last envelope appended");
  }
  if (count_ == 1) {
    clear();
    return;
  }
  array_.resize(last_at_ - 1);  // and the comma before it
  --last_seq_;
  --count_;
  last_at_ = std::string::npos;
}

// ---- writes ----

void Store::Impl::insert_events(database::Connection& db, std::int64_t match_id,
                                const EventRecord& part) {
  auto& st =
      writer_.stmt(db,
                   "INSERT INTO match_events (match_id, first_seq, last_seq, rally, envelopes) "
                   "VALUES (?, ?, ?, ?, ?)");
  st.bind(1, match_id);
  st.bind(2, part.first_seq);
  st.bind(3, part.last_seq);
  if (part.rally) {
    st.bind(4, *part.rally);
  } else {
    st.bind_null(4);
  }
  st.bind(5, part.envelopes);
  st.exec();
}

// Replayed after a lost connection (the part's key is (match, first_seq): written once). On
// PostgreSQL fenced in its transaction (store_leases.cpp): a player's part only while no sweep
// ended the match (FOR SHARE: a sweep waits for this commit, then sees the part), so nothing of a
// stalled server's lands after another server's abort, even before any of its fenced writes. A
// replay in doubt locks the match row first, then looks the key up: it waits for its lost COMMIT
// when that is still running on the server.
void Store::Impl::write_part(database::Connection& db, std::int64_t match_id,
                             const EventRecord& part, Store::Appender by,
                             const std::string& notice) {
  const bool player = by == Appender::kPlayer;
  if (player && fenced(match_id)) return;
  database::Transaction tx(db);
  if (writer_.replaying_in_doubt()) {
    // The lost COMMIT may still be running on the server (waiting for a synchronous standby, its
    // session stalled): its part is not visible yet, and the INSERT would wait on the key
    // (match_id, first_seq), then fail with a duplicate key once it lands. It holds a lock on the
    // match row until it ends (a player's FOR SHARE below, a sweeper's only the FOR KEY SHARE of
    // its INSERT's foreign key check), which the FOR SHARE below would not wait for: FOR NO KEY
    // UPDATE waits for a player's, FOR UPDATE for a sweeper's (lock_match_row), and the lookup
    // after it sees what that COMMIT wrote.
    lock_match_row(db, match_id, /*fenced=*/false,
                   player ? RowLock::kNoKeyUpdate : RowLock::kUpdate);
    auto& had =
        writer_.stmt(db, "SELECT count(*) FROM match_events WHERE match_id = ? AND first_seq = ?");
    had.bind(1, match_id);
    had.bind(2, part.first_seq);
    const bool written = had.step() && had.column(0).as_int64() > 0;
    had.reset();
    if (written) return;  // its notice went with it
  }
  if (fencing()) {
    auto& open = writer_.stmt(db, player ? "SELECT id FROM matches WHERE id = ? AND server_id = ? "
                                           "AND aborted_by IS NULL FOR SHARE"
                                         : "SELECT id FROM matches WHERE id = ? AND aborted_by "
                                           "IS NOT NULL");
    open.bind(1, match_id);
    if (player) open.bind(2, server_id_);
    const bool ours = open.step();
    open.reset();
    if (!ours) {
      if (player) fence(match_id);  // nothing more of it is written
      return;                       // tx rolls back
    }
  }
  if (player) {
    // The player's parts are written in seq order by this server alone (fenced above), so what is
    // stored from this part's first seq on can only be what a lost COMMIT of this match wrote: a
    // rally not played, whose envelopes this part carries as they were sent (the point left out,
    // its seq the next envelope's). Its take-out (match_writer.cpp) deletes that part; when the
    // take-out was not made (dropped, failed), replacing it here still stores each seq once, as
    // the watchers got it, and no key is written twice. Nothing to delete otherwise.
    auto& stale =
        writer_.stmt(db, "DELETE FROM match_events WHERE match_id = ? AND first_seq >= ?");
    stale.bind(1, match_id);
    stale.bind(2, part.first_seq);
    stale.exec();
  }
  insert_events(db, match_id, part);
  if (!notice.empty()) notify(db, {notice});
  tx.commit();
}

void Store::append_events(std::int64_t match_id, EventRecord part, Appender by) {
  impl_->writer_.call(
      [this, match_id, &part, by](database::Connection& db) {
        impl_->write_part(db, match_id, part, by, {});
      },
      Replay::kAlways);
}

void Store::keep_events(std::int64_t match_id, EventRecord part, const std::string& topic,
                        const std::string& body) {
  const std::string notice =
      topic.empty() || !impl_->postgres_ ? std::string() : impl_->notice_text(topic, body);
  auto* impl = impl_.get();
  impl->writer_.post(
      [impl, match_id, part = std::move(part), notice](database::Connection& db) {
        impl->write_part(db, match_id, part, Appender::kPlayer, notice);
      },
      Replay::kDeferred);
}

// ---- reads ----

EventPage Store::list_events(std::int64_t match_id, const PageRequest& page,
                             std::optional<int> rally) const {
  check_page_size(page.page_size);
  EventPage out;
  out.after_seq = page.page_token.empty() ? -1 : decode_index_token('e', page.page_token);
  auto db = impl_->reader();
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  require_match(*db, match_id);
  database::Statement q(*db, std::string("SELECT first_seq, last_seq, rally, envelopes FROM "
                                         "match_events WHERE match_id = ? AND last_seq > ?") +
                                 (rally ? " AND rally = ?" : "") + " ORDER BY first_seq");
  q.bind(1, match_id);
  q.bind(2, out.after_seq);
  if (rally) q.bind(3, *rally);
  std::int64_t taken = 0;  // envelopes of the page so far
  while (q.step()) {
    const std::int64_t first = std::max(q.column(0).as_int64(), out.after_seq + 1);
    const std::int64_t last = q.column(1).as_int64();
    if (taken == page.page_size) {  // a part beyond the page: there is a next one
      out.next_page_token = index_token('e', out.last_seq);
      break;
    }
    EventRecord part;
    if (!q.column(2).is_null()) part.rally = q.column(2).as_int();
    part.first_seq = q.column(0).as_int64();
    part.last_seq = last;
    part.envelopes = q.column(3).as_text();
    out.records.push_back(std::move(part));
    const std::int64_t room = page.page_size - taken;
    if (last - first + 1 > room) {  // the page ends inside this part
      out.last_seq = first + room - 1;
      out.next_page_token = index_token('e', out.last_seq);
      break;
    }
    taken += last - first + 1;
    out.last_seq = last;
  }
  return out;
}

EventPage Store::list_events_after(std::int64_t match_id, std::int64_t after_seq,
                                   int page_size) const {
  PageRequest page;
  page.page_size = page_size;
  if (after_seq >= 0) page.page_token = index_token('e', after_seq);
  return list_events(match_id, page);
}

std::int64_t Store::last_event_seq(std::int64_t match_id) const {
  auto db = impl_->reader();
  database::Statement q(*db, "SELECT MAX(last_seq) FROM match_events WHERE match_id = ?");
  q.bind(1, match_id);
  return q.step() && !q.column(0).is_null() ? q.column(0).as_int64() : -1;
}

}  // namespace pingpong::store
