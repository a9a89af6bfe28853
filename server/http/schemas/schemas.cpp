// The schema table and the code's enum tables it takes its enums from.
#include "server/http/schemas/schemas.hpp"

#include <functional>
#include <map>
#include <stdexcept>

#include "engine/match/match.hpp"
#include "engine/match/opponent.hpp"
#include "engine/match/referee.hpp"
#include "engine/match/robot_turn.hpp"
#include "engine/physics/simulator.hpp"
#include "engine/planner/strike.hpp"
#include "engine/robot/motion.hpp"
#include "engine/world/world.hpp"
#include "server/api/event_api.hpp"
#include "server/api/opponent_api.hpp"
#include "server/api/robot_api.hpp"
#include "server/service/requests.hpp"
#include "server/store/statuses.hpp"
#include "server/api/ws_messages.hpp"
#include "strategies/registry.hpp"

namespace pingpong::http {

using api::json;

namespace {

// The names of the enum values first..last (contiguous), as the code's own to_string prints them.
template <typename E, typename ToString>
std::vector<std::string> names_of(E first, E last, ToString to_string) {
  std::vector<std::string> out;
  for (int i = static_cast<int>(first); i <= static_cast<int>(last); ++i) {
    out.emplace_back(to_string(static_cast<E>(i)));
  }
  return out;
}

template <typename List>
std::vector<std::string> strings_of(const List& list) {
  return std::vector<std::string>(std::begin(list), std::end(list));
}

using Table = std::function<std::vector<std::string>()>;

const std::map<std::string, Table, std::less<>>& tables() {
  static const std::map<std::string, Table, std::less<>> all = {
      {"quantity",
       [] {
         return names_of(planner::Quantity::kLandingSpeed, planner::kLastQuantity,
                         [](planner::Quantity q) { return planner::to_string(q); });
       }},
      {"goal", [] { return strings_of(api::kObjectiveGoals); }},
      {"strategy", [] { return strategies::Registry::global().names(); }},
      {"opponent", [] { return strings_of(api::kOpponentProfiles); }},
      {"spin_kind",
       [] {
         return names_of(match::SpinKind::kTopspin, match::SpinKind::kFlat,
                         [](match::SpinKind k) { return match::to_string(k); });
       }},
      {"robot", [] { return strings_of(api::kNamedRobots); }},
      {"sensing",
       [] {
         return names_of(match::Sensing::kCamera, match::Sensing::kState,
                         [](match::Sensing s) { return match::to_string(s); });
       }},
      {"preset", [] { return strings_of(api::kPresets); }},
      {"pace", [] { return strings_of(service::kPaces); }},
      {"match_status", [] { return strings_of(store::kMatchStatuses); }},
      {"session_status", [] { return strings_of(store::kSessionStatuses); }},
      {"match_result", [] { return strings_of(store::kMatchResults); }},
      {"player",
       [] {
         return names_of(match::Player::kRobot, match::Player::kOpponent,
                         [](match::Player p) { return match::to_string(p); });
       }},
      {"side",
       [] {
         return names_of(physics::Side::kRobot, physics::Side::kOpponent,
                         [](physics::Side s) { return physics::to_string(s); });
       }},
      {"point_reason",
       [] {
         return names_of(match::PointReason::kNoFeasibleStrike, match::PointReason::kRallyCap,
                         [](match::PointReason r) { return match::to_string(r); });
       }},
      {"miss",  // world::Miss without kNone: a hit has "miss": null
       [] {
         return names_of(world::Miss::kNoMeeting, world::Miss::kNotApproaching,
                         [](world::Miss m) { return world::to_string(m); });
       }},
      {"flight_event",
       [] {
         using Type = physics::TrajectoryEvent::Type;
         return names_of(Type::kBounce, Type::kFloor, [](Type t) { return physics::to_string(t); });
       }},
      {"robot_limit",
       [] {
         return names_of(robot::Limit::kNone, robot::Limit::kTime,
                         [](robot::Limit l) { return robot::to_string(l); });
       }},
      {"axis",
       [] {
         std::vector<std::string> out;
         for (int a = 0; a <= robot::kPitchAxis; ++a) out.emplace_back(robot::axis_name(a));
         return out;
       }},
      {"client_message",
       [] {
         return names_of(api::ClientMessageType::kSubscribe, api::ClientMessageType::kSetStrategy,
                         [](api::ClientMessageType t) { return api::type_name(t); });
       }},
      {"coach_command",
       [] {
         return names_of(api::ClientMessageType::kSetObjectives, api::ClientMessageType::kSetStrategy,
                         [](api::ClientMessageType t) { return api::type_name(t); });
       }},
      {"event", [] { return strings_of(api::kEventTypes); }},
  };
  return all;
}

void resolve(json& node) {
  if (node.is_array()) {
    for (json& item : node) resolve(item);
    return;
  }
  if (!node.is_object()) return;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (it.key() == "enum" && it->is_string()) {
      std::string name = it->get<std::string>();
      if (name.empty() || name[0] != '@') throw std::out_of_range("enum " + name + ": not @table");
      const bool nullable = name.back() == '?';
      name = name.substr(1, name.size() - (nullable ? 2 : 1));
      json values = json::array();
      for (const std::string& v : enum_table(name)) values.push_back(v);
      if (nullable) values.push_back(nullptr);
      *it = std::move(values);
    } else {
      resolve(*it);
    }
  }
}

}  // namespace

std::vector<std::string> enum_table(std::string_view name) {
  const auto& t = tables();
  const auto it = t.find(name);
  if (it == t.end()) throw std::out_of_range("no enum table \"" + std::string(name) + "\"");
  return it->second();
}

json extended(const json& base, const json& members, const std::string& description) {
  json out = base;
  for (const auto& [name, schema] : members.items()) {
    out["properties"][name] = schema;
    out["required"].push_back(name);
  }
  out["description"] = description;
  return out;
}

json with_enums(json schema) {
  resolve(schema);
  return schema;
}

const json& component_schemas() {
  static const json all = [] {
    json out = json::object();
    schemas::add_common(out);
    schemas::add_robot(out);
    schemas::add_compute(out);
    schemas::add_match(out);
    schemas::add_training(out);
    schemas::add_events(out);
    return with_enums(std::move(out));
  }();
  return all;
}

}  // namespace pingpong::http
