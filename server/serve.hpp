// `pingpong serve`: the REST/WebSocket server and the dashboard on one port.
#pragma once

#include <string>
#include <vector>

namespace CLI { class App; }

namespace pingpong {

struct ServeArgs {
  std::string host = "127.0.0.1";  // loopback unless asked otherwise
  unsigned short port = 8080;      // 0: any free port (the URL printed says which)
  std::string db = "data/pingpong.db";
  std::string web = "web/";        // "" : no static files
  int threads = 0;                 // I/O threads; 0: the hardware's threads (at least 2)
  std::string coach_token;         // "": a random one, printed in the dashboard URL
  int plan_threads = 0;            // a pool for POST /api/plan and /api/simulate; 0: none (the
                                   // I/O threads plan; docs/server.md says why)
  // Without the coach token (docs/operations.md, "Strangers"): a plan of at most this many cost
  // evaluations, a simulation of at most this many seconds; 403 beyond.
  long anonymous_max_evaluations = 200'000;
  double anonymous_max_sim_seconds = 10.0;
  // POST /api/plan and /api/simulate without the coach token: a token bucket per client address
  // of `rate_limit` requests/s (0: no limit) and `rate_burst` requests; 429 when empty.
  double rate_limit = 20.0;
  int rate_burst = 40;
  std::vector<std::string> cors_origins;  // --cors-origin; empty: CORS off
  int plan_queue = 64;  // with --plan-threads: requests queued or running at most; more get 503
  // A PostgreSQL store (issue 20): a server silent this long is gone, and the others abort its
  // running matches (store::StoreOptions::lease).
  double db_lease_seconds = 15.0;
  // A PostgreSQL store: how long a write waits for a lost database before it fails
  // (store::StoreOptions::outage_wait).
  double db_outage_wait_seconds = 10.0;
};

// The options above that the first version of `serve` did not have, on `serve` (CLI11).
void add_serve_limit_options(CLI::App& serve, ServeArgs& args);

// Opens the store (creating its folder), builds the settings, services, hub and AppContext,
// serves until SIGINT or SIGTERM, then stops accepting, stops the running matches (marked
// stopped), closes the store and answers 0. Prints "dashboard: http://HOST:PORT/?token=TOKEN"
// on standard output once listening; logs on standard error. 1 when it cannot start.
int run_serve(const ServeArgs& args);

}  // namespace pingpong
