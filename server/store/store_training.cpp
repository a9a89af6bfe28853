#include "server/store/store_impl.hpp"

namespace pingpong::store {

void Store::put_strategy_config(const std::string& strategy, const api::json& params) {
  const std::string at = impl_->now();
  impl_->call([this, &strategy, &params, &at](SQLite::Database& db) {
    auto& st = impl_->stmt(
        db, "INSERT INTO strategy_configs (strategy, params, created_at) VALUES (?, ?, ?)");
    st.bind(1, strategy);
    st.bind(2, params.dump());
    st.bind(3, at);
    st.exec();
  });
}

std::optional<api::json> Store::strategy_config(const std::string& strategy) const {
  auto db = impl_->reader();
  SQLite::Statement q(*db,
                      "SELECT params FROM strategy_configs WHERE strategy = ? "
                      "ORDER BY id DESC LIMIT 1");
  q.bind(1, strategy);
  if (!q.executeStep()) return std::nullopt;
  return parse_stored(q.getColumn(0).getString());
}

std::map<std::string, api::json> Store::strategy_configs() const {
  auto db = impl_->reader();
  SQLite::Statement q(*db,
                      "SELECT c.strategy, c.params FROM strategy_configs c "
                      "WHERE c.id = (SELECT max(id) FROM strategy_configs d "
                      "WHERE d.strategy = c.strategy)");
  std::map<std::string, api::json> out;
  while (q.executeStep()) out[q.getColumn(0).getString()] = parse_stored(q.getColumn(1).getString());
  return out;
}

api::json Store::put_objectives(const api::json& objectives) {
  if (!objectives.is_array()) {
    throw api::FieldError("objectives", "must be an array of objectives");
  }
  const std::string at = impl_->now();
  impl_->call([this, &objectives, &at](SQLite::Database& db) {
    auto& st = impl_->stmt(db, "INSERT INTO objectives (objectives, updated_at) VALUES (?, ?)");
    st.bind(1, objectives.dump());
    st.bind(2, at);
    st.exec();
  });
  return {{"objectives", objectives}, {"updated_at", at}};
}

api::json Store::objectives() const {
  auto db = impl_->reader();
  SQLite::Statement q(*db, "SELECT objectives, updated_at FROM objectives ORDER BY id DESC LIMIT 1");
  if (!q.executeStep()) return {{"objectives", json::array()}, {"updated_at", nullptr}};
  return {{"objectives", parse_stored(q.getColumn(0).getString())},
          {"updated_at", q.getColumn(1).getString()}};
}

std::int64_t Store::create_training_session(const TrainingInfo& info) {
  const std::string at = impl_->now();
  return impl_->call([this, &info, &at](SQLite::Database& db) {
    auto& st = impl_->stmt(db,
                           "INSERT INTO training_sessions (status, drill, drill_name, strategy, "
                           "params, seed, preset, started_at, robot, robot_description, "
                           "sensing, camera) VALUES ('running', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    st.bind(1, info.drill.dump());
    st.bind(2, info.drill_name);
    st.bind(3, info.strategy);
    st.bind(4, info.params.dump());
    st.bind(5, static_cast<std::int64_t>(info.seed));
    st.bind(6, info.preset);
    st.bind(7, at);
    bind_robot(st, 8, info.robot, info.robot_description);
    bind_sensing(st, 10, info.sensing, info.camera);
    st.exec();
    return db.getLastInsertRowid();
  });
}

void Store::finish_training_session(std::int64_t id, const match::DrillResult& result) {
  const std::string at = impl_->now();
  auto* impl = impl_.get();
  impl->post([impl, id, result, at](SQLite::Database& db) {
    SQLite::Transaction tx(db, SQLite::TransactionBehavior::IMMEDIATE);
    auto& b = impl->stmt(db,
                         "INSERT INTO training_balls (session_id, idx, ball, repetition, time, "
                         "fed, aim_x, aim_y, aim_speed, aim_spin, feasible, reason, hit, "
                         "returned, target_x, target_y, landing_x, landing_y, error, "
                         "evaluations, yaw, pitch, frames, plans, position_error, "
                         "velocity_error, spin_error) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                         "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const auto& r : result.records) {
      b.reset();
      b.clearBindings();
      b.bind(1, id);
      b.bind(2, r.index);
      b.bind(3, r.ball);
      b.bind(4, r.repetition);
      b.bind(5, r.time);
      b.bind(6, r.fed ? 1 : 0);
      b.bind(7, r.aim.bounce_point.x());
      b.bind(8, r.aim.bounce_point.y());
      b.bind(9, r.aim.speed);
      b.bind(10, api::encode_vec(r.aim.spin).dump());
      b.bind(11, r.feasible ? 1 : 0);
      b.bind(12, r.reason);
      b.bind(13, r.hit ? 1 : 0);
      b.bind(14, r.returned ? 1 : 0);
      b.bind(15, r.target.x());
      b.bind(16, r.target.y());
      b.bind(17, r.landing.x());
      b.bind(18, r.landing.y());
      b.bind(19, r.error);
      b.bind(20, r.plan_evaluations);
      b.bind(21, r.racket_angles.x());
      b.bind(22, r.racket_angles.y());
      b.bind(23, r.frames);
      b.bind(24, r.plans);
      bind_estimate_error(b, 25, r.estimate_error);
      b.exec();
    }
    json map = json::array();
    for (const auto& row : result.landing_map) {
      json cells = json::array();
      for (int n : row) cells.push_back(n);
      map.push_back(std::move(cells));
    }
    auto& up = impl->stmt(db,
                          "UPDATE training_sessions SET status = 'finished', finished_at = ?, "
                          "fed = ?, returned = ?, return_rate = ?, mean_error = ?, "
                          "median_error = ?, p90_error = ?, landing_map = ?, "
                          "median_position_error = ?, median_velocity_error = ?, "
                          "median_spin_error = ? WHERE id = ?");
    up.bind(1, at);
    up.bind(2, result.fed);
    up.bind(3, result.returned);
    up.bind(4, result.return_rate);
    up.bind(5, result.mean_error);
    up.bind(6, result.median_error);
    up.bind(7, result.p90_error);
    up.bind(8, map.dump());
    bind_estimate_error(up, 9, result.median_estimate_error);
    up.bind(12, id);
    up.exec();
    tx.commit();
  });
}

void Store::mark_training_session(std::int64_t id, std::string_view status) {
  if (status != "running" && status != "finished" && status != "aborted") {
    throw std::invalid_argument("mark_training_session: not a session status: " +
                                std::string(status));
  }
  impl_->post_status("training_sessions", id, std::string(status));
}

api::json Store::list_training_sessions(const PageRequest& page) const {
  check_page_size(page.page_size);
  std::string sql = std::string("SELECT ") + Impl::kSessionColumns + " FROM training_sessions";
  std::string after_time;
  std::int64_t after_id = 0;
  const bool paged = !page.page_token.empty();
  if (paged) {
    decode_time_token('t', page.page_token, &after_time, &after_id);
    sql += " WHERE (started_at < ? OR (started_at = ? AND id < ?))";
  }
  sql += " ORDER BY started_at DESC, id DESC LIMIT ?";
  auto db = impl_->reader();
  SQLite::Statement q(*db, sql);
  int i = 1;
  if (paged) {
    q.bind(i++, after_time);
    q.bind(i++, after_time);
    q.bind(i++, after_id);
  }
  q.bind(i, page.page_size + 1);
  json sessions = json::array();
  json next = nullptr;
  std::string last_time;
  std::int64_t last_id = 0;
  while (q.executeStep()) {
    if (static_cast<int>(sessions.size()) == page.page_size) {
      next = time_token('t', last_time, last_id);
      break;
    }
    last_id = q.getColumn(0).getInt64();
    last_time = q.getColumn(6).getString();
    sessions.push_back(Impl::encode_session(q));
  }
  return {{"training_sessions", std::move(sessions)}, {"next_page_token", std::move(next)}};
}

api::json Store::get_training_session(std::int64_t id) const {
  auto db = impl_->reader();
  SQLite::Transaction snapshot(*db);
  SQLite::Statement q(*db, std::string("SELECT ") + Impl::kSessionColumns +
                               " FROM training_sessions WHERE id = ?");
  q.bind(1, id);
  if (!q.executeStep()) throw api::not_found("no training session " + std::to_string(id));
  json out = Impl::encode_session(q);
  SQLite::Statement b(*db,
                      "SELECT idx, ball, repetition, time, fed, aim_x, aim_y, aim_speed, "
                      "aim_spin, feasible, hit, returned, target_x, target_y, landing_x, "
                      "landing_y, error, reason, yaw, pitch, frames, plans, position_error, "
                      "velocity_error, spin_error FROM training_balls "
                      "WHERE session_id = ? "
                      "ORDER BY idx");
  b.bind(1, id);
  json balls = json::array();
  while (b.executeStep()) {
    // The same members, in the same order, as api::encode_drill_result's balls.
    json r;
    r["index"] = b.getColumn(0).getInt();
    r["ball"] = b.getColumn(1).getInt();
    r["repetition"] = b.getColumn(2).getInt();
    r["time"] = b.getColumn(3).getDouble();
    r["fed"] = b.getColumn(4).getInt() != 0;
    r["aim"] = {{"bounce_point",
                 json::array({b.getColumn(5).getDouble(), b.getColumn(6).getDouble()})},
                {"speed", b.getColumn(7).getDouble()},
                {"spin", parse_stored(b.getColumn(8).getString())}};
    r["feasible"] = b.getColumn(9).getInt() != 0;
    const bool hit = b.getColumn(10).getInt() != 0;
    r["hit"] = hit;
    r["returned"] = b.getColumn(11).getInt() != 0;
    r["target"] = json::array({b.getColumn(12).getDouble(), b.getColumn(13).getDouble()});
    r["racket_angles"] = json::array({b.getColumn(18).getDouble(), b.getColumn(19).getDouble()});
    r["frames"] = b.getColumn(20).getInt();
    r["plans"] = b.getColumn(21).getInt();
    r["estimate_error"] = estimate_error_of_row(b.getColumn(22), b.getColumn(23), b.getColumn(24));
    if (hit) {
      r["landing"] = json::array({b.getColumn(14).getDouble(), b.getColumn(15).getDouble()});
      r["error"] = b.getColumn(16).getDouble();
    }
    const std::string reason = b.getColumn(17).getString();
    if (!reason.empty()) r["reason"] = reason;
    balls.push_back(std::move(r));
  }
  out["balls"] = std::move(balls);
  return out;
}


}  // namespace pingpong::store
