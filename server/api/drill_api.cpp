#include "server/api/drill_api.hpp"

#include "server/api/sensing_api.hpp"

namespace pingpong::api {
namespace {

match::DrillBall decode_ball_program(const json& value, const std::string& field) {
  ObjectReader r(value, field);
  match::DrillBall b;
  b.placement = as_vector<2>(r.require("placement"), r.path_of("placement"));
  if (const json* spread = r.get("placement_spread")) {
    if (spread->is_number()) {
      const double s = as_number(*spread, r.path_of("placement_spread"), 0.0, 1.0);
      b.placement_spread = match::Vec2(s, s);
    } else {
      b.placement_spread = as_vector<2>(*spread, r.path_of("placement_spread"));
    }
  }
  b.speed = r.required_number("speed", 0.5, 30.0);
  b.speed_spread = r.number("speed_spread", 0.0, 0.0, 10.0);
  if (const json* spin = r.get("spin")) {
    const auto kind = spin->is_string() ? match::spin_kind_from_string(spin->get<std::string>())
                                        : std::nullopt;
    if (!kind) throw FieldError(r.path_of("spin"), "must be topspin, backspin, sidespin or flat");
    b.spin = *kind;
  }
  b.spin_amount = r.number("spin_amount", 10.0, -500.0, 500.0);
  b.spin_spread = r.number("spin_spread", 0.0, 0.0, 200.0);
  b.interval = r.number("interval", 1.5, 0.5, 60.0);
  b.repeat = static_cast<int>(r.integer("repeat", 1, 1, 1000));
  r.finish();
  return b;
}

}  // namespace

match::Drill decode_drill(const json& value) {
  ObjectReader r(value, "drill");
  match::Drill d;
  if (const json* name = r.get("name")) {
    if (!name->is_string() || name->get<std::string>().size() > 100) {
      throw FieldError("drill.name", "must be a string of at most 100 characters");
    }
    d.name = name->get<std::string>();
  }
  if (const json* feeder = r.get("feeder")) d.feeder = as_vec3(*feeder, "drill.feeder");
  const json& balls = r.require("balls");
  if (!balls.is_array()) throw FieldError("drill.balls", "must be an array");
  for (std::size_t i = 0; i < balls.size(); ++i) {
    d.balls.push_back(decode_ball_program(balls[i], "drill.balls[" + std::to_string(i) + "]"));
  }
  r.finish();
  if (const std::string problem = match::validate(d); !problem.empty()) {
    const auto colon = problem.find(':');
    throw FieldError("drill." + problem.substr(0, colon), problem.substr(colon + 2));
  }
  return d;
}

json encode_drill_result(const match::Drill& drill, const match::DrillResult& result) {
  json balls = json::array();
  for (const auto& rec : result.records) {
    json b;
    b["index"] = rec.index;
    b["ball"] = rec.ball;
    b["repetition"] = rec.repetition;
    b["time"] = rec.time;
    b["fed"] = rec.fed;
    b["aim"] = {{"bounce_point", json::array({rec.aim.bounce_point.x(), rec.aim.bounce_point.y()})},
                {"speed", rec.aim.speed},
                {"spin", encode_vec(rec.aim.spin)}};
    b["feasible"] = rec.feasible;
    b["hit"] = rec.hit;
    b["returned"] = rec.returned;
    b["target"] = json::array({rec.target.x(), rec.target.y()});
    b["racket_angles"] = json::array({rec.racket_angles.x(), rec.racket_angles.y()});
    b["frames"] = rec.frames;
    b["plans"] = rec.plans;
    b["estimate_error"] = encode_estimate_error(rec.estimate_error);
    if (rec.landed) {
      b["landing"] = json::array({rec.landing.x(), rec.landing.y()});
      b["error"] = rec.error;
    }
    if (!rec.reason.empty()) b["reason"] = rec.reason;
    balls.push_back(std::move(b));
  }
  json map = json::array();
  for (const auto& row : result.landing_map) {
    json r = json::array();
    for (int n : row) r.push_back(n);
    map.push_back(std::move(r));
  }
  return {{"drill", drill.name},
          {"fed", result.fed},
          {"returned", result.returned},
          {"return_rate", result.return_rate},
          {"mean_error", result.mean_error},
          {"median_error", result.median_error},
          {"p90_error", result.p90_error},
          {"median_estimate_error", encode_estimate_error(result.median_estimate_error)},
          {"landing_map", {{"rows", match::kMapRows},
                           {"columns", match::kMapColumns},
                           {"counts", std::move(map)}}},
          {"balls", std::move(balls)}};
}

}  // namespace pingpong::api
