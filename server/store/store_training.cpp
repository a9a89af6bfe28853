// The store's training sessions and their balls.
#include <spdlog/spdlog.h>

#include "server/store/columns.hpp"
#include "server/store/page_tokens.hpp"
#include "server/store/store_impl.hpp"

namespace pingpong::store {

std::int64_t Store::create_training_session(const TrainingInfo& info) {
  const std::string at = impl_->now();
  // Looked up by its id after a connection lost during its commit (Impl::insert_running).
  return impl_->insert_running(
      "training_sessions",
      "INSERT INTO training_sessions (status, drill, drill_name, strategy, "
      "params, seed, preset, started_at, robot, robot_description, "
      "sensing, camera, server_id, id) VALUES ('running', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?) RETURNING id",
      13, [&info, &at](database::Statement& st) {
        st.bind(1, blob_text(info.drill));
        st.bind(2, info.drill_name);
        st.bind(3, info.strategy);
        st.bind(4, blob_text(info.params));
        st.bind(5, static_cast<std::int64_t>(info.seed));
        st.bind(6, info.preset);
        st.bind(7, at);
        bind_robot(st, 8, info.robot, info.robot_description);
        bind_sensing(st, 10, info.sensing, info.camera);
        return 12;  // the server's id
      });
}

void Store::finish_training_session(std::int64_t id, const match::DrillResult& result) {
  const std::string at = impl_->now();
  auto* impl = impl_.get();
  // Kept through an outage and written once the database is back; after a connection lost
  // during its commit, written only if the session is not finished already.
  impl->writer_.post(
      [impl, id, result, at](database::Connection& db) {
        database::Transaction tx(db);
        if (impl->writer_.replaying_in_doubt()) {
          // On PostgreSQL the lost COMMIT may still be running on the server (waiting for a
          // synchronous standby, its session stalled): its balls and status are not visible
          // yet, and the INSERT below would wait on the balls' key (session_id, idx), then fail
          // with a duplicate key once it lands. It updated the session's row (the UPDATE below),
          // so that row's lock, taken first, waits for it to end; the lookup after it sees what
          // it committed (READ COMMITTED: a new snapshot each). Unfenced: the UPDATE below is.
          if (impl->postgres_) {
            auto& lock = impl->writer_.stmt(
                db, "SELECT id FROM training_sessions WHERE id = ? FOR NO KEY UPDATE");
            lock.bind(1, id);
            lock.step();
            lock.reset();
          }
          auto& had = impl->writer_.stmt(
              db, "SELECT count(*) FROM training_sessions WHERE id = ? AND status = 'finished'");
          had.bind(1, id);
          const bool written = had.step() && had.column(0).as_int64() > 0;
          had.reset();
          if (written) return;
        }
        auto& b = impl->writer_.stmt(
            db,
            "INSERT INTO training_balls (session_id, idx, ball, repetition, time, "
            "fed, aim_x, aim_y, aim_speed, aim_spin, feasible, reason, hit, "
            "returned, target_x, target_y, landing_x, landing_y, error, "
            "evaluations, yaw, pitch, frames, plans, position_error, "
            "velocity_error, spin_error, landed) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, "
            "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
        for (const auto& r : result.records) {
          b.reset();
          b.clear_bindings();
          b.bind(1, id);
          b.bind(2, r.index);
          b.bind(3, r.ball);
          b.bind(4, r.repetition);
          b.bind(5, r.time);
          b.bind(6, r.fed ? 1 : 0);
          b.bind(7, r.aim.bounce_point.x());
          b.bind(8, r.aim.bounce_point.y());
          b.bind(9, r.aim.speed);
          b.bind(10, xyz_text({r.aim.spin.x(), r.aim.spin.y(), r.aim.spin.z()}));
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
          b.bind(28, r.landed ? 1 : 0);
          b.exec();
        }
        Json map = Json::array();
        for (const auto& row : result.landing_map) {
          Json cells = Json::array();
          for (int n : row) cells.push_back(n);
          map.push_back(std::move(cells));
        }
        // PostgreSQL's fence (store_leases.cpp): still running, and this server's.
        auto& up = impl->writer_.stmt(
            db, std::string("UPDATE training_sessions SET status = 'finished', finished_at = ?, "
                            "fed = ?, returned = ?, return_rate = ?, mean_error = ?, "
                            "median_error = ?, p90_error = ?, landing_map = ?, "
                            "median_position_error = ?, median_velocity_error = ?, "
                            "median_spin_error = ? WHERE id = ?") +
                    impl->fence_where());
        up.bind(1, at);
        up.bind(2, result.fed);
        up.bind(3, result.returned);
        up.bind(4, result.return_rate);
        up.bind(5, result.mean_error);
        up.bind(6, result.median_error);
        up.bind(7, result.p90_error);
        up.bind(8, blob_text(map));
        bind_estimate_error(up, 9, result.median_estimate_error);
        up.bind(12, id);
        if (!impl->exec_fenced(up, 13)) {
          // Rolled back, balls and all: another server aborted it when this one's lease expired.
          spdlog::error(
              "training session {} is no longer this server's (its lease expired and "
              "another server marked it aborted): its results are not written",
              id);
          return;
        }
        tx.commit();
      },
      Replay::kDeferred);
}

void Store::mark_training_session(std::int64_t id, std::string_view status) {
  if (status != "running" && status != "finished" && status != "aborted") {
    throw std::invalid_argument("mark_training_session: not a session status: " +
                                std::string(status));
  }
  impl_->post_status("training_sessions", id, std::string(status));
}

TrainingSessionPage Store::list_training_sessions(const PageRequest& page) const {
  check_page_size(page.page_size);
  std::string sql = std::string("SELECT ") + kSessionColumns + " FROM training_sessions";
  std::string after_time;
  std::int64_t after_id = 0;
  const bool paged = !page.page_token.empty();
  if (paged) {
    decode_time_token('t', page.page_token, &after_time, &after_id);
    sql += " WHERE (started_at < ? OR (started_at = ? AND id < ?))";
  }
  sql += " ORDER BY started_at DESC, id DESC LIMIT ?";
  auto db = impl_->reader();
  database::Statement q(*db, sql);
  int i = 1;
  if (paged) {
    q.bind(i++, after_time);
    q.bind(i++, after_time);
    q.bind(i++, after_id);
  }
  q.bind(i, page.page_size + 1);
  TrainingSessionPage out;
  while (q.step()) {
    if (static_cast<int>(out.sessions.size()) == page.page_size) {
      const TrainingSessionRecord& last = out.sessions.back();
      out.next_page_token = time_token('t', last.started_at, last.id);
      break;
    }
    out.sessions.push_back(session_of(q));
  }
  return out;
}

TrainingSessionRecord Store::get_training_session(std::int64_t id) const {
  auto db = impl_->reader();
  database::Statement q(
      *db, std::string("SELECT ") + kSessionColumns + " FROM training_sessions WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) throw NotFound("no training session " + std::to_string(id));
  return session_of(q);
}

TrainingBallPage Store::list_training_balls(std::int64_t session_id,
                                            const PageRequest& page) const {
  check_page_size(page.page_size);
  const std::int64_t after =
      page.page_token.empty() ? -1 : decode_index_token('b', page.page_token);
  auto db = impl_->reader();
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  require_session(*db, session_id);
  TrainingBallPage out;
  out.balls = balls_of(*db, session_id, after, page.page_size + 1);
  out.next_page_token = trim_page(&out.balls, page.page_size, [](const TrainingBallRecord& b) {
    return index_token('b', b.index);
  });
  return out;
}

std::vector<TrainingBallRecord> Store::training_balls(std::int64_t session_id) const {
  auto db = impl_->reader();
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  require_session(*db, session_id);
  return balls_of(*db, session_id, -1, -1);
}

}  // namespace pingpong::store
