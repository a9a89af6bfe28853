// Runs training drills for the server (POST /api/training-sessions): each on a worker thread of
// the service's own pool; the session row is created at start ("running") and its results and
// balls written at the end ("finished", or "aborted" when the drill failed). Thread-safe.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "server/api/json_util.hpp"

namespace pingpong::store { class Store; }

namespace pingpong::service {

class Settings;

struct TrainingServiceOptions {
  int workers = 2;
  int max_queued = 32;  // more are refused with 503
};

class TrainingService {
 public:
  TrainingService(store::Store& store, Settings& settings, TrainingServiceOptions options = {});
  ~TrainingService();  // stop_all_and_wait()
  TrainingService(const TrainingService&) = delete;
  TrainingService& operator=(const TrainingService&) = delete;

  // docs/api.md TrainingRequest {"drill", "strategy", "params"?, "seed"?, "preset"?} → the new
  // TrainingSession (status "running"). FieldError naming the field; ApiError 503 when full.
  api::json start(const api::json& request);
  // TrainingSession with "balls" (the store's); ApiError 404.
  api::json get(std::int64_t id) const;
  // Sessions running or queued.
  int running() const;
  // Blocks until every session started so far is over.
  void wait_idle();
  // Shutdown: queued sessions are marked aborted (never played); running drills (which cannot be
  // interrupted) are finished; the workers are joined.
  void stop_all_and_wait();

 private:
  void worker_loop();

  store::Store& store_;
  Settings& settings_;
  TrainingServiceOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable work_cv_, idle_cv_;
  std::deque<std::function<void()>> queue_;
  std::vector<std::int64_t> queued_ids_;
  int active_ = 0;
  bool shutting_down_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace pingpong::service
