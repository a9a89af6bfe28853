// pingpong_soak: the load-and-soak test of issue 10, on loopback and bounded in time. It starts
// `pingpong serve` as a child (fresh temp dir, --port 0, --threads 2), then for --seconds:
//   - keeps two realtime matches running (POST /api/matches with the coach token, fixed seeds; a
//     match that ends is replaced in its slot);
//   - holds --watchers WebSocket clients on one client thread: the even ones subscribe to "all"
//     before any match starts (so they must see every match from seq 0), the odd ones to the
//     match of their slot (from whatever seq is current). Every event is parsed; per match, seq
//     must follow on without a gap and end with match_over; no watcher may be closed or dropped;
//   - drives POST /api/plan (examples/case1_plan.json, paper preset, seed 1) on
//     --plan-connections keep-alive connections, closed loop: every answer must be 200 and the
//     same plan as the first one (`elapsed_us` aside), which is checked to be a feasible plan;
//   - with --stalled-readers, holds that many WebSocket clients that subscribe to "all" and never
//     read (tests/soak/stalled_reader.hpp): the server must drop them, not grow; reported at the end;
//   - samples the server's VmRSS / VmHWM / RssAnon (/proc/<pid>/status) every second and prints
//     a row: time, memory, plans so far, plans/s, events received.
// At the end it stops the matches over REST (their watchers must each get match_over), closes
// the watchers, sends SIGTERM and wants exit status 0, and judges the memory (see rss_verdict).
// Exit 0 when everything held; 1 with "FAIL: …" lines otherwise.
//
//   pingpong_soak --pingpong build/bin/pingpong [--seconds 60] [--watchers 100]
//                 [--plan-connections 4] [--stalled-readers 0] [--rss-growth-mib 16] [--keep]
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "tests/server/http/http_client.hpp"
#include "tests/soak/server_child.hpp"
#include "tests/soak/stalled_reader.hpp"

namespace {

namespace fs = std::filesystem;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;
using nlohmann::json;
using pingpong::testing::HttpClient;
using pingpong::testing::http_request;
namespace bhttp = pingpong::testing::bhttp;

// Failures, from any thread; printed at the end (and the first few as they happen).
class Failures {
 public:
  void add(const std::string& what) {
    std::lock_guard lock(mutex_);
    if (list_.size() < 5) std::fprintf(stderr, "soak: %s\n", what.c_str());
    list_.push_back(what);
  }
  std::vector<std::string> all() const {
    std::lock_guard lock(mutex_);
    return list_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> list_;
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- the server as a child: server_child.hpp ----------------------------------------------

using namespace pingpong::soak;

// ---- the WebSocket watchers (all on the client thread) ---------------------------------------

struct Track {
  long next = -1;  // the seq expected next (-1: none seen yet)
  bool over = false;
  long last = -1;  // the seq of match_over (-1: it had none, or not seen)
};

struct Counters {
  std::atomic<long> events{0};      // seq-numbered events, every watcher
  std::atomic<long> subscribed{0};  // "subscribed" answers
  std::atomic<long long> bytes{0};
  Failures* failures = nullptr;
  std::mutex ended_mutex;
  std::set<std::int64_t> ended;  // matches a watcher saw end (match_over with a seq)
};

class Watcher : public std::enable_shared_from_this<Watcher> {
 public:
  Watcher(net::io_context& ioc, int index, bool all, Counters& counters)
      : ws_(ioc), index_(index), all_(all), counters_(counters) {}

  void connect(const tcp::endpoint& endpoint) {
    beast::get_lowest_layer(ws_).connect(endpoint);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::client));
    ws_.handshake("127.0.0.1", "/ws");
  }
  void start_reading() { read(); }

  // From any thread: queue a subscribe message (written on the client thread).
  void subscribe(const std::string& match) {
    net::post(ws_.get_executor(), [self = shared_from_this(), match] {
      self->outbox_.push_back(R"({"type":"subscribe","match":)" + match + "}");
      if (self->outbox_.size() == 1) self->write_next();
    });
  }
  void close() {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      self->closing_ = true;
      self->ws_.async_close(websocket::close_code::normal, [self](beast::error_code) {});
    });
  }

  bool all() const { return all_; }
  int index() const { return index_; }
  const std::map<std::int64_t, Track>& tracks() const { return tracks_; }
  long events() const { return events_; }
  const std::string& error() const { return error_; }

 private:
  void fail(const std::string& what) {
    if (!error_.empty()) return;
    error_ = "watcher " + std::to_string(index_) + ": " + what;
    counters_.failures->add(error_);
  }

  void write_next() {
    ws_.async_write(net::buffer(outbox_.front()),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      if (ec) return self->fail("write: " + ec.message());
                      self->outbox_.pop_front();
                      if (!self->outbox_.empty()) self->write_next();
                    });
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      if (ec) {
        if (!self->closing_) {
          const auto& reason = self->ws_.reason();
          self->fail("closed by the server (" + ec.message() + ", close code " +
                     std::to_string(reason.code) + " " +
                     std::string(reason.reason.data(), reason.reason.size()) + ")");
        }
        return;
      }
      self->counters_.bytes += static_cast<long long>(n);
      try {
        self->handle(beast::buffers_to_string(self->buffer_.data()));
      } catch (const std::exception& e) {  // a member of the wrong type: not the API's shape
        self->fail(std::string("bad message: ") + e.what());
      }
      self->buffer_.consume(self->buffer_.size());
      self->read();
    });
  }

  void handle(const std::string& text) {
    json m;
    try {
      m = json::parse(text);
    } catch (const std::exception& e) {
      return fail(std::string("not JSON: ") + e.what());
    }
    if (!m.is_object()) return fail("not an object: " + text.substr(0, 200));
    const std::string type = m.value("type", "");
    if (type == "subscribed") {
      ++counters_.subscribed;
      return;
    }
    if (type == "error" || !m.contains("match") || !m["match"].is_number_integer()) {
      return fail("unexpected message " + text.substr(0, 200));
    }
    const auto match = m["match"].get<std::int64_t>();
    Track& t = tracks_[match];
    if (!m.contains("seq")) {  // subscribed after its end: the stored Match, once
      if (type != "match_over") return fail("an event without seq: " + text.substr(0, 200));
      if (t.over) return fail("match " + std::to_string(match) + ": a second match_over");
      t.over = true;
      return;
    }
    const long seq = m["seq"].get<long>();
    if (t.over) return fail("match " + std::to_string(match) + ": an event after match_over");
    if (t.next < 0 && all_ && seq != 0) {
      return fail("match " + std::to_string(match) + ": first event seq " + std::to_string(seq) +
                  ", expected 0 (subscribed to all before it started)");
    }
    if (t.next >= 0 && seq != t.next) {
      return fail("match " + std::to_string(match) + ": seq " + std::to_string(seq) +
                  " after " + std::to_string(t.next - 1));
    }
    t.next = seq + 1;
    ++events_;
    ++counters_.events;
    if (type == "match_over") {
      t.over = true;
      t.last = seq;
      std::lock_guard lock(counters_.ended_mutex);
      counters_.ended.insert(match);
    }
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::deque<std::string> outbox_;
  int index_;
  bool all_;
  bool closing_ = false;
  Counters& counters_;
  std::map<std::int64_t, Track> tracks_;
  long events_ = 0;
  std::string error_;
};

// Runs `f` on the client thread and returns its result (the watchers' state is that thread's).
template <class F>
auto on_client_thread(net::io_context& ioc, F f) -> decltype(f()) {
  auto task = std::make_shared<std::packaged_task<decltype(f())()>>(std::move(f));
  auto result = task->get_future();
  net::post(ioc, [task] { (*task)(); });
  return result.get();
}

// ---- plan requests ---------------------------------------------------------------------------

// The answer without its "elapsed_us" member (the only one that differs between two answers to
// the same request).
std::string without_elapsed(const std::string& body) {
  const std::string key = "\"elapsed_us\":";
  const auto at = body.find(key);
  if (at == std::string::npos) return body;
  auto end = at + key.size();
  while (end < body.size() && body[end] != ',' && body[end] != '}') ++end;
  std::string out = body.substr(0, at) + body.substr(end);
  const auto comma = out.find(",}");
  if (comma != std::string::npos) out.erase(comma, 1);
  return out;
}

// Whether `body` is a feasible plan (the first answer; the others must equal it).
std::string check_plan(const std::string& body) {
  try {
    const json p = json::parse(body);
    if (!p.at("feasible").get<bool>()) return "not feasible";
    if (p.at("strike").at("racket_velocity").size() != 3) return "no racket velocity";
    if (p.at("strike").at("time").get<double>() <= 0) return "no strike time";
    if (p.at("preset") != "paper") return "not the paper preset";
    if (p.at("evaluations").get<long>() <= 0) return "no evaluations";
    if (!p.at("elapsed_us").is_number()) return "no elapsed_us";
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

struct PlanWorker {
  std::vector<float> latencies_ms;
  long errors = 0;
};

void plan_loop(unsigned short port, const std::string& body, const std::string& expected,
               const std::atomic<bool>& stop, std::atomic<long>& plans, Failures& failures,
               PlanWorker& out) {
  try {
    HttpClient client(port);
    while (!stop.load(std::memory_order_relaxed)) {
      const auto t0 = Clock::now();
      const auto res = client.send(bhttp::verb::post, "/api/plan", body);
      out.latencies_ms.push_back(
          std::chrono::duration<float, std::milli>(Clock::now() - t0).count());
      if (res.result_int() != 200 || without_elapsed(res.body()) != expected) {
        if (++out.errors <= 3) {
          failures.add("POST /api/plan: " + std::to_string(res.result_int()) + " " +
                       res.body().substr(0, 200));
        }
      }
      plans.fetch_add(1, std::memory_order_relaxed);
    }
  } catch (const std::exception& e) {
    ++out.errors;
    failures.add(std::string("plan connection: ") + e.what());
  }
}

// ---- matches -----------------------------------------------------------------------------------

struct Slot {
  std::int64_t match = 0;
  std::uint64_t seed = 0;
};

std::int64_t start_match(unsigned short port, const std::string& token, std::uint64_t seed) {
  const json request = {{"strategy", "corner"}, {"opponent", "beginner"}, {"best_of", 7},
                        {"seed", seed},         {"pace", "realtime"}};
  const auto res = http_request(port, bhttp::verb::post, "/api/matches", request.dump(),
                                {{"Authorization", "Bearer " + token}});
  if (res.result_int() != 201) {
    throw std::runtime_error("POST /api/matches: " + std::to_string(res.result_int()) + " " +
                             res.body());
  }
  return json::parse(res.body()).at("id").get<std::int64_t>();
}

// ---- memory verdict ----------------------------------------------------------------------------

struct Sample {
  double t = 0;
  Memory memory;
  long plans = 0;
  long events = 0;
};

// "Stable": the highest RSS over the last third of the run exceeds the RSS at the end of the
// warm-up (the first third) by at most `bound_mib`. The warm-up absorbs what grows once and then
// levels off: the allocator's arenas for each thread, SQLite's page cache (2 MB a connection),
// the sessions' buffers, ASan's 16 MB quarantine (child_environment). After it, what still grows
// legitimately is small: a running match keeps its rallies (a few KB each, a few rallies a
// minute). The default bound, 16 MiB, is far above the noise measured (docs/server.md, "Soak":
// after the warm-up the RSS moved by +0.05 MiB on the dev build, +1 to +2 MiB with the server
// under ASan) and far below what a leak costs: the plans answered between the warm-up and the
// end number over 100,000 on the dev build (3,000-7,000 a second × 40 s) and still 10,000-20,000
// under ASan on a loaded machine, so a leak of 2 KiB a plan request adds ≥ 20 MiB even there
// (the verdict prints the smallest leak a plan that would have broken the bound); a leak per
// WebSocket message delivered (100 watchers × ~8 events/s × 40 s = 32,000 of them, 1-2 KB
// each) likewise.
struct Verdict {
  bool ok = true;
  std::string text;
};

Verdict rss_verdict(const std::vector<Sample>& samples, double seconds, double bound_mib) {
  Verdict v;
  if (samples.size() < 3) return {false, "too few memory samples"};
  const Sample* warm = &samples.front();
  for (const auto& s : samples) {
    if (s.t <= seconds / 3) warm = &s;
  }
  const Sample* peak = nullptr;
  for (const auto& s : samples) {
    if (s.t >= 2 * seconds / 3 && (peak == nullptr || s.memory.rss_kb > peak->memory.rss_kb)) {
      peak = &s;
    }
  }
  if (peak == nullptr) return {false, "no memory sample in the last third"};
  const double growth_mib = static_cast<double>(peak->memory.rss_kb - warm->memory.rss_kb) / 1024;
  const long plans_after = samples.back().plans - warm->plans;
  char text[1024];
  std::snprintf(text, sizeof text,
                "RSS %.1f MiB at start, %.1f MiB after the warm-up (t=%.0f s), max %.1f MiB in the "
                "last third (t=%.0f s), %.1f MiB at the end; growth %+.2f MiB (bound %.0f MiB); "
                "VmHWM %.1f MiB; %ld plans after the warm-up: a leak of %.0f bytes a plan would "
                "have broken the bound",
                static_cast<double>(samples.front().memory.rss_kb) / 1024,
                static_cast<double>(warm->memory.rss_kb) / 1024, warm->t,
                static_cast<double>(peak->memory.rss_kb) / 1024, peak->t,
                static_cast<double>(samples.back().memory.rss_kb) / 1024, growth_mib, bound_mib,
                static_cast<double>(samples.back().memory.hwm_kb) / 1024, plans_after,
                plans_after > 0 ? bound_mib * 1024 * 1024 / static_cast<double>(plans_after) : 0.0);
  v.text = text;
  v.ok = growth_mib <= bound_mib;
  return v;
}

float percentile(std::vector<float>& v, double p) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

struct Options {
  std::string pingpong;
  double seconds = 60;
  int watchers = 100;
  int plan_connections = 4;
  int stalled_readers = 0;  // WebSocket clients that subscribe to all and never read
  double rss_growth_mib = 16;
  bool keep = false;
};

int soak(const Options& opt, const fs::path& dir, Failures& failures) {
  std::printf("soak: %s, %.0f s, %d watchers, %d plan connections; %u cores, load average %s\n",
              opt.pingpong.c_str(), opt.seconds, opt.watchers, opt.plan_connections,
              std::thread::hardware_concurrency(), load_average().c_str());
  const fs::path out = dir / "serve.out", err = dir / "serve.err";
  const pid_t pid = spawn_server(opt.pingpong,
                                 {"--port", "0", "--db", (dir / "soak.db").string(), "--web", "",
                                  "--threads", "2", "--rate-limit", "0"},  // plans at full rate
                                 out, err);
  if (pid < 0) {
    failures.add("cannot start " + opt.pingpong);
    return 1;
  }
  g_server_pid = pid;
  std::optional<int> exited;
  auto server_log_tail = [&] {
    const std::string log = slurp(err);
    return log.size() > 2000 ? log.substr(log.size() - 2000) : log;
  };

  // The dashboard line: port and coach token.
  std::smatch m;
  std::string line;
  const std::regex url(R"(dashboard: http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]+)\s*)");
  for (const auto deadline = Clock::now() + std::chrono::seconds(60); Clock::now() < deadline;) {
    line = slurp(out);
    if (line.find('\n') != std::string::npos || (exited = reap(pid, false))) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!std::regex_match(line, m, url)) {
    failures.add("no dashboard line from the server: '" + line + "'\n" + server_log_tail());
    if (!exited) {
      kill(pid, SIGKILL);
      reap(pid, true);
    }
    return 1;
  }
  const auto port = static_cast<unsigned short>(std::stoi(m[1].str()));
  const std::string token = m[2].str();
  const bool asan = maps_contain(pid, "libasan");
  std::printf("server: pid %d, port %u%s\n", static_cast<int>(pid), port,
              asan ? ", built with AddressSanitizer (quarantine_size_mb=16)" : "");

  Counters counters;
  counters.failures = &failures;
  net::io_context ioc(1);
  auto work = net::make_work_guard(ioc);
  std::vector<std::shared_ptr<Watcher>> watchers;
  std::thread client_thread;
  std::atomic<bool> stop_plans{false};
  std::atomic<long> plans{0};
  std::vector<PlanWorker> workers(static_cast<std::size_t>(opt.plan_connections));
  std::vector<std::thread> plan_threads;
  std::vector<Slot> slots(2);
  std::vector<std::int64_t> all_matches;
  std::vector<Sample> samples;
  double cpu0 = 0, run_seconds = 0;
  std::string body, expected;  // the plan request and its answer (read by the plan threads)
  std::vector<std::unique_ptr<pingpong::soak::StalledReader>> stalled;
  try {
    // Watchers first: the even ones on "all" before any match exists.
    const tcp::endpoint endpoint(net::ip::make_address("127.0.0.1"), port);
    for (int i = 0; i < opt.watchers; ++i) {
      auto w = std::make_shared<Watcher>(ioc, i, i % 2 == 0, counters);
      w->connect(endpoint);
      watchers.push_back(w);
    }
    client_thread = std::thread([&ioc] { ioc.run(); });
    long want_subscribed = 0;
    for (auto& w : watchers) {
      w->start_reading();
      if (w->all()) {
        w->subscribe("\"all\"");
        ++want_subscribed;
      }
    }
    for (const auto deadline = Clock::now() + std::chrono::seconds(30);
         counters.subscribed < want_subscribed && Clock::now() < deadline;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (counters.subscribed < want_subscribed) throw std::runtime_error("watchers not subscribed");
    for (int i = 0; i < opt.stalled_readers; ++i) {
      stalled.push_back(std::make_unique<pingpong::soak::StalledReader>(endpoint));
    }

    auto fill_slot = [&](std::size_t k, std::uint64_t seed) {
      slots[k] = {start_match(port, token, seed), seed};
      all_matches.push_back(slots[k].match);
      for (auto& w : watchers) {
        if (!w->all() && static_cast<std::size_t>(w->index() / 2) % slots.size() == k) {
          w->subscribe(std::to_string(slots[k].match));
        }
      }
    };
    std::uint64_t next_seed = 1;
    for (std::size_t k = 0; k < slots.size(); ++k) fill_slot(k, next_seed++);

    // The reference plan, then the closed-loop plan connections.
    body = slurp(PINGPONG_EXAMPLES_DIR "/case1_plan.json");
    const auto first = http_request(port, bhttp::verb::post, "/api/plan", body);
    if (first.result_int() != 200) throw std::runtime_error("POST /api/plan: " + first.body());
    if (const std::string bad = check_plan(first.body()); !bad.empty()) {
      throw std::runtime_error("POST /api/plan is not a valid plan (" + bad + "): " + first.body());
    }
    expected = without_elapsed(first.body());
    for (auto& w : workers) {
      plan_threads.emplace_back(plan_loop, port, std::cref(body), std::cref(expected),
                                std::cref(stop_plans), std::ref(plans), std::ref(failures),
                                std::ref(w));
    }

    // The run: one sample a second.
    cpu0 = cpu_seconds(pid);
    const auto start = Clock::now();
    std::printf("%6s %9s %9s %9s %9s %8s %9s %8s\n", "t [s]", "RSS MiB", "HWM MiB", "anon MiB",
                "plans", "plans/s", "events", "matches");
    long last_plans = 0;
    for (int tick = 1; tick <= static_cast<int>(opt.seconds); ++tick) {
      std::this_thread::sleep_until(start + std::chrono::seconds(tick));
      if ((exited = reap(pid, false))) throw std::runtime_error("the server exited during the run");
      Sample s{seconds_since(start), read_memory(pid), plans.load(), counters.events.load()};
      samples.push_back(s);
      std::set<std::int64_t> ended;
      {
        std::lock_guard lock(counters.ended_mutex);
        ended = counters.ended;
      }
      for (std::size_t k = 0; k < slots.size(); ++k) {
        if (ended.count(slots[k].match) != 0) {
          std::printf("match %lld ended; slot %zu gets a new one\n",
                      static_cast<long long>(slots[k].match), k);
          fill_slot(k, next_seed++);
        }
      }
      std::printf("%6.0f %9.1f %9.1f %9.1f %9ld %8ld %9ld %8zu\n", s.t,
                  static_cast<double>(s.memory.rss_kb) / 1024,
                  static_cast<double>(s.memory.hwm_kb) / 1024,
                  static_cast<double>(s.memory.anon_kb) / 1024, s.plans, s.plans - last_plans,
                  s.events, all_matches.size());
      std::fflush(stdout);
      last_plans = s.plans;
      // Every few seconds the health answer too (a REST call that reads the store).
      if (tick % 5 == 0 && http_request(port, bhttp::verb::get, "/api/health").result_int() != 200) {
        failures.add("GET /api/health did not answer 200");
      }
    }
    run_seconds = seconds_since(start);
  } catch (const std::exception& e) {
    failures.add(std::string("soak: ") + e.what());
  }
  stop_plans = true;
  for (auto& t : plan_threads) t.join();
  const double cpu = exited ? 0 : cpu_seconds(pid) - cpu0;
  int dropped = 0;
  long long drained = 0;
  for (auto& r : stalled) dropped += r->drained_to_end(std::chrono::seconds(30), &drained) ? 1 : 0;
  if (!stalled.empty()) {
    std::printf("stalled readers: %zu, dropped by the server: %d (%.1f MB were still buffered)\n",
                stalled.size(), dropped, static_cast<double>(drained) / 1e6);
  }

  // Stop the matches: every watcher must see each of its matches end with match_over.
  if (!exited) {
    for (const auto& slot : slots) {
      if (slot.match == 0) continue;
      const auto res = http_request(port, bhttp::verb::post,
                                    "/api/matches/" + std::to_string(slot.match) + "/stop", "",
                                    {{"Authorization", "Bearer " + token}});
      if (res.result_int() != 200 && res.result_int() != 409) {  // 409: it ended meanwhile
        failures.add("stop match " + std::to_string(slot.match) + ": " + res.body());
      }
    }
  }
  auto incomplete = [&] {
    return on_client_thread(ioc, [&] {
      int n = 0;
      for (const auto& w : watchers) {
        if (!w->error().empty()) continue;  // failed already
        for (std::size_t k = 0; k < slots.size(); ++k) {
          if (slots[k].match == 0) continue;
          const auto it = w->tracks().find(slots[k].match);
          const bool mine =
              w->all() || static_cast<std::size_t>(w->index() / 2) % slots.size() == k;
          if (mine && (it == w->tracks().end() || !it->second.over)) ++n;
        }
      }
      return n;
    });
  };
  if (client_thread.joinable()) {
    for (const auto deadline = Clock::now() + std::chrono::seconds(30);
         incomplete() > 0 && Clock::now() < deadline;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (const int n = incomplete(); n > 0) {
      failures.add(std::to_string(n) + " (watcher, match) pairs never saw match_over");
    }
  }

  // Every watcher: no failure; the "all" ones saw every match whole, all agree on its last seq.
  std::map<std::int64_t, long> last_seq;
  long min_events = -1, max_events = 0;
  if (client_thread.joinable()) {
    on_client_thread(ioc, [&] {
      for (const auto& w : watchers) {
        min_events = min_events < 0 ? w->events() : std::min(min_events, w->events());
        max_events = std::max(max_events, w->events());
        for (const auto& [match, t] : w->tracks()) {
          if (t.last < 0) continue;
          auto [it, inserted] = last_seq.emplace(match, t.last);
          if (!inserted && it->second != t.last) {
            failures.add("match " + std::to_string(match) + ": watchers disagree on its last seq");
          }
        }
        if (w->all()) {
          for (const auto id : all_matches) {
            if (w->tracks().count(id) == 0 || w->tracks().at(id).last < 0) {
              failures.add("watcher " + std::to_string(w->index()) + " did not see match " +
                           std::to_string(id) + " whole");
            }
          }
        }
      }
      return 0;
    });
    for (auto& w : watchers) w->close();
    work.reset();
    client_thread.join();
  }

  // The server: SIGTERM, exit 0 within 30 s.
  if (!exited) {
    kill(pid, SIGTERM);
    for (const auto deadline = Clock::now() + std::chrono::seconds(30);
         !(exited = reap(pid, false)) && Clock::now() < deadline;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!exited) {
      failures.add("the server did not exit within 30 s of SIGTERM");
      kill(pid, SIGKILL);
      exited = reap(pid, true);
    }
  }
  if (exited && *exited != 0) {
    failures.add("the server exited with status " + std::to_string(*exited) + "\n" +
                 server_log_tail());
  }
  // Its log: no error or warning line.
  std::istringstream log_lines(slurp(err));
  for (std::string l; std::getline(log_lines, l);) {
    if (l.find("] [error] ") != std::string::npos || l.find("] [warning] ") != std::string::npos ||
        l.find("ERROR: AddressSanitizer") != std::string::npos ||
        l.find("runtime error:") != std::string::npos) {
      failures.add("server log: " + l);
    }
  }

  // The summary.
  std::vector<float> latencies;
  long plan_errors = 0;
  for (auto& w : workers) {
    latencies.insert(latencies.end(), w.latencies_ms.begin(), w.latencies_ms.end());
    plan_errors += w.errors;
  }
  const long total_plans = static_cast<long>(latencies.size());
  std::printf("\nsummary after %.1f s (load average %s):\n", run_seconds, load_average().c_str());
  std::printf("plans: %ld answered on %d connections, %.0f/s, %ld errors; latency p50 %.2f ms, "
              "p99 %.2f ms, max %.2f ms; server CPU %.1f s (%.0f us a plan, matches and "
              "watchers included)\n",
              total_plans, opt.plan_connections,
              run_seconds > 0 ? static_cast<double>(total_plans) / run_seconds : 0.0, plan_errors,
              static_cast<double>(percentile(latencies, 0.5)),
              static_cast<double>(percentile(latencies, 0.99)),
              latencies.empty() ? 0.0
                                : static_cast<double>(*std::max_element(latencies.begin(),
                                                                        latencies.end())),
              cpu, total_plans > 0 ? cpu * 1e6 / static_cast<double>(total_plans) : 0.0);
  std::printf("watchers: %zu, %ld events received in all (%.1f MB), %ld to %ld a watcher; "
              "matches played: %zu",
              watchers.size(), counters.events.load(),
              static_cast<double>(counters.bytes.load()) / 1e6, std::max(min_events, 0L),
              max_events, all_matches.size());
  for (const auto& [match, seq] : last_seq) {
    std::printf("%s%lld: %ld events", match == last_seq.begin()->first ? " (" : ", ",
                static_cast<long long>(match), seq + 1);
  }
  std::printf("%s\n", last_seq.empty() ? "" : ")");
  const Verdict memory = rss_verdict(samples, opt.seconds, opt.rss_growth_mib);
  std::printf("memory: %s: %s\n", memory.ok ? "stable" : "NOT STABLE", memory.text.c_str());
  if (!memory.ok) failures.add("memory not stable: " + memory.text);
  if (total_plans == 0) failures.add("no plan answered");
  return failures.all().empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pingpong_soak: WebSocket watchers, plan requests and realtime matches against "
               "`pingpong serve` for a bounded time; checks order, answers and memory"};
  Options opt;
  app.add_option("--pingpong", opt.pingpong, "the pingpong program")->required();
  app.add_option("--seconds", opt.seconds, "length of the run")->check(CLI::Range(3.0, 3600.0));
  app.add_option("--watchers", opt.watchers, "WebSocket clients")->check(CLI::Range(2, 1000));
  app.add_option("--plan-connections", opt.plan_connections, "keep-alive POST /api/plan clients")
      ->check(CLI::Range(1, 64));
  app.add_option("--stalled-readers", opt.stalled_readers,
                 "WebSocket clients that subscribe to all and never read")
      ->check(CLI::Range(0, 100));
  app.add_option("--rss-growth-mib", opt.rss_growth_mib,
                 "how much the RSS may grow after the warm-up");
  app.add_flag("--keep", opt.keep, "keep the temp folder (database, server log)");
  CLI11_PARSE(app, argc, argv);

  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  std::string pattern = (fs::temp_directory_path() / "pingpong_soak.XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    std::perror("mkdtemp");
    return 1;
  }
  const fs::path dir = pattern;
  Failures failures;
  const int status = soak(opt, dir, failures);
  const auto list = failures.all();
  for (const auto& f : list) std::printf("FAIL: %s\n", f.c_str());
  if (status == 0 && list.empty()) std::printf("PASS\n");
  if (opt.keep || status != 0) {
    std::printf("the database and server log are in %s\n", dir.c_str());
  } else {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  return status == 0 && list.empty() ? 0 : 1;
}
