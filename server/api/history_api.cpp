#include "server/api/history_api.hpp"

#include "server/api/robot_api.hpp"

namespace pingpong::api {

namespace {

json xy(const store::Xy& v) { return json::array({v[0], v[1]}); }
json xyz(const store::Xyz& v) { return json::array({v[0], v[1], v[2]}); }
json pair(const std::pair<int, int>& v) { return json::array({v.first, v.second}); }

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

json camera(const std::optional<store::CameraRecord>& c) {
  if (!c) return nullptr;
  return {{"hz", c->hz}, {"sigma", c->sigma}, {"latency", c->latency}};
}

json robot_losses(const std::optional<store::RobotLossesRecord>& l) {
  if (!l) return nullptr;
  return {{"infeasible", l->infeasible}, {"missed", l->missed}, {"out", l->out}, {"net", l->net}};
}

// A stored JSON object's text (written by the store from a JSON value).
json stored(const std::string& text) { return json::parse(text); }

// {"<name>": [item…], "next_page_token": string | null}
template <class Item, class Encode>
json page_of(const char* name, const std::vector<Item>& items,
             const std::optional<std::string>& next, Encode encode) {
  json list = json::array();
  for (const auto& item : items) list.push_back(encode(item));
  return {{name, std::move(list)}, {"next_page_token", opt(next)}};
}

}  // namespace

json encode_objective_records(const std::vector<store::ObjectiveRecord>& objectives) {
  json out = json::array();
  for (const auto& o : objectives) {
    out.push_back({{"quantity", o.quantity}, {"goal", o.goal}, {"weight", o.weight}});
  }
  return out;
}

json encode_robot_of(const std::string& name, const std::optional<std::string>& description) {
  if (description) return stored(*description);
  if (name == "paper" || name == "wrist") return encode_robot(named_robot(name));
  return {{"name", name}};
}

json encode_match(const store::MatchRecord& m) {
  json out;
  out["id"] = m.id;
  out["status"] = m.status;
  out["strategy"] = m.strategy;
  out["params"] = stored(m.params);
  out["opponent"] = m.opponent;
  out["best_of"] = m.best_of;
  out["seed"] = m.seed;
  out["pace"] = m.pace;
  out["preset"] = m.preset;
  out["robot"] = encode_robot_of(m.robot, m.robot_description);
  out["sensing"] = m.sensing;
  out["camera"] = camera(m.camera);
  out["started_at"] = m.started_at;
  out["finished_at"] = opt(m.finished_at);
  out["winner"] = opt(m.winner);
  json games = json::array();
  for (const auto& g : m.games) games.push_back(pair(g));
  out["games"] = std::move(games);
  out["score"] = pair(m.score);
  out["rallies"] = m.rallies;
  out["robot_strikes"] = m.robot_strikes;
  out["robot_returns_on_table"] = m.robot_returns_on_table;
  out["mean_landing_error"] = opt(m.mean_landing_error);
  out["robot_losses"] = robot_losses(m.robot_losses);
  out["median_estimate_error"] = estimate_error(m.median_estimate_error);
  out["median_plans"] = opt(m.median_plans);
  out["event_hash"] = opt(m.event_hash);
  return out;
}

json encode_match_with_games(const store::MatchRecord& m) {
  json out = encode_match(m);
  json detail = json::array();
  for (std::size_t i = 0; i < m.games.size(); ++i) {
    detail.push_back({{"index", static_cast<int>(i)}, {"score", pair(m.games[i])}});
  }
  out["games_detail"] = std::move(detail);
  return out;
}

json encode_match_page(const store::MatchPage& page) {
  return page_of("matches", page.matches, page.next_page_token,
                 [](const store::MatchRecord& m) { return encode_match(m); });
}

json encode_strike(const store::StrikeRecord& k, bool with_rally) {
  json out;
  if (with_rally) {
    out["rally"] = k.rally;
    out["game"] = k.game;
  }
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
  return page_of("strikes", page.strikes, page.next_page_token,
                 [](const store::StrikeRecord& k) { return encode_strike(k, true); });
}

json encode_rally(const store::RallyRecord& r) {
  json out;
  out["index"] = r.index;
  out["game"] = r.game;
  out["server"] = r.server;
  out["winner"] = r.winner;
  out["reason"] = r.reason;
  out["detail"] = r.detail;
  out["score"] = pair(r.score);
  out["strategy"] = r.played_with.strategy;
  out["params"] = stored(r.played_with.params);
  out["objectives"] = r.played_with.objectives ? encode_objective_records(*r.played_with.objectives)
                                               : json(nullptr);
  json strikes = json::array();
  for (const auto& k : r.strikes) strikes.push_back(encode_strike(k));
  out["strikes"] = std::move(strikes);
  return out;
}

json encode_rally_page(const store::RallyPage& page) {
  return page_of("rallies", page.rallies, page.next_page_token,
                 [](const store::RallyRecord& r) { return encode_rally(r); });
}

json encode_training_session(const store::TrainingSessionRecord& s) {
  json out;
  out["id"] = s.id;
  out["status"] = s.status;
  out["drill"] = s.drill;
  out["strategy"] = s.strategy;
  out["params"] = s.params;
  out["seed"] = s.seed;
  out["preset"] = s.preset;
  out["robot"] = encode_robot_of(s.robot, s.robot_description);
  out["sensing"] = s.sensing;
  out["camera"] = camera(s.camera);
  out["started_at"] = s.started_at;
  out["finished_at"] = opt(s.finished_at);
  out["fed"] = opt(s.fed);
  out["returned"] = opt(s.returned);
  out["return_rate"] = opt(s.return_rate);
  out["mean_error"] = opt(s.mean_error);
  out["median_error"] = opt(s.median_error);
  out["p90_error"] = opt(s.p90_error);
  out["median_estimate_error"] = estimate_error(s.median_estimate_error);
  out["landing_map"] = s.landing_map ? json(*s.landing_map) : json(nullptr);
  return out;
}

json encode_training_session_page(const store::TrainingSessionPage& page) {
  return page_of("training_sessions", page.sessions, page.next_page_token,
                 [](const store::TrainingSessionRecord& s) { return encode_training_session(s); });
}

// The members in the order of api::encode_drill_result's balls, then "evaluations".
json encode_training_ball(const store::TrainingBallRecord& b, bool with_evaluations) {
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
  if (with_evaluations) r["evaluations"] = b.evaluations;
  return r;
}

json encode_training_ball_page(const store::TrainingBallPage& page) {
  return page_of("balls", page.balls, page.next_page_token,
                 [](const store::TrainingBallRecord& b) { return encode_training_ball(b); });
}

namespace {

json encode_stats_record(const store::StatsRecord& a) {
  using store::HeatGrid;
  json hist = json::array();
  for (const auto& [n, count] : a.rally_length_histogram) {
    hist.push_back({{"strikes", n}, {"rallies", count}});
  }
  json counts = json::array();
  for (const auto& row : a.heat) counts.push_back(json(std::vector<int>(row.begin(), row.end())));
  return {{"key", a.key},
          {"matches", a.matches},
          {"finished", a.finished},
          {"wins", a.wins},
          {"win_rate", a.finished > 0 ? json(static_cast<double>(a.wins) / a.finished) : json()},
          {"robot_strikes", a.robot_strikes},
          {"returns_on_table", a.returns_on_table},
          {"return_rate", a.robot_strikes > 0
                              ? json(static_cast<double>(a.returns_on_table) / a.robot_strikes)
                              : json()},
          {"mean_landing_error", opt(a.mean_landing_error)},
          {"median_landing_error", opt(a.median_landing_error)},
          {"rally_length_histogram", std::move(hist)},
          {"landing_heatmap",
           {{"columns", HeatGrid::kColumns},
            {"rows", HeatGrid::kRows},
            {"x", json::array({HeatGrid::kX0, HeatGrid::kX1})},
            {"y", json::array({HeatGrid::kY0, HeatGrid::kY1})},
            {"counts", std::move(counts)}}}};
}

json encode_stats_list(const std::vector<store::StatsRecord>& list) {
  json out = json::array();
  for (const auto& s : list) out.push_back(encode_stats_record(s));
  return out;
}

}  // namespace

json encode_stats(const store::StatsRecords& stats) {
  json out = json::object();
  if (stats.by_strategy) out["by_strategy"] = encode_stats_list(*stats.by_strategy);
  if (stats.by_opponent) out["by_opponent"] = encode_stats_list(*stats.by_opponent);
  return out;
}

json encode_objectives(const store::ObjectivesRecord& o) {
  return {{"objectives", encode_objective_records(o.objectives)},
          {"updated_at", opt(o.updated_at)}};
}

json match_json(const store::Store& store, std::int64_t id, bool include_rallies) {
  return store_call([&] {
    if (!include_rallies) return encode_match_with_games(store.get_match(id));
    const store::MatchDetail detail = store.get_match_detail(id);
    json out = encode_match_with_games(detail.match);
    json rallies = json::array();
    for (const auto& r : detail.rallies) rallies.push_back(encode_rally(r));
    out["rallies_detail"] = std::move(rallies);
    return out;
  });
}

json training_session_json(const store::Store& store, std::int64_t id) {
  return store_call([&] {
    json out = encode_training_session(store.get_training_session(id));
    json balls = json::array();
    for (const auto& b : store.training_balls(id)) balls.push_back(encode_training_ball(b, false));
    out["balls"] = std::move(balls);
    return out;
  });
}

json stats_json(const store::Store& store, const store::StatsQuery& query) {
  return store_call([&] { return encode_stats(store.stats(query)); });
}

}  // namespace pingpong::api
