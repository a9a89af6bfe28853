// The stored event stream of a match (issue 18, Replay; schema/0004_events.sql): the envelopes
// its watchers got on /ws, as the text they got, kept in parts of consecutive seq (a rally's
// events, match_started, a game_over, match_over). Plain rows: the store neither builds nor
// reads the envelopes (server/service builds them, server/api slices the pages).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pingpong::store {

// One part of a match's stream: the envelopes with seq first_seq … last_seq (every one between),
// as one JSON array's text.
struct EventRecord {
  std::optional<int> rally;  // the rally's index; none for match_started and match_over
  std::int64_t first_seq = 0;
  std::int64_t last_seq = 0;
  std::string envelopes;  // "[{…},{…}]"
};

// A page of a match's events (Store::list_events): the parts that hold the page's envelopes,
// which are those with after_seq < seq ≤ last_seq (the first and last part may hold more).
struct EventPage {
  std::vector<EventRecord> records;
  std::int64_t after_seq = -1;
  std::int64_t last_seq = -1;
  std::optional<std::string> next_page_token;  // nullopt on the last page
};

// The envelopes of the part of the stream in play, in the order they are sent: the match
// service appends each envelope before it hands it to the hub, and takes a part out where the
// stream is stored (the match writer takes the rally's at on_point, in the rally's transaction).
// Not thread-safe: the match thread's.
class EventBuffer {
 public:
  // `envelope` is the text sent; its seq follows the previous one's (std::logic_error if not).
  void append(std::int64_t seq, std::string_view envelope);
  bool empty() const { return count_ == 0; }
  // The envelopes appended since the last take, as the part of `rally`; the buffer is emptied.
  // std::logic_error when it is empty.
  EventRecord take(std::optional<int> rally);
  // take()'s part without emptying the buffer (the match writer's: it empties it with clear()
  // once the rally is committed, and a rally whose write failed leaves its envelopes here, to be
  // stored with the next part). std::logic_error when it is empty.
  EventRecord peek(std::optional<int> rally) const;
  void clear();
  // Takes back the last envelope appended, which has `seq`: one that was never sent (the point of
  // a rally whose write failed), so that `seq` is the next one's and the stream has no gap. Once
  // between two appends; std::logic_error when the last envelope is not `seq`'s.
  void withdraw_last(std::int64_t seq);

 private:
  std::string array_;  // "[e0,e1,…" (the closing bracket is added by take)
  std::int64_t first_seq_ = 0;
  std::int64_t last_seq_ = -1;
  int count_ = 0;
  std::size_t last_at_ = std::string::npos;  // where the last envelope starts in array_
};

}  // namespace pingpong::store
