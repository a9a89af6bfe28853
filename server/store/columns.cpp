#include "server/store/columns.hpp"

#include <cmath>
#include <limits>

#include "server/store/errors.hpp"

namespace pingpong::store {

// ---- values ----

Json parse_stored(const std::string& text) { return Json::parse(text); }

std::string blob_text(const Json& value) {
  return value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::optional<double> opt_real(const SQLite::Column& c) {
  if (c.isNull()) return std::nullopt;
  return c.getDouble();
}

std::optional<std::string> opt_text(const SQLite::Column& c) {
  if (c.isNull()) return std::nullopt;
  return c.getString();
}

std::optional<bool> opt_flag(const SQLite::Column& c) {
  if (c.isNull()) return std::nullopt;
  return c.getInt() != 0;
}

std::optional<Xy> opt_xy(const SQLite::Column& x, const SQLite::Column& y) {
  if (x.isNull() || y.isNull()) return std::nullopt;
  return Xy{x.getDouble(), y.getDouble()};
}

std::optional<EstimateErrorRecord> opt_estimate_error(const SQLite::Column& position,
                                                      const SQLite::Column& velocity,
                                                      const SQLite::Column& spin) {
  if (position.isNull()) return std::nullopt;
  return EstimateErrorRecord{opt_real(position), opt_real(velocity), opt_real(spin)};
}

std::optional<CameraRecord> camera_of(const SQLite::Column& c) {
  if (c.isNull()) return std::nullopt;
  const Json cam = parse_stored(c.getString());
  return CameraRecord{cam.value("hz", 0.0), cam.value("sigma", 0.0), cam.value("latency", 0.0)};
}

std::string xyz_text(const Xyz& v) { return blob_text(Json::array({v[0], v[1], v[2]})); }

Xyz xyz_of(const Json& v) {
  Xyz out{};
  if (!v.is_array()) return out;
  for (std::size_t i = 0; i < out.size() && i < v.size(); ++i) {
    // A non-finite number was written as null.
    out[i] = v[i].is_number() ? v[i].get<double>() : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

std::string ball_text(const std::optional<BallRecord>& ball) {
  if (!ball) return "null";
  const auto xyz = [](const Xyz& v) { return Json::array({v[0], v[1], v[2]}); };
  return blob_text(Json{{"position", xyz(ball->position)},
                        {"velocity", xyz(ball->velocity)},
                        {"spin", xyz(ball->spin)}});
}

std::optional<BallRecord> ball_of(const std::string& stored) {
  const Json b = parse_stored(stored);
  if (!b.is_object()) return std::nullopt;
  return BallRecord{xyz_of(b.value("position", Json())), xyz_of(b.value("velocity", Json())),
                    xyz_of(b.value("spin", Json()))};
}

std::string objectives_text(const std::vector<ObjectiveRecord>& objectives) {
  Json out = Json::array();
  for (const auto& o : objectives) {
    out.push_back({{"quantity", o.quantity}, {"goal", o.goal}, {"weight", o.weight}});
  }
  return blob_text(out);
}

std::vector<ObjectiveRecord> objectives_of(const std::string& stored) {
  std::vector<ObjectiveRecord> out;
  for (const Json& o : parse_stored(stored)) {
    out.push_back({o.value("quantity", std::string()), o.value("goal", std::string("max")),
                   o.value("weight", 0.0)});
  }
  return out;
}

void bind_opt(SQLite::Statement& st, int index, const std::optional<double>& v) {
  if (v && std::isfinite(*v)) {
    st.bind(index, *v);
  } else {
    st.bind(index);
  }
}

void bind_robot(SQLite::Statement& st, int index, const std::string& name,
                const Json& description) {
  st.bind(index, name);
  if (description.is_null()) {
    st.bind(index + 1);
  } else {
    st.bind(index + 1, blob_text(description));
  }
}

void bind_sensing(SQLite::Statement& st, int index, const std::string& sensing,
                  const Json& camera) {
  st.bind(index, sensing);
  if (camera.is_null()) {
    st.bind(index + 1);
  } else {
    st.bind(index + 1, blob_text(camera));
  }
}

void bind_estimate_error(SQLite::Statement& st, int index,
                         const std::optional<match::EstimateError>& error) {
  if (!error) {
    for (int i = 0; i < 3; ++i) st.bind(index + i);
    return;
  }
  bind_opt(st, index, error->position);
  bind_opt(st, index + 1, error->velocity);
  bind_opt(st, index + 2, error->spin);
}

void bind_robot_losses(SQLite::Statement& st, int index, const match::RobotLosses& losses) {
  st.bind(index, losses.infeasible);
  st.bind(index + 1, losses.missed);
  st.bind(index + 2, losses.out);
  st.bind(index + 3, losses.net);
}

// ---- rows ----

const char* const kMatchColumns =
    "id, status, strategy, params, opponent, best_of, seed, pace, preset, started_at, "
    "finished_at, winner, score_robot, score_opponent, rallies, robot_strikes, "
    "robot_returns_on_table, landed, landing_error_sum, mean_landing_error, event_hash, robot, "
    "robot_description, sensing, camera, losses_infeasible, losses_missed, losses_out, "
    "losses_net, median_position_error, median_velocity_error, median_spin_error, "
    "median_plans";

const char* const kStrikeColumns =
    "idx, serve, observed, truth, lead_time, target_x, target_y, objectives, feasible, "
    "reason, t, vx, vy, vz, predicted_x, predicted_y, world_x, world_y, error, "
    "predicted_error, cost, evaluations, plan_time, replanned, hit, miss, on_opponent_half, yaw, "
    "pitch, frames, plans, position_error, velocity_error, spin_error";

const char* const kSessionColumns =
    "id, status, drill, strategy, params, seed, started_at, finished_at, fed, returned, "
    "return_rate, mean_error, median_error, p90_error, landing_map, preset, robot, "
    "robot_description, sensing, camera, median_position_error, median_velocity_error, "
    "median_spin_error";

MatchRecord match_of(SQLite::Statement& m, SQLite::Statement& games) {
  MatchRecord r;
  r.id = m.getColumn(0).getInt64();
  r.status = m.getColumn(1).getString();
  r.strategy = m.getColumn(2).getString();
  r.params = m.getColumn(3).getString();
  r.opponent = m.getColumn(4).getString();
  r.best_of = m.getColumn(5).getInt();
  r.seed = static_cast<std::uint64_t>(m.getColumn(6).getInt64());
  r.pace = m.getColumn(7).getString();
  r.preset = m.getColumn(8).getString();
  r.started_at = m.getColumn(9).getString();
  r.finished_at = opt_text(m.getColumn(10));
  r.winner = opt_text(m.getColumn(11));
  r.score = {m.getColumn(12).getInt(), m.getColumn(13).getInt()};
  r.rallies = m.getColumn(14).getInt();
  r.robot_strikes = m.getColumn(15).getInt();
  r.robot_returns_on_table = m.getColumn(16).getInt();
  const int landed = m.getColumn(17).getInt();
  r.mean_landing_error = opt_real(m.getColumn(19));  // the summary's, else the running mean
  if (!r.mean_landing_error && landed > 0) {
    r.mean_landing_error = m.getColumn(18).getDouble() / landed;
  }
  r.event_hash = opt_text(m.getColumn(20));
  r.robot = m.getColumn(21).getString();
  r.robot_description = opt_text(m.getColumn(22));
  r.sensing = m.getColumn(23).getString();
  r.camera = camera_of(m.getColumn(24));
  if (!m.getColumn(25).isNull()) {
    r.robot_losses = RobotLossesRecord{m.getColumn(25).getInt(), m.getColumn(26).getInt(),
                                       m.getColumn(27).getInt(), m.getColumn(28).getInt()};
  }
  r.median_estimate_error = opt_estimate_error(m.getColumn(29), m.getColumn(30), m.getColumn(31));
  r.median_plans = opt_real(m.getColumn(32));
  games.reset();
  games.bind(1, r.id);
  while (games.executeStep()) {
    r.games.emplace_back(games.getColumn(0).getInt(), games.getColumn(1).getInt());
  }
  return r;
}

StrikeRecord strike_of(SQLite::Statement& s) {
  StrikeRecord k;
  k.index = s.getColumn(0).getInt();
  k.serve = s.getColumn(1).getInt() != 0;
  k.observed = ball_of(s.getColumn(2).getString());
  k.truth = ball_of(s.getColumn(3).getString());
  k.lead_time = s.getColumn(4).getDouble();
  k.target = {s.getColumn(5).getDouble(), s.getColumn(6).getDouble()};
  k.objectives = objectives_of(s.getColumn(7).getString());
  k.feasible = s.getColumn(8).getInt() != 0;
  k.reason = opt_text(s.getColumn(9));
  k.time = s.getColumn(10).getDouble();
  k.racket_velocity = {s.getColumn(11).getDouble(), s.getColumn(12).getDouble(),
                       s.getColumn(13).getDouble()};
  k.predicted_landing = opt_xy(s.getColumn(14), s.getColumn(15));
  k.world_landing = opt_xy(s.getColumn(16), s.getColumn(17));
  k.error = opt_real(s.getColumn(18));
  k.predicted_error = opt_real(s.getColumn(19));
  k.cost = opt_real(s.getColumn(20));
  k.evaluations = s.getColumn(21).getInt64();
  k.plan_time = s.getColumn(22).getDouble();
  k.replanned = s.getColumn(23).getInt() != 0;
  k.hit = opt_flag(s.getColumn(24));
  k.miss = opt_text(s.getColumn(25));
  k.on_opponent_half = opt_flag(s.getColumn(26));
  k.racket_angles = {s.getColumn(27).getDouble(), s.getColumn(28).getDouble()};
  k.frames = s.getColumn(29).getInt();
  k.plans = s.getColumn(30).getInt();
  k.estimate_error = opt_estimate_error(s.getColumn(31), s.getColumn(32), s.getColumn(33));
  return k;
}

TrainingSessionRecord session_of(SQLite::Statement& s) {
  TrainingSessionRecord r;
  r.id = s.getColumn(0).getInt64();
  r.status = s.getColumn(1).getString();
  r.drill = parse_stored(s.getColumn(2).getString());
  r.strategy = s.getColumn(3).getString();
  r.params = parse_stored(s.getColumn(4).getString());
  r.seed = static_cast<std::uint64_t>(s.getColumn(5).getInt64());
  r.started_at = s.getColumn(6).getString();
  r.finished_at = opt_text(s.getColumn(7));
  if (!s.getColumn(8).isNull()) r.fed = s.getColumn(8).getInt();
  if (!s.getColumn(9).isNull()) r.returned = s.getColumn(9).getInt();
  r.return_rate = opt_real(s.getColumn(10));
  r.mean_error = opt_real(s.getColumn(11));
  r.median_error = opt_real(s.getColumn(12));
  r.p90_error = opt_real(s.getColumn(13));
  if (!s.getColumn(14).isNull()) {
    std::vector<std::vector<int>> map;
    for (const Json& row : parse_stored(s.getColumn(14).getString())) {
      map.push_back(row.get<std::vector<int>>());
    }
    r.landing_map = std::move(map);
  }
  r.preset = s.getColumn(15).getString();
  r.robot = s.getColumn(16).getString();
  r.robot_description = opt_text(s.getColumn(17));
  r.sensing = s.getColumn(18).getString();
  r.camera = camera_of(s.getColumn(19));
  r.median_estimate_error = opt_estimate_error(s.getColumn(20), s.getColumn(21), s.getColumn(22));
  return r;
}

void require_match(SQLite::Database& db, std::int64_t id) {
  SQLite::Statement q(db, "SELECT 1 FROM matches WHERE id = ?");
  q.bind(1, id);
  if (!q.executeStep()) throw NotFound("no match " + std::to_string(id));
}

void require_session(SQLite::Database& db, std::int64_t id) {
  SQLite::Statement q(db, "SELECT 1 FROM training_sessions WHERE id = ?");
  q.bind(1, id);
  if (!q.executeStep()) throw NotFound("no training session " + std::to_string(id));
}

std::vector<RallyRecord> rallies_of(SQLite::Database& db, std::int64_t match_id, std::int64_t after,
                                    int limit) {
  // A rally stored before the attribution migration without a strategy would be the match's (the
  // migration fills them; COALESCE keeps a read of a hand-made row sound).
  SQLite::Statement r(db,
                      "SELECT r.id, r.idx, r.game, r.server, r.winner, r.reason, r.detail, "
                      "r.score_robot, r.score_opponent, coalesce(r.strategy, m.strategy), "
                      "coalesce(r.params, m.params), r.objectives FROM rallies r "
                      "JOIN matches m ON m.id = r.match_id WHERE r.match_id = ? AND r.idx > ? "
                      "ORDER BY r.idx LIMIT ?");
  r.bind(1, match_id);
  r.bind(2, after);
  r.bind(3, limit);
  SQLite::Statement s(db, std::string("SELECT ") + kStrikeColumns +
                              " FROM strikes WHERE rally_id = ? ORDER BY idx");
  std::vector<RallyRecord> rallies;
  while (r.executeStep()) {
    RallyRecord rally;
    rally.index = r.getColumn(1).getInt();
    rally.game = r.getColumn(2).getInt();
    rally.server = r.getColumn(3).getString();
    rally.winner = r.getColumn(4).getString();
    rally.reason = r.getColumn(5).getString();
    rally.detail = r.getColumn(6).getString();
    rally.score = {r.getColumn(7).getInt(), r.getColumn(8).getInt()};
    rally.played_with.strategy = r.getColumn(9).getString();
    rally.played_with.params = r.getColumn(10).getString();
    if (!r.getColumn(11).isNull()) {
      rally.played_with.objectives = objectives_of(r.getColumn(11).getString());
    }
    s.reset();
    s.bind(1, r.getColumn(0).getInt64());
    while (s.executeStep()) {
      StrikeRecord k = strike_of(s);
      k.rally = rally.index;
      k.game = rally.game;
      rally.strikes.push_back(std::move(k));
    }
    rallies.push_back(std::move(rally));
  }
  return rallies;
}

std::vector<StrikeRecord> strikes_of(SQLite::Database& db, std::int64_t match_id,
                                     std::pair<std::int64_t, std::int64_t> after, int limit) {
  SQLite::Statement q(db, std::string("SELECT ") + kStrikeColumns +
                              ", rally_idx, rally_game FROM (SELECT s.*, r.idx AS rally_idx, "
                              "r.game AS rally_game FROM strikes s JOIN rallies r "
                              "ON r.id = s.rally_id WHERE r.match_id = ?) "
                              "WHERE (rally_idx, idx) > (?, ?) ORDER BY rally_idx, idx LIMIT ?");
  q.bind(1, match_id);
  q.bind(2, after.first);
  q.bind(3, after.second);
  q.bind(4, limit);
  std::vector<StrikeRecord> out;
  while (q.executeStep()) {
    StrikeRecord k = strike_of(q);
    k.rally = q.getColumn(34).getInt();
    k.game = q.getColumn(35).getInt();
    out.push_back(std::move(k));
  }
  return out;
}

std::vector<TrainingBallRecord> balls_of(SQLite::Database& db, std::int64_t id, std::int64_t after,
                                         int limit) {
  SQLite::Statement b(db,
                      "SELECT idx, ball, repetition, time, fed, aim_x, aim_y, aim_speed, "
                      "aim_spin, feasible, hit, returned, target_x, target_y, landing_x, "
                      "landing_y, error, reason, yaw, pitch, frames, plans, position_error, "
                      "velocity_error, spin_error, evaluations, landed FROM training_balls "
                      "WHERE session_id = ? AND idx > ? ORDER BY idx LIMIT ?");
  b.bind(1, id);
  b.bind(2, after);
  b.bind(3, limit);
  std::vector<TrainingBallRecord> out;
  while (b.executeStep()) {
    TrainingBallRecord r;
    r.index = b.getColumn(0).getInt();
    r.ball = b.getColumn(1).getInt();
    r.repetition = b.getColumn(2).getInt();
    r.time = b.getColumn(3).getDouble();
    r.fed = b.getColumn(4).getInt() != 0;
    r.aim_bounce_point = {b.getColumn(5).getDouble(), b.getColumn(6).getDouble()};
    r.aim_speed = b.getColumn(7).getDouble();
    r.aim_spin = xyz_of(parse_stored(b.getColumn(8).getString()));
    r.feasible = b.getColumn(9).getInt() != 0;
    r.hit = b.getColumn(10).getInt() != 0;
    r.returned = b.getColumn(11).getInt() != 0;
    r.target = {b.getColumn(12).getDouble(), b.getColumn(13).getDouble()};
    // A landing and an error only for a ball that came down (`landed`; before schema 0006, NULL:
    // every hit was taken for landed).
    const bool landed = b.getColumn(26).isNull() ? r.hit : b.getColumn(26).getInt() != 0;
    if (landed) {
      r.landing = Xy{b.getColumn(14).getDouble(), b.getColumn(15).getDouble()};
      r.error = b.getColumn(16).getDouble();
    }
    r.reason = b.getColumn(17).getString();
    r.racket_angles = {b.getColumn(18).getDouble(), b.getColumn(19).getDouble()};
    r.frames = b.getColumn(20).getInt();
    r.plans = b.getColumn(21).getInt();
    r.estimate_error = opt_estimate_error(b.getColumn(22), b.getColumn(23), b.getColumn(24));
    r.evaluations = b.getColumn(25).getDouble();
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace pingpong::store
