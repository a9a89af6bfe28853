#include "server/service/match_setup.hpp"

#include <chrono>
#include <random>

#include "server/api/sensing_api.hpp"
#include "strategies/registry.hpp"

namespace pingpong::service {

std::unique_ptr<strategies::Strategy> make_strategy(const std::string& name,
                                                    const nlohmann::json& params,
                                                    const std::string& prefix) {
  try {
    return strategies::Registry::global().create(name, params);
  } catch (const strategies::ParamError& e) {
    throw api::FieldError(prefix + e.field(), e.reason());
  }
}

namespace {

planner::Preset decode_preset(const std::string& name) {
  planner::Preset preset;
  if (!planner::parse_preset(name, &preset)) {
    throw api::FieldError("preset", "must be paper or default, got \"" + name + "\"");
  }
  return preset;
}

}  // namespace

match::MatchConfig make_match_config(const match::OpponentProfile& opponent, int best_of,
                                     const std::string& preset, std::uint64_t seed,
                                     const robot::RobotModel& robot,
                                     const match::SensingConfig& sensing) {
  match::MatchConfig config;
  config.opponent = opponent;
  config.rules.best_of = best_of;
  if (auto bad = match::validate(config.rules)) throw api::FieldError("best_of", *bad);
  config.planner = match::match_planner_options(decode_preset(preset));
  config.seed = seed;
  config.robot = robot;
  if (auto problem = api::sensing_problem(sensing)) throw *problem;
  config.sensing = sensing;
  return config;
}

match::DrillConfig make_drill_config(const match::Drill& drill, const std::string& preset,
                                     std::uint64_t seed, const robot::RobotModel& robot,
                                     const match::SensingConfig& sensing) {
  match::DrillConfig config;
  config.drill = drill;
  config.robot.planner = match::match_planner_options(decode_preset(preset));
  if (auto problem = api::sensing_problem(sensing)) throw *problem;
  config.robot.sensing = sensing;  // its state noise: the match's, {0.002, 0.05, 5.0}
  config.robot.actuator.timing = 0.002;
  config.robot.actuator.velocity = physics::Vec3::Constant(0.05);
  config.robot.actuator.position = physics::Vec3::Constant(0.005);
  config.robot.model = planner::with_robot(config.robot.model, robot);
  config.seed = seed;
  return config;
}

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::uint64_t draw_seed() {
  std::random_device rd;
  const std::uint64_t hi = rd(), lo = rd();
  return ((hi << 32) | lo) & ((std::uint64_t{1} << 53) - 1);
}

}  // namespace pingpong::service
