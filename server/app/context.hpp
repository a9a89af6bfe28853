// What every request handler and WebSocket session shares: the store, the services and the
// server's settings. Built once by `pingpong serve` (server/serve.cpp) or by a test, and kept
// alive (it outlives every session) until the I/O threads have stopped.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace pingpong {
namespace store {
class Store;
}
namespace service {
class Settings;
class MatchService;
class TrainingService;
class PeerFeed;
}  // namespace service
namespace hub {
class Hub;
}
namespace http {
class RateLimiter;
class ComputeQueue;
}  // namespace http

struct ServerLimits {
  std::size_t body_bytes = 1 << 20;          // request body limit: larger gets 413
  std::size_t header_bytes = 16 * 1024;      // request header limit: larger gets 431
  std::chrono::seconds read_timeout{15};     // a request must arrive whole within this
  std::chrono::seconds idle_timeout{60};     // a keep-alive connection idle this long is closed
  std::size_t ws_message_bytes = 64 * 1024;  // a WebSocket message larger is refused (close 1009)
  std::size_t ws_queue_messages = 1024;      // a WebSocket client further behind is dropped
  std::size_t ws_queue_bytes = 8 << 20;      // … or with this many bytes unsent
};

// What POST /api/plan and /api/simulate may ask without the coach token (server/api/budget.hpp);
// beyond it 403. With the token: the decoders' maxima (10,000,000 evaluations, 60 s).
struct AnonymousLimits {
  long max_evaluations = 200'000;  // cost evaluations of one plan, as planner::evaluation_bound
  double max_sim_seconds = 10.0;   // [s] of simulated flight of one simulation
};

struct AppContext {
  store::Store* store = nullptr;
  service::Settings* settings = nullptr;
  service::MatchService* matches = nullptr;
  service::TrainingService* training = nullptr;
  hub::Hub* hub = nullptr;
  // The other servers of a shared PostgreSQL (peer_feed.hpp); nullptr: none (SQLite, tests).
  service::PeerFeed* peers = nullptr;
  std::string coach_token;         // writes need "Authorization: Bearer <coach_token>"
  std::filesystem::path web_root;  // the dashboard's static files (empty: none served)
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  ServerLimits limits;
  AnonymousLimits anonymous;
  // The compute endpoints' token bucket per client address (server/http/rate_limit.hpp); nullptr:
  // no rate limit. Requests with the coach token are not limited.
  http::RateLimiter* rate_limiter = nullptr;
  // With a plan pool: how many requests may wait for it or run on it (compute_queue.hpp); more
  // get 503. nullptr: no bound.
  http::ComputeQueue* compute_queue = nullptr;
  // Origins allowed by CORS, lower case (server/http/cors.hpp); empty: CORS off.
  std::vector<std::string> cors_origins;
  std::string version = "0.1.0";
};

}  // namespace pingpong
