#include "server/service/training_service.hpp"

#include <algorithm>
#include <iostream>
#include <memory>
#include <random>

#include "server/api/drill_api.hpp"
#include "server/api/errors.hpp"
#include "server/service/match_setup.hpp"
#include "server/service/settings.hpp"
#include "server/store/store.hpp"
#include "strategies/registry.hpp"

namespace pingpong::service {

TrainingService::TrainingService(store::Store& store, Settings& settings,
                                 TrainingServiceOptions options)
    : store_(store), settings_(settings), options_(options) {
  const int n = std::max(1, options_.workers);
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { worker_loop(); });
}

TrainingService::~TrainingService() { stop_all_and_wait(); }

api::json TrainingService::start(const api::json& request) {
  api::ObjectReader r(request, "request");
  const api::json& drill_value = r.require("drill");
  const match::Drill drill = api::decode_drill(drill_value);
  const api::json& strategy_value = r.require("strategy");
  if (!strategy_value.is_string()) throw api::FieldError("strategy", "must be a string");
  const std::string name = strategy_value.get<std::string>();
  if (!strategies::Registry::global().contains(name)) {
    throw api::FieldError("strategy", "unknown strategy \"" + name + "\"");
  }
  const api::json params = r.has("params") ? *r.get("params") : settings_.strategy_config(name);
  const bool seeded = r.has("seed");
  std::uint64_t seed = r.unsigned_integer("seed", 0);
  const std::string preset = r.string("preset", "default", {"default", "paper"});
  r.finish();
  if (!seeded) {
    std::random_device rd;
    seed = ((std::uint64_t{rd()} << 32) | rd()) & ((std::uint64_t{1} << 53) - 1);
  }

  std::shared_ptr<strategies::Strategy> strategy =
      make_strategy(name, nlohmann::json::parse(params.dump()));
  auto config = std::make_shared<match::DrillConfig>(make_drill_config(drill, preset, seed));
  config->robot.coach_objectives = settings_.objective_terms();

  store::TrainingInfo info;
  info.drill = drill_value;
  info.drill_name = drill.name;
  info.strategy = name;
  info.params = api::json::parse(strategy->params().dump());
  info.seed = seed;
  info.preset = preset;

  std::unique_lock lock(mutex_);
  if (shutting_down_) throw api::ApiError(503, "Service Unavailable", "the server is shutting down");
  if (static_cast<int>(queue_.size()) >= options_.max_queued) {
    throw api::ApiError(503, "Service Unavailable", "too many training sessions queued");
  }
  const std::int64_t id = store_.create_training_session(info);
  queued_ids_.push_back(id);
  queue_.push_back([this, id, config, strategy] {
    try {
      const match::DrillResult result = match::run_drill(*config, *strategy);
      store_.finish_training_session(id, result);
    } catch (const std::exception& e) {
      std::cerr << "training session " << id << " failed: " << e.what() << "\n";
      store_.mark_training_session(id, "aborted");
    }
    try {
      store_.flush();
    } catch (const std::exception& e) {
      std::cerr << "training session " << id << ": store: " << e.what() << "\n";
    }
  });
  work_cv_.notify_one();
  lock.unlock();
  return store_.get_training_session(id);
}

api::json TrainingService::get(std::int64_t id) const { return store_.get_training_session(id); }

int TrainingService::running() const {
  std::lock_guard lock(mutex_);
  return active_ + static_cast<int>(queue_.size());
}

void TrainingService::wait_idle() {
  std::unique_lock lock(mutex_);
  idle_cv_.wait(lock, [this] { return active_ == 0 && queue_.empty(); });
}

void TrainingService::worker_loop() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(mutex_);
      work_cv_.wait(lock, [this] { return shutting_down_ || !queue_.empty(); });
      if (queue_.empty()) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      queued_ids_.erase(queued_ids_.begin());
      ++active_;
    }
    job();
    std::lock_guard lock(mutex_);
    --active_;
    idle_cv_.notify_all();
  }
}

void TrainingService::stop_all_and_wait() {
  std::vector<std::int64_t> never_played;
  {
    std::lock_guard lock(mutex_);
    if (shutting_down_ && workers_.empty()) return;
    shutting_down_ = true;
    queue_.clear();
    never_played.swap(queued_ids_);
    work_cv_.notify_all();
  }
  for (auto id : never_played) store_.mark_training_session(id, "aborted");
  for (auto& t : workers_) {
    if (t.joinable()) t.join();
  }
  workers_.clear();
  try {
    store_.flush();
  } catch (const std::exception& e) {
    std::cerr << "training service: store: " << e.what() << "\n";
  }
  std::lock_guard lock(mutex_);
  idle_cv_.notify_all();
}

}  // namespace pingpong::service
