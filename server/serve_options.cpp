// `pingpong serve`'s options for strangers: the anonymous budget, the rate limit, CORS.
#include <CLI/CLI.hpp>

#include "server/serve.hpp"

namespace pingpong {

void add_serve_limit_options(CLI::App& serve, ServeArgs& args) {
  serve
      .add_option("--anonymous-max-evaluations", args.anonymous_max_evaluations,
                  "without the coach token, a plan may spend at most this many cost "
                  "evaluations (default 200000; 403 beyond)")
      ->check(CLI::Range(1L, 10'000'000L));
  serve
      .add_option("--anonymous-max-sim-seconds", args.anonymous_max_sim_seconds,
                  "without the coach token, a simulation may cover at most this many seconds "
                  "(default 10; 403 beyond)")
      ->check(CLI::Range(0.001, 60.0));
  serve
      .add_option("--rate-limit", args.rate_limit,
                  "POST /api/plan and /api/simulate without the coach token: requests a second "
                  "per client address (default 20; 0: no limit; 429 with Retry-After beyond)")
      ->check(CLI::Range(0.0, 1e6));
  serve.add_option("--rate-burst", args.rate_burst, "the rate limit's burst (default 40)")
      ->check(CLI::Range(1, 1'000'000));
  serve
      .add_option("--plan-queue", args.plan_queue,
                  "with --plan-threads: at most this many plan and simulate requests queued or "
                  "running on the pool (default 64; more get 503 with Retry-After)")
      ->check(CLI::Range(1, 100000));
  serve
      .add_option("--db-lease", args.db_lease_seconds,
                  "with a postgresql:// --db: a server whose heartbeat is older than this many "
                  "seconds is gone, and another marks its running matches aborted (default 15)")
      ->check(CLI::Range(0.3, 3600.0));
  serve
      .add_option("--db-outage-wait", args.db_outage_wait_seconds,
                  "with a postgresql:// --db: a write waits this many seconds for a lost "
                  "database to come back before it fails (default 10; 0: fails at once)")
      ->check(CLI::Range(0.0, 3600.0));
  serve.add_option("--cors-origin", args.cors_origins,
                   "allow this origin (scheme://host[:port]) to call the API from a browser "
                   "(CORS); repeatable; default: none (CORS off)");
}

}  // namespace pingpong
