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

std::optional<double> opt_real(const database::Column& c) {
  if (c.is_null()) return std::nullopt;
  return c.as_double();
}

std::optional<std::string> opt_text(const database::Column& c) {
  if (c.is_null()) return std::nullopt;
  return c.as_text();
}

std::optional<bool> opt_flag(const database::Column& c) {
  if (c.is_null()) return std::nullopt;
  return c.as_int() != 0;
}

std::optional<Xy> opt_xy(const database::Column& x, const database::Column& y) {
  if (x.is_null() || y.is_null()) return std::nullopt;
  return Xy{x.as_double(), y.as_double()};
}

std::optional<EstimateErrorRecord> opt_estimate_error(const database::Column& position,
                                                      const database::Column& velocity,
                                                      const database::Column& spin) {
  if (position.is_null()) return std::nullopt;
  return EstimateErrorRecord{opt_real(position), opt_real(velocity), opt_real(spin)};
}

std::optional<CameraRecord> camera_of(const database::Column& c) {
  if (c.is_null()) return std::nullopt;
  const Json cam = parse_stored(c.as_text());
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

void bind_opt(database::Statement& st, int index, const std::optional<double>& v) {
  if (v && std::isfinite(*v)) {
    st.bind(index, *v);
  } else {
    st.bind_null(index);
  }
}

void bind_robot(database::Statement& st, int index, const std::string& name,
                const Json& description) {
  st.bind(index, name);
  if (description.is_null()) {
    st.bind_null(index + 1);
  } else {
    st.bind(index + 1, blob_text(description));
  }
}

void bind_sensing(database::Statement& st, int index, const std::string& sensing,
                  const Json& camera) {
  st.bind(index, sensing);
  if (camera.is_null()) {
    st.bind_null(index + 1);
  } else {
    st.bind(index + 1, blob_text(camera));
  }
}

void bind_estimate_error(database::Statement& st, int index,
                         const std::optional<match::EstimateError>& error) {
  if (!error) {
    for (int i = 0; i < 3; ++i) st.bind_null(index + i);
    return;
  }
  bind_opt(st, index, error->position);
  bind_opt(st, index + 1, error->velocity);
  bind_opt(st, index + 2, error->spin);
}

void bind_robot_losses(database::Statement& st, int index, const match::RobotLosses& losses) {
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

std::optional<double> mean_landing_error_of(std::optional<double> stored, int landed,
                                            double landing_error_sum) {
  if (stored) return stored;
  if (landed > 0) return landing_error_sum / landed;
  return std::nullopt;
}

MatchRecord match_of(database::Statement& m, database::Statement& games) {
  MatchRecord r;
  r.id = m.column(0).as_int64();
  r.status = m.column(1).as_text();
  r.strategy = m.column(2).as_text();
  r.params = m.column(3).as_text();
  r.opponent = m.column(4).as_text();
  r.best_of = m.column(5).as_int();
  r.seed = static_cast<std::uint64_t>(m.column(6).as_int64());
  r.pace = m.column(7).as_text();
  r.preset = m.column(8).as_text();
  r.started_at = m.column(9).as_text();
  r.finished_at = opt_text(m.column(10));
  r.winner = opt_text(m.column(11));
  r.score = {m.column(12).as_int(), m.column(13).as_int()};
  r.rallies = m.column(14).as_int();
  r.robot_strikes = m.column(15).as_int();
  r.robot_returns_on_table = m.column(16).as_int();
  r.mean_landing_error = mean_landing_error_of(opt_real(m.column(19)), m.column(17).as_int(),
                                               m.column(18).as_double());
  r.event_hash = opt_text(m.column(20));
  r.robot = m.column(21).as_text();
  r.robot_description = opt_text(m.column(22));
  r.sensing = m.column(23).as_text();
  r.camera = camera_of(m.column(24));
  if (!m.column(25).is_null()) {
    r.robot_losses = RobotLossesRecord{m.column(25).as_int(), m.column(26).as_int(),
                                       m.column(27).as_int(), m.column(28).as_int()};
  }
  r.median_estimate_error = opt_estimate_error(m.column(29), m.column(30), m.column(31));
  r.median_plans = opt_real(m.column(32));
  games.reset();
  games.bind(1, r.id);
  while (games.step()) {
    r.games.emplace_back(games.column(0).as_int(), games.column(1).as_int());
  }
  return r;
}

StrikeRecord strike_of(database::Statement& s) {
  StrikeRecord k;
  k.index = s.column(0).as_int();
  k.serve = s.column(1).as_int() != 0;
  k.observed = ball_of(s.column(2).as_text());
  k.truth = ball_of(s.column(3).as_text());
  k.lead_time = s.column(4).as_double();
  k.target = {s.column(5).as_double(), s.column(6).as_double()};
  k.objectives = objectives_of(s.column(7).as_text());
  k.feasible = s.column(8).as_int() != 0;
  k.reason = opt_text(s.column(9));
  k.time = s.column(10).as_double();
  k.racket_velocity = {s.column(11).as_double(), s.column(12).as_double(),
                       s.column(13).as_double()};
  k.predicted_landing = opt_xy(s.column(14), s.column(15));
  k.world_landing = opt_xy(s.column(16), s.column(17));
  k.error = opt_real(s.column(18));
  k.predicted_error = opt_real(s.column(19));
  k.cost = opt_real(s.column(20));
  k.evaluations = s.column(21).as_int64();
  k.plan_time = s.column(22).as_double();
  k.replanned = s.column(23).as_int() != 0;
  k.hit = opt_flag(s.column(24));
  k.miss = opt_text(s.column(25));
  k.on_opponent_half = opt_flag(s.column(26));
  k.racket_angles = {s.column(27).as_double(), s.column(28).as_double()};
  k.frames = s.column(29).as_int();
  k.plans = s.column(30).as_int();
  k.estimate_error = opt_estimate_error(s.column(31), s.column(32), s.column(33));
  return k;
}

TrainingSessionRecord session_of(database::Statement& s) {
  TrainingSessionRecord r;
  r.id = s.column(0).as_int64();
  r.status = s.column(1).as_text();
  r.drill = parse_stored(s.column(2).as_text());
  r.strategy = s.column(3).as_text();
  r.params = parse_stored(s.column(4).as_text());
  r.seed = static_cast<std::uint64_t>(s.column(5).as_int64());
  r.started_at = s.column(6).as_text();
  r.finished_at = opt_text(s.column(7));
  if (!s.column(8).is_null()) r.fed = s.column(8).as_int();
  if (!s.column(9).is_null()) r.returned = s.column(9).as_int();
  r.return_rate = opt_real(s.column(10));
  r.mean_error = opt_real(s.column(11));
  r.median_error = opt_real(s.column(12));
  r.p90_error = opt_real(s.column(13));
  if (!s.column(14).is_null()) {
    std::vector<std::vector<int>> map;
    for (const Json& row : parse_stored(s.column(14).as_text())) {
      map.push_back(row.get<std::vector<int>>());
    }
    r.landing_map = std::move(map);
  }
  r.preset = s.column(15).as_text();
  r.robot = s.column(16).as_text();
  r.robot_description = opt_text(s.column(17));
  r.sensing = s.column(18).as_text();
  r.camera = camera_of(s.column(19));
  r.median_estimate_error = opt_estimate_error(s.column(20), s.column(21), s.column(22));
  return r;
}

void require_match(database::Connection& db, std::int64_t id) {
  database::Statement q(db, "SELECT 1 FROM matches WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) throw NotFound("no match " + std::to_string(id));
}

void require_session(database::Connection& db, std::int64_t id) {
  database::Statement q(db, "SELECT 1 FROM training_sessions WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) throw NotFound("no training session " + std::to_string(id));
}

namespace {

// A LIMIT: `limit` rows, all of them for limit < 0 (PostgreSQL refuses a negative LIMIT and
// SQLite a NULL one; both take the largest integer).
void bind_limit(database::Statement& st, int index, int limit) {
  st.bind(index, limit < 0 ? std::numeric_limits<std::int64_t>::max() : std::int64_t{limit});
}

}  // namespace

std::vector<RallyRecord> rallies_of(database::Connection& db, std::int64_t match_id,
                                    std::int64_t after, int limit) {
  // A rally stored before the attribution migration without a strategy would be the match's (the
  // migration fills them; COALESCE keeps a read of a hand-made row sound).
  database::Statement r(db,
                        "SELECT r.id, r.idx, r.game, r.server, r.winner, r.reason, r.detail, "
                        "r.score_robot, r.score_opponent, coalesce(r.strategy, m.strategy), "
                        "coalesce(r.params, m.params), r.objectives FROM rallies r "
                        "JOIN matches m ON m.id = r.match_id WHERE r.match_id = ? AND r.idx > ? "
                        "ORDER BY r.idx LIMIT ?");
  r.bind(1, match_id);
  r.bind(2, after);
  bind_limit(r, 3, limit);
  database::Statement s(db, std::string("SELECT ") + kStrikeColumns +
                                " FROM strikes WHERE rally_id = ? ORDER BY idx");
  std::vector<RallyRecord> rallies;
  while (r.step()) {
    RallyRecord rally;
    rally.index = r.column(1).as_int();
    rally.game = r.column(2).as_int();
    rally.server = r.column(3).as_text();
    rally.winner = r.column(4).as_text();
    rally.reason = r.column(5).as_text();
    rally.detail = r.column(6).as_text();
    rally.score = {r.column(7).as_int(), r.column(8).as_int()};
    rally.played_with.strategy = r.column(9).as_text();
    rally.played_with.params = r.column(10).as_text();
    if (!r.column(11).is_null()) {
      rally.played_with.objectives = objectives_of(r.column(11).as_text());
    }
    s.reset();
    s.bind(1, r.column(0).as_int64());
    while (s.step()) {
      StrikeRecord k = strike_of(s);
      k.rally = rally.index;
      k.game = rally.game;
      rally.strikes.push_back(std::move(k));
    }
    rallies.push_back(std::move(rally));
  }
  return rallies;
}

std::vector<StrikeRecord> strikes_of(database::Connection& db, std::int64_t match_id,
                                     std::pair<std::int64_t, std::int64_t> after, int limit) {
  database::Statement q(db, std::string("SELECT ") + kStrikeColumns +
                                ", rally_idx, rally_game FROM (SELECT s.*, r.idx AS rally_idx, "
                                "r.game AS rally_game FROM strikes s JOIN rallies r "
                                "ON r.id = s.rally_id WHERE r.match_id = ?) AS k "
                                "WHERE (rally_idx, idx) > (?, ?) ORDER BY rally_idx, idx LIMIT ?");
  q.bind(1, match_id);
  q.bind(2, after.first);
  q.bind(3, after.second);
  bind_limit(q, 4, limit);
  std::vector<StrikeRecord> out;
  while (q.step()) {
    StrikeRecord k = strike_of(q);
    k.rally = q.column(34).as_int();
    k.game = q.column(35).as_int();
    out.push_back(std::move(k));
  }
  return out;
}

std::vector<TrainingBallRecord> balls_of(database::Connection& db, std::int64_t id,
                                         std::int64_t after, int limit) {
  database::Statement b(db,
                        "SELECT idx, ball, repetition, time, fed, aim_x, aim_y, aim_speed, "
                        "aim_spin, feasible, hit, returned, target_x, target_y, landing_x, "
                        "landing_y, error, reason, yaw, pitch, frames, plans, position_error, "
                        "velocity_error, spin_error, evaluations, landed FROM training_balls "
                        "WHERE session_id = ? AND idx > ? ORDER BY idx LIMIT ?");
  b.bind(1, id);
  b.bind(2, after);
  bind_limit(b, 3, limit);
  std::vector<TrainingBallRecord> out;
  while (b.step()) {
    TrainingBallRecord r;
    r.index = b.column(0).as_int();
    r.ball = b.column(1).as_int();
    r.repetition = b.column(2).as_int();
    r.time = b.column(3).as_double();
    r.fed = b.column(4).as_int() != 0;
    r.aim_bounce_point = {b.column(5).as_double(), b.column(6).as_double()};
    r.aim_speed = b.column(7).as_double();
    r.aim_spin = xyz_of(parse_stored(b.column(8).as_text()));
    r.feasible = b.column(9).as_int() != 0;
    r.hit = b.column(10).as_int() != 0;
    r.returned = b.column(11).as_int() != 0;
    r.target = {b.column(12).as_double(), b.column(13).as_double()};
    // A landing and an error only for a ball that came down (`landed`; before schema 0006, NULL:
    // every hit was taken for landed).
    const bool landed = b.column(26).is_null() ? r.hit : b.column(26).as_int() != 0;
    if (landed) {
      r.landing = Xy{b.column(14).as_double(), b.column(15).as_double()};
      r.error = b.column(16).as_double();
    }
    r.reason = b.column(17).as_text();
    r.racket_angles = {b.column(18).as_double(), b.column(19).as_double()};
    r.frames = b.column(20).as_int();
    r.plans = b.column(21).as_int();
    r.estimate_error = opt_estimate_error(b.column(22), b.column(23), b.column(24));
    r.evaluations = b.column(25).as_double();
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace pingpong::store
