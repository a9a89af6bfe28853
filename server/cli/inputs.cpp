#include "server/cli/inputs.hpp"

#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "server/api/opponent_api.hpp"
#include "server/api/sensing_api.hpp"
#include "server/service/match_setup.hpp"
#include "strategies/registry.hpp"

namespace pingpong::cli {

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

match::OpponentProfile load_opponent(const std::string& arg) {
  using namespace pingpong::api;
  if (arg == "beginner" || arg == "intermediate" || arg == "advanced") {
    return decode_opponent(json(arg), "opponent");
  }
  std::string text, error;
  if (arg.empty() || arg == "-" || !read_input(arg, &text, &error)) {
    throw FieldError("opponent",
                     "must be beginner, intermediate, advanced or a readable JSON "
                     "profile file, got \"" +
                         arg + "\"");
  }
  return decode_opponent(parse_json(text, "opponent"), "opponent");
}

api::RobotChoice load_robot(const std::string& arg) {
  using namespace pingpong::api;
  if (arg == "paper" || arg == "wrist") return decode_robot(json(arg), "robot");
  std::string text, error;
  if (arg.empty() || arg == "-" || !read_input(arg, &text, &error)) {
    throw FieldError("robot",
                     "must be paper, wrist or a readable JSON robot description file, "
                     "got \"" +
                         arg + "\"");
  }
  return decode_robot(parse_json(text, "robot"), "robot");
}

std::unique_ptr<strategies::Strategy> make_strategy(const std::string& name,
                                                    const std::string& params_text) {
  nlohmann::json params = nlohmann::json::object();
  if (!params_text.empty()) {
    try {
      params = nlohmann::json::parse(params_text);
    } catch (const nlohmann::json::parse_error& e) {
      throw api::FieldError("params",
                            std::string("--strategy-params is not valid JSON: ") + e.what());
    }
  }
  return service::make_strategy(name, params);
}

api::json stored_params(const std::string& name, const std::string& params_text) {
  const nlohmann::json given =
      params_text.empty() ? nlohmann::json::object() : nlohmann::json::parse(params_text);
  const auto& registry = strategies::Registry::global();
  return api::json(
      strategies::params_to_json(registry.schema(name), registry.validate(name, given)));
}

store::MatchInfo match_info(const match::MatchConfig& config, const std::string& strategy,
                            const std::string& params_text, const api::RobotChoice& robot,
                            int best_of, const std::string& preset) {
  store::MatchInfo info;
  info.strategy = strategy;
  info.params = stored_params(strategy, params_text);
  info.opponent = config.opponent.name;
  info.opponent_profile = api::encode_opponent(config.opponent);
  info.best_of = best_of;
  info.seed = config.seed;
  info.pace = "fast";
  info.preset = preset;
  info.robot = robot.name;
  info.robot_description = api::encode_robot(robot);
  info.sensing = match::to_string(config.sensing.mode);
  info.camera = api::camera_or_null(config.sensing);
  return info;
}

std::unique_ptr<store::Store> open_db(const std::string& path) {
  try {
    // Another server's expired lease is the servers' to sweep (they end the streams too).
    store::StoreOptions options;
    options.sweep = false;
    return store::Store::open_target(path, std::move(options));
  } catch (const store::StoreError& e) {
    std::cerr << "error: db: " << e.what() << "\n";
    return nullptr;
  }
}

}  // namespace pingpong::cli
