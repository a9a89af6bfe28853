#include "server/api/event_api.hpp"

#include <algorithm>
#include <cmath>

#include "engine/physics/simulator.hpp"
#include "server/api/sensing_api.hpp"

namespace pingpong::api {

namespace {

json vec2(const planner::Vec2& v) { return json::array({v.x(), v.y()}); }
json pair_json(std::pair<int, int> p) { return json::array({p.first, p.second}); }

json positions_json(const std::vector<physics::Vec3>& positions) {
  json out = json::array();
  for (const auto& p : positions) out.push_back(encode_vec(p));
  return out;
}

json times_json(const std::vector<double>& times) {
  json out = json::array();
  for (double t : times) out.push_back(t);
  return out;
}

// The compensation the match plays: one whose world prediction lands (match.cpp).
const planner::Compensation* landing_compensation(const planner::StrikePlan& plan) {
  if (plan.compensation && plan.compensation->world.lands) return &*plan.compensation;
  return nullptr;
}

}  // namespace

json event_message(const std::string& type, std::int64_t match_id, std::uint64_t seq,
                   json payload) {
  return json{{"type", type}, {"match", match_id}, {"seq", seq}, {"payload", std::move(payload)}};
}

json encode_rally_started(int rally, match::Player server, std::pair<int, int> score,
                          std::pair<int, int> games) {
  return json{{"rally", rally},
              {"server", match::to_string(server)},
              {"score", pair_json(score)},
              {"games", pair_json(games)}};
}

json encode_ball_incoming(const match::BallIncoming& ball) {
  return json{{"rally", ball.rally_index},
              {"strike", ball.strike_in_rally},
              {"serve", ball.serve},
              {"lead_time", ball.lead_time},
              {"times", times_json(ball.times)},
              {"positions", positions_json(ball.positions)},
              {"truth", encode_ball(ball.truth)},
              {"observed", encode_ball(ball.observed)},
              {"observed_bounce_time", ball.observed_bounce_time},
              {"frames", encode_frames(ball.frames)},
              {"track", encode_track(ball.track)}};
}

std::vector<physics::Vec3> predicted_path(const planner::StrikePlan& plan) {
  std::vector<physics::Vec3> path;
  if (!plan.feasible) return path;
  const planner::StrikeModel model;
  physics::SimulationParams sim;
  sim.linear = model.flight;
  sim.world = model.world;
  sim.table = model.table;
  sim.table_contact = model.table_contact;
  physics::BallState start;
  double flight = 0.0;
  if (const auto* c = landing_compensation(plan)) {
    sim.model = physics::FlightModelKind::kWorld;
    start = c->world.after;
    flight = c->world.flight_time;
  } else {
    sim.model = physics::FlightModelKind::kPlanner;
    start = plan.outcome.after;
    flight = plan.outcome.flight_time;
  }
  if (!std::isfinite(flight) || flight <= 0.0) return {start.position};
  flight = std::min(flight, model.max_flight_time);
  sim.duration = flight + 1e-9;
  std::vector<double> times;
  const int steps = static_cast<int>(std::floor(flight / match::kDisplayStep));
  for (int i = 0; i <= steps; ++i) times.push_back(i * match::kDisplayStep);
  if (flight - times.back() > 1e-9) times.push_back(flight);
  const physics::Trajectory trajectory = physics::simulate(start, sim);
  for (const auto& s : physics::sample(trajectory, sim, times)) path.push_back(s.position);
  return path;
}

json encode_strike_planned(const planner::StrikePlan& plan, const match::ShotIntent& intent,
                           const match::StrikePlanInfo& info) {
  const auto* c = landing_compensation(plan);
  const planner::StrikeVector strike = c ? c->strike : plan.strike;
  json out{{"rally", info.rally_index},
           {"strike", info.strike_in_rally},
           {"serve", info.serve},
           {"target", vec2(intent.target)},
           {"objectives", encode_objectives(intent.objectives)},
           {"feasible", plan.feasible},
           {"reason", plan.feasible ? json(nullptr) : json(plan.reason)},
           {"time", strike[0]},
           {"racket_velocity", json::array({strike[1], strike[2], strike[3]})},
           {"racket_angles", vec2(planner::strike_angles(strike))},
           {"racket_normal", encode_vec(robot::racket_normal(planner::strike_angles(strike)))}};
  if (plan.feasible) {
    out["contact_point"] = encode_vec(c ? c->world.before.position : plan.outcome.before.position);
    out["predicted_landing"] = vec2(c ? c->world.landing : plan.outcome.landing);
  } else {
    out["contact_point"] = nullptr;
    out["predicted_landing"] = nullptr;
  }
  out["predicted_path"] = positions_json(predicted_path(plan));
  out["cost"] = std::isfinite(plan.outcome.cost) ? json(plan.outcome.cost) : json(nullptr);
  out["evaluations"] = info.evaluations;
  out["plan_time"] = info.plan_time;
  out["replanned"] = info.replanned;
  out["sensing"] = match::to_string(info.sensing);
  out["frames"] = info.frames;
  out["plans"] = info.plans;
  out["estimate_error"] = encode_estimate_error(info.estimate_error);
  return out;
}

json encode_strike_executed(const match::StrikeExecuted& s) {
  json out{{"rally", s.rally_index},
           {"strike", s.strike_in_rally},
           {"hit", s.hit},
           {"miss", s.miss == world::Miss::kNone ? json(nullptr) : json(world::to_string(s.miss))},
           {"contact_time", s.contact_time},
           {"contact_point", s.hit ? encode_vec(s.contact_point) : json(nullptr)},
           {"racket_angles", vec2(s.racket_angles)},
           {"racket_normal", encode_vec(s.racket_normal)},
           {"landed", s.landed},
           {"hit_net", s.hit_net},
           {"landing", s.landed ? vec2(s.landing) : json(nullptr)},
           {"on_opponent_half", s.on_opponent_half},
           {"target", vec2(s.target)},
           {"error", s.landed ? json((s.landing - s.target).norm()) : json(nullptr)},
           {"times", times_json(s.times)},
           {"positions", positions_json(s.positions)}};
  return out;
}

json encode_ball_landed(const match::BallLanded& l) {
  return json{{"rally", l.rally_index},
              {"struck_by", match::to_string(l.struck_by)},
              {"position", vec2(l.position)},
              {"side", physics::to_string(l.side)},
              {"on_table", l.on_table}};
}

json encode_point(const match::PointEvent& p) {
  return json{{"rally", p.rally_index},
              {"winner", match::to_string(p.winner)},
              {"reason", p.reason_text.empty() ? std::string(match::to_string(p.reason))
                                                : p.reason_text},
              {"detail", p.detail},
              {"score", pair_json(p.score)},
              {"games", pair_json(p.games)}};
}

json encode_game_over(const match::GameOver& g) {
  return json{{"game", g.game_index}, {"score", pair_json(g.score)}, {"games", pair_json(g.games)}};
}

}  // namespace pingpong::api
