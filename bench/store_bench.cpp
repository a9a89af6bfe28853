// store_bench (issue 20): the store on SQLite and on PostgreSQL, side by side in one run, and
// the latency of a point from one server to another's watchers. Prints a table.
//
//   store_bench [--matches 20] [--queries 50] [--seed 1]
//
// One real match (best of 3, paper preset) is played once and its observer calls kept; they are
// replayed into each store through MatchRecorder (the server's recorder: the rows, the rally's
// envelopes in its transaction, the notices), so the writes are the server's own and no time
// goes to play. Measured per backend:
//   rally writes/s  rallies committed per second (on_point waits for its commit), over
//                   --matches replayed matches;
//   list / rallies / stats  the median and p90 of Store::list_matches (a page of 50),
//                   list_rallies (a page of 50 of one match) and stats(), --queries times each.
// Then, on PostgreSQL, two stores ("servers" A and B) on one database: A replays a match through
// its recorder, B's PeerFeed hands A's envelopes to B's hub; the latency of each point is from
// the return of A's on_point (committed, announced) to its arrival at B's hub subscriber.
// PostgreSQL is a throw-away server (tests/support/postgres_server.hpp: initdb in /tmp, a Unix
// socket, fsync off, like the tests'), so its commits are not flushed to disk: compare the
// SQLite figures with `PRAGMA synchronous` in mind (the store's is NORMAL in WAL mode).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/match/match.hpp"
#include "server/hub/hub.hpp"
#include "server/service/match_recorder.hpp"
#include "server/service/peer_feed.hpp"
#include "server/store/store.hpp"
#include "strategies/registry.hpp"
#include "tests/support/postgres_server.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace pingpong;

// A match's observer calls, kept to be replayed.
class Tape final : public match::MatchObserver {
 public:
  using Call = std::function<void(match::MatchObserver&)>;
  void on_match_started(const match::MatchConfig& c) override {
    calls.push_back([c](match::MatchObserver& o) { o.on_match_started(c); });
  }
  void before_rally(int rally, match::RallyControl&) override {
    calls.push_back([rally](match::MatchObserver& o) {
      match::RallyControl control;
      o.before_rally(rally, control);
    });
  }
  void on_rally_started(int rally, match::Player server) override {
    calls.push_back([=](match::MatchObserver& o) { o.on_rally_started(rally, server); });
  }
  void on_ball_incoming(const match::BallIncoming& b) override {
    calls.push_back([b](match::MatchObserver& o) { o.on_ball_incoming(b); });
  }
  void on_strike_planned(const planner::StrikePlan& p, const match::ShotIntent& i,
                         const match::StrikePlanInfo& info) override {
    calls.push_back([p, i, info](match::MatchObserver& o) { o.on_strike_planned(p, i, info); });
  }
  void on_strike_executed(const match::StrikeExecuted& e) override {
    calls.push_back([e](match::MatchObserver& o) { o.on_strike_executed(e); });
  }
  void on_ball_landed(const match::BallLanded& l) override {
    calls.push_back([l](match::MatchObserver& o) { o.on_ball_landed(l); });
  }
  void on_point(const match::PointEvent& p) override {
    ++rallies;
    calls.push_back([p](match::MatchObserver& o) { o.on_point(p); });
  }
  void on_game_over(const match::GameOver& g) override {
    calls.push_back([g](match::MatchObserver& o) { o.on_game_over(g); });
  }
  void on_match_over(const match::MatchSummary& s) override {
    calls.push_back([s](match::MatchObserver& o) { o.on_match_over(s); });
  }
  std::vector<Call> calls;
  int rallies = 0;
};

// A recorder that stamps the return of each on_point.
class Stamping final : public match::MatchObserver {
 public:
  explicit Stamping(service::MatchRecorder& r) : r_(r) {}
  void on_match_started(const match::MatchConfig& c) override { r_.on_match_started(c); }
  void before_rally(int i, match::RallyControl& c) override { r_.before_rally(i, c); }
  void on_rally_started(int i, match::Player s) override { r_.on_rally_started(i, s); }
  void on_ball_incoming(const match::BallIncoming& b) override { r_.on_ball_incoming(b); }
  void on_strike_planned(const planner::StrikePlan& p, const match::ShotIntent& i,
                         const match::StrikePlanInfo& info) override {
    r_.on_strike_planned(p, i, info);
  }
  void on_strike_executed(const match::StrikeExecuted& e) override { r_.on_strike_executed(e); }
  void on_ball_landed(const match::BallLanded& l) override { r_.on_ball_landed(l); }
  void on_point(const match::PointEvent& p) override {
    r_.on_point(p);
    points.push_back(Clock::now());
  }
  void on_game_over(const match::GameOver& g) override { r_.on_game_over(g); }
  void on_match_over(const match::MatchSummary& s) override { r_.on_match_over(s); }
  std::vector<Clock::time_point> points;

 private:
  service::MatchRecorder& r_;
};

store::MatchInfo info_of(int seed) {
  store::MatchInfo info;
  info.strategy = "corner";
  info.opponent = "beginner";
  info.best_of = 3;
  info.seed = seed;
  info.preset = "paper";
  return info;
}

// Replays the tape as a new match of `s`; answers the match's id.
std::int64_t replay(store::Store& s, const Tape& tape, int seed, std::vector<Clock::time_point>*
                                                                     points = nullptr) {
  const std::int64_t id = s.create_match(info_of(seed));
  service::MatchRecorder recorder(s, id, api::json::object());
  Stamping stamping(recorder);
  for (const auto& call : tape.calls) call(stamping);
  recorder.finish();
  if (points) *points = stamping.points;
  return id;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

template <class F>
std::vector<double> timed_ms(int n, F f) {
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    f();
    out.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return out;
}

struct Row {
  std::string backend;
  double rally_writes = 0;
  std::vector<double> list, rallies, stats;
};

Row measure(const std::string& backend, store::Store& s, const Tape& tape, int matches,
            int queries) {
  Row row;
  row.backend = backend;
  const auto t0 = Clock::now();
  std::int64_t last = 0;
  for (int m = 0; m < matches; ++m) last = replay(s, tape, m + 1);
  s.flush();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  row.rally_writes = matches * tape.rallies / seconds;
  store::MatchFilter filter;
  filter.page.page_size = 50;
  row.list = timed_ms(queries, [&] { (void)s.list_matches(filter); });
  row.rallies = timed_ms(queries, [&] { (void)s.list_rallies(last, {50, ""}); });
  row.stats = timed_ms(queries, [&] { (void)s.stats(); });
  return row;
}

// B's hub subscriber: the arrival time of each point envelope of A's match.
class Arrivals final : public hub::Subscriber {
 public:
  void deliver(std::int64_t, const hub::Message& m) override {
    if (m->find("\"type\":\"point\"") == std::string::npos) return;
    std::lock_guard lock(mutex_);
    at.push_back(Clock::now());
  }
  std::size_t count() {
    std::lock_guard lock(mutex_);
    return at.size();
  }
  std::mutex mutex_;
  std::vector<Clock::time_point> at;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"store_bench: the store on SQLite and PostgreSQL; a point from server to server"};
  int matches = 20, queries = 50, seed = 1;
  app.add_option("--matches", matches, "matches replayed into each store")
      ->check(CLI::Range(1, 10000));
  app.add_option("--queries", queries, "times each query is run")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "the match's seed");
  CLI11_PARSE(app, argc, argv);

  match::MatchConfig config;
  config.rules.best_of = 3;
  config.opponent = match::beginner();
  config.planner = match::match_planner_options(planner::Preset::kPaper);
  config.seed = static_cast<std::uint64_t>(seed);
  const auto strategy = strategies::Registry::global().create("corner", nlohmann::json::object());
  Tape tape;
  match::play_match(config, *strategy, &tape);
  std::printf("one match replayed: %d rallies, %zu observer calls\n", tape.rallies,
              tape.calls.size());

  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("pingpong_store_bench_" +
                                                    std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<Row> rows;
  {
    auto lite = store::Store::open(dir / "bench.db");
    rows.push_back(measure("sqlite", *lite, tape, matches, queries));
  }
  pingpong::testing::PostgresServer pg;
  if (!pg.available()) {
    std::printf("no PostgreSQL: %s\n", pg.why_not().c_str());
  } else {
    pg.create_database("bench");
    auto a = store::Store::open_target(pg.url("bench"));
    rows.push_back(measure("postgresql", *a, tape, matches, queries));
  }
  std::printf("\n%-11s %14s %18s %18s %18s\n", "backend", "rally writes/s", "list ms p50/p90",
              "rallies ms p50/p90", "stats ms p50/p90");
  for (const Row& r : rows) {
    std::printf("%-11s %14.0f %9.3f/%-8.3f %9.3f/%-8.3f %9.3f/%-8.3f\n", r.backend.c_str(),
                r.rally_writes, percentile(r.list, 0.5), percentile(r.list, 0.9),
                percentile(r.rallies, 0.5), percentile(r.rallies, 0.9), percentile(r.stats, 0.5),
                percentile(r.stats, 0.9));
  }

  if (pg.available()) {
    pg.create_database("watch");
    auto a = store::Store::open_target(pg.url("watch"));
    auto b = store::Store::open_target(pg.url("watch"));
    hub::Hub hub;
    auto arrivals = std::make_shared<Arrivals>();
    hub.subscribe_all(arrivals);
    service::PeerFeed feed(*b, &hub, nullptr, nullptr);
    feed.start();
    std::vector<double> latency;
    for (int m = 0; m < std::max(1, matches / 4); ++m) {
      std::vector<Clock::time_point> points;
      const std::size_t before = arrivals->count();
      replay(*a, tape, 1000 + m, &points);
      const auto deadline = Clock::now() + std::chrono::seconds(10);
      while (arrivals->count() < before + points.size() && Clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      std::lock_guard lock(arrivals->mutex_);
      for (std::size_t i = 0; i < points.size() && before + i < arrivals->at.size(); ++i) {
        latency.push_back(
            std::chrono::duration<double, std::milli>(arrivals->at[before + i] - points[i])
                .count());
      }
    }
    feed.stop();
    std::printf("\npoint on A -> B's hub (PostgreSQL NOTIFY, %zu points): p50 %.3f ms, p90 %.3f "
                "ms, max %.3f ms\n",
                latency.size(), percentile(latency, 0.5), percentile(latency, 0.9),
                percentile(latency, 1.0));
  }
  std::error_code ignored;
  fs::remove_all(dir, ignored);
  return 0;
}
