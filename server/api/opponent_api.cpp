#include "server/api/opponent_api.hpp"

#include <iterator>

namespace pingpong::api {
namespace {

match::OpponentProfile builtin(const std::string& name, const std::string& field) {
  static_assert(std::size(kOpponentProfiles) == 3);
  if (name == kOpponentProfiles[0]) return match::beginner();
  if (name == kOpponentProfiles[1]) return match::intermediate();
  if (name == kOpponentProfiles[2]) return match::advanced();
  throw FieldError(field, "must be \"beginner\", \"intermediate\", \"advanced\" or an object, got \"" +
                              name + "\"");
}

match::ShotType decode_shot(const json& value, const std::string& field) {
  ObjectReader r(value, field);
  match::ShotType s;
  const json& kind = r.require("kind");
  if (!kind.is_string()) throw FieldError(field + ".kind", "must be a string");
  const auto k = match::spin_kind_from_string(kind.get<std::string>());
  if (!k) throw FieldError(field + ".kind", "must be one of topspin, backspin, sidespin, flat");
  s.kind = *k;
  s.speed_min = r.required_number("speed_min", 1.0, 30.0);
  s.speed_max = r.required_number("speed_max", 1.0, 30.0);
  if (s.speed_max < s.speed_min) throw FieldError(field + ".speed_max", "must be ≥ speed_min");
  s.spin_min = r.number("spin_min", 0.0, 0.0, 500.0);
  s.spin_max = r.number("spin_max", s.spin_min, 0.0, 500.0);
  if (s.spin_max < s.spin_min) throw FieldError(field + ".spin_max", "must be ≥ spin_min");
  s.weight = r.number("weight", 1.0, 0.0, 1000.0);
  r.finish();
  return s;
}

}  // namespace

match::OpponentProfile decode_opponent(const json& value, const std::string& field) {
  if (value.is_string()) return builtin(value.get<std::string>(), field);
  ObjectReader r(value, field);
  match::OpponentProfile p;
  if (const json* base = r.get("base_profile")) {
    if (!base->is_string()) throw FieldError(r.path_of("base_profile"), "must be a string");
    p = builtin(base->get<std::string>(), r.path_of("base_profile"));
  }
  if (const json* name = r.get("name")) {
    if (!name->is_string() || name->get<std::string>().empty() ||
        name->get<std::string>().size() > 64) {
      throw FieldError(r.path_of("name"), "must be a string of 1 to 64 characters");
    }
    p.name = name->get<std::string>();
  }
  p.reach = r.number("reach", p.reach, 0.0, 3.0);
  p.reaction = r.number("reaction", p.reaction, 0.0, 2.0);
  p.base = r.number("base", p.base, 0.0, 1.0);
  p.speed_coefficient = r.number("speed_coefficient", p.speed_coefficient, 0.0, 10.0);
  p.spin_coefficient = r.number("spin_coefficient", p.spin_coefficient, 0.0, 1.0);
  p.distance_coefficient = r.number("distance_coefficient", p.distance_coefficient, 0.0, 100.0);
  p.placement_error = r.number("placement_error", p.placement_error, 0.0, 1.0);
  if (const json* stance = r.get("stance")) {
    p.stance = as_vec3(*stance, r.path_of("stance"));
    if (!(p.stance.y() > 0.0)) throw FieldError(r.path_of("stance"), "must be on the opponent's side (y > 0)");
  }
  if (const json* rep = r.get("repertoire")) {
    if (!rep->is_array() || rep->empty() || rep->size() > 32) {
      throw FieldError(r.path_of("repertoire"), "must be an array of 1 to 32 shots");
    }
    p.repertoire.clear();
    for (std::size_t i = 0; i < rep->size(); ++i) {
      p.repertoire.push_back(
          decode_shot((*rep)[i], r.path_of("repertoire") + "[" + std::to_string(i) + "]"));
    }
  }
  r.finish();
  if (p.repertoire.empty()) throw FieldError(r.path_of("repertoire"), "is required");
  double total = 0.0;
  for (const auto& s : p.repertoire) total += s.weight;
  if (!(total > 0.0)) throw FieldError(r.path_of("repertoire"), "needs a shot with weight > 0");
  return p;
}

json encode_opponent(const match::OpponentProfile& p) {
  json rep = json::array();
  for (const auto& s : p.repertoire) {
    rep.push_back({{"kind", match::to_string(s.kind)},
                   {"speed_min", s.speed_min},
                   {"speed_max", s.speed_max},
                   {"spin_min", s.spin_min},
                   {"spin_max", s.spin_max},
                   {"weight", s.weight}});
  }
  return {{"name", p.name},
          {"reach", p.reach},
          {"reaction", p.reaction},
          {"base", p.base},
          {"speed_coefficient", p.speed_coefficient},
          {"spin_coefficient", p.spin_coefficient},
          {"distance_coefficient", p.distance_coefficient},
          {"placement_error", p.placement_error},
          {"stance", encode_vec(p.stance)},
          {"repertoire", std::move(rep)}};
}

}  // namespace pingpong::api
