// build/bin/pingpong: the command-line program. Wiring only: each sub-command reads its
// input, calls the api/ layer, prints the answer.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "engine/match/drill.hpp"
#include "engine/match/match.hpp"
#include "server/api/json_util.hpp"
#include "server/api/drill_api.hpp"
#include "server/api/match_api.hpp"
#include "server/api/opponent_api.hpp"
#include "server/api/plan_api.hpp"
#include "server/api/robot_api.hpp"
#include "server/api/sensing_api.hpp"
#include "server/api/simulate_api.hpp"
#include "server/cli/evaluate.hpp"
#include "server/cli/evaluate_report.hpp"
#include "server/cli/inputs.hpp"
#include "server/cli/migrate_db.hpp"
#include "server/serve.hpp"
#include "server/service/match_recorder.hpp"
#include "server/service/match_setup.hpp"
#include "server/store/observer_list.hpp"
#include "server/store/store.hpp"
#include "strategies/registry.hpp"

namespace {

constexpr int kExitBadInput = 2;

// The inputs the sub-commands share (server/cli/inputs.hpp).
using pingpong::cli::load_opponent;
using pingpong::cli::load_robot;
using pingpong::cli::make_strategy;
using pingpong::cli::open_db;
using pingpong::cli::read_input;
using pingpong::cli::stored_params;

// One JSON request from FILE or standard input, one answer on standard output; bad input is
// one line `error: <field>: <reason>` and kExitBadInput.
template <class Answer>
int answer_one(const std::string& path, Answer&& answer) {
  using namespace pingpong::api;
  std::string text, error;
  if (!read_input(path, &text, &error)) {
    std::cerr << "error: " << error << "\n";
    return kExitBadInput;
  }
  try {
    std::cout << dump_json(answer(parse_json(text))) << "\n";
    return 0;
  } catch (const FieldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
}

int run_simulate(const std::string& path) {
  using namespace pingpong::api;
  return answer_one(path, [](const json& request) {
    return pingpong::api::run_simulate(decode_simulate(request));
  });
}

// `plan --jsonl`: one request per line, one answer per line, in order; a bad line answers with
// its error. Each answer is written and flushed as soon as its line is read, so that a
// controller can keep the pipe open and wait for each answer before it sends the next request.
int run_plan_lines(const std::string& path) {
  using namespace pingpong::api;
  std::ifstream file;
  if (!path.empty() && path != "-") {
    file.open(path, std::ios::binary);
    if (!file) {
      std::cerr << "error: cannot open " << path << "\n";
      return kExitBadInput;
    }
  }
  std::istream& in = file.is_open() ? static_cast<std::istream&>(file) : std::cin;
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    try {
      const auto job = decode_plan(parse_json(line, "line " + std::to_string(number)));
      std::cout << dump_json(pingpong::api::run_plan(job)) << std::endl;
    } catch (const FieldError& e) {
      std::cout << dump_json(json{{"error", e.what()}, {"field", e.field()}}) << std::endl;
    }
  }
  return 0;
}

int run_plan(const std::string& path, bool jsonl) {
  using namespace pingpong::api;
  if (jsonl) return run_plan_lines(path);
  return answer_one(path, [](const json& request) {
    return pingpong::api::run_plan(decode_plan(request));
  });
}

// --sensing and the camera's flags, shared by `match` and `train`.
struct SensingArgs {
  std::string sensing = "camera";
  pingpong::world::CameraParams camera;  // the engine's defaults: 200 Hz, 2 mm, 10 ms
  std::vector<const CLI::Option*> camera_flags;  // to tell a given flag from its default
};

void add_sensing_options(CLI::App* command, SensingArgs& a) {
  const pingpong::world::CameraParams defaults;
  command->add_option("--sensing", a.sensing,
                      "how the robot senses the incoming ball: camera (default; frames and a "
                      "filter, MODEL.md §9) or state (its state read directly, with noise)");
  char help[160];
  std::snprintf(help, sizeof help, "camera frames per second [Hz] (default %g)", defaults.rate);
  a.camera_flags.push_back(command->add_option("--camera-hz", a.camera.rate, help));
  std::snprintf(help, sizeof help,
                "the camera's position error, per axis, 1 sd [m] (default %g)", defaults.sigma);
  a.camera_flags.push_back(command->add_option("--camera-sigma", a.camera.sigma, help));
  std::snprintf(help, sizeof help,
                "from taking a frame to the robot having it [s] (default %g)", defaults.latency);
  a.camera_flags.push_back(command->add_option("--camera-latency", a.camera.latency, help));
}

// The flag of a sensing field as match::validate names it.
std::string sensing_flag(const std::string& field) {
  if (field == "camera.hz") return "--camera-hz";
  if (field == "camera.sigma") return "--camera-sigma";
  if (field == "camera.latency") return "--camera-latency";
  if (field == "sensing") return "--sensing";
  return field;
}

// The sensing the flags ask for, checked by the engine (api::sensing_problem); a FieldError
// names the flag ("--camera-hz") and the reason.
pingpong::match::SensingConfig sensing_config(const SensingArgs& a) {
  using namespace pingpong;
  match::SensingConfig out;
  if (!match::parse_sensing(a.sensing, &out.mode)) {
    throw api::FieldError("--sensing", "must be camera or state, got \"" + a.sensing + "\"");
  }
  if (out.mode == match::Sensing::kState) {
    for (const CLI::Option* flag : a.camera_flags) {
      if (flag->count() > 0) {
        throw api::FieldError(flag->get_name(), "only with --sensing camera (state sensing has "
                                                "no camera)");
      }
    }
  }
  out.camera = a.camera;
  if (auto problem = api::sensing_problem(out)) {
    throw api::FieldError(sensing_flag(problem->field()), problem->reason());
  }
  return out;
}

// "camera 200 Hz, sigma 2.0 mm, latency 10.0 ms" or "state".
std::string sensing_text(const pingpong::match::SensingConfig& s) {
  if (s.mode != pingpong::match::Sensing::kCamera) return "state";
  char text[96];
  std::snprintf(text, sizeof text, "camera %g Hz, sigma %.1f mm, latency %.1f ms", s.camera.rate,
                1000.0 * s.camera.sigma, 1000.0 * s.camera.latency);
  return text;
}

struct MatchArgs {
  std::string strategy;
  std::string strategy_params;
  std::string opponent;
  int best_of = 5;
  std::uint64_t seed = 1;
  std::string db;
  bool json = false;
  std::string preset = "default";
  std::string robot = pingpong::api::kMatchRobot;
  SensingArgs sensing;
};

struct TrainArgs {
  std::string drill;
  std::string strategy;
  std::string strategy_params;
  std::uint64_t seed = 1;
  std::string db;
  bool json = false;
  std::string preset = "default";
  std::string robot = pingpong::api::kMatchRobot;
  SensingArgs sensing;
};

// A one-line progress report on a terminal, rewritten after every point.
class ProgressBar : public pingpong::match::MatchObserver {
 public:
  void on_point(const pingpong::match::PointEvent& p) override {
    std::fprintf(stderr, "\r  game %d  %2d-%-2d  games %d-%d  rallies %d ",
                 game_ + 1, p.score.first, p.score.second,
                 p.games.first, p.games.second, ++rallies_);
    std::fflush(stderr);
  }
  void on_game_over(const pingpong::match::GameOver& g) override {
    std::fprintf(stderr, "\r  game %d over: %d-%d%20s\n", g.game_index + 1, g.score.first,
                 g.score.second, "");
    game_ = g.game_index + 1;
  }

 private:
  int rallies_ = 0;
  int game_ = 0;
};

int run_match(const MatchArgs& args) {
  using namespace pingpong;
  using api::FieldError;
  match::MatchConfig config;
  std::unique_ptr<strategies::Strategy> strategy;
  api::RobotChoice robot;
  try {
    if (args.strategy.empty()) throw FieldError("strategy", "--strategy is required");
    if (args.opponent.empty()) throw FieldError("opponent", "--opponent is required");
    strategy = make_strategy(args.strategy, args.strategy_params);
    robot = load_robot(args.robot);
    const match::SensingConfig sensing = sensing_config(args.sensing);
    // The server's configuration of a match (service/match_setup.hpp): the same seed, the same
    // match, whether played here or through POST /api/matches.
    config = service::make_match_config(load_opponent(args.opponent), args.best_of, args.preset,
                                        args.seed, robot.model, sensing);
    config.clock = service::steady_seconds;  // times each plan for the store; changes nothing
  } catch (const FieldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  // --db: the match's rows go to the store as it is played (each rally when it ends), with its
  // event stream, as the server records its own (service/match_recorder.hpp): it replays too.
  std::unique_ptr<store::Store> db;
  std::unique_ptr<service::MatchRecorder> recorder;
  std::int64_t match_id = 0;
  if (!args.db.empty()) {
    db = open_db(args.db);
    if (!db) return kExitBadInput;
    match_id = db->create_match(
        cli::match_info(config, args.strategy, args.strategy_params, robot, args.best_of,
                        args.preset));
    recorder = std::make_unique<service::MatchRecorder>(*db, match_id,
                                                        service::match_payload(*db, match_id));
  }
  ProgressBar progress;
  const bool terminal = isatty(STDERR_FILENO) != 0;
  store::ObserverList observers;
  if (terminal) observers.add(&progress);
  observers.add(recorder.get());
  match::MatchSummary s;
  try {
    s = match::play_match(config, *strategy, observers.empty() ? nullptr : &observers);
  } catch (...) {
    if (db) {
      recorder->mark("aborted");  // through its writer: its match_over says what the row will
      recorder->finish();
    }
    throw;
  }
  if (terminal) std::fprintf(stderr, "\n");
  if (recorder) {
    recorder->finish();  // waits for the store
    if (const auto failed = recorder->store_error()) std::rethrow_exception(failed);
  }
  if (args.json) {
    api::json out =
        api::encode_match_summary(s, args.seed, args.strategy, config.opponent.name);
    out["robot"] = robot.name;
    out["sensing"] = match::to_string(config.sensing.mode);
    out["camera"] = api::camera_or_null(config.sensing);
    if (db) out["match_id"] = match_id;
    std::cout << api::dump_json(out) << "\n";
    return 0;
  }
  int robot_games = 0;
  for (const auto& g : s.games) robot_games += g.first > g.second ? 1 : 0;
  const int opponent_games = static_cast<int>(s.games.size()) - robot_games;
  std::cout << match::to_string(s.winner) << " wins " << robot_games << "-" << opponent_games
            << " (robot first) against " << config.opponent.name << ", strategy "
            << args.strategy << ", robot " << robot.name << ", seed " << args.seed << "\n";
  std::cout << "sensing: " << sensing_text(config.sensing) << "\n";
  std::cout << "games:";
  for (const auto& g : s.games) std::cout << " " << g.first << "-" << g.second;
  std::cout << "\n";
  char line[256];
  std::snprintf(line, sizeof line,
                "rallies %d; robot strikes %d, on the table %d (%.1f%%); mean landing error "
                "%.1f mm\npoints robot %d, opponent %d; event hash %s\n",
                s.rallies, s.robot_strikes, s.robot_returns_on_table,
                s.robot_strikes > 0 ? 100.0 * s.robot_returns_on_table / s.robot_strikes : 0.0,
                1000.0 * s.mean_landing_error, s.robot_points, s.opponent_points,
                api::hash_hex(s.event_hash).c_str());
  std::cout << line;
  const auto& l = s.robot_losses;
  const auto& e = s.median_estimate_error;
  std::snprintf(line, sizeof line,
                "robot's rally points lost: %d infeasible, %d missed, %d out, %d net\n"
                "at the strike (median): estimate error %.1f mm, %.3f m/s, %.1f rad/s; %.1f "
                "plans\n",
                l.infeasible, l.missed, l.out, l.net, 1000.0 * e.position, e.velocity, e.spin,
                s.median_plans);
  std::cout << line;
  if (db) std::cout << "stored as match " << match_id << " in " << args.db << "\n";
  return 0;
}

// ---- evaluate ----

struct EvaluateArgs {
  std::string strategies;
  std::string opponents;
  std::string robots = pingpong::api::kMatchRobot;
  std::string matches = "20";
  std::uint64_t seed = 1;
  int best_of = 1;
  std::string preset = "default";
  std::string threads;  // "" for one per core
  std::string db;
  bool json = false;
  SensingArgs sensing;
};

// A comma-separated list of names: at least one, none empty.
std::vector<std::string> split_list(const std::string& text, const std::string& field) {
  if (text.empty()) throw pingpong::api::FieldError(field, "give at least one (a, b, …)");
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    out.push_back(text.substr(start, comma == std::string::npos ? comma : comma - start));
    if (out.back().empty()) {
      throw pingpong::api::FieldError(field, "an empty name in \"" + text + "\"");
    }
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

// A whole number from lo to hi, or FieldError naming `field`.
int parse_count(const std::string& text, int lo, int hi, const std::string& field) {
  long long value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value < lo || value > hi) {
    throw pingpong::api::FieldError(field, "must be a whole number from " + std::to_string(lo) +
                                               " to " + std::to_string(hi) + ", got \"" + text +
                                               "\"");
  }
  return static_cast<int>(value);
}

// Loads one item of a list with `load` (load_opponent, load_robot), its FieldError renamed from
// the singular field to the list's ("opponent.serve" → "opponents.serve"), naming the item.
template <class Load>
auto load_item(const std::string& item, const std::string& singular, const std::string& plural,
               Load load) {
  try {
    return load(item);
  } catch (const pingpong::api::FieldError& e) {
    const std::string& f = e.field();
    const std::string field =
        f.rfind(singular, 0) == 0 ? plural + f.substr(singular.size()) : plural + "." + f;
    std::string reason = e.reason();
    if (reason.find(item) == std::string::npos) reason += " (in " + item + ")";
    throw pingpong::api::FieldError(field, reason);
  }
}

int default_threads() {
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0
             ? 1
             : static_cast<int>(std::min<unsigned>(cores, pingpong::cli::kMaxEvaluateThreads));
}

int run_evaluate(const EvaluateArgs& args) {
  using namespace pingpong;
  cli::EvaluateSpec spec;
  try {
    spec.strategies = split_list(args.strategies, "strategies");
    for (const auto& name : split_list(args.opponents, "opponents")) {
      spec.opponents.push_back(load_item(name, "opponent", "opponents", load_opponent));
    }
    for (const auto& name : split_list(args.robots, "robots")) {
      spec.robots.push_back(load_item(name, "robot", "robots", load_robot));
    }
    spec.matches = parse_count(args.matches, 1, cli::kMaxEvaluateMatches, "matches");
    spec.threads = args.threads.empty()
                       ? default_threads()
                       : parse_count(args.threads, 1, cli::kMaxEvaluateThreads, "threads");
    spec.seed = args.seed;
    spec.best_of = args.best_of;
    spec.preset = args.preset;
    spec.sensing = sensing_config(args.sensing);
    cli::check_spec(spec);
  } catch (const api::FieldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::unique_ptr<store::Store> db;
  if (!args.db.empty()) {
    db = open_db(args.db);
    if (!db) return kExitBadInput;
  }
  // The progress line, on a terminal only; the workers call it one at a time.
  const bool terminal = isatty(STDERR_FILENO) != 0;
  const double start = service::steady_seconds();
  cli::EvaluateProgress progress;
  if (terminal) {
    progress = [start](int done, int total) {
      const double elapsed = service::steady_seconds() - start;
      std::fprintf(stderr, "\r  %d/%d matches (%.0f%%), %.1f s, %.2f matches/s ", done, total,
                   100.0 * done / total, elapsed, done / elapsed);
      std::fflush(stderr);
    };
  }
  const cli::EvaluateRun run = cli::run_evaluate(spec, db.get(), progress);
  const double wall = service::steady_seconds() - start;
  if (terminal) std::fprintf(stderr, "\n");
  if (db) db->flush();
  const auto cells = cli::aggregate(spec, run);
  if (args.json) {
    std::cout << api::dump_json(cli::report_json(spec, run, cells, db != nullptr)) << "\n";
  } else {
    std::cout << cli::report_table(spec, cells, sensing_text(spec.sensing));
    if (db) std::cout << "stored " << run.matches.size() << " matches in " << args.db << "\n";
  }
  // Wall time: for a human, on standard error, never in the report (which the seed decides).
  const int played = static_cast<int>(run.matches.size());
  const int threads = std::min(spec.threads, played);
  std::fprintf(stderr, "evaluated %d matches in %.2f s on %d thread%s: %.3f matches/s\n", played,
               wall, threads, threads == 1 ? "" : "s", played / wall);
  return 0;
}

}  // namespace

int run_train(const TrainArgs& args) {
  using namespace pingpong;
  using api::FieldError;
  match::DrillConfig config;
  std::unique_ptr<strategies::Strategy> strategy;
  api::RobotChoice robot;
  std::string text;  // the drill, read once: "-" is standard input, which cannot be read twice
  try {
    if (args.drill.empty()) throw FieldError("drill", "--drill is required");
    if (args.strategy.empty()) throw FieldError("strategy", "--strategy is required");
    strategy = make_strategy(args.strategy, args.strategy_params);
    robot = load_robot(args.robot);
    std::string error;
    if (!read_input(args.drill, &text, &error)) throw FieldError("drill", error);
    const match::SensingConfig sensing = sensing_config(args.sensing);
    config = service::make_drill_config(api::decode_drill(api::parse_json(text, "drill")),
                                        args.preset, args.seed, robot.model, sensing);
  } catch (const FieldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  // --db: the session is recorded (running while it plays, then its results and balls).
  std::unique_ptr<store::Store> db;
  std::int64_t session_id = 0;
  if (!args.db.empty()) {
    db = open_db(args.db);
    if (!db) return kExitBadInput;
    store::TrainingInfo info;
    info.drill = api::parse_json(text, "drill");
    info.drill_name = config.drill.name;
    info.strategy = args.strategy;
    info.params = stored_params(args.strategy, args.strategy_params);
    info.seed = args.seed;
    info.preset = args.preset;
    info.robot = robot.name;
    info.robot_description = api::encode_robot(robot);
    info.sensing = match::to_string(config.robot.sensing.mode);
    info.camera = api::camera_or_null(config.robot.sensing);
    session_id = db->create_training_session(info);
  }
  match::DrillResult r;
  try {
    r = match::run_drill(config, *strategy);
  } catch (...) {
    if (db) db->mark_training_session(session_id, "aborted");
    throw;
  }
  if (db) {
    db->finish_training_session(session_id, r);
    db->flush();
  }
  if (args.json) {
    api::json out = api::encode_drill_result(config.drill, r);
    out["robot"] = robot.name;
    out["sensing"] = match::to_string(config.robot.sensing.mode);
    out["camera"] = api::camera_or_null(config.robot.sensing);
    if (db) out["session_id"] = session_id;
    std::cout << api::dump_json(out) << "\n";
    return 0;
  }
  if (db) std::printf("stored as training session %lld in %s\n",
                      static_cast<long long>(session_id), args.db.c_str());
  std::printf("drill %s, strategy %s, robot %s, seed %llu: %d balls fed, %d returned (%.1f%%)\n",
              config.drill.name.c_str(), args.strategy.c_str(), robot.name.c_str(),
              static_cast<unsigned long long>(args.seed), r.fed, r.returned,
              100.0 * r.return_rate);
  std::printf("landing error: mean %.1f mm, median %.1f mm, p90 %.1f mm\n", 1000.0 * r.mean_error,
              1000.0 * r.median_error, 1000.0 * r.p90_error);
  std::printf("sensing: %s; estimate error at the strike (median): %.1f mm, %.3f m/s, %.1f rad/s\n",
              sensing_text(config.robot.sensing).c_str(), 1000.0 * r.median_estimate_error.position,
              r.median_estimate_error.velocity, r.median_estimate_error.spin);
  std::printf("landings on the opponent's half (net at the top, -x on the left):\n");
  for (const auto& row : r.landing_map) {
    std::printf("  ");
    for (int n : row) std::printf("%4d", n);
    std::printf("\n");
  }
  return 0;
}

int main(int argc, char** argv) {
  // Logs go to standard error in every command: standard output carries their answers.
  spdlog::set_default_logger(spdlog::stderr_color_mt("pingpong"));
  CLI::App app{"pingpong: strike planner and match server for a ping-pong robot (the paper's "
               "3-DOF robot, or with a wrist)"};
  app.require_subcommand(1);

  std::string simulate_input;
  auto* simulate = app.add_subcommand(
      "simulate", "Fly one ball (JSON request from FILE or standard input) and print its states "
                  "and events as JSON");
  simulate->add_option("file", simulate_input, "request file ('-' or absent: standard input)");

  std::string plan_input;
  bool plan_jsonl = false;
  auto* plan = app.add_subcommand(
      "plan", "Plan one strike (JSON request from FILE or standard input) and print the plan");
  plan->add_option("file", plan_input, "request file ('-' or absent: standard input)");
  plan->add_flag("--jsonl", plan_jsonl, "one request per line in, one answer per line out");

  MatchArgs match_args;
  auto* match = app.add_subcommand(
      "match", "Play a whole simulated match, headless, and print its summary (a progress line "
               "on standard error when it is a terminal)");
  match->add_option("--strategy", match_args.strategy, "strategy: random, corner, spin-heavy");
  match->add_option("--strategy-params", match_args.strategy_params,
                    "the strategy's parameters as a JSON object");
  match->add_option("--opponent", match_args.opponent,
                    "opponent: beginner, intermediate, advanced, or a JSON profile FILE");
  match->add_option("--best-of", match_args.best_of, "games: 1, 3, 5 or 7 (default 5)");
  match->add_option("--seed", match_args.seed, "the match's seed: the same seed, the same match");
  match->add_option("--db", match_args.db,
                    "the store, a SQLite FILE or a postgresql:// URL: the match's rallies and "
                    "strikes are recorded as it is played (created and migrated when needed)");
  match->add_flag("--json", match_args.json, "print the summary as JSON");
  match->add_option("--preset", match_args.preset,
                    "planner preset: paper or default (compensation on in both)");
  match->add_option("--robot", match_args.robot,
                    "robot: paper, wrist (default) or a JSON robot description FILE");
  add_sensing_options(match, match_args.sensing);

  TrainArgs train_args;
  auto* train = app.add_subcommand(
      "train", "Play a training drill (a JSON program of fed balls) and print its results");
  train->add_option("--drill", train_args.drill, "the drill program (JSON file)");
  train->add_option("--strategy", train_args.strategy, "strategy: random, corner, spin-heavy");
  train->add_option("--strategy-params", train_args.strategy_params,
                    "the strategy's parameters as a JSON object");
  train->add_option("--seed", train_args.seed, "the session's seed");
  train->add_option("--db", train_args.db,
                    "the store, a SQLite FILE or a postgresql:// URL: the session and its balls "
                    "are recorded (created and migrated when needed)");
  train->add_flag("--json", train_args.json, "print the results as JSON");
  train->add_option("--preset", train_args.preset, "planner preset: paper or default");
  train->add_option("--robot", train_args.robot,
                    "robot: paper, wrist (default) or a JSON robot description FILE");
  add_sensing_options(train, train_args.sensing);

  EvaluateArgs evaluate_args;
  auto* evaluate = app.add_subcommand(
      "evaluate",
      "Play every strategy against every opponent with every robot, N matches a "
      "cell on a pool of threads, and print each cell's win rate (95% CI), points "
      "won, strikes on the table and median placement error");
  evaluate->add_option("--strategies", evaluate_args.strategies,
                       "comma-separated strategies: random, corner, spin-heavy (their default "
                       "parameters)");
  evaluate->add_option("--opponents", evaluate_args.opponents,
                       "comma-separated opponents: beginner, intermediate, advanced, or JSON "
                       "profile FILEs");
  evaluate->add_option("--robots", evaluate_args.robots,
                       "comma-separated robots: paper, wrist (default), or JSON robot "
                       "description FILEs");
  evaluate->add_option("--matches", evaluate_args.matches, "matches a cell (default 20)")
      ->type_name("INT");
  evaluate->add_option("--seed", evaluate_args.seed,
                       "the base seed S: match k (0-based) of every cell is played with seed "
                       "S + k, as `pingpong match --seed S+k` plays it (default 1)");
  evaluate->add_option("--best-of", evaluate_args.best_of, "games a match: 1 (default), 3, 5, 7");
  evaluate->add_option("--preset", evaluate_args.preset, "planner preset: paper or default");
  add_sensing_options(evaluate, evaluate_args.sensing);
  evaluate->add_option("--threads", evaluate_args.threads,
                       "worker threads, each playing whole matches (default: one per core)")
      ->type_name("INT");
  evaluate->add_flag("--json", evaluate_args.json, "print the report as JSON");
  evaluate->add_option("--db", evaluate_args.db,
                       "the store, a SQLite FILE or a postgresql:// URL: every match is "
                       "recorded as `pingpong match --db` records it");

  pingpong::ServeArgs serve_args;
  auto* serve = app.add_subcommand(
      "serve", "Serve the REST API, the WebSocket and the dashboard on one port until SIGINT or "
               "SIGTERM; prints the dashboard's URL (with the coach token)");
  serve->add_option("--host", serve_args.host, "address to bind (default 127.0.0.1: loopback)");
  serve->add_option("--port", serve_args.port, "TCP port (default 8080; 0: any free port)");
  serve->add_option("--db", serve_args.db,
                    "the store: a SQLite FILE (default data/pingpong.db) or a postgresql://user@"
                    "host/db URL, shared with other servers (the password from PGPASSWORD or "
                    "~/.pgpass, never in the URL)");
  serve->add_option("--web", serve_args.web,
                    "the dashboard's folder (default web/; \"\": no static files)");
  serve->add_option("--threads", serve_args.threads, "I/O threads (default: one per core)")
      ->check(CLI::Range(0, 256));
  serve->add_option("--coach-token", serve_args.coach_token,
                    "the coach token writes need (default: $PINGPONG_COACH_TOKEN, else a "
                    "random one, printed)")
      ->envname("PINGPONG_COACH_TOKEN");
  serve->add_option("--plan-threads", serve_args.plan_threads,
                    "a pool for POST /api/plan and /api/simulate (default 0: the I/O threads)")
      ->check(CLI::Range(0, 256));
  pingpong::add_serve_limit_options(*serve, serve_args);

  std::string migrate_from, migrate_to;
  auto* migrate = app.add_subcommand(
      "migrate-db", "Copy a whole history into another, empty store, ids kept (e.g. a SQLite "
                    "file into PostgreSQL: migrate-db data/pingpong.db postgresql://coach@db/pp)");
  migrate->add_option("FROM", migrate_from, "the store to copy: a SQLite FILE or a URL")
      ->required();
  migrate->add_option("TO", migrate_to, "the empty store to fill: a SQLite FILE or a URL")
      ->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*simulate) return run_simulate(simulate_input);
    if (*serve) return pingpong::run_serve(serve_args);
    if (*plan) return run_plan(plan_input, plan_jsonl);
    if (*match) return run_match(match_args);
    if (*train) return run_train(train_args);
    if (*evaluate) return run_evaluate(evaluate_args);
    if (*migrate) {
      return pingpong::cli::run_migrate_db(migrate_from, migrate_to, std::cout, std::cerr);
    }
  } catch (const std::exception& e) {
    std::cerr << "error: internal: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
