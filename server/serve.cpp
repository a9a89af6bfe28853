#include "server/serve.hpp"

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/thread_pool.hpp>

#include <cstdio>
#include <filesystem>
#include <future>
#include <iostream>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include "server/app/context.hpp"
#include "server/http/compute_queue.hpp"
#include "server/http/cors.hpp"
#include "server/http/listener.hpp"
#include "server/http/rate_limit.hpp"
#include "server/hub/hub.hpp"
#include "server/service/match_service.hpp"
#include "server/service/peer_feed.hpp"
#include "server/service/settings.hpp"
#include "server/service/training_service.hpp"
#include "server/store/store.hpp"

namespace pingpong {

namespace {

namespace net = boost::asio;
namespace fs = std::filesystem;

// 128 random bits as 32 hex digits.
std::string random_token() {
  std::random_device rd;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 4; ++i) {
    std::uint32_t word = rd();
    for (int j = 0; j < 8; ++j) {
      token.push_back(kHex[word & 0xF]);
      word >>= 4;
    }
  }
  return token;
}

bool valid_token(const std::string& token) {
  if (token.size() < 16 || token.size() > 256) return false;  // 16: not guessable by hand
  for (const char c : token) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.' || c == '~';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

int run_serve(const ServeArgs& args) {
  // Logs on standard error (standard output carries the dashboard's URL); SPDLOG_LEVEL=debug
  // shows one line per request.
  if (!spdlog::get("pingpong")) spdlog::set_default_logger(spdlog::stderr_color_mt("pingpong"));
  spdlog::set_level(spdlog::level::info);
  spdlog::cfg::load_env_levels();

  if (!args.coach_token.empty() && !valid_token(args.coach_token)) {
    std::cerr << "error: coach-token: must be 16–256 characters of A–Z a–z 0–9 - _ . ~\n";
    return 2;
  }
  std::vector<std::string> origins;
  for (const auto& text : args.cors_origins) {
    std::string why;
    const auto origin = http::normalize_origin(text, &why);
    if (!origin) {
      std::cerr << "error: cors-origin: \"" << text << "\" " << why << "\n";
      return 2;
    }
    origins.push_back(*origin);
  }
  boost::system::error_code ec;
  const auto address = net::ip::make_address(args.host, ec);
  if (ec) {
    std::cerr << "error: host: not an IP address: \"" << args.host << "\"\n";
    return 2;
  }
  const int threads = args.threads > 0
                          ? args.threads
                          : std::max(2, static_cast<int>(std::thread::hardware_concurrency()));

  std::unique_ptr<store::Store> store;
  try {
    if (!store::Store::is_url(args.db)) {
      const fs::path db(args.db);
      if (db.has_parent_path()) fs::create_directories(db.parent_path());
    }
    store::StoreOptions options;
    options.lease = std::chrono::milliseconds(static_cast<long>(args.db_lease_seconds * 1000.0));
    options.outage_wait =
        std::chrono::milliseconds(static_cast<long>(args.db_outage_wait_seconds * 1000.0));
    store = store::Store::open_target(args.db, std::move(options));
  } catch (const std::exception& e) {
    std::cerr << "error: db: " << e.what() << "\n";
    return 1;
  }
  if (store->aborted_at_open() > 0) {
    spdlog::warn("{} match(es) or session(s) left running by an earlier run marked aborted",
                 store->aborted_at_open());
  }

  AppContext ctx;
  ctx.coach_token = args.coach_token.empty() ? random_token() : args.coach_token;
  ctx.anonymous.max_evaluations = args.anonymous_max_evaluations;
  ctx.anonymous.max_sim_seconds = args.anonymous_max_sim_seconds;
  ctx.cors_origins = std::move(origins);
  std::unique_ptr<http::RateLimiter> rate_limiter;
  if (args.rate_limit > 0.0) {
    http::RateLimit limit;
    limit.rate = args.rate_limit;
    limit.burst = args.rate_burst;
    rate_limiter = std::make_unique<http::RateLimiter>(limit);
    ctx.rate_limiter = rate_limiter.get();
  }
  if (!args.web.empty()) {
    std::error_code fec;
    if (fs::is_directory(args.web, fec)) {
      ctx.web_root = fs::weakly_canonical(args.web, fec);
    } else {
      spdlog::warn("web: {} is not a folder; no dashboard is served", args.web);
    }
  }

  hub::Hub hub;
  auto settings = std::make_unique<service::Settings>(store.get());
  auto matches = std::make_unique<service::MatchService>(*store, *settings, &hub);
  auto training = std::make_unique<service::TrainingService>(*store, *settings);
  ctx.store = store.get();
  ctx.settings = settings.get();
  ctx.matches = matches.get();
  ctx.training = training.get();
  ctx.hub = &hub;
  // The other servers of a shared PostgreSQL: their matches' events, settings and commands.
  service::PeerFeed peers(*store, &hub, settings.get(), matches.get());
  try {
    peers.start();
  } catch (const std::exception& e) {
    std::cerr << "error: db: " << e.what() << "\n";
    return 1;
  }
  if (store->shared()) ctx.peers = &peers;

  net::io_context ioc(threads);
  std::unique_ptr<net::thread_pool> compute;
  std::unique_ptr<http::ComputeQueue> compute_queue;
  if (args.plan_threads > 0) {
    compute = std::make_unique<net::thread_pool>(static_cast<std::size_t>(args.plan_threads));
    compute_queue = std::make_unique<http::ComputeQueue>(static_cast<std::size_t>(args.plan_queue));
    ctx.compute_queue = compute_queue.get();
  }
  std::shared_ptr<http::Listener> listener;
  try {
    listener = std::make_shared<http::Listener>(
        ioc, ctx, net::ip::tcp::endpoint(address, args.port), compute.get());
  } catch (const boost::system::system_error& e) {
    std::cerr << "error: cannot listen on " << args.host << ":" << args.port << ": "
              << e.code().message() << "\n";
    return 1;
  }
  listener->run();

  std::promise<int> signalled;
  net::signal_set signals(ioc, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& error, int signal) {
    if (!error) signalled.set_value(signal);
  });

  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int i = 0; i < threads; ++i) pool.emplace_back([&ioc] { ioc.run(); });

  const auto endpoint = listener->local_endpoint();
  const std::string shown_host = endpoint.address().is_v6()
                                     ? "[" + endpoint.address().to_string() + "]"
                                     : endpoint.address().to_string();
  spdlog::info("pingpong {} serving on {}:{} ({} I/O threads, {} plan threads, db {}, web {})",
               ctx.version, shown_host, endpoint.port(), threads, args.plan_threads, args.db,
               ctx.web_root.empty() ? std::string("none") : ctx.web_root.string());
  std::string cors = ctx.cors_origins.empty() ? "off" : "for";
  for (const auto& o : ctx.cors_origins) cors += " " + o;
  spdlog::info(
      "without the coach token: plans up to {} evaluations, simulations up to {} s, {}; "
      "CORS {}",
      ctx.anonymous.max_evaluations, ctx.anonymous.max_sim_seconds,
      rate_limiter
          ? fmt::format("{} requests/s per address (burst {})", args.rate_limit, args.rate_burst)
          : std::string("no rate limit"),
      cors);
  std::cout << "dashboard: http://" << shown_host << ":" << endpoint.port()
            << "/?token=" << ctx.coach_token << std::endl;

  const int signal = signalled.get_future().get();
  spdlog::info("signal {}: shutting down", signal);
  listener->stop();
  peers.stop();
  matches->stop_all_and_wait();
  training->stop_all_and_wait();
  if (compute) compute->join();  // the plans being computed are answered first
  ioc.stop();
  for (auto& t : pool) t.join();
  int status = 0;
  try {
    store->flush();
  } catch (const std::exception& e) {
    spdlog::error("store: {}", e.what());
    status = 1;
  }
  // The services before the store they write to; the store last (it closes the file).
  training.reset();
  matches.reset();
  settings.reset();
  store.reset();
  spdlog::info("stopped");
  return status;
}

}  // namespace pingpong
