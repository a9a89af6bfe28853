// The WebSocket hub: who watches which match. Match threads publish encoded events; the hub hands
// each to the sessions subscribed to that match or to "all". Thread-safe. publish() never blocks
// on a session: Subscriber::deliver must only queue (a session posts to its strand and drops
// itself when its queue is over its bound).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace pingpong::hub {

using Message = std::shared_ptr<const std::string>;

class Subscriber {
 public:
  virtual ~Subscriber() = default;
  // Called on the publisher's thread, with no hub lock held. Must not block.
  virtual void deliver(std::int64_t match_id, const Message& message) = 0;
};

class Hub {
 public:
  // The subscriber is held weakly: a destroyed one is skipped and forgotten. Answers whether the
  // match's last message (publish_last) was already handed out: then this subscriber gets nothing
  // more of that match from the hub (the session sends the stored Match instead). Without that,
  // a session subscribing while the match ends could send match_over twice, or never.
  [[nodiscard]] bool subscribe(std::int64_t match_id, const std::shared_ptr<Subscriber>& subscriber);
  void subscribe_all(const std::shared_ptr<Subscriber>& subscriber);
  void unsubscribe(std::int64_t match_id, const Subscriber* subscriber);
  void unsubscribe_all(const Subscriber* subscriber);
  // Every subscription of `subscriber` (a session that closes).
  void remove(const Subscriber* subscriber);

  // Hands `message` to every subscriber of `match_id` and of "all" (each once).
  void publish(std::int64_t match_id, const Message& message);
  // publish() for the match's last message (match_over): the match is remembered as ended, under
  // the same lock as the handing out, for subscribe() (the last kEndedKept matches), and its
  // subscriptions are forgotten.
  void publish_last(std::int64_t match_id, const Message& message);
  static constexpr std::size_t kEndedKept = 4096;

  // Subscriptions: of one match (not counting "all"), and of "all".
  std::size_t subscribers(std::int64_t match_id) const;
  std::size_t all_subscribers() const;
  // Sessions currently open (counted by the sessions themselves; GET /api/health may show it).
  std::size_t sessions() const;
  void session_opened();
  void session_closed();

 private:
  using Weak = std::weak_ptr<Subscriber>;
  struct Entry {
    const Subscriber* key;
    Weak ref;
  };
  static void add(std::vector<Entry>& list, const std::shared_ptr<Subscriber>& s);
  static void erase(std::vector<Entry>& list, const Subscriber* s);
  void publish(std::int64_t match_id, const Message& message, bool last);

  mutable std::mutex mutex_;
  std::map<std::int64_t, std::vector<Entry>> by_match_;
  std::vector<Entry> all_;
  std::set<std::int64_t> ended_;           // matches whose last message was handed out
  std::deque<std::int64_t> ended_order_;   // the same, oldest first (bounds ended_)
  std::size_t sessions_ = 0;
};

}  // namespace pingpong::hub
