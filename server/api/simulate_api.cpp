#include "server/api/simulate_api.hpp"

#include <cmath>

namespace pingpong::api {

SimulateRequest decode_simulate(const json& request) {
  ObjectReader r(request, "request");
  SimulateRequest out;
  out.ball = decode_ball(r.require("ball"), "ball");
  const std::string model = r.string("model", "planner", {"planner", "world"});
  out.params.model =
      model == "world" ? physics::FlightModelKind::kWorld : physics::FlightModelKind::kPlanner;
  if (const json* world = r.get("world")) {
    // Explicit world coefficients (MODEL §3), for "model": "world".
    if (model != "world") throw FieldError("world", "is only allowed with \"model\": \"world\"");
    ObjectReader w(*world, "world");
    auto& p = out.params.world;
    p.kd = w.number("kd", p.kd, 0.0, 10.0);
    p.km = w.number("km", p.km, -1.0, 1.0);
    p.g = w.number("g", p.g, 0.0, 100.0);
    // The integrator: adaptive Dormand–Prince (error per step `tolerance`), or the fixed-step
    // RK4 reference (`step`); each knob only with its integrator.
    const std::string integrator = w.string("integrator", "adaptive", {"adaptive", "rk4"});
    using Integrator = physics::WorldFlightParams::Integrator;
    p.integrator = integrator == "rk4" ? Integrator::kRk4 : Integrator::kAdaptive;
    if (w.get("step") && integrator != "rk4") {
      throw FieldError("world.step", "is the RK4 step: only with \"integrator\": \"rk4\"");
    }
    if (w.get("tolerance") && integrator != "adaptive") {
      throw FieldError("world.tolerance", "only with \"integrator\": \"adaptive\"");
    }
    p.step = w.number("step", p.step, 1e-5, 1e-2);
    p.tolerance = w.number("tolerance", p.tolerance, 1e-13, 1e-3);
    w.finish();
  }
  if (const json* table = r.get("table_contact")) {
    ObjectReader t(*table, "table_contact");
    auto& c = out.params.table_contact;
    c.restitution = t.number("restitution", c.restitution, 0.0, 1.0);
    c.friction = t.number("friction", c.friction, 0.0, 2.0);
    t.finish();
  }
  out.params.duration = r.number("duration", 3.0, 0.0, kMaxDuration);
  if (!(out.params.duration > 0.0)) throw FieldError("duration", "must be positive");
  if (const json* times = r.get("times")) {
    if (!times->is_array()) throw FieldError("times", "must be an array of numbers");
    if (times->size() > kMaxTimes) {
      throw FieldError("times", "at most " + std::to_string(kMaxTimes) + " times");
    }
    out.times.reserve(times->size());
    for (std::size_t i = 0; i < times->size(); ++i) {
      out.times.push_back(as_number((*times)[i], "times[" + std::to_string(i) + "]", 0.0,
                                    out.params.duration));
    }
  }
  r.finish();
  return out;
}

json run_simulate(const SimulateRequest& request) {
  const physics::Trajectory traj = physics::simulate(request.ball, request.params);
  std::vector<double> times = request.times;
  if (times.empty()) {
    const auto n = static_cast<long>(std::floor(traj.end_time / kDefaultSampleStep + 1e-9));
    for (long i = 0; i <= n; ++i) times.push_back(static_cast<double>(i) * kDefaultSampleStep);
    if (times.back() < traj.end_time) times.push_back(traj.end_time);
  }
  const auto states = physics::sample(traj, request.params, times);
  json out;
  out["model"] = request.params.model == physics::FlightModelKind::kWorld ? "world" : "planner";
  json jstates = json::array();
  for (std::size_t i = 0; i < times.size(); ++i) {
    json s;
    s["time"] = times[i];
    s["position"] = encode_vec(states[i].position);
    s["velocity"] = encode_vec(states[i].velocity);
    s["spin"] = encode_vec(states[i].spin);
    s["in_flight"] = !(traj.ended_early && times[i] >= traj.end_time);
    jstates.push_back(std::move(s));
  }
  json jevents = json::array();
  for (const auto& e : traj.events) {
    json j;
    j["type"] = physics::to_string(e.type);
    j["time"] = e.time;
    j["position"] = encode_vec(e.state.position);
    j["velocity"] = encode_vec(e.state.velocity);
    j["spin"] = encode_vec(e.state.spin);
    j["on_table"] = e.on_table;
    j["side"] = physics::to_string(e.side);
    jevents.push_back(std::move(j));
  }
  out["states"] = std::move(jstates);
  out["events"] = std::move(jevents);
  out["end_time"] = traj.end_time;
  return out;
}

}  // namespace pingpong::api
