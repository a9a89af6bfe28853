#include "server/api/export_api.hpp"

namespace pingpong::api {

namespace {

json xy(const store::Xy& v) { return json::array({v[0], v[1]}); }
json xyz(const store::Xyz& v) { return json::array({v[0], v[1], v[2]}); }

template <class T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

json opt_xy(const std::optional<store::Xy>& v) { return v ? xy(*v) : json(nullptr); }

json ball(const std::optional<store::BallRecord>& b) {
  if (!b) return nullptr;
  return {{"position", xyz(b->position)}, {"velocity", xyz(b->velocity)}, {"spin", xyz(b->spin)}};
}

json estimate_error(const std::optional<store::EstimateErrorRecord>& e) {
  if (!e) return nullptr;
  return {{"position", opt(e->position)}, {"velocity", opt(e->velocity)}, {"spin", opt(e->spin)}};
}

json next_token(const std::optional<std::string>& token) { return opt(token); }

}  // namespace

json encode_objective_records(const std::vector<store::ObjectiveRecord>& objectives) {
  json out = json::array();
  for (const auto& o : objectives) {
    out.push_back({{"quantity", o.quantity}, {"goal", o.goal}, {"weight", o.weight}});
  }
  return out;
}

// The members in the order of the Rally's strikes (the store's encode_strike).
json encode_strike_record(const store::StrikeRecord& k) {
  json out;
  out["rally"] = k.rally;
  out["game"] = k.game;
  out["index"] = k.index;
  out["serve"] = k.serve;
  out["incoming"] = {
      {"observed", ball(k.observed)}, {"truth", ball(k.truth)}, {"lead_time", k.lead_time}};
  out["target"] = xy(k.target);
  out["objectives"] = encode_objective_records(k.objectives);
  out["feasible"] = k.feasible;
  out["reason"] = opt(k.reason);
  out["time"] = k.time;
  out["racket_velocity"] = xyz(k.racket_velocity);
  out["racket_angles"] = xy(k.racket_angles);
  out["predicted_landing"] = opt_xy(k.predicted_landing);
  out["world_landing"] = opt_xy(k.world_landing);
  out["error"] = opt(k.error);
  out["predicted_error"] = opt(k.predicted_error);
  out["cost"] = opt(k.cost);
  out["evaluations"] = k.evaluations;
  out["plan_time"] = k.plan_time;
  out["replanned"] = k.replanned;
  out["frames"] = k.frames;
  out["plans"] = k.plans;
  out["estimate_error"] = estimate_error(k.estimate_error);
  out["hit"] = opt(k.hit);
  out["miss"] = opt(k.miss);
  out["on_opponent_half"] = opt(k.on_opponent_half);
  return out;
}

json encode_strike_page(const store::StrikePage& page) {
  json strikes = json::array();
  for (const auto& k : page.strikes) strikes.push_back(encode_strike_record(k));
  return {{"strikes", std::move(strikes)}, {"next_page_token", next_token(page.next_page_token)}};
}

// The members in the order of GET /api/training-sessions/{id}'s balls, then "evaluations".
json encode_training_ball(const store::TrainingBallRecord& b) {
  json r;
  r["index"] = b.index;
  r["ball"] = b.ball;
  r["repetition"] = b.repetition;
  r["time"] = b.time;
  r["fed"] = b.fed;
  r["aim"] = {
      {"bounce_point", xy(b.aim_bounce_point)}, {"speed", b.aim_speed}, {"spin", xyz(b.aim_spin)}};
  r["feasible"] = b.feasible;
  r["hit"] = b.hit;
  r["returned"] = b.returned;
  r["target"] = xy(b.target);
  r["racket_angles"] = xy(b.racket_angles);
  r["frames"] = b.frames;
  r["plans"] = b.plans;
  r["estimate_error"] = estimate_error(b.estimate_error);
  if (b.landing) r["landing"] = xy(*b.landing);
  if (b.error) r["error"] = *b.error;
  if (!b.reason.empty()) r["reason"] = b.reason;
  r["evaluations"] = b.evaluations;
  return r;
}

json encode_training_ball_page(const store::TrainingBallPage& page) {
  json balls = json::array();
  for (const auto& b : page.balls) balls.push_back(encode_training_ball(b));
  return {{"balls", std::move(balls)}, {"next_page_token", next_token(page.next_page_token)}};
}

}  // namespace pingpong::api
