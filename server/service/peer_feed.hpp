// The other servers on one PostgreSQL (issue 20): what they tell this one through the store's
// notices (store/notices.hpp), relayed here by a thread of its own.
//   "event"     a match's envelope (match_recorder.cpp): handed to the hub in seq order, with no
//               gap and no repeat; an envelope too large for a notice, or one missed while the
//               feed reconnected, is read from the stored stream once it is there (a rally's at
//               its point). So a watcher on any server gets any match's events.
//   "settings"  a strategy's configuration or the objectives changed: Settings reloads.
//   "command"   a coach's set_objectives / set_strategy for a match running here (sent by
//               forward_command on the server the coach is connected to): applied from the next
//               rally, as if sent here.
// And when a server's lease expires (store_leases.cpp), the sweeping server ends its matches'
// streams: a match_over (the Match, aborted) stored after their last envelope and sent to all.
// Nothing for SQLite (one server).
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "server/api/json_util.hpp"
#include "server/store/notices.hpp"

namespace pingpong::store {
class Store;
}
namespace pingpong::hub {
class Hub;
}

namespace pingpong::service {

class Settings;
class MatchService;

class PeerFeed {
 public:
  // Everything given must outlive the feed; hub, settings and matches may be nullptr.
  PeerFeed(store::Store& store, hub::Hub* hub, Settings* settings, MatchService* matches);
  ~PeerFeed();  // stop()
  PeerFeed(const PeerFeed&) = delete;
  PeerFeed& operator=(const PeerFeed&) = delete;

  // Starts the thread (nothing when the store is not shared). StoreError when the first feed
  // cannot connect; later losses are retried every second, and logged.
  void start();
  void stop();
  // A watcher here subscribed to match `id`, running on another server (ws_conversation.cpp):
  // unless the feed follows it already, it does from now on, starting with the last envelope
  // of its stored stream (handed out at once), so that nothing after it is missed, even while
  // the feed reconnects (caught up from the stored stream, in seq order, no gap, no repeat).
  // Any thread; done on the feed's.
  void follow(std::int64_t id);

 private:
  void relay(std::shared_ptr<store::NoticeFeed> feed);  // the thread
  void on_notice(const store::Notice& n);
  void on_event(const std::string& body);
  void on_command(const std::string& body);
  void end_expired(std::int64_t id);
  void start_following(std::int64_t id);
  // Hands out match `id`'s stored envelopes from next_[id] on.
  void catch_up(std::int64_t id);
  void deliver(std::int64_t id, std::int64_t seq, std::string text, bool last);
  bool ended(std::int64_t id) const { return ended_.count(id) > 0; }

  store::Store& store_;
  hub::Hub* hub_;
  Settings* settings_;
  MatchService* matches_;
  // The relay thread's alone (everything below is handled on it).
  std::map<std::int64_t, std::int64_t> next_;  // a followed match's next seq to hand out
  std::set<std::int64_t> ended_;               // matches whose match_over was handed out
  std::deque<std::int64_t> ended_order_;       // the same, oldest first (bounds ended_)
  static constexpr std::size_t kEndedKept = 4096;
  std::set<std::string> commands_;          // the ids of the commands applied (forward_command's)
  std::deque<std::string> commands_order_;  // the same, oldest first (bounds commands_)
  static constexpr std::size_t kCommandsKept = 4096;
  // The matches a lease sweep aborted, queued by the store's callback for the thread, and those
  // follow() was asked for.
  std::mutex expired_mutex_;
  std::vector<std::int64_t> expired_;
  std::vector<std::int64_t> to_follow_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// An "event" notice's body: "<match> <seq> <last 0|1> <envelope>", the envelope left out when
// it would not fit a notice (the other servers then read it from the stored stream).
std::string event_notice(std::int64_t match, std::int64_t seq, bool last,
                         const std::string& envelope);

// A coach's command (set_objectives / set_strategy, already validated) for match `id`, which
// runs on another server: sent to it, with an id of its own (the receiver applies each id once).
// The objectives_changed / strategy_changed of its stream tell from which rally it applies.
void forward_command(store::Store& store, std::int64_t id, const std::string& type,
                     const api::json& payload);

}  // namespace pingpong::service
