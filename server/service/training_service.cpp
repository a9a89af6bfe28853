#include "server/service/training_service.hpp"

#include <algorithm>
#include <iostream>
#include <memory>
#include <spdlog/spdlog.h>

#include "server/api/errors.hpp"
#include "server/api/sensing_api.hpp"
#include "server/service/match_setup.hpp"
#include "server/service/requests.hpp"
#include "server/service/settings.hpp"
#include "server/service/workers.hpp"
#include "server/api/history_api.hpp"
#include "server/store/store.hpp"

namespace pingpong::service {

TrainingService::TrainingService(store::Store& store, Settings& settings,
                                 TrainingServiceOptions options)
    : store_(store), settings_(settings), options_(options) {
  const int n = std::max(1, options_.workers);
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { worker_loop(); });
}

TrainingService::~TrainingService() { stop_all_and_wait(); }

api::json TrainingService::start(const api::json& body) {
  const TrainingRequest request = decode_training_request(body);
  const api::json params =
      request.params ? *request.params : settings_.strategy_config(request.strategy);
  const std::uint64_t seed = request.seed ? *request.seed : draw_seed();

  std::shared_ptr<strategies::Strategy> strategy =
      make_strategy(request.strategy, nlohmann::json::parse(params.dump()));
  auto config =
      std::make_shared<match::DrillConfig>(make_drill_config(request.drill, request.preset, seed,
                                                              request.robot.model,
                                                              request.sensing));
  config->robot.coach_objectives = settings_.objective_terms();

  store::TrainingInfo info;
  info.drill = request.drill_value;
  info.drill_name = request.drill.name;
  info.strategy = request.strategy;
  info.params = api::json::parse(strategy->params().dump());
  info.seed = seed;
  info.preset = request.preset;
  info.robot = request.robot.name;
  info.robot_description = api::encode_robot(request.robot);
  info.sensing = match::to_string(request.sensing.mode);
  info.camera = api::camera_or_null(request.sensing);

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
      spdlog::error("training session {} failed: {}", id, e.what());
      store_.mark_training_session(id, "aborted");
    }
    try {
      store_.flush();
    } catch (const std::exception& e) {
      spdlog::error("training session {}: store: {}", id, e.what());
    }
  });
  work_cv_.notify_one();
  lock.unlock();
  return api::training_session_json(store_, id);
}

api::json TrainingService::get(std::int64_t id) const {
  return api::training_session_json(store_, id);
}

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
  join_workers_and_flush(workers_, store_, "training service");
  std::lock_guard lock(mutex_);
  idle_cv_.notify_all();
}

}  // namespace pingpong::service
