#include "server/hub/hub.hpp"

#include <algorithm>

namespace pingpong::hub {

void Hub::add(std::vector<Entry>& list, const std::shared_ptr<Subscriber>& s) {
  for (const auto& e : list) {
    if (e.key == s.get()) return;
  }
  // Forget the entries of destroyed subscribers while we are here.
  std::erase_if(list, [](const Entry& e) { return e.ref.expired(); });
  list.push_back({s.get(), s});
}

void Hub::erase(std::vector<Entry>& list, const Subscriber* s) {
  std::erase_if(list, [s](const Entry& e) { return e.key == s || e.ref.expired(); });
}

bool Hub::subscribe(std::int64_t match_id, const std::shared_ptr<Subscriber>& subscriber) {
  std::lock_guard lock(mutex_);
  if (ended_.contains(match_id)) return true;  // nothing more will come: no entry to keep
  add(by_match_[match_id], subscriber);
  return false;
}

void Hub::subscribe_all(const std::shared_ptr<Subscriber>& subscriber) {
  std::lock_guard lock(mutex_);
  add(all_, subscriber);
}

void Hub::unsubscribe(std::int64_t match_id, const Subscriber* subscriber) {
  std::lock_guard lock(mutex_);
  auto it = by_match_.find(match_id);
  if (it == by_match_.end()) return;
  erase(it->second, subscriber);
  if (it->second.empty()) by_match_.erase(it);
}

void Hub::unsubscribe_all(const Subscriber* subscriber) {
  std::lock_guard lock(mutex_);
  erase(all_, subscriber);
}

void Hub::remove(const Subscriber* subscriber) {
  std::lock_guard lock(mutex_);
  erase(all_, subscriber);
  for (auto it = by_match_.begin(); it != by_match_.end();) {
    erase(it->second, subscriber);
    it = it->second.empty() ? by_match_.erase(it) : std::next(it);
  }
}

void Hub::publish(std::int64_t match_id, const Message& message) {
  publish(match_id, message, false);
}

void Hub::publish_last(std::int64_t match_id, const Message& message) {
  publish(match_id, message, true);
}

void Hub::publish(std::int64_t match_id, const Message& message, bool last) {
  std::vector<std::shared_ptr<Subscriber>> targets;
  {
    std::lock_guard lock(mutex_);
    if (last && ended_.insert(match_id).second) {
      ended_order_.push_back(match_id);
      if (ended_order_.size() > kEndedKept) {
        ended_.erase(ended_order_.front());
        ended_order_.pop_front();
      }
    }
    auto collect = [&targets](const std::vector<Entry>& list) {
      for (const auto& e : list) {
        if (auto s = e.ref.lock()) {
          if (std::find(targets.begin(), targets.end(), s) == targets.end()) {
            targets.push_back(std::move(s));
          }
        }
      }
    };
    collect(all_);
    if (auto it = by_match_.find(match_id); it != by_match_.end()) {
      collect(it->second);
      if (last) by_match_.erase(it);  // the match's subscriptions end with its last message
    }
  }
  for (const auto& s : targets) s->deliver(match_id, message);
}

std::size_t Hub::subscribers(std::int64_t match_id) const {
  std::lock_guard lock(mutex_);
  auto it = by_match_.find(match_id);
  if (it == by_match_.end()) return 0;
  return static_cast<std::size_t>(std::count_if(it->second.begin(), it->second.end(),
                                                [](const Entry& e) { return !e.ref.expired(); }));
}

std::size_t Hub::all_subscribers() const {
  std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(
      std::count_if(all_.begin(), all_.end(), [](const Entry& e) { return !e.ref.expired(); }));
}

std::size_t Hub::sessions() const {
  std::lock_guard lock(mutex_);
  return sessions_;
}

void Hub::session_opened() {
  std::lock_guard lock(mutex_);
  ++sessions_;
}

void Hub::session_closed() {
  std::lock_guard lock(mutex_);
  if (sessions_ > 0) --sessions_;
}

}  // namespace pingpong::hub
