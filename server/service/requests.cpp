#include "server/service/requests.hpp"

#include "server/api/drill_api.hpp"
#include "server/api/opponent_api.hpp"
#include "server/api/plan_api.hpp"
#include "server/api/sensing_api.hpp"
#include "strategies/registry.hpp"

namespace pingpong::service {

namespace {

enum class UnknownName { kPlain, kListKnown };

// The member "strategy", a registered strategy's name: FieldError when it is missing, not a
// string or not registered (with kListKnown the message names the registered ones).
std::string read_strategy_name(api::ObjectReader& r, UnknownName unknown) {
  const std::string field = r.path_of("strategy");
  const api::json& value = r.require("strategy");
  if (!value.is_string()) throw api::FieldError(field, "must be a string");
  std::string name = value.get<std::string>();
  const strategies::Registry& registry = strategies::Registry::global();
  if (registry.contains(name)) return name;
  std::string reason = "unknown strategy \"" + name + "\"";
  if (unknown == UnknownName::kListKnown) {
    std::string names;
    for (const auto& n : registry.names()) names += (names.empty() ? "" : ", ") + n;
    reason += "; one of " + names;
  }
  throw api::FieldError(field, reason);
}

std::optional<api::json> read_params(api::ObjectReader& r) {
  if (const api::json* p = r.get("params")) return *p;
  return std::nullopt;
}

std::optional<std::uint64_t> read_seed(api::ObjectReader& r) {
  if (!r.has("seed")) return std::nullopt;
  return r.unsigned_integer("seed", 0);
}

std::string read_preset(api::ObjectReader& r) {
  return r.string("preset", "default", api::kPresets);
}

// "robot": a named robot or a description; absent, the wrist (matches and drills).
api::RobotChoice read_robot(api::ObjectReader& r) {
  if (const api::json* v = r.get("robot")) return api::decode_robot(*v, r.path_of("robot"));
  return api::named_robot(api::kMatchRobot);
}

// "sensing" and "camera" (api::decode_sensing); absent, the engine's default cameras.
match::SensingConfig read_sensing(api::ObjectReader& r) {
  const api::json* sensing = r.get("sensing");
  const api::json* camera = r.get("camera");
  return api::decode_sensing(sensing, camera);
}

}  // namespace

MatchRequest decode_match_request(const api::json& request) {
  api::ObjectReader r(request, "request");
  MatchRequest out;
  out.strategy = read_strategy_name(r, UnknownName::kListKnown);
  out.params = read_params(r);
  out.opponent_value = r.require("opponent");
  out.opponent = api::decode_opponent(out.opponent_value, "opponent");
  out.best_of = static_cast<int>(r.integer("best_of", 5, 0, 99));
  out.seed = read_seed(r);
  out.pace = r.string("pace", "fast", kPaces);
  out.preset = read_preset(r);
  out.robot = read_robot(r);
  out.sensing = read_sensing(r);
  r.finish();
  return out;
}

TrainingRequest decode_training_request(const api::json& request) {
  api::ObjectReader r(request, "request");
  TrainingRequest out;
  out.drill_value = r.require("drill");
  out.drill = api::decode_drill(out.drill_value);
  out.strategy = read_strategy_name(r, UnknownName::kPlain);
  out.params = read_params(r);
  out.seed = read_seed(r);
  out.preset = read_preset(r);
  out.robot = read_robot(r);
  out.sensing = read_sensing(r);
  r.finish();
  return out;
}

StrategyChange decode_strategy_change(const api::json& payload) {
  api::ObjectReader r(payload, "payload");
  StrategyChange out;
  out.strategy = read_strategy_name(r, UnknownName::kPlain);
  out.params = read_params(r);
  r.finish();
  return out;
}

}  // namespace pingpong::service
