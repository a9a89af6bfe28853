// The store's typed reads for the exports (issue 18): a match's strikes, the matches a filter
// keeps, a training session's balls, as the plain rows of rows.hpp.
#include "server/store/match_filter.hpp"
#include "server/store/store_impl.hpp"

namespace pingpong::store {

namespace {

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

// Null when the first column (position) is NULL, as estimate_error_of_row.
std::optional<EstimateErrorRecord> opt_estimate_error(const SQLite::Column& position,
                                                      const SQLite::Column& velocity,
                                                      const SQLite::Column& spin) {
  if (position.isNull()) return std::nullopt;
  return EstimateErrorRecord{opt_real(position), opt_real(velocity), opt_real(spin)};
}

Xyz xyz_of(const json& v) {
  Xyz out{};
  if (!v.is_array()) return out;
  for (std::size_t i = 0; i < out.size() && i < v.size(); ++i) out[i] = v[i].get<double>();
  return out;
}

std::optional<BallRecord> ball_of(const std::string& stored) {
  const json b = parse_stored(stored);
  if (!b.is_object()) return std::nullopt;
  return BallRecord{xyz_of(b.value("position", json())), xyz_of(b.value("velocity", json())),
                    xyz_of(b.value("spin", json()))};
}

std::vector<ObjectiveRecord> objectives_of(const std::string& stored) {
  std::vector<ObjectiveRecord> out;
  for (const json& o : parse_stored(stored)) {
    out.push_back({o.value("quantity", std::string()), o.value("goal", std::string("max")),
                   o.value("weight", 0.0)});
  }
  return out;
}

// The strikes of one match with their rally's index and game, for SELECT kStrikeColumns.
constexpr const char* kMatchStrikes =
    "(SELECT s.*, r.idx AS rally_idx, r.game AS rally_game FROM strikes s "
    "JOIN rallies r ON r.id = s.rally_id WHERE r.match_id = ?)";

// A row of SELECT kStrikeColumns, rally_idx, rally_game.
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
  k.rally = s.getColumn(34).getInt();
  k.game = s.getColumn(35).getInt();
  return k;
}

// Strikes after (rally, index) = `after` (all for rally < 0), at most `limit` (all for < 0).
std::vector<StrikeRecord> strikes_of(SQLite::Database& db, std::int64_t match_id,
                                     std::pair<std::int64_t, std::int64_t> after, int limit) {
  SQLite::Statement q(db, std::string("SELECT ") + Store::Impl::kStrikeColumns +
                              ", rally_idx, rally_game FROM " + kMatchStrikes +
                              " WHERE (rally_idx, idx) > (?, ?) ORDER BY rally_idx, idx LIMIT ?");
  q.bind(1, match_id);
  q.bind(2, after.first);
  q.bind(3, after.second);
  q.bind(4, limit);
  std::vector<StrikeRecord> out;
  while (q.executeStep()) out.push_back(strike_of(q));
  return out;
}

// Page tokens of the strike list: hex of "k|<rally>|<index>".
std::string strike_token(const StrikeRecord& k) {
  return hex_encode("k|" + std::to_string(k.rally) + "|" + std::to_string(k.index));
}

std::pair<std::int64_t, std::int64_t> decode_strike_token(const std::string& token) {
  std::string text;
  std::int64_t rally = 0, index = 0;
  if (hex_decode(token, &text) && text.starts_with("k|")) {
    const auto mid = text.find('|', 2);
    if (mid != std::string::npos && parse_int64(text.substr(2, mid - 2), &rally) &&
        parse_int64(text.substr(mid + 1), &index)) {
      return {rally, index};
    }
  }
  throw api::FieldError("page_token",
                        "is not a page token of this list (use the previous "
                        "answer's next_page_token)");
}

std::optional<CameraRecord> camera_of(const SQLite::Column& c) {
  if (c.isNull()) return std::nullopt;
  const json cam = parse_stored(c.getString());
  return CameraRecord{cam.value("hz", 0.0), cam.value("sigma", 0.0), cam.value("latency", 0.0)};
}

// A row of SELECT kMatchColumns, with its games.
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
  while (games.executeStep())
    r.games.emplace_back(games.getColumn(0).getInt(), games.getColumn(1).getInt());
  return r;
}

void require_session(SQLite::Database& db, std::int64_t id) {
  SQLite::Statement q(db, "SELECT 1 FROM training_sessions WHERE id = ?");
  q.bind(1, id);
  if (!q.executeStep()) throw api::not_found("no training session " + std::to_string(id));
}

// Balls of a session with index > after, at most `limit` (all for < 0).
std::vector<TrainingBallRecord> balls_of(SQLite::Database& db, std::int64_t id, std::int64_t after,
                                         int limit) {
  SQLite::Statement b(db,
                      "SELECT idx, ball, repetition, time, fed, aim_x, aim_y, aim_speed, "
                      "aim_spin, feasible, hit, returned, target_x, target_y, landing_x, "
                      "landing_y, error, reason, yaw, pitch, frames, plans, position_error, "
                      "velocity_error, spin_error, evaluations FROM training_balls "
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
    if (r.hit) {  // as get_training_session: a landing and an error only for a hit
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

}  // namespace

StrikePage Store::list_strikes(std::int64_t match_id, const PageRequest& page) const {
  check_page_size(page.page_size);
  const auto after = page.page_token.empty() ? std::pair<std::int64_t, std::int64_t>{-1, -1}
                                             : decode_strike_token(page.page_token);
  auto db = impl_->reader();
  SQLite::Transaction snapshot(*db);
  Impl::require_match(*db, match_id);
  StrikePage out;
  out.strikes = strikes_of(*db, match_id, after, page.page_size + 1);
  if (static_cast<int>(out.strikes.size()) > page.page_size) {
    out.strikes.pop_back();
    out.next_page_token = strike_token(out.strikes.back());
  }
  return out;
}

std::vector<StrikeRecord> Store::strikes(std::int64_t match_id) const {
  auto db = impl_->reader();
  SQLite::Transaction snapshot(*db);
  Impl::require_match(*db, match_id);
  return strikes_of(*db, match_id, {-1, -1}, -1);
}

std::vector<MatchRecord> Store::matches(const MatchFilter& filter) const {
  std::vector<std::string> args;
  const std::string sql = std::string("SELECT ") + Impl::kMatchColumns + " FROM matches WHERE 1" +
                          match_filter_sql(filter, &args) + " ORDER BY started_at DESC, id DESC";
  auto db = impl_->reader();
  SQLite::Transaction snapshot(*db);
  SQLite::Statement q(*db, sql);
  for (std::size_t i = 0; i < args.size(); ++i) q.bind(static_cast<int>(i) + 1, args[i]);
  SQLite::Statement games(*db,
                          "SELECT score_robot, score_opponent FROM games WHERE match_id = ? "
                          "ORDER BY idx");
  std::vector<MatchRecord> out;
  while (q.executeStep()) out.push_back(match_of(q, games));
  return out;
}

TrainingBallPage Store::list_training_balls(std::int64_t session_id,
                                            const PageRequest& page) const {
  check_page_size(page.page_size);
  const std::int64_t after =
      page.page_token.empty() ? -1 : decode_index_token('b', page.page_token);
  auto db = impl_->reader();
  SQLite::Transaction snapshot(*db);
  require_session(*db, session_id);
  TrainingBallPage out;
  out.balls = balls_of(*db, session_id, after, page.page_size + 1);
  if (static_cast<int>(out.balls.size()) > page.page_size) {
    out.balls.pop_back();
    out.next_page_token = index_token('b', out.balls.back().index);
  }
  return out;
}

std::vector<TrainingBallRecord> Store::training_balls(std::int64_t session_id) const {
  auto db = impl_->reader();
  SQLite::Transaction snapshot(*db);
  require_session(*db, session_id);
  return balls_of(*db, session_id, -1, -1);
}

}  // namespace pingpong::store
