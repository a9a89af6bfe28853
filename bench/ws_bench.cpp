// ws_bench: WebSocket event latency with many watchers of one match. An in-process server (the
// store in a temp file, the match service, the hub, ws::WsListener on loopback) and N Beast
// clients subscribed to the match; the latency of an event is from the moment the match thread
// publishes it (a hub subscriber registered first stamps each seq) to the moment each client has
// read it whole. Prints the percentiles over every (client, event) pair.
//
//   ws_bench [--watchers 100] [--best-of 5] [--seed 1] [--pace fast|realtime] [--scale 1]
//            [--io-threads 2]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <unordered_map>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "server/app/context.hpp"
#include "server/service/match_service.hpp"
#include "server/service/settings.hpp"
#include "server/store/store.hpp"
#include "server/hub/hub.hpp"
#include "server/ws/ws_listener.hpp"

namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;
using pingpong::api::json;

// Stamps the publish time of every event (it is the hub's first subscriber, so it is handed each
// event before any session).
class Stamper : public pingpong::hub::Subscriber {
 public:
  void deliver(std::int64_t, const pingpong::hub::Message& message) override {
    const auto now = Clock::now();
    const long seq = seq_of(*message);
    std::lock_guard lock(mutex_);
    if (seq >= 0) stamps_[seq] = now;
  }
  Clock::time_point at(long seq) const {
    std::lock_guard lock(mutex_);
    auto it = stamps_.find(seq);
    return it == stamps_.end() ? Clock::time_point{} : it->second;
  }
  std::size_t count() const {
    std::lock_guard lock(mutex_);
    return stamps_.size();
  }
  static long seq_of(const std::string& text) {
    const auto p = text.find("\"seq\":");
    if (p == std::string::npos) return -1;
    return std::strtol(text.c_str() + p + 6, nullptr, 10);
  }

 private:
  mutable std::mutex mutex_;
  std::unordered_map<long, Clock::time_point> stamps_;
};

struct Watcher : std::enable_shared_from_this<Watcher> {
  explicit Watcher(net::io_context& ioc) : ws(ioc) {}
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer buffer;
  std::vector<std::pair<long, Clock::time_point>> received;  // seq, when read
  bool over = false;
  bool failed = false;
  std::atomic<bool>* all_done = nullptr;

  void read() {
    ws.async_read(buffer, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->failed = !self->over;
        return;
      }
      const auto now = Clock::now();
      const std::string text = beast::buffers_to_string(self->buffer.data());
      self->buffer.consume(self->buffer.size());
      const long seq = Stamper::seq_of(text);
      if (seq >= 0) self->received.emplace_back(seq, now);
      if (text.find("\"type\":\"match_over\"") != std::string::npos) {
        self->over = true;
        self->ws.async_close(websocket::close_code::normal, [self](beast::error_code) {});
        return;
      }
      self->read();
    });
  }
};

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ws_bench: WebSocket event latency with many watchers of one match"};
  int watchers = 100, best_of = 5, io_threads = 2;
  std::uint64_t seed = 1;
  std::string pace = "fast";
  double scale = 1.0;
  app.add_option("--watchers", watchers, "WebSocket clients watching the match");
  app.add_option("--best-of", best_of, "games of the match");
  app.add_option("--seed", seed, "the match's seed");
  app.add_option("--pace", pace, "fast or realtime");
  app.add_option("--scale", scale, "realtime pacing factor on every sleep (1: the ball's speed)");
  app.add_option("--io-threads", io_threads, "server I/O threads");
  CLI11_PARSE(app, argc, argv);

  using namespace pingpong;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("pingpong_ws_bench_" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  int status = 0;
  {
    auto store = store::Store::open(dir / "bench.db");
    service::Settings settings(store.get());
    hub::Hub hub;
    auto stamper = std::make_shared<Stamper>();
    hub.subscribe_all(stamper);
    service::MatchServiceOptions options;
    options.workers = 2;
    options.time_scale = scale;
    service::MatchService matches(*store, settings, &hub, options);
    AppContext ctx;
    ctx.store = store.get();
    ctx.settings = &settings;
    ctx.matches = &matches;
    ctx.hub = &hub;

    net::io_context server_ioc(io_threads);
    auto listener = std::make_shared<ws::WsListener>(
        server_ioc, ctx, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
    listener->run();
    auto guard = net::make_work_guard(server_ioc);
    std::vector<std::thread> server_threads;
    for (int i = 0; i < io_threads; ++i) server_threads.emplace_back([&] { server_ioc.run(); });

    // Every watcher subscribes to "all" before the match starts, so each sees it from seq 0.
    net::io_context client_ioc(1);
    std::vector<std::shared_ptr<Watcher>> clients;
    const tcp::endpoint endpoint(net::ip::make_address("127.0.0.1"), listener->port());
    for (int i = 0; i < watchers; ++i) {
      auto w = std::make_shared<Watcher>(client_ioc);
      beast::get_lowest_layer(w->ws).connect(endpoint);
      w->ws.handshake("127.0.0.1", "/ws");
      w->ws.write(net::buffer(std::string(R"({"type":"subscribe","match":"all"})")));
      beast::flat_buffer reply;
      w->ws.read(reply);  // subscribed
      clients.push_back(w);
    }
    while (hub.all_subscribers() < static_cast<std::size_t>(watchers) + 1) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    for (auto& w : clients) w->read();
    std::thread client_thread([&] { client_ioc.run(); });

    const auto t0 = Clock::now();
    const json match = matches.start(json{{"strategy", "corner"}, {"opponent", "intermediate"},
                                          {"best_of", best_of}, {"seed", seed}, {"pace", pace}});
    matches.wait_idle();
    client_thread.join();
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();

    std::vector<double> latency;
    int complete = 0, failed = 0;
    std::size_t events = stamper->count();
    for (auto& w : clients) {
      if (w->over) ++complete;
      if (w->failed) ++failed;
      for (const auto& [seq, when] : w->received) {
        const auto published = stamper->at(seq);
        if (published == Clock::time_point{}) continue;
        latency.push_back(std::chrono::duration<double, std::micro>(when - published).count());
      }
    }
    char scale_text[64] = "";
    if (pace == "realtime") std::snprintf(scale_text, sizeof scale_text, ", scale %.2f", scale);
    std::printf("ws_bench: %d watchers, match %lld (best of %d, seed %llu, pace %s%s), %zu events, "
                "%.2f s\n",
                watchers, static_cast<long long>(match.at("id").get<std::int64_t>()), best_of,
                static_cast<unsigned long long>(seed), pace.c_str(), scale_text, events, wall);
    std::printf("watchers that saw match_over: %d; dropped or failed: %d\n", complete, failed);
    std::printf("latency publish -> receive over %zu deliveries [ms]: p50 %.3f  p90 %.3f  "
                "p99 %.3f  max %.3f\n",
                latency.size(), percentile(latency, 0.5) / 1000.0,
                percentile(latency, 0.9) / 1000.0, percentile(latency, 0.99) / 1000.0,
                latency.empty() ? 0.0 : *std::max_element(latency.begin(), latency.end()) / 1000.0);
    if (complete != watchers) status = 1;

    listener->stop();
    guard.reset();
    server_ioc.stop();
    for (auto& t : server_threads) t.join();
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return status;
}
