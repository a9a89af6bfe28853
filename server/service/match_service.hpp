// Runs matches for the server (issue 8): POST /api/matches, POST /api/matches/{id}/stop, the
// WebSocket's set_objectives / set_strategy, and the shutdown. Each match plays on a worker thread
// of the service's own bounded pool (never on an I/O thread); its observer writes the store's rows
// (store::Store::match_writer), publishes every event to the Hub as
// {"type", "match", "seq" (0, 1, … no gaps), "payload"} (server/api/event_api.hpp), stores those
// very envelopes as the match's event stream (a rally's in the rally's transaction), and for pace
// "realtime" sleeps on the match thread so the events leave at the ball's pace. Thread-safe.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/match/serve_shelf.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::store { class Store; }
namespace pingpong::hub { class Hub; }

namespace pingpong::service {

class Settings;

struct MatchServiceOptions {
  int workers = 0;         // matches played at once; 0: max(2, hardware threads)
  int max_queued = 64;     // matches waiting for a worker; more are refused with 503
  // Realtime pacing: the pause between rallies [s], and a factor on every sleep (1: the ball's
  // real speed; tests use less).
  double rally_pause = 1.0;
  double time_scale = 1.0;
};

class MatchService {
 public:
  // `store` and `settings` must outlive the service; `hub` may be nullptr (no WebSocket).
  MatchService(store::Store& store, Settings& settings, hub::Hub* hub,
               MatchServiceOptions options = {});
  ~MatchService();  // stop_all_and_wait()
  MatchService(const MatchService&) = delete;
  MatchService& operator=(const MatchService&) = delete;

  // docs/api.md MatchRequest → the new Match (status "running"). FieldError naming the field
  // (strategy, params.<p>, opponent…, best_of, seed, pace, preset); ApiError 503 when the pool
  // and its queue are full or the service is shutting down. The match starts at once when a
  // worker is free, else when one frees up (its row says "running" meanwhile).
  api::json start(const api::json& request);

  // Stops a running match at its next rally boundary (a realtime match's pacing sleep is cut
  // short) and waits until it is stopped and its row written (status "stopped"). ApiError 404
  // for an unknown match, 409 when it is not running.
  void stop(std::int64_t id);

  // Coach commands for a running match, applied from the next rally; answer that rally's index.
  // set_objectives payload: {"objectives": [Objective, …]}; set_strategy payload:
  // {"strategy", "params"?} (default params: the strategy's stored config). FieldErrors are named
  // "payload.<field>"; ApiError 404 unknown match, 409 not running.
  int set_objectives(std::int64_t id, const api::json& payload);
  int set_strategy(std::int64_t id, const api::json& payload);
  // The payloads' checks alone (FieldError as above), for a match of another server
  // (peer_feed.hpp's forward_command).
  void check_objectives(const api::json& payload) const;
  void check_strategy(const api::json& payload) const;

  // Whether the match is being played (or queued) by this service now.
  bool is_running(std::int64_t id) const;
  // Matches running or queued.
  int running() const;

  // The serve books its matches share (serve_shelf.hpp): a match of a configuration played
  // before serves from that match's book, which changes nothing it plays.
  const match::ServeShelf& serve_shelf() const { return serve_shelf_; }

  // Blocks until every match started so far is over (tests, benchmarks).
  void wait_idle();

  // Shutdown: no new matches; queued ones are marked stopped, running ones stop at their next
  // rally boundary and are marked stopped; then the workers are joined and the store flushed.
  void stop_all_and_wait();

  class Run;  // one match being played (match_service.cpp)

 private:
  void worker_loop();
  std::shared_ptr<Run> find(std::int64_t id) const;

  store::Store& store_;
  Settings& settings_;
  hub::Hub* hub_;
  MatchServiceOptions options_;
  match::ServeShelf serve_shelf_;

  mutable std::mutex mutex_;
  std::condition_variable work_cv_;   // a job queued, or shutting down
  std::condition_variable idle_cv_;   // a match finished
  std::deque<std::shared_ptr<Run>> queue_;
  std::map<std::int64_t, std::shared_ptr<Run>> runs_;  // queued or playing
  bool shutting_down_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace pingpong::service
