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

// The heat map's grid over the opponent's half (docs/api.md Stats).
constexpr int kHeatColumns = 6, kHeatRows = 4;
constexpr double kHeatX0 = -0.7625, kHeatX1 = 0.7625, kHeatY0 = 0.0, kHeatY1 = 1.37;

}  // namespace

api::json Store::stats(StatsBy by) const {
  auto db = impl_->reader();
  SQLite::Transaction snapshot(*db);
  auto group = [&](const char* column) {
    struct Acc {
      int matches = 0, finished = 0, wins = 0, strikes = 0, returns = 0;
      std::vector<double> errors;
      std::map<int, int> histogram;
      std::vector<std::vector<int>> heat =
          std::vector<std::vector<int>>(kHeatRows, std::vector<int>(kHeatColumns, 0));
    };
    std::map<std::string, Acc> acc;
    const std::string key = std::string("m.") + column;
    SQLite::Statement m(*db, "SELECT " + key +
                                 ", count(*), sum(m.status = 'finished'), "
                                 "sum(m.status = 'finished' AND m.winner = 'robot'), "
                                 "sum(m.robot_strikes), sum(m.robot_returns_on_table) "
                                 "FROM matches m GROUP BY " + key);
    while (m.executeStep()) {
      Acc& a = acc[m.getColumn(0).getString()];
      a.matches = m.getColumn(1).getInt();
      a.finished = m.getColumn(2).getInt();
      a.wins = m.getColumn(3).getInt();
      a.strikes = m.getColumn(4).getInt();
      a.returns = m.getColumn(5).getInt();
    }
    SQLite::Statement e(*db, "SELECT " + key +
                                 ", s.error, s.world_x, s.world_y, s.on_opponent_half "
                                 "FROM strikes s JOIN rallies r ON s.rally_id = r.id "
                                 "JOIN matches m ON r.match_id = m.id "
                                 "WHERE s.world_x IS NOT NULL");
    while (e.executeStep()) {
      Acc& a = acc[e.getColumn(0).getString()];
      a.errors.push_back(e.getColumn(1).getDouble());
      if (e.getColumn(4).getInt() == 0) continue;
      const double x = e.getColumn(2).getDouble(), y = e.getColumn(3).getDouble();
      const int col = std::clamp(
          static_cast<int>(std::floor((x - kHeatX0) / (kHeatX1 - kHeatX0) * kHeatColumns)), 0,
          kHeatColumns - 1);
      const int row = std::clamp(
          static_cast<int>(std::floor((y - kHeatY0) / (kHeatY1 - kHeatY0) * kHeatRows)), 0,
          kHeatRows - 1);
      ++a.heat[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)];
    }
    SQLite::Statement h(*db, "SELECT " + key +
                                 ", n, count(*) FROM (SELECT r.match_id AS match_id, "
                                 "count(s.id) AS n FROM rallies r LEFT JOIN strikes s "
                                 "ON s.rally_id = r.id GROUP BY r.id) c "
                                 "JOIN matches m ON c.match_id = m.id GROUP BY " + key + ", n");
    while (h.executeStep()) {
      acc[h.getColumn(0).getString()].histogram[h.getColumn(1).getInt()] += h.getColumn(2).getInt();
    }
    json out = json::array();
    for (auto& [name, a] : acc) {
      json hist = json::array();
      for (const auto& [n, count] : a.histogram) hist.push_back({{"strikes", n}, {"rallies", count}});
      double mean = 0.0;
      for (double v : a.errors) mean += v;
      json counts = json::array();
      for (const auto& row : a.heat) counts.push_back(row);
      out.push_back(
          {{"key", name},
           {"matches", a.matches},
           {"finished", a.finished},
           {"wins", a.wins},
           {"win_rate", a.finished > 0 ? json(static_cast<double>(a.wins) / a.finished) : json()},
           {"robot_strikes", a.strikes},
           {"returns_on_table", a.returns},
           {"return_rate",
            a.strikes > 0 ? json(static_cast<double>(a.returns) / a.strikes) : json()},
           {"mean_landing_error",
            a.errors.empty() ? json() : json(mean / static_cast<double>(a.errors.size()))},
           {"median_landing_error", a.errors.empty() ? json() : json(median_of(a.errors))},
           {"rally_length_histogram", std::move(hist)},
           {"landing_heatmap",
            {{"columns", kHeatColumns},
             {"rows", kHeatRows},
             {"x", json::array({kHeatX0, kHeatX1})},
             {"y", json::array({kHeatY0, kHeatY1})},
             {"counts", std::move(counts)}}}});
    }
    return out;
  };
  json out = json::object();
  if (by != StatsBy::kOpponent) out["by_strategy"] = group("strategy");
  if (by != StatsBy::kStrategy) out["by_opponent"] = group("opponent");
  return out;
}

}  // namespace pingpong::store
