#include "server/store/store.hpp"

#include "server/store/match_filter.hpp"
#include "server/store/store_impl.hpp"

namespace pingpong::store {

namespace {

// ---- the observer that writes a match ----

class MatchWriter final : public match::MatchObserver {
 public:
  MatchWriter(Store::Impl* store, std::int64_t match_id, EventBuffer* events)
      : store_(store), match_id_(match_id), events_(events) {}

  void on_rally_started(int rally_index, match::Player server) override {
    rally_ = RallyRow{};
    rally_.index = rally_index;
    rally_.game = game_;
    rally_.server = match::to_string(server);
    have_incoming_ = false;
  }

  void on_ball_incoming(const match::BallIncoming& ball) override {
    incoming_ = ball;
    incoming_.times.clear();
    incoming_.positions.clear();
    have_incoming_ = true;
  }

  void on_strike_planned(const planner::StrikePlan& plan, const match::ShotIntent& intent,
                         const match::StrikePlanInfo& info) override {
    StrikeRow k;
    k.index = static_cast<int>(rally_.strikes.size());
    k.engine_index = info.strike_in_rally;
    k.serve = info.serve;
    if (have_incoming_) {
      k.observed = api::encode_ball(incoming_.observed).dump();
      k.truth = api::encode_ball(incoming_.truth).dump();
      k.lead_time = incoming_.lead_time;
    } else {
      k.observed = k.truth = "null";
    }
    k.target_x = intent.target.x();
    k.target_y = intent.target.y();
    k.objectives = api::encode_objectives(intent.objectives).dump();
    k.feasible = plan.feasible;
    k.reason = plan.reason;
    k.t = plan.strike[0];
    k.vx = plan.strike[1];
    k.vy = plan.strike[2];
    k.vz = plan.strike[3];
    k.yaw = plan.strike[4];
    k.pitch = plan.strike[5];
    if (plan.feasible) {
      // The landing the plan expects: the world's (compensation) when it was asked for.
      const planner::Vec2 landing = plan.compensation && plan.compensation->world.lands
                                        ? plan.compensation->world.landing
                                        : plan.outcome.landing;
      k.predicted_x = landing.x();
      k.predicted_y = landing.y();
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
    k.estimate_error = info.estimate_error;
    rally_.strikes.push_back(std::move(k));
    have_incoming_ = false;
  }

  void on_strike_executed(const match::StrikeExecuted& s) override {
    for (auto it = rally_.strikes.rbegin(); it != rally_.strikes.rend(); ++it) {
      if (it->serve || it->engine_index != s.strike_in_rally) continue;
      it->executed = true;
      it->hit = s.hit;
      it->miss = s.hit ? std::string() : std::string(world::to_string(s.miss));
      it->on_opponent_half = s.on_opponent_half;
      ++rally_.executed;
      if (s.on_opponent_half) ++rally_.returns_on_table;
      if (s.landed) {
        it->world_x = s.landing.x();
        it->world_y = s.landing.y();
        it->error = (s.landing - s.target).norm();
        ++rally_.landed;
        rally_.landing_error_sum += *it->error;
      }
      break;
    }
  }

  void on_point(const match::PointEvent& p) override {
    rally_.winner = match::to_string(p.winner);
    rally_.reason = p.reason_text;
    rally_.detail = p.detail;
    rally_.score_robot = p.score.first;
    rally_.score_opponent = p.score.second;
    (p.winner == match::Player::kRobot ? rally_.robot_points : rally_.opponent_points) = 1;
    auto* store = store_;
    const auto id = match_id_;
    RallyRow rally = std::move(rally_);
    rally_ = RallyRow{};
    if (events_ && !events_->empty()) rally.events = events_->take(rally.index);
    // Synchronous: when on_point returns, the rally is committed, so whatever the caller does next
    // (the server announces the point) happens after the commit.
    try {
      store->call([store, id, &rally](SQLite::Database& db) { store->write_rally(db, id, rally); });
    } catch (const std::exception& e) {
      throw StoreError(store->file_.string() + ": match " + std::to_string(id) + " rally " +
                       std::to_string(rally.index) + ": a write failed: " + e.what());
    }
  }

  void on_game_over(const match::GameOver& g) override {
    ++game_;
    auto* store = store_;
    const auto id = match_id_;
    store->post([store, id, g](SQLite::Database& db) { store->write_game(db, id, g); });
  }

  void on_match_over(const match::MatchSummary& summary) override {
    auto* store = store_;
    const auto id = match_id_;
    const std::string at = store->now();
    store->post([store, id, summary, at](SQLite::Database& db) {
      store->write_match_over(db, id, summary, at);
    });
  }

 private:
  Store::Impl* store_;
  std::int64_t match_id_;
  EventBuffer* events_;  // the rally's envelopes, stored with it (may be nullptr)
  int game_ = 0;
  RallyRow rally_;
  match::BallIncoming incoming_;
  bool have_incoming_ = false;
};

}  // namespace

// ---- Store ----

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Store::~Store() {
  try {
    impl_->flush();
  } catch (const std::exception& e) {
    std::cerr << "store: " << e.what() << "\n";
  }
}

std::unique_ptr<Store> Store::open(const std::filesystem::path& file, StoreOptions options) {
  auto impl = std::make_unique<Impl>(file, std::move(options));
  impl->open();
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

int Store::schema_version() { return migrations().back().version; }

const std::filesystem::path& Store::path() const { return impl_->file_; }

int Store::aborted_at_open() const { return impl_->aborted_at_open_; }

bool Store::healthy() const {
  try {
    auto db = impl_->reader();
    return db->execAndGet("SELECT count(*) FROM sqlite_schema").getInt() >= 0;
  } catch (const std::exception&) {
    return false;
  }
}

void Store::flush() { impl_->flush(); }

std::int64_t Store::create_match(const MatchInfo& info) {
  const std::string at = impl_->now();
  return impl_->call([this, &info, &at](SQLite::Database& db) {
    auto& st = impl_->stmt(db,
                           "INSERT INTO matches (status, strategy, params, opponent, "
                           "opponent_profile, best_of, seed, pace, preset, started_at, robot, "
                           "robot_description, sensing, camera) "
                           "VALUES ('running', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    st.bind(1, info.strategy);
    st.bind(2, info.params.dump());
    st.bind(3, info.opponent);
    if (info.opponent_profile.is_null()) {
      st.bind(4);
    } else {
      st.bind(4, info.opponent_profile.dump());
    }
    st.bind(5, info.best_of);
    st.bind(6, static_cast<std::int64_t>(info.seed));
    st.bind(7, info.pace);
    st.bind(8, info.preset);
    st.bind(9, at);
    bind_robot(st, 10, info.robot, info.robot_description);
    bind_sensing(st, 12, info.sensing, info.camera);
    st.exec();
    return db.getLastInsertRowid();
  });
}

std::unique_ptr<match::MatchObserver> Store::match_writer(std::int64_t match_id,
                                                         EventBuffer* events) {
  return std::make_unique<MatchWriter>(impl_.get(), match_id, events);
}

void Store::mark_match(std::int64_t id, std::string_view status) {
  if (!valid_match_status(status)) {
    throw std::invalid_argument("mark_match: not a match status: " + std::string(status));
  }
  impl_->post_status("matches", id, std::string(status));
}

std::string Store::match_status(std::int64_t id) const {
  auto db = impl_->reader();
  SQLite::Statement q(*db, "SELECT status FROM matches WHERE id = ?");
  q.bind(1, id);
  if (!q.executeStep()) throw api::not_found("no match " + std::to_string(id));
  return q.getColumn(0).getString();
}

int Store::count_matches(std::string_view status) const {
  auto db = impl_->reader();
  SQLite::Statement q(*db, "SELECT count(*) FROM matches WHERE status = ?");
  q.bind(1, std::string(status));
  q.executeStep();
  return q.getColumn(0).getInt();
}

api::json Store::list_matches(const MatchFilter& f) const {
  check_page_size(f.page.page_size);
  std::string sql = std::string("SELECT ") + Impl::kMatchColumns + " FROM matches WHERE 1";
  std::vector<std::string> args;
  sql += match_filter_sql(f, &args);
  std::string after_time;
  std::int64_t after_id = 0;
  const bool paged = !f.page.page_token.empty();
  if (paged) {
    decode_time_token('m', f.page.page_token, &after_time, &after_id);
    sql += " AND (started_at < ? OR (started_at = ? AND id < ?))";
  }
  sql += " ORDER BY started_at DESC, id DESC LIMIT ?";
  auto db = impl_->reader();
  SQLite::Statement q(*db, sql);
  int i = 1;
  for (const auto& a : args) q.bind(i++, a);
  if (paged) {
    q.bind(i++, after_time);
    q.bind(i++, after_time);
    q.bind(i++, after_id);
  }
  q.bind(i, f.page.page_size + 1);
  json matches = json::array();
  json next = nullptr;
  std::string last_time;
  std::int64_t last_id = 0;
  while (q.executeStep()) {
    if (static_cast<int>(matches.size()) == f.page.page_size) {
      next = time_token('m', last_time, last_id);
      break;
    }
    last_id = q.getColumn(0).getInt64();
    last_time = q.getColumn(9).getString();
    matches.push_back(Impl::encode_match(*db, q, nullptr));
  }
  return {{"matches", std::move(matches)}, {"next_page_token", std::move(next)}};
}

api::json Store::get_match(std::int64_t id, bool include_rallies) const {
  auto db = impl_->reader();
  SQLite::Transaction snapshot(*db);  // one consistent read of the match and its rows
  SQLite::Statement q(*db, std::string("SELECT ") + Impl::kMatchColumns +
                               " FROM matches WHERE id = ?");
  q.bind(1, id);
  if (!q.executeStep()) throw api::not_found("no match " + std::to_string(id));
  json detail = json::array();
  json out = Impl::encode_match(*db, q, &detail);
  out["games_detail"] = std::move(detail);
  if (include_rallies) out["rallies_detail"] = Impl::rallies_of(*db, id, -1, -1);
  return out;
}

api::json Store::list_rallies(std::int64_t match_id, const PageRequest& page) const {
  check_page_size(page.page_size);
  const std::int64_t after =
      page.page_token.empty() ? -1 : decode_index_token('r', page.page_token);
  auto db = impl_->reader();
  SQLite::Transaction snapshot(*db);
  Impl::require_match(*db, match_id);
  json rallies = Impl::rallies_of(*db, match_id, after, page.page_size + 1);
  json next = nullptr;
  if (static_cast<int>(rallies.size()) > page.page_size) {
    rallies.erase(rallies.end() - 1);
    next = index_token('r', rallies.back()["index"].get<std::int64_t>());
  }
  return {{"rallies", std::move(rallies)}, {"next_page_token", std::move(next)}};
}

}  // namespace pingpong::store
