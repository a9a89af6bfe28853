#include "server/cli/evaluate.hpp"

#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "engine/match/serve_shelf.hpp"
#include "server/cli/inputs.hpp"
#include "server/service/match_recorder.hpp"
#include "server/service/match_setup.hpp"
#include "server/store/observer_list.hpp"
#include "strategies/registry.hpp"

namespace pingpong::cli {

namespace {

constexpr std::uint64_t kMaxJsonInteger = (std::uint64_t{1} << 53) - 1;

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// No list may be empty or name the same thing twice (a cell would be played twice).
template <class Item, class Name>
void check_list(const std::vector<Item>& items, const std::string& field, Name name) {
  if (items.empty()) throw api::FieldError(field, "give at least one");
  std::set<std::string> seen;
  for (const auto& item : items) {
    if (!seen.insert(name(item)).second) {
      throw api::FieldError(field, "\"" + name(item) + "\" is given twice");
    }
  }
}

// The placement error of each of the robot's strikes that landed, as the match summary's
// mean_landing_error counts them.
class PlacementErrors final : public match::MatchObserver {
 public:
  explicit PlacementErrors(std::vector<double>* out) : out_(out) {}
  void on_strike_executed(const match::StrikeExecuted& s) override {
    if (s.landed) out_->push_back((s.landing - s.target).norm());
  }

 private:
  std::vector<double>* out_;
};

}  // namespace

std::vector<EvaluateCell> evaluate_cells(const EvaluateSpec& spec) {
  std::vector<EvaluateCell> cells;
  const int ns = static_cast<int>(spec.strategies.size());
  const int no = static_cast<int>(spec.opponents.size());
  const int nr = static_cast<int>(spec.robots.size());
  for (int s = 0; s < ns; ++s) {
    for (int o = 0; o < no; ++o) {
      for (int r = 0; r < nr; ++r) cells.push_back({s, o, r});
    }
  }
  return cells;
}

std::uint64_t evaluate_seed(const EvaluateSpec& spec, int k) {
  return spec.seed + static_cast<std::uint64_t>(k);
}

void check_spec(const EvaluateSpec& spec) {
  using api::FieldError;
  const auto& registry = strategies::Registry::global();
  check_list(spec.strategies, "strategies", [](const std::string& s) { return s; });
  for (const auto& name : spec.strategies) {
    if (!registry.contains(name)) {
      throw FieldError("strategies", "unknown strategy \"" + name +
                                         "\" (known: " + joined(registry.names()) + ")");
    }
  }
  check_list(spec.opponents, "opponents", [](const match::OpponentProfile& o) { return o.name; });
  check_list(spec.robots, "robots", [](const api::RobotChoice& r) { return r.name; });
  if (spec.matches < 1 || spec.matches > kMaxEvaluateMatches) {
    throw FieldError("matches", "must be 1 to " + std::to_string(kMaxEvaluateMatches) +
                                    " a cell, got " + std::to_string(spec.matches));
  }
  if (spec.seed > kMaxJsonInteger - static_cast<std::uint64_t>(spec.matches - 1)) {
    throw FieldError("seed",
                     "the seeds seed … seed + matches − 1 must stay below 2^53 (JSON "
                     "numbers hold them exactly), got " +
                         std::to_string(spec.seed));
  }
  if (spec.threads < 1 || spec.threads > kMaxEvaluateThreads) {
    throw FieldError("threads", "must be 1 to " + std::to_string(kMaxEvaluateThreads) + ", got " +
                                    std::to_string(spec.threads));
  }
  // best_of, preset and the sensing, checked as `pingpong match` checks them.
  service::make_match_config(spec.opponents.front(), spec.best_of, spec.preset, spec.seed,
                             spec.robots.front().model, spec.sensing);
}

EvaluateRun run_evaluate(const EvaluateSpec& spec, store::Store* db,
                         const EvaluateProgress& progress) {
  check_spec(spec);
  EvaluateRun run;
  run.cells = evaluate_cells(spec);
  const int total = static_cast<int>(run.cells.size()) * spec.matches;
  run.matches.resize(static_cast<std::size_t>(total));

  // Each cell's configuration, seed aside. The cells of one robot share a serve book: their
  // matches differ in strategy and opponent only, which the book's serves do not depend on (a
  // strategy's objectives are part of a serve's key), and it changes nothing that is played.
  std::vector<match::MatchConfig> configs;
  match::ServeShelf shelf(spec.robots.size());
  for (const EvaluateCell& c : run.cells) {
    match::MatchConfig config = service::make_match_config(
        spec.opponents[static_cast<std::size_t>(c.opponent)], spec.best_of, spec.preset, spec.seed,
        spec.robots[static_cast<std::size_t>(c.robot)].model, spec.sensing);
    config.clock = service::steady_seconds;  // times each plan for the store; changes nothing
    config.serve_book = shelf.book_for(config);
    configs.push_back(std::move(config));
  }

  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards first_error, done and the progress calls
  std::exception_ptr first_error;
  int done = 0;

  auto play = [&](int index) {
    const std::size_t cell = static_cast<std::size_t>(index / spec.matches);
    const int k = index % spec.matches;
    MatchOutcome& out = run.matches[static_cast<std::size_t>(index)];
    out.seed = evaluate_seed(spec, k);
    match::MatchConfig config = configs[cell];
    config.seed = out.seed;
    const EvaluateCell& c = run.cells[cell];
    const std::string& name = spec.strategies[static_cast<std::size_t>(c.strategy)];
    const auto strategy = make_strategy(name, "");
    PlacementErrors errors(&out.placement_errors);
    store::ObserverList observers;
    observers.add(&errors);
    // --db: rows and event stream, as `pingpong match --db` (service/match_recorder.hpp).
    std::unique_ptr<service::MatchRecorder> recorder;
    if (db != nullptr) {
      out.match_id = db->create_match(match_info(config, name, "",
                                                 spec.robots[static_cast<std::size_t>(c.robot)],
                                                 spec.best_of, spec.preset));
      recorder = std::make_unique<service::MatchRecorder>(
          *db, out.match_id, service::match_payload(*db, out.match_id));
      observers.add(recorder.get());
    }
    try {
      out.summary = match::play_match(config, *strategy, &observers);
    } catch (...) {
      if (db != nullptr) {
        recorder->mark("aborted");  // through its writer, as the server's
        recorder->finish();
      }
      throw;
    }
    if (recorder) {
      recorder->finish();
      if (const auto store_failed = recorder->store_error()) std::rethrow_exception(store_failed);
    }
  };

  auto worker = [&] {
    for (;;) {
      if (failed.load()) return;
      const int index = next.fetch_add(1);
      if (index >= total) return;
      try {
        play(index);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!first_error) first_error = std::current_exception();
        failed.store(true);
        return;
      }
      std::lock_guard lock(mutex);
      ++done;
      if (progress) progress(done, total);
    }
  };

  const int workers = std::min(spec.threads, total);
  std::vector<std::thread> pool;
  auto join = [&pool] {
    for (auto& t : pool) t.join();
  };
  try {
    for (int i = 1; i < workers; ++i) pool.emplace_back(worker);
  } catch (...) {  // no thread for another worker: stop those started, then fail
    failed.store(true);
    join();
    throw;
  }
  worker();  // this thread is one of the workers
  join();
  if (first_error) std::rethrow_exception(first_error);
  return run;
}

}  // namespace pingpong::cli
