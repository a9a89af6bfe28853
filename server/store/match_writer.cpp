#include "server/store/match_writer.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <stdexcept>

#include "server/store/columns.hpp"
#include "server/store/store_impl.hpp"

namespace pingpong::store {

bool Store::Impl::lock_match_row(database::Connection& db, std::int64_t match_id, bool fenced,
                                 RowLock mode) {
  if (!fencing()) return true;
  auto& lock =
      writer_.stmt(db, std::string("SELECT id FROM matches WHERE id = ?") + fence_where(fenced) +
                           (mode == RowLock::kUpdate ? " FOR UPDATE" : " FOR NO KEY UPDATE"));
  lock.bind(1, match_id);
  if (fenced) lock.bind(2, server_id_);
  const bool there = lock.step();
  lock.reset();
  return there;
}

namespace {

BallRecord ball_record(const physics::BallState& b) {
  const auto xyz = [](const physics::Vec3& v) { return Xyz{v.x(), v.y(), v.z()}; };
  return {xyz(b.position), xyz(b.velocity), xyz(b.spin)};
}

std::optional<double> finite(double v) {
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

void bind_opt_xy(database::Statement& st, int index, const std::optional<Xy>& v) {
  bind_opt(st, index, v ? std::optional<double>((*v)[0]) : std::nullopt);
  bind_opt(st, index + 1, v ? std::optional<double>((*v)[1]) : std::nullopt);
}

void bind_text(database::Statement& st, int index, const std::optional<std::string>& v) {
  if (v) {
    st.bind(index, *v);
  } else {
    st.bind_null(index);
  }
}

void bind_flag(database::Statement& st, int index, const std::optional<bool>& v) {
  if (v) {
    st.bind(index, *v ? 1 : 0);
  } else {
    st.bind_null(index);
  }
}

void write_rally(Store::Impl& store, database::Connection& db, std::int64_t match_id,
                 const PendingRally& p) {
  const RallyRecord& r = p.rally;
  database::Transaction tx(db);
  if (store.writer_.replaying_in_doubt()) {
    // Its connection was lost during its commit: the natural key (match, rally) tells whether
    // it was written; never twice. On PostgreSQL that COMMIT may still be running on the server
    // (waiting for a synchronous standby, its session stalled): its rows are not visible yet, and
    // an INSERT would wait on UNIQUE (match_id, idx), then fail with a duplicate key once it
    // lands, the rally committed all the same. It updated the match row, so the row's lock,
    // taken first, waits for it to end (lock_match_row): the count then sees what it committed.
    // Unfenced: a rally that COMMIT wrote before another server's sweep aborted the match is
    // the one that sweep found (its stream ends after it), and is played; one it did not write
    // is fenced by the UPDATE below.
    store.lock_match_row(db, match_id);
    auto& had =
        store.writer_.stmt(db, "SELECT count(*) FROM rallies WHERE match_id = ? AND idx = ?");
    had.bind(1, match_id);
    had.bind(2, r.index);
    const bool written = had.step() && had.column(0).as_int64() > 0;
    had.reset();
    if (written) return;
  }
  auto& ins = store.writer_.stmt(
      db,
      "INSERT INTO rallies (match_id, idx, game, server, winner, reason, detail, score_robot, "
      "score_opponent, strategy, params, objectives) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) "
      "RETURNING id");
  ins.bind(1, match_id);
  ins.bind(2, r.index);
  ins.bind(3, r.game);
  ins.bind(4, r.server);
  ins.bind(5, r.winner);
  ins.bind(6, r.reason);
  ins.bind(7, r.detail);
  ins.bind(8, r.score.first);
  ins.bind(9, r.score.second);
  ins.bind(10, r.played_with.strategy);
  ins.bind(11, r.played_with.params);
  bind_text(ins, 12,
            r.played_with.objectives ? std::optional(objectives_text(*r.played_with.objectives))
                                     : std::nullopt);
  if (!ins.step()) throw StoreError("rallies: the insert returned no id");
  const std::int64_t rally_id = ins.column(0).as_int64();
  ins.reset();
  auto& s = store.writer_.stmt(
      db,
      "INSERT INTO strikes (rally_id, idx, serve, observed, truth, lead_time, target_x, target_y, "
      "objectives, feasible, reason, t, vx, vy, vz, predicted_x, predicted_y, predicted_error, "
      "world_x, world_y, error, cost, evaluations, plan_time, replanned, executed, hit, miss, "
      "on_opponent_half, yaw, pitch, frames, plans, position_error, velocity_error, spin_error) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?, ?, ?, ?, ?, ?, ?)");
  for (const PendingStrike& pk : p.strikes) {
    const StrikeRecord& k = pk.record;
    s.reset();
    s.clear_bindings();
    s.bind(1, rally_id);
    s.bind(2, k.index);
    s.bind(3, k.serve ? 1 : 0);
    s.bind(4, ball_text(k.observed));
    s.bind(5, ball_text(k.truth));
    s.bind(6, k.lead_time);
    s.bind(7, k.target[0]);
    s.bind(8, k.target[1]);
    s.bind(9, objectives_text(k.objectives));
    s.bind(10, k.feasible ? 1 : 0);
    bind_text(s, 11, k.reason);
    s.bind(12, k.time);
    s.bind(13, k.racket_velocity[0]);
    s.bind(14, k.racket_velocity[1]);
    s.bind(15, k.racket_velocity[2]);
    bind_opt_xy(s, 16, k.predicted_landing);
    bind_opt(s, 18, k.predicted_error);
    bind_opt_xy(s, 19, k.world_landing);
    bind_opt(s, 21, k.error);
    bind_opt(s, 22, k.cost);
    s.bind(23, k.evaluations);
    s.bind(24, k.plan_time);
    s.bind(25, k.replanned ? 1 : 0);
    s.bind(26, pk.executed ? 1 : 0);
    bind_flag(s, 27, k.hit);
    bind_text(s, 28, k.miss);
    bind_flag(s, 29, k.on_opponent_half);
    s.bind(30, k.racket_angles[0]);
    s.bind(31, k.racket_angles[1]);
    s.bind(32, k.frames);
    s.bind(33, k.plans);
    if (k.estimate_error) {
      bind_opt(s, 34, k.estimate_error->position);
      bind_opt(s, 35, k.estimate_error->velocity);
      bind_opt(s, 36, k.estimate_error->spin);
    } else {
      for (int i = 34; i <= 36; ++i) s.bind_null(i);
    }
    s.exec();
  }
  // On PostgreSQL the fence (store_leases.cpp): the match must still be running and this
  // server's, or another server aborted it when this one's lease expired.
  auto& up = store.writer_.stmt(
      db,
      std::string("UPDATE matches SET rallies = rallies + 1, robot_strikes = robot_strikes + ?, "
                  "robot_returns_on_table = robot_returns_on_table + ?, landed = landed + ?, "
                  "landing_error_sum = landing_error_sum + ?, score_robot = ?, score_opponent = "
                  "?, robot_points = robot_points + ?, opponent_points = opponent_points + ? "
                  "WHERE id = ?") +
          store.fence_where());
  up.bind(1, p.executed);
  up.bind(2, p.returns_on_table);
  up.bind(3, p.landed);
  up.bind(4, p.landing_error_sum);
  up.bind(5, r.score.first);
  up.bind(6, r.score.second);
  up.bind(7, p.robot_points);
  up.bind(8, p.opponent_points);
  up.bind(9, match_id);
  if (!store.exec_fenced(up, 10)) {
    store.fence(match_id);  // the transaction rolls back: not this rally either
    throw MatchFenced("match " + std::to_string(match_id) +
                      " is no longer this server's: its lease expired and another server marked "
                      "the match aborted; it ends here and nothing more is written for it");
  }
  if (p.events) store.insert_events(db, match_id, *p.events);
  tx.commit();
}

// A rally whose connection was lost during its COMMIT, with the database not back within
// outage_wait (or lost again under its replay): its write failed, its point was not announced, the
// match fails, and its end and its stream say the rally was not played; the lost COMMIT may have
// written it all the same. Once the database is back (posted kDeferred before the match's mark and
// the rest of its stream), what that COMMIT wrote is taken out, found by the rally's natural key
// (match, rally): the rally (its strikes with it), its part of the stream (from its first seq:
// the part kept after it starts there, without the point) and its totals in the row, set back to
// what the committed rallies left (`row`: the writer's, as row_as_written reads them). Fenced as a
// rally is: a match another server aborted meanwhile keeps what it found (its sweep ended the
// stream after the stored rally). Replayed, it finds nothing the second time.
//
// On PostgreSQL the lost COMMIT may still be running on the server (waiting for a synchronous
// standby, a stalled disk) when this runs: its rows are not committed yet, so a DELETE would find
// nothing and the COMMIT land after it. That transaction updated the match row (write_rally), so
// the row's lock, taken first (lock_match_row), waits for it to end: committed, the statements
// after the lock see what it wrote; rolled back, there is nothing to take out.
// The wait has no bound of the store's own: a COMMIT the server runs needs no client, and ends
// once the server has made it durable (its disk, the synchronous standbys it waits for), or when
// the session is ended (pg_terminate_backend, a restart); a transaction whose COMMIT never reached
// the server is idle in it, and idle_in_transaction_session_timeout ends it (3 times the answer
// wait, at least 5 s: database/postgres.hpp). Giving up sooner would not help: the match's later
// writes (its mark, the rest of its stream) update that row or insert by that key, and wait for
// the same transaction. Meanwhile this server's writes (its heartbeat too) wait: past the lease
// another server aborts its matches, and this one, fenced, keeps what that sweep found. SQLite has
// one writer: nothing of an earlier transaction can be running.
void take_out_rally(Store::Impl& store, database::Connection& db, std::int64_t match_id, int rally,
                    std::optional<std::int64_t> first_seq, const RowTotals& row) {
  if (store.fenced(match_id)) return;
  database::Transaction tx(db);
  if (!store.lock_match_row(db, match_id, /*fenced=*/true)) {
    store.fence(match_id);  // another server's abort: the row and stream stay as it left them
    return;
  }
  auto& del = store.writer_.stmt(db, "DELETE FROM rallies WHERE match_id = ? AND idx = ?");
  del.bind(1, match_id);
  del.bind(2, rally);
  if (del.exec() == 0) return;  // its COMMIT was not made: nothing to take out
  auto& up = store.writer_.stmt(
      db,
      std::string("UPDATE matches SET rallies = ?, robot_strikes = ?, robot_returns_on_table "
                  "= ?, landed = ?, landing_error_sum = ?, score_robot = ?, score_opponent = ?, "
                  "robot_points = ?, opponent_points = ? WHERE id = ?") +
          store.fence_where());
  up.bind(1, row.rallies);
  up.bind(2, row.robot_strikes);
  up.bind(3, row.returns);
  up.bind(4, row.landed);
  up.bind(5, row.landing_error_sum);
  up.bind(6, row.score.first);
  up.bind(7, row.score.second);
  up.bind(8, row.points.first);
  up.bind(9, row.points.second);
  up.bind(10, match_id);
  if (!store.exec_fenced(up, 11)) {
    store.fence(match_id);  // another server's abort: the row and stream stay as it left them
    return;                 // tx rolls back: the rally stays too
  }
  if (first_seq) {
    auto& part =
        store.writer_.stmt(db, "DELETE FROM match_events WHERE match_id = ? AND first_seq = ?");
    part.bind(1, match_id);
    part.bind(2, *first_seq);
    part.exec();
  }
  tx.commit();
  spdlog::warn(
      "store: {}: match {} rally {}: its lost COMMIT had written it; taken out, as the match's "
      "end says it was not played",
      store.file_.string(), match_id, rally);
}

void write_game(Store::Impl& store, database::Connection& db, std::int64_t match_id,
                const match::GameOver& g) {
  if (store.fenced(match_id)) return;
  database::Transaction tx(db);
  if (store.writer_.replaying_in_doubt()) {  // written already? Its key is (match, game)
    // As a rally's replay (write_rally): the lost COMMIT updated the match row, so its lock,
    // taken first, waits for that COMMIT when it is still running on the server (without it,
    // the INSERT would wait on UNIQUE (match_id, idx) and fail with a duplicate key). Fenced by
    // the UPDATE below when not written.
    store.lock_match_row(db, match_id);
    auto& had = store.writer_.stmt(db, "SELECT count(*) FROM games WHERE match_id = ? AND idx = ?");
    had.bind(1, match_id);
    had.bind(2, g.game_index);
    const bool written = had.step() && had.column(0).as_int64() > 0;
    had.reset();
    if (written) return;
  }
  auto& ins = store.writer_.stmt(db,
                                 "INSERT INTO games (match_id, idx, score_robot, score_opponent) "
                                 "VALUES (?, ?, ?, ?)");
  ins.bind(1, match_id);
  ins.bind(2, g.game_index);
  ins.bind(3, g.score.first);
  ins.bind(4, g.score.second);
  ins.exec();
  // Fenced in this transaction, as a rally is: a game of a match another server aborted since
  // (this one stalled past its lease after the deciding rally) is rolled back.
  auto& up = store.writer_.stmt(
      db, std::string("UPDATE matches SET score_robot = 0, score_opponent = 0 WHERE id = ?") +
              store.fence_where());
  up.bind(1, match_id);
  if (!store.exec_fenced(up, 2)) {
    store.fence(match_id);  // nothing more of it is written
    return;                 // tx rolls back: not the game either
  }
  tx.commit();
}

std::string hash_text(std::uint64_t hash) {
  static const char* digits = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, hash >>= 4) out[static_cast<std::size_t>(i)] = digits[hash & 15];
  return out;
}

// The end's UPDATE binds `end` (ended_row's) and the summary's points (not in the record).
void write_match_over(Store::Impl& store, database::Connection& db, std::int64_t match_id,
                      const MatchRecord& end, const match::MatchSummary& s) {
  if (store.fenced(match_id)) return;
  // Fenced in the UPDATE itself: only a match still running and this server's ends here, not one
  // another server aborted while this one stalled after its last rally.
  auto& up = store.writer_.stmt(
      db, std::string("UPDATE matches SET status = ?, finished_at = ?, winner = ?, rallies = ?, "
                      "robot_strikes = ?, robot_returns_on_table = ?, mean_landing_error = ?, "
                      "robot_points = ?, opponent_points = ?, event_hash = ?, "
                      "losses_infeasible = ?, losses_missed = ?, losses_out = ?, losses_net = ?, "
                      "median_position_error = ?, median_velocity_error = ?, "
                      "median_spin_error = ?, median_plans = ? WHERE id = ?") +
              store.fence_where());
  up.bind(1, end.status);
  bind_text(up, 2, end.finished_at);
  bind_text(up, 3, end.winner);
  up.bind(4, end.rallies);
  up.bind(5, end.robot_strikes);
  up.bind(6, end.robot_returns_on_table);
  bind_opt(up, 7, end.mean_landing_error);
  up.bind(8, s.robot_points);
  up.bind(9, s.opponent_points);
  bind_text(up, 10, end.event_hash);
  const RobotLossesRecord losses = end.robot_losses.value_or(RobotLossesRecord{});
  up.bind(11, losses.infeasible);
  up.bind(12, losses.missed);
  up.bind(13, losses.out);
  up.bind(14, losses.net);
  const EstimateErrorRecord e = end.median_estimate_error.value_or(EstimateErrorRecord{});
  bind_opt(up, 15, e.position);
  bind_opt(up, 16, e.velocity);
  bind_opt(up, 17, e.spin);
  bind_opt(up, 18, end.median_plans);
  up.bind(19, match_id);
  if (store.exec_fenced(up, 20)) return;
  // Not running any more: this write's own earlier commit (a replay after a connection lost
  // during it) left the status it writes; anything else is another server's abort.
  auto& now = store.writer_.stmt(db, "SELECT status FROM matches WHERE id = ?");
  now.bind(1, match_id);
  const bool ours =
      store.writer_.replaying_in_doubt() && now.step() && now.column(0).as_text() == end.status;
  now.reset();
  if (!ours) store.fence(match_id);  // nothing more of it (its stream's end) is written
}

}  // namespace

std::vector<ObjectiveRecord> objective_records(const std::vector<planner::Objective>& terms) {
  std::vector<ObjectiveRecord> out;
  for (const auto& o : terms) {
    out.push_back({std::string(planner::to_string(o.quantity)),
                   o.goal == planner::Goal::kMax ? "max" : "min", o.weight});
  }
  return out;
}

MatchRecord ended_row(MatchRecord row, const match::MatchSummary& s, const std::string& finished_at,
                      int landed) {
  row.status = s.stopped ? "stopped" : "finished";
  row.finished_at = finished_at;
  row.winner.reset();
  if (!s.stopped) row.winner = std::string(match::to_string(s.winner));
  row.rallies = s.rallies;
  row.robot_strikes = s.robot_strikes;
  row.robot_returns_on_table = s.robot_returns_on_table;
  row.mean_landing_error.reset();
  if (landed > 0) row.mean_landing_error = finite(s.mean_landing_error);
  row.robot_losses = RobotLossesRecord{s.robot_losses.infeasible, s.robot_losses.missed,
                                       s.robot_losses.out, s.robot_losses.net};
  // Read back as none when its position is null (columns.cpp, opt_estimate_error).
  const match::EstimateError& e = s.median_estimate_error;
  row.median_estimate_error.reset();
  if (std::isfinite(e.position)) {
    row.median_estimate_error = EstimateErrorRecord{e.position, finite(e.velocity), finite(e.spin)};
  }
  row.median_plans = finite(s.median_plans);
  row.event_hash = hash_text(s.event_hash);
  return row;
}

MatchWriter::MatchWriter(Store::Impl* store, std::int64_t match_id, Attribution initial,
                         EventBuffer* events)
    : store_(store), match_id_(match_id), events_(events), playing_(std::move(initial)) {}

void MatchWriter::play_with(std::string strategy, std::string params) {
  playing_.strategy = std::move(strategy);
  playing_.params = std::move(params);
}

void MatchWriter::play_with_objectives(std::vector<ObjectiveRecord> objectives) {
  playing_.objectives = std::move(objectives);
}

void MatchWriter::on_match_started(const match::MatchConfig& config) {
  playing_.objectives = objective_records(config.coach_objectives);
}

void MatchWriter::before_rally(int, match::RallyControl& control) {
  if (control.coach_objectives) {
    // As the engine applies them: at most kMaxObjectives terms.
    auto terms = *control.coach_objectives;
    if (terms.size() > planner::kMaxObjectives) terms.resize(planner::kMaxObjectives);
    playing_.objectives = objective_records(terms);
  }
}

void MatchWriter::on_rally_started(int rally_index, match::Player server) {
  rally_ = PendingRally{};
  rally_.rally.index = rally_index;
  rally_.rally.game = game_;
  rally_.rally.server = match::to_string(server);
  rally_.rally.played_with = playing_;
  have_incoming_ = false;
}

void MatchWriter::on_ball_incoming(const match::BallIncoming& ball) {
  incoming_ = ball;
  incoming_.times.clear();
  incoming_.positions.clear();
  have_incoming_ = true;
}

void MatchWriter::on_strike_planned(const planner::StrikePlan& plan,
                                    const match::ShotIntent& intent,
                                    const match::StrikePlanInfo& info) {
  PendingStrike pk;
  pk.engine_index = info.strike_in_rally;
  StrikeRecord& k = pk.record;
  k.rally = rally_.rally.index;
  k.game = rally_.rally.game;
  k.index = static_cast<int>(rally_.strikes.size());
  k.serve = info.serve;
  if (have_incoming_) {
    k.observed = ball_record(incoming_.observed);
    k.truth = ball_record(incoming_.truth);
    k.lead_time = incoming_.lead_time;
  }
  k.target = {intent.target.x(), intent.target.y()};
  k.objectives = objective_records(intent.objectives);
  k.feasible = plan.feasible;
  if (!plan.reason.empty()) k.reason = plan.reason;
  k.time = plan.strike[0];
  k.racket_velocity = {plan.strike[1], plan.strike[2], plan.strike[3]};
  k.racket_angles = {plan.strike[4], plan.strike[5]};
  if (plan.feasible) {
    // The landing the plan expects: the world's (compensation) when it was asked for.
    const planner::Vec2 landing = plan.compensation && plan.compensation->world.lands
                                      ? plan.compensation->world.landing
                                      : plan.outcome.landing;
    k.predicted_landing = Xy{landing.x(), landing.y()};
    k.predicted_error = (landing - intent.target).norm();
    k.cost = plan.outcome.cost;
  } else {
    k.hit = false;
    k.on_opponent_half = false;
  }
  k.evaluations = info.evaluations;
  k.plan_time = info.plan_time;
  k.replanned = info.replanned;
  k.frames = info.frames;
  k.plans = info.plans;
  if (info.estimate_error) {
    k.estimate_error = EstimateErrorRecord{finite(info.estimate_error->position),
                                           finite(info.estimate_error->velocity),
                                           finite(info.estimate_error->spin)};
  }
  rally_.strikes.push_back(std::move(pk));
  have_incoming_ = false;
}

void MatchWriter::on_strike_executed(const match::StrikeExecuted& s) {
  for (auto it = rally_.strikes.rbegin(); it != rally_.strikes.rend(); ++it) {
    StrikeRecord& k = it->record;
    if (k.serve || it->engine_index != s.strike_in_rally) continue;
    it->executed = true;
    k.hit = s.hit;
    if (s.hit) {
      k.miss.reset();
    } else {
      k.miss = std::string(world::to_string(s.miss));
    }
    k.on_opponent_half = s.on_opponent_half;
    ++rally_.executed;
    if (s.on_opponent_half) ++rally_.returns_on_table;
    if (s.landed) {
      k.world_landing = Xy{s.landing.x(), s.landing.y()};
      k.error = (s.landing - s.target).norm();
      ++rally_.landed;
      rally_.landing_error_sum += *k.error;
    }
    break;
  }
}

void MatchWriter::on_point(const match::PointEvent& p) {
  rally_.rally.winner = match::to_string(p.winner);
  rally_.rally.reason = p.reason_text;
  rally_.rally.detail = p.detail;
  rally_.rally.score = p.score;
  (p.winner == match::Player::kRobot ? rally_.robot_points : rally_.opponent_points) = 1;
  auto* store = store_;
  const auto id = match_id_;
  PendingRally rally = std::move(rally_);
  rally_ = PendingRally{};
  // The rally's envelopes stay in the buffer until it is committed: when its write fails they are
  // the caller's to store with its next part (the stream has no gap where the rally was).
  const bool with_events = events_ && !events_->empty();
  if (with_events) rally.events = events_->peek(rally.rally.index);
  // Synchronous: when on_point returns, the rally is committed, so whatever the caller does next
  // (the server announces the point) happens after the commit.
  // Replayed after a lost connection: before COMMIT nothing was written, and during it the
  // natural key tells (write_rally).
  bool doubt = false;  // a connection was lost during its COMMIT, not resolved by a replay
  try {
    store->writer_.call(
        [store, id, &rally, &doubt](database::Connection& db) {
          try {
            write_rally(*store, db, id, rally);
          } catch (const database::ConnectionLost& e) {
            if (e.in_doubt()) doubt = true;
            throw;
          }
        },
        Replay::kAlways);
  } catch (const MatchFenced&) {
    throw;
  } catch (const std::exception& e) {
    if (doubt) {  // not played, as the match's end will say: what it wrote is taken out
      // Its replay found the database away past outage_wait (unavailable), lost its connection
      // under it again until the writer gave up (it reached the database each time), or ran and
      // failed (a statement's error): the log says which, with the error's text.
      const char* replay = "failed";
      if (dynamic_cast<const ConnectionLostTooOften*>(&e) != nullptr) {
        replay = "lost its connection too often";
      } else if (dynamic_cast<const StoreUnavailable*>(&e) != nullptr) {
        replay = "did not reach the database";
      }
      spdlog::warn(
          "store: {}: match {} rally {}: the connection was lost during its commit, and its "
          "replay {}: {}; it is not played, and taken out once the database is back if it was "
          "written",
          store->file_.string(), id, rally.rally.index, replay, e.what());
      std::optional<std::int64_t> first_seq;
      if (rally.events) first_seq = rally.events->first_seq;
      const RowTotals row{rallies_,           robot_strikes_, returns_, landed_,
                          landing_error_sum_, score_,         points_};
      store->writer_.post(
          [store, id, index = rally.rally.index, first_seq, row](database::Connection& db) {
            take_out_rally(*store, db, id, index, first_seq, row);
          },
          Replay::kDeferred,
          // Not made: what the lost COMMIT wrote stays. Dropped alone (its statement failed, its
          // connection was lost too often), the match's later parts replace its stream from
          // their first seq on (write_part): the stored stream is still the one sent. Dropped
          // with the kept writes after it (no room for it, the stop), those parts, the match's
          // end and its mark may be dropped too: the stored stream may end with that rally's
          // part, its point never announced, and no match_over, the row still running until a
          // sweep aborts it once this server's lease has expired.
          [where = store->file_.string(), id, index = rally.rally.index](WriterThread::Drop cause,
                                                                         const std::string& why) {
            const bool alone =
                cause == WriterThread::Drop::kFailed || cause == WriterThread::Drop::kLost;
            spdlog::error(
                "store: {}: match {} rally {}: not taken out ({}): if its lost COMMIT wrote it, "
                "the rally, its strikes and its totals in the match row stay stored though the "
                "match's end says it was not played (docs/operations.md); {}",
                where, id, index, why,
                alone ? "its stream is stored as it was sent"
                      : "the match's later writes kept with it may be dropped too, its stream "
                        "then stored with that rally's point, never announced, and without the "
                        "match's end, the row left running until a sweep marks it aborted");
          });
    }
    throw StoreError(store->file_.string() + ": match " + std::to_string(id) + " rally " +
                     std::to_string(rally.rally.index) + ": a write failed: " + e.what());
  }
  // Committed: its envelopes with it, and what write_rally's UPDATE did to the row.
  if (with_events) events_->clear();
  ++rallies_;
  robot_strikes_ += rally.executed;
  returns_ += rally.returns_on_table;
  landed_ += rally.landed;
  landing_error_sum_ += rally.landing_error_sum;
  score_ = rally.rally.score;
  points_.first += rally.robot_points;
  points_.second += rally.opponent_points;
}

void MatchWriter::on_game_over(const match::GameOver& g) {
  ++game_;
  if (!refused_) {  // write_game's INSERT and UPDATE
    games_.push_back(g.score);
    score_ = {0, 0};
  }
  auto* store = store_;
  const auto id = match_id_;
  store->writer_.post([store, id, g](database::Connection& db) { write_game(*store, db, id, g); },
                      Replay::kDeferred);
}

void MatchWriter::on_match_over(const match::MatchSummary& summary) {
  auto* store = store_;
  const auto id = match_id_;
  const std::string at = store->now();
  MatchRecord end = ended_row(MatchRecord{}, summary, at, landed_);
  if (applies(end.status)) {
    ended_ = end;
    status_ = end.status;
    finished_at_ = at;
    status_written_ = true;
  } else {
    refused_ = true;
  }
  store->writer_.post(  // absolute: written again after a lost connection, kept through an outage
      [store, id, end = std::move(end), summary](database::Connection& db) {
        write_match_over(*store, db, id, end, summary);
      },
      Replay::kDeferred);
}

void MatchWriter::mark(std::string_view status) {
  if (!valid_match_status(status)) {
    throw std::invalid_argument("mark: not a match status: " + std::string(status));
  }
  const std::string at = store_->post_status("matches", match_id_, std::string(status));
  if (!applies(status)) {
    refused_ = true;
    return;
  }
  status_ = std::string(status);
  finished_at_.reset();
  if (status != "running") finished_at_ = at;
  status_written_ = true;
}

// PostgreSQL fences a match's end in its UPDATE (status still running, this server's): an end
// over an ended row is refused, and nothing more of the match is written. SQLite writes it.
bool MatchWriter::applies(std::string_view status) const {
  if (refused_) return false;
  return !(store_->fencing() && status != "running" && status_ != "running");
}

MatchRecord MatchWriter::row_as_written(const MatchRecord& created) const {
  MatchRecord row = created;
  row.games = games_;
  row.score = score_;
  row.rallies = rallies_;
  row.robot_strikes = robot_strikes_;
  row.robot_returns_on_table = returns_;
  if (ended_) {  // what write_match_over's UPDATE sets
    row.winner = ended_->winner;
    row.rallies = ended_->rallies;
    row.robot_strikes = ended_->robot_strikes;
    row.robot_returns_on_table = ended_->robot_returns_on_table;
    row.mean_landing_error = ended_->mean_landing_error;
    row.robot_losses = ended_->robot_losses;
    row.median_estimate_error = ended_->median_estimate_error;
    row.median_plans = ended_->median_plans;
    row.event_hash = ended_->event_hash;
  }
  // As match_of reads it back: the end's mean, else the committed rallies' running mean.
  row.mean_landing_error =
      mean_landing_error_of(row.mean_landing_error, landed_, landing_error_sum_);
  if (status_written_) {
    row.status = status_;
    row.finished_at = finished_at_;
  }
  return row;
}

}  // namespace pingpong::store
