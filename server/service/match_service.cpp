#include "server/service/match_service.hpp"

#include <spdlog/spdlog.h>
#include <algorithm>
#include <chrono>
#include <iostream>
#include <optional>

#include "server/api/errors.hpp"
#include "server/api/event_api.hpp"
#include "server/api/history_api.hpp"
#include "server/api/opponent_api.hpp"
#include "server/api/sensing_api.hpp"
#include "server/hub/hub.hpp"
#include "server/service/match_recorder.hpp"
#include "server/service/match_setup.hpp"
#include "server/service/requests.hpp"
#include "server/service/settings.hpp"
#include "server/service/workers.hpp"
#include "server/store/store.hpp"

namespace pingpong::service {

namespace {

api::ApiError unavailable(std::string detail) {
  return {503, "Service Unavailable", std::move(detail)};
}

}  // namespace

// One match: its configuration, its controls and its pacing around the recorder (the rows, the
// envelopes, the stored stream and the hub: match_recorder.hpp).
class MatchService::Run : public match::MatchObserver {
 public:
  Run(store::Store& store, hub::Hub* hub, const MatchServiceOptions& options)
      : store_(store), hub_(hub), options_(options) {}

  std::int64_t id = 0;
  match::MatchConfig config;
  std::unique_ptr<strategies::Strategy> strategy;
  bool realtime = false;
  store::MatchRecord created;  // the row as created
  api::json started_match;     // its Match

  // ---- controls (any thread) ----
  void request_stop() {
    std::lock_guard lock(mutex_);
    stop_requested_ = true;
    cv_.notify_all();
  }
  int set_objectives(std::vector<planner::Objective> terms) {
    std::lock_guard lock(mutex_);
    if (done_) throw api::conflict("match " + std::to_string(id) + " is not running");
    pending_objectives_ = std::move(terms);
    return next_rally_;
  }
  int set_strategy(std::unique_ptr<strategies::Strategy> s, std::string name, api::json params) {
    std::lock_guard lock(mutex_);
    if (done_) throw api::conflict("match " + std::to_string(id) + " is not running");
    pending_strategy_ = std::move(s);
    pending_strategy_name_ = std::move(name);
    pending_params_ = std::move(params);
    return next_rally_;
  }
  bool started() const {
    std::lock_guard lock(mutex_);
    return started_;
  }
  // Claims the run for playing; false when it was stopped while queued.
  bool claim() {
    std::lock_guard lock(mutex_);
    if (stop_requested_ || done_) return false;
    started_ = true;
    return true;
  }
  void wait_done() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return done_; });
  }
  bool done() const {
    std::lock_guard lock(mutex_);
    return done_;
  }

  // ---- the match thread ----
  void play() {
    try {
      recorder_ = std::make_unique<MatchRecorder>(store_, created, hub_);
      match::play_match(config, *strategy, this);
    } catch (const store::MatchFenced& e) {
      // Another server aborted it (this one stalled past its lease): its row stays as it left it.
      spdlog::error("match {} ended: {}", id, e.what());
    } catch (const std::exception& e) {
      spdlog::error("match {} failed: {}", id, e.what());
      mark("aborted");
    }
    finish();
  }
  // A match stopped before it began: its row is marked stopped and match_over sent.
  void finish_unplayed() {
    try {
      recorder_ = std::make_unique<MatchRecorder>(store_, created, hub_);
    } catch (const std::exception& e) {
      spdlog::error("match {}: {}", id, e.what());
    }
    mark("stopped");
    finish();
  }

  // ---- MatchObserver: the recorder's, with the pacing and the coach's changes ----
  void on_match_started(const match::MatchConfig& c) override { recorder_->on_match_started(c); }
  void before_rally(int rally_index, match::RallyControl& control) override {
    if (rally_index > 0) pace(options_.rally_pause);
    std::optional<std::vector<planner::Objective>> objectives;
    std::unique_ptr<strategies::Strategy> new_strategy;
    std::string name;
    api::json params;
    {
      std::lock_guard lock(mutex_);
      if (stop_requested_) control.stop = true;
      objectives.swap(pending_objectives_);
      new_strategy.swap(pending_strategy_);
      name = pending_strategy_name_;
      params = pending_params_;
      next_rally_ = rally_index + 1;
    }
    if (!control.stop) {
      if (objectives) {
        recorder_->objectives_changed(rally_index, *objectives);
        control.coach_objectives = std::move(objectives);
      }
      if (new_strategy) {
        control.strategy = new_strategy.get();
        kept_.push_back(std::move(new_strategy));
        recorder_->strategy_changed(rally_index, name, params);
      }
    }
    recorder_->before_rally(rally_index, control);
  }
  // Mid-rally: a stop waits for the stroke in play, not for the rest of the rally.
  bool stop_now() override {
    std::lock_guard lock(mutex_);
    return stop_requested_;
  }
  void on_rally_started(int rally_index, match::Player server) override {
    recorder_->on_rally_started(rally_index, server);
  }
  void on_ball_incoming(const match::BallIncoming& ball) override {
    recorder_->on_ball_incoming(ball);
    pace(ball.serve && !ball.times.empty() ? ball.times.back() : ball.lead_time);
  }
  void on_strike_planned(const planner::StrikePlan& plan, const match::ShotIntent& intent,
                         const match::StrikePlanInfo& info) override {
    recorder_->on_strike_planned(plan, intent, info);
  }
  void on_strike_executed(const match::StrikeExecuted& strike) override {
    recorder_->on_strike_executed(strike);
    if (strike.hit && !strike.times.empty()) pace(strike.times.back());
  }
  void on_ball_landed(const match::BallLanded& landing) override {
    recorder_->on_ball_landed(landing);
  }
  void on_point(const match::PointEvent& point) override { recorder_->on_point(point); }
  void on_game_over(const match::GameOver& game) override { recorder_->on_game_over(game); }
  void on_match_over(const match::MatchSummary& summary) override {
    recorder_->on_match_over(summary);
  }

 private:
  // Realtime pacing: sleeps on the match thread, cut short by a stop.
  void pace(double seconds) {
    if (!realtime || !(seconds > 0.0)) return;
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, std::chrono::duration<double>(seconds * options_.time_scale),
                 [this] { return stop_requested_; });
  }

  // Through the recorder's writer when there is one: its match_over then says what the row will.
  void mark(std::string_view status) {
    try {
      if (recorder_) {
        recorder_->mark(status);
      } else {
        store_.mark_match(id, status);
      }
    } catch (const std::exception& e) {
      spdlog::error("match {}: cannot mark it {}: {}", id, status, e.what());
    }
  }

  void finish() {
    if (recorder_) {
      recorder_->finish();
      recorder_.reset();
    } else if (hub_) {
      // No recorder (the store could not be read): the watchers still learn the end.
      api::json final_match = started_match;
      final_match["status"] = "aborted";
      hub_->publish_last(id, std::make_shared<const std::string>(api::dump_json(
                                 api::event_message("match_over", id, 0, std::move(final_match)))));
    }
    std::lock_guard lock(mutex_);
    done_ = true;
    cv_.notify_all();
  }

  store::Store& store_;
  hub::Hub* hub_;
  MatchServiceOptions options_;
  std::unique_ptr<MatchRecorder> recorder_;
  std::vector<std::unique_ptr<strategies::Strategy>> kept_;  // strategies set mid-match

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_requested_ = false;
  bool started_ = false;
  bool done_ = false;
  int next_rally_ = 0;
  std::optional<std::vector<planner::Objective>> pending_objectives_;
  std::unique_ptr<strategies::Strategy> pending_strategy_;
  std::string pending_strategy_name_;
  api::json pending_params_;
};

MatchService::MatchService(store::Store& store, Settings& settings, hub::Hub* hub,
                           MatchServiceOptions options)
    : store_(store), settings_(settings), hub_(hub), options_(options) {
  int n = options_.workers;
  if (n <= 0) n = std::max(2, static_cast<int>(std::thread::hardware_concurrency()));
  options_.workers = n;
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { worker_loop(); });
}

MatchService::~MatchService() { stop_all_and_wait(); }

api::json MatchService::start(const api::json& body) {
  const MatchRequest request = decode_match_request(body);
  const api::json params =
      request.params ? *request.params : settings_.strategy_config(request.strategy);

  auto run = std::make_shared<Run>(store_, hub_, options_);
  run->strategy = make_strategy(request.strategy, nlohmann::json::parse(params.dump()));
  run->config = make_match_config(request.opponent, request.best_of, request.preset,
                                  request.seed ? *request.seed : draw_seed(), request.robot.model,
                                  request.sensing);
  run->config.coach_objectives = settings_.objective_terms();
  run->config.clock = steady_seconds;
  run->realtime = request.pace == "realtime";

  store::MatchInfo info;
  info.strategy = request.strategy;
  info.params = api::json::parse(run->strategy->params().dump());
  info.opponent = request.opponent.name;
  info.opponent_profile = request.opponent_value.is_string()
                              ? api::json(nullptr)
                              : api::encode_opponent(request.opponent);
  info.best_of = request.best_of;
  info.seed = run->config.seed;
  info.pace = request.pace;
  info.preset = request.preset;
  info.robot = request.robot.name;
  info.robot_description = api::encode_robot(request.robot);
  info.sensing = match::to_string(request.sensing.mode);
  info.camera = api::camera_or_null(request.sensing);

  std::unique_lock lock(mutex_);
  if (shutting_down_) throw unavailable("the server is shutting down");
  if (static_cast<int>(queue_.size()) >= options_.max_queued) {
    throw unavailable("too many matches: " + std::to_string(runs_.size()) +
                      " running or queued; try again later");
  }
  // Only for a match that will be played: a refused one neither makes nor promotes a book.
  run->config.serve_book = serve_shelf_.book_for(run->config);
  run->id = store_.create_match(info);
  run->created = api::store_call([&] { return store_.get_match(run->id); });
  run->started_match = api::encode_match(run->created);
  runs_[run->id] = run;
  queue_.push_back(run);
  work_cv_.notify_one();
  return run->started_match;
}

std::shared_ptr<MatchService::Run> MatchService::find(std::int64_t id) const {
  {
    std::lock_guard lock(mutex_);
    if (auto it = runs_.find(id); it != runs_.end()) return it->second;
  }
  // Not ours: 404 when the store has no such match, else it is over.
  const std::string status = api::store_call([&] { return store_.match_status(id); });
  throw api::conflict("match " + std::to_string(id) + " is not running (status " + status + ")");
}

void MatchService::stop(std::int64_t id) {
  auto run = find(id);
  run->request_stop();
  bool unplayed = false;
  {
    std::lock_guard lock(mutex_);
    auto it = std::find(queue_.begin(), queue_.end(), run);
    if (it != queue_.end()) {
      queue_.erase(it);
      unplayed = true;
    }
  }
  if (unplayed) {
    run->finish_unplayed();
    std::lock_guard lock(mutex_);
    runs_.erase(id);
    idle_cv_.notify_all();
  }
  run->wait_done();
  std::lock_guard lock(mutex_);
  runs_.erase(id);
  idle_cv_.notify_all();
}

int MatchService::set_objectives(std::int64_t id, const api::json& payload) {
  auto terms = decode_objective_list(payload, "payload.");
  return find(id)->set_objectives(std::move(terms));
}

int MatchService::set_strategy(std::int64_t id, const api::json& payload) {
  const StrategyChange change = decode_strategy_change(payload);
  const api::json params =
      change.params ? *change.params : settings_.strategy_config(change.strategy);
  auto run = find(id);
  auto s = make_strategy(change.strategy, nlohmann::json::parse(params.dump()), "payload.");
  api::json full = api::json::parse(s->params().dump());
  return run->set_strategy(std::move(s), change.strategy, std::move(full));
}

void MatchService::check_objectives(const api::json& payload) const {
  decode_objective_list(payload, "payload.");
}

void MatchService::check_strategy(const api::json& payload) const {
  const StrategyChange change = decode_strategy_change(payload);
  const api::json params =
      change.params ? *change.params : settings_.strategy_config(change.strategy);
  make_strategy(change.strategy, nlohmann::json::parse(params.dump()), "payload.");
}

bool MatchService::is_running(std::int64_t id) const {
  std::shared_ptr<Run> run;
  {
    std::lock_guard lock(mutex_);
    auto it = runs_.find(id);
    if (it == runs_.end()) return false;
    run = it->second;
  }
  return !run->done();
}

int MatchService::running() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(runs_.size());
}

void MatchService::wait_idle() {
  std::unique_lock lock(mutex_);
  idle_cv_.wait(lock, [this] { return runs_.empty(); });
}

void MatchService::worker_loop() {
  for (;;) {
    std::shared_ptr<Run> run;
    {
      std::unique_lock lock(mutex_);
      work_cv_.wait(lock, [this] { return shutting_down_ || !queue_.empty(); });
      if (queue_.empty()) return;  // shutting down, nothing left
      run = queue_.front();
      queue_.pop_front();
    }
    if (run->claim()) {
      run->play();
    } else if (!run->done()) {
      run->finish_unplayed();
    }
    std::lock_guard lock(mutex_);
    runs_.erase(run->id);
    idle_cv_.notify_all();
  }
}

void MatchService::stop_all_and_wait() {
  std::deque<std::shared_ptr<Run>> queued;
  std::vector<std::shared_ptr<Run>> playing;
  {
    std::lock_guard lock(mutex_);
    if (shutting_down_ && workers_.empty()) return;
    shutting_down_ = true;
    queued.swap(queue_);
    for (auto& [id, run] : runs_) playing.push_back(run);
    work_cv_.notify_all();
  }
  for (auto& run : playing) run->request_stop();
  for (auto& run : queued) {
    run->finish_unplayed();
    std::lock_guard lock(mutex_);
    runs_.erase(run->id);
  }
  join_workers_and_flush(workers_, store_, "match service");
  std::lock_guard lock(mutex_);
  idle_cv_.notify_all();
}

}  // namespace pingpong::service
