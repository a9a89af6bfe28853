// build/bin/pingpong: the command-line program. Wiring only: each sub-command reads its
// input, calls the api/ layer, prints the answer.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>

#include "engine/match/drill.hpp"
#include "engine/match/match.hpp"
#include "server/api/json_util.hpp"
#include "server/api/drill_api.hpp"
#include "server/api/match_api.hpp"
#include "server/api/opponent_api.hpp"
#include "server/api/plan_api.hpp"
#include "server/api/simulate_api.hpp"
#include "strategies/registry.hpp"

namespace {

constexpr int kExitBadInput = 2;

// Reads a whole file, or standard input for "" or "-".
bool read_input(const std::string& path, std::string* text, std::string* error) {
  if (path.empty() || path == "-") {
    *text = std::string(std::istreambuf_iterator<char>(std::cin), {});
    return true;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot open " + path;
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return true;
}

int run_simulate(const std::string& path) {
  using namespace pingpong::api;
  std::string text, error;
  if (!read_input(path, &text, &error)) {
    std::cerr << "error: " << error << "\n";
    return kExitBadInput;
  }
  try {
    const auto request = decode_simulate(parse_json(text));
    std::cout << dump17(pingpong::api::run_simulate(request)) << "\n";
    return 0;
  } catch (const FieldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
}

int run_plan(const std::string& path, bool jsonl) {
  using namespace pingpong::api;
  std::string text, error;
  if (!read_input(path, &text, &error)) {
    std::cerr << "error: " << error << "\n";
    return kExitBadInput;
  }
  if (!jsonl) {
    try {
      const auto job = decode_plan(parse_json(text));
      std::cout << dump17(pingpong::api::run_plan(job)) << "\n";
      return 0;
    } catch (const FieldError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return kExitBadInput;
    }
  }
  // One request per line, one answer per line, in order; a bad line answers with its error.
  std::istringstream lines(text);
  std::string line;
  long number = 0;
  while (std::getline(lines, line)) {
    ++number;
    try {
      const auto job = decode_plan(parse_json(line, "line " + std::to_string(number)));
      std::cout << dump17(pingpong::api::run_plan(job)) << "\n";
    } catch (const FieldError& e) {
      std::cout << dump17(json{{"error", e.what()}, {"field", e.field()}}) << "\n";
    }
  }
  return 0;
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
};

struct TrainArgs {
  std::string drill;
  std::string strategy;
  std::string strategy_params;
  std::uint64_t seed = 1;
  std::string db;
  bool json = false;
  std::string preset = "default";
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

// "beginner", "intermediate", "advanced", or a JSON profile file.
pingpong::match::OpponentProfile load_opponent(const std::string& arg) {
  using namespace pingpong::api;
  if (arg == "beginner" || arg == "intermediate" || arg == "advanced") {
    return decode_opponent(json(arg), "opponent");
  }
  std::string text, error;
  if (arg.empty() || arg == "-" || !read_input(arg, &text, &error)) {
    throw FieldError("opponent", "must be beginner, intermediate, advanced or a readable JSON "
                                 "profile file, got \"" + arg + "\"");
  }
  return decode_opponent(parse_json(text, "opponent"), "opponent");
}

// The strategy named on the command line, with its parameters (a JSON object) validated.
std::unique_ptr<pingpong::strategies::Strategy> make_strategy(const std::string& name,
                                                              const std::string& params_text) {
  using namespace pingpong;
  using api::FieldError;
  nlohmann::json params = nlohmann::json::object();
  if (!params_text.empty()) {
    try {
      params = nlohmann::json::parse(params_text);
    } catch (const nlohmann::json::parse_error& e) {
      throw FieldError("params", std::string("--strategy-params is not valid JSON: ") + e.what());
    }
  }
  try {
    return strategies::Registry::global().create(name, params);
  } catch (const strategies::ParamError& e) {
    throw FieldError(e.field(), e.reason());
  }
}

int run_match(const MatchArgs& args) {
  using namespace pingpong;
  using api::FieldError;
  match::MatchConfig config;
  std::unique_ptr<strategies::Strategy> strategy;
  try {
    if (args.strategy.empty()) throw FieldError("strategy", "--strategy is required");
    if (args.opponent.empty()) throw FieldError("opponent", "--opponent is required");
    strategy = make_strategy(args.strategy, args.strategy_params);
    config.opponent = load_opponent(args.opponent);
    config.rules.best_of = args.best_of;
    if (auto bad = match::validate(config.rules)) throw FieldError("best_of", *bad);
    planner::Preset preset;
    if (!planner::parse_preset(args.preset, &preset)) {
      throw FieldError("preset", "must be paper or default, got \"" + args.preset + "\"");
    }
    config.planner = match::match_planner_options(preset);
    config.seed = args.seed;
  } catch (const FieldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  ProgressBar progress;
  const bool terminal = isatty(STDERR_FILENO) != 0;
  const match::MatchSummary s =
      match::play_match(config, *strategy, terminal ? &progress : nullptr);
  if (terminal) std::fprintf(stderr, "\n");
  if (args.json) {
    std::cout << api::dump17(api::encode_match_summary(s, args.seed, args.strategy,
                                                       config.opponent.name))
              << "\n";
    return 0;
  }
  int robot_games = 0;
  for (const auto& g : s.games) robot_games += g.first > g.second ? 1 : 0;
  const int opponent_games = static_cast<int>(s.games.size()) - robot_games;
  std::cout << match::to_string(s.winner) << " wins " << robot_games << "-" << opponent_games
            << " (robot first) against " << config.opponent.name << ", strategy "
            << args.strategy << ", seed " << args.seed << "\n";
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
  return 0;
}

}  // namespace

int run_train(const TrainArgs& args) {
  using namespace pingpong;
  using api::FieldError;
  match::DrillConfig config;
  std::unique_ptr<strategies::Strategy> strategy;
  try {
    if (args.drill.empty()) throw FieldError("drill", "--drill is required");
    if (args.strategy.empty()) throw FieldError("strategy", "--strategy is required");
    strategy = make_strategy(args.strategy, args.strategy_params);
    std::string text, error;
    if (!read_input(args.drill, &text, &error)) throw FieldError("drill", error);
    config.drill = api::decode_drill(api::parse_json(text, "drill"));
    planner::Preset preset;
    if (!planner::parse_preset(args.preset, &preset)) {
      throw FieldError("preset", "must be paper or default, got \"" + args.preset + "\"");
    }
    config.robot.planner = match::match_planner_options(preset);
    config.robot.sensor = {0.002, 0.05, 5.0};
    config.robot.actuator.timing = 0.002;
    config.robot.actuator.velocity = physics::Vec3::Constant(0.05);
    config.robot.actuator.position = physics::Vec3::Constant(0.005);
    config.seed = args.seed;
  } catch (const FieldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const match::DrillResult r = match::run_drill(config, *strategy);
  if (args.json) {
    std::cout << api::dump17(api::encode_drill_result(config.drill, r)) << "\n";
    return 0;
  }
  std::printf("drill %s, strategy %s, seed %llu: %d balls fed, %d returned (%.1f%%)\n",
              config.drill.name.c_str(), args.strategy.c_str(),
              static_cast<unsigned long long>(args.seed), r.fed, r.returned,
              100.0 * r.return_rate);
  std::printf("landing error: mean %.1f mm, median %.1f mm, p90 %.1f mm\n", 1000.0 * r.mean_error,
              1000.0 * r.median_error, 1000.0 * r.p90_error);
  std::printf("landings on the opponent's half (net at the top, -x on the left):\n");
  for (const auto& row : r.landing_map) {
    std::printf("  ");
    for (int n : row) std::printf("%4d", n);
    std::printf("\n");
  }
  return 0;
}

int main(int argc, char** argv) {
  CLI::App app{"pingpong: strike planner and match server for a 3-DOF ping-pong robot"};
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
                    "SQLite store FILE (accepted and unused until the store exists)");
  match->add_flag("--json", match_args.json, "print the summary as JSON");
  match->add_option("--preset", match_args.preset,
                    "planner preset: paper or default (compensation on in both)");

  TrainArgs train_args;
  auto* train = app.add_subcommand(
      "train", "Play a training drill (a JSON program of fed balls) and print its results");
  train->add_option("--drill", train_args.drill, "the drill program (JSON file)");
  train->add_option("--strategy", train_args.strategy, "strategy: random, corner, spin-heavy");
  train->add_option("--strategy-params", train_args.strategy_params,
                    "the strategy's parameters as a JSON object");
  train->add_option("--seed", train_args.seed, "the session's seed");
  train->add_option("--db", train_args.db,
                    "SQLite file to record the session (accepted; unused until the store exists)");
  train->add_flag("--json", train_args.json, "print the results as JSON");
  train->add_option("--preset", train_args.preset, "planner preset: paper or default");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*simulate) return run_simulate(simulate_input);
    if (*plan) return run_plan(plan_input, plan_jsonl);
    if (*match) return run_match(match_args);
    if (*train) return run_train(train_args);
  } catch (const std::exception& e) {
    std::cerr << "error: internal: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
