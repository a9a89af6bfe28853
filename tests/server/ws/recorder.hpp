// A Hub subscriber for tests: records every event message it is handed, parsed.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <vector>

#include "server/api/json_util.hpp"
#include "server/hub/hub.hpp"

namespace pingpong::testing {

class Recorder : public hub::Subscriber {
 public:
  void deliver(std::int64_t /*match_id*/, const hub::Message& message) override {
    std::lock_guard lock(mutex_);
    events_.push_back(api::json::parse(*message));
    cv_.notify_all();
  }
  std::vector<api::json> events(std::int64_t match) const {
    std::lock_guard lock(mutex_);
    std::vector<api::json> out;
    for (const auto& e : events_) {
      if (e.at("match").get<std::int64_t>() == match) out.push_back(e);
    }
    return out;
  }
  // Waits until `pred` holds for the events of `match` (true), or the timeout (false).
  bool wait_for(std::int64_t match, const std::function<bool(const std::vector<api::json>&)>& pred,
                std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] {
      std::vector<api::json> mine;
      for (const auto& e : events_) {
        if (e.at("match").get<std::int64_t>() == match) mine.push_back(e);
      }
      return pred(mine);
    });
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<api::json> events_;
};

inline bool has_type(const std::vector<api::json>& events, const std::string& type) {
  for (const auto& e : events) {
    if (e.at("type") == type) return true;
  }
  return false;
}

}  // namespace pingpong::testing
