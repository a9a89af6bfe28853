// The store's statistics (GET /api/stats): per strategy and per opponent, over the matches
// started in a time range. By strategy, the rallies and strikes count under the strategy that
// played them (the rally's, schema/NNNN_attribution.sql), the matches and their results under
// the match's starting strategy.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "server/store/store_impl.hpp"

namespace pingpong::store {

namespace {

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Acc {
  StatsRecord record;
  std::vector<double> errors;
  std::map<int, int> histogram;
};

// " AND m.started_at >= ? …" for the query's range, its values appended to `args`.
std::string range_sql(const StatsQuery& q, std::vector<std::string>* args) {
  std::string sql;
  if (!q.from.empty()) {
    sql += " AND m.started_at >= ?";
    args->push_back(q.from);
  }
  if (!q.to.empty()) {
    sql += " AND m.started_at <= ?";
    args->push_back(q.to);
  }
  return sql;
}

void bind_all(database::Statement& st, const std::vector<std::string>& args) {
  for (std::size_t i = 0; i < args.size(); ++i) st.bind(static_cast<int>(i) + 1, args[i]);
}

int heat_cell(double v, double lo, double hi, int n) {
  return std::clamp(static_cast<int>(std::floor((v - lo) / (hi - lo) * n)), 0, n - 1);
}

// `match_key`: the matches' column their results count under; `rally_key`: the expression the
// rallies and strikes count under (r. or m. columns).
std::vector<StatsRecord> group(database::Connection& db, const StatsQuery& query,
                               const std::string& match_key, const std::string& rally_key,
                               bool strikes_from_matches) {
  std::map<std::string, Acc> acc;
  std::vector<std::string> args;
  const std::string range = range_sql(query, &args);
  database::Statement m(db,
                        "SELECT " + match_key +
                            ", count(*), sum(CASE WHEN m.status = 'finished' THEN 1 ELSE 0 END), "
                            "sum(CASE WHEN m.status = 'finished' AND m.winner = 'robot' "
                            "THEN 1 ELSE 0 END), "
                            "sum(m.robot_strikes), sum(m.robot_returns_on_table) "
                            "FROM matches m WHERE TRUE" +
                            range + " GROUP BY " + match_key);
  bind_all(m, args);
  while (m.step()) {
    StatsRecord& a = acc[m.column(0).as_text()].record;
    a.matches = m.column(1).as_int();
    a.finished = m.column(2).as_int();
    a.wins = m.column(3).as_int();
    if (strikes_from_matches) {
      a.robot_strikes = m.column(4).as_int();
      a.returns_on_table = m.column(5).as_int();
    }
  }
  const std::string joined =
      " FROM strikes s JOIN rallies r ON s.rally_id = r.id "
      "JOIN matches m ON r.match_id = m.id WHERE TRUE" +
      range;
  if (!strikes_from_matches) {
    // The executed returns (not serves) the rally's strategy played, as the summary counts them.
    database::Statement k(db, "SELECT " + rally_key +
                                  ", sum(s.executed), "
                                  "sum(CASE WHEN s.executed <> 0 AND s.on_opponent_half = 1 "
                                  "THEN 1 ELSE 0 END)" +
                                  joined + " AND s.serve = 0 GROUP BY " + rally_key);
    bind_all(k, args);
    while (k.step()) {
      StatsRecord& a = acc[k.column(0).as_text()].record;
      a.robot_strikes = k.column(1).as_int();
      a.returns_on_table = k.column(2).as_int();
    }
  }
  database::Statement e(db, "SELECT " + rally_key +
                                ", s.error, s.world_x, s.world_y, s.on_opponent_half" + joined +
                                " AND s.world_x IS NOT NULL");
  bind_all(e, args);
  while (e.step()) {
    Acc& a = acc[e.column(0).as_text()];
    a.errors.push_back(e.column(1).as_double());
    if (e.column(4).as_int() == 0) continue;
    const int col =
        heat_cell(e.column(2).as_double(), HeatGrid::kX0, HeatGrid::kX1, HeatGrid::kColumns);
    const int row =
        heat_cell(e.column(3).as_double(), HeatGrid::kY0, HeatGrid::kY1, HeatGrid::kRows);
    ++a.record.heat[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)];
  }
  database::Statement h(
      db, "SELECT key, n, count(*) FROM (SELECT " + rally_key +
              " AS key, count(s.id) AS n FROM rallies r LEFT JOIN strikes s "
              "ON s.rally_id = r.id JOIN matches m ON r.match_id = m.id WHERE TRUE" +
              range + " GROUP BY r.id, " + rally_key + ") AS per_rally GROUP BY key, n");
  bind_all(h, args);
  while (h.step()) {
    acc[h.column(0).as_text()].histogram[h.column(1).as_int()] += h.column(2).as_int();
  }
  std::vector<StatsRecord> out;
  for (auto& [name, a] : acc) {
    StatsRecord r = std::move(a.record);
    r.key = name;
    for (const auto& [n, count] : a.histogram) r.rally_length_histogram.emplace_back(n, count);
    if (!a.errors.empty()) {
      double sum = 0.0;
      for (double v : a.errors) sum += v;
      r.mean_landing_error = sum / static_cast<double>(a.errors.size());
      r.median_landing_error = median_of(a.errors);
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

StatsRecords Store::stats(const StatsQuery& query) const {
  auto db = impl_->reader();
  database::Transaction snapshot(*db, database::Transaction::kSnapshot);
  // PostgreSQL: this snapshot's idle_in_transaction_session_timeout off (no_idle_timeout).
  // Between its statements the client reads every strike of the range (a string, a map lookup
  // and three numbers a row, for each grouping): the session is idle in its transaction, for
  // seconds on a history of millions of strikes, beyond the timeout each connection sets
  // (postgres.hpp, idle_transaction_timeout: 5 s when tcp_user_timeout is 1-2 s), which would end
  // the session and fail every /api/stats as a lost connection. A READ ONLY snapshot holds no row
  // locks, so the writes the timeout frees (a rally replayed past an old session) never wait for
  // one left idle; one left behind a silent path keeps its tables' share locks and its snapshot
  // (as migrate-db's copy would) until the database or the path drops the session.
  no_idle_timeout(*db, impl_->postgres_);
  StatsRecords out;
  if (query.by != StatsBy::kOpponent) {
    out.by_strategy = group(*db, query, "m.strategy", "coalesce(r.strategy, m.strategy)", false);
  }
  if (query.by != StatsBy::kStrategy) {
    out.by_opponent = group(*db, query, "m.opponent", "m.opponent", true);
  }
  return out;
}

}  // namespace pingpong::store
