#include "server/cli/evaluate_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "server/api/match_api.hpp"
#include "server/api/sensing_api.hpp"

namespace pingpong::cli {

namespace {

double ratio(int part, int whole) { return whole > 0 ? static_cast<double>(part) / whole : 0.0; }

std::optional<double> median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

// "1 robot", "2 robots".
std::string count(std::size_t n, const char* singular, const char* plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

std::string format(const char* pattern, double a, double b = 0.0) {
  char text[64];
  std::snprintf(text, sizeof text, pattern, a, b);
  return text;
}

}  // namespace

Interval wilson_interval(int successes, int trials, double z) {
  if (trials < 1) return {};
  const double n = trials;
  const double p = successes / n;
  const double z2 = z * z;
  const double denominator = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denominator;
  const double half = z / denominator * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::vector<CellReport> aggregate(const EvaluateSpec& spec, const EvaluateRun& run) {
  std::vector<CellReport> out;
  for (std::size_t c = 0; c < run.cells.size(); ++c) {
    const EvaluateCell& cell = run.cells[c];
    CellReport r;
    r.strategy = spec.strategies[static_cast<std::size_t>(cell.strategy)];
    r.opponent = spec.opponents[static_cast<std::size_t>(cell.opponent)].name;
    r.robot = spec.robots[static_cast<std::size_t>(cell.robot)].name;
    std::vector<double> errors;
    for (int k = 0; k < spec.matches; ++k) {
      const MatchOutcome& m =
          run.matches[c * static_cast<std::size_t>(spec.matches) + static_cast<std::size_t>(k)];
      const match::MatchSummary& s = m.summary;
      ++r.matches;
      r.wins += s.winner == match::Player::kRobot ? 1 : 0;
      r.robot_points += s.robot_points;
      r.opponent_points += s.opponent_points;
      r.robot_strikes += s.robot_strikes;
      r.returns_on_table += s.robot_returns_on_table;
      errors.insert(errors.end(), m.placement_errors.begin(), m.placement_errors.end());
    }
    r.win_rate = ratio(r.wins, r.matches);
    r.win_rate_ci95 = wilson_interval(r.wins, r.matches);
    r.points_won = ratio(r.robot_points, r.robot_points + r.opponent_points);
    r.on_table_rate = ratio(r.returns_on_table, r.robot_strikes);
    r.landed_strikes = static_cast<int>(errors.size());
    r.median_placement_error = median(std::move(errors));
    out.push_back(std::move(r));
  }
  return out;
}

api::json report_json(const EvaluateSpec& spec, const EvaluateRun& run,
                      const std::vector<CellReport>& cells, bool with_ids) {
  using api::json;
  json out;
  out["seed"] = spec.seed;
  out["matches_per_cell"] = spec.matches;
  out["best_of"] = spec.best_of;
  out["preset"] = spec.preset;
  out["sensing"] = match::to_string(spec.sensing.mode);
  out["camera"] = api::camera_or_null(spec.sensing);
  out["strategies"] = spec.strategies;
  json opponents = json::array(), robots = json::array();
  for (const auto& o : spec.opponents) opponents.push_back(o.name);
  for (const auto& r : spec.robots) robots.push_back(r.name);
  out["opponents"] = opponents;
  out["robots"] = robots;
  json list = json::array();
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const CellReport& r = cells[c];
    json j;
    j["strategy"] = r.strategy;
    j["opponent"] = r.opponent;
    j["robot"] = r.robot;
    j["matches"] = r.matches;
    j["wins"] = r.wins;
    j["win_rate"] = r.win_rate;
    j["win_rate_ci95"] = json::array({r.win_rate_ci95.low, r.win_rate_ci95.high});
    j["robot_points"] = r.robot_points;
    j["opponent_points"] = r.opponent_points;
    j["points_won"] = r.points_won;
    j["robot_strikes"] = r.robot_strikes;
    j["returns_on_table"] = r.returns_on_table;
    j["on_table_rate"] = r.on_table_rate;
    j["landed_strikes"] = r.landed_strikes;
    j["median_placement_error"] =
        r.median_placement_error ? json(*r.median_placement_error) : json(nullptr);
    j["match_seeds"] = json::array({evaluate_seed(spec, 0), evaluate_seed(spec, spec.matches - 1)});
    json detail = json::array();
    for (int k = 0; k < spec.matches; ++k) {
      const MatchOutcome& m =
          run.matches[c * static_cast<std::size_t>(spec.matches) + static_cast<std::size_t>(k)];
      json games = json::array();
      for (const auto& g : m.summary.games) games.push_back(json::array({g.first, g.second}));
      json d;
      d["seed"] = m.seed;
      d["winner"] = match::to_string(m.summary.winner);
      d["games"] = games;
      d["robot_points"] = m.summary.robot_points;
      d["opponent_points"] = m.summary.opponent_points;
      d["event_hash"] = api::hash_hex(m.summary.event_hash);
      if (with_ids) d["match_id"] = m.match_id;
      detail.push_back(std::move(d));
    }
    j["matches_detail"] = std::move(detail);
    list.push_back(std::move(j));
  }
  out["cells"] = std::move(list);
  return out;
}

std::string report_table(const EvaluateSpec& spec, const std::vector<CellReport>& cells,
                         const std::string& sensing) {
  std::size_t ws = 8, wo = 8, wr = 5;  // the columns' names: "strategy", "opponent", "robot"
  for (const auto& r : cells) {
    ws = std::max(ws, r.strategy.size());
    wo = std::max(wo, r.opponent.size());
    wr = std::max(wr, r.robot.size());
  }
  const int iws = static_cast<int>(ws), iwo = static_cast<int>(wo), iwr = static_cast<int>(wr);
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line,
                "%s x %s x %s, %d matches a cell (seeds %llu to %llu, the same in every cell), "
                "best of %d, preset %s\nsensing: %s\n",
                count(spec.strategies.size(), "strategy", "strategies").c_str(),
                count(spec.opponents.size(), "opponent", "opponents").c_str(),
                count(spec.robots.size(), "robot", "robots").c_str(), spec.matches,
                static_cast<unsigned long long>(evaluate_seed(spec, 0)),
                static_cast<unsigned long long>(evaluate_seed(spec, spec.matches - 1)),
                spec.best_of, spec.preset.c_str(), sensing.c_str());
  out += line;
  std::snprintf(line, sizeof line, "%-*s  %-*s  %-*s  %7s  %5s  %8s  %13s  %10s  %8s  %12s\n", iws,
                "strategy", iwo, "opponent", iwr, "robot", "matches", "wins", "win rate", "95% CI",
                "points won", "on table", "median error");
  out += line;
  for (const auto& r : cells) {
    const std::string ci =
        format("%.1f-%.1f%%", 100.0 * r.win_rate_ci95.low, 100.0 * r.win_rate_ci95.high);
    const std::string error = r.median_placement_error
                                  ? format("%.1f mm", 1000.0 * *r.median_placement_error)
                                  : std::string("-");
    std::snprintf(line, sizeof line,
                  "%-*s  %-*s  %-*s  %7d  %5d  %7.1f%%  %13s  %9.1f%%  %7.1f%%  %12s\n", iws,
                  r.strategy.c_str(), iwo, r.opponent.c_str(), iwr, r.robot.c_str(), r.matches,
                  r.wins, 100.0 * r.win_rate, ci.c_str(), 100.0 * r.points_won,
                  100.0 * r.on_table_rate, error.c_str());
    out += line;
  }
  out +=
      "win rate: matches the robot won; 95% CI: Wilson score interval; points won: of all "
      "points; on table: the robot's rally strikes (serves aside) landing on the opponent's "
      "half; median error: |landing - target| over every landed strike of the cell\n";
  return out;
}

}  // namespace pingpong::cli
