// The typed rows the store takes and answers (issue 18, "Typed rows, JSON at the edge"): plain
// structs of what its tables hold, nothing of the API. server/api/history_api.hpp encodes them
// as docs/api.md's JSON (Match, Rally, Strike, TrainingSession, Stats), server/api/export_csv.hpp
// as CSV. Free-form blobs the store only saves and returns (a strategy's parameters, a drill, a
// robot's description) are JSON text or a Json value.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace pingpong::store {

// An opaque JSON value the store saves and returns as given (members kept in order).
using Json = nlohmann::ordered_json;

using Xy = std::array<double, 2>;
using Xyz = std::array<double, 3>;

// A ball's state as stored: position [m], velocity [m/s], spin [rad/s].
struct BallRecord {
  Xyz position{};
  Xyz velocity{};
  Xyz spin{};
};

// The norms of the estimate's error at the strike; a component is nullopt when it was not finite.
struct EstimateErrorRecord {
  std::optional<double> position;  // [m]
  std::optional<double> velocity;  // [m/s]
  std::optional<double> spin;      // [rad/s]
  bool operator==(const EstimateErrorRecord&) const = default;
};

struct ObjectiveRecord {
  std::string quantity;  // "landing_speed", …
  std::string goal;      // "max" | "min"
  double weight = 0.0;
};

// One robot strike (a row of `strikes` with its rally's index and game).
struct StrikeRecord {
  int rally = 0;  // the rally's index in the match, from 0
  int game = 0;   // the game it was played in, from 0
  int index = 0;  // the robot's strikes before it in the rally, its serve included
  bool serve = false;
  std::optional<BallRecord> observed;  // the estimate it struck from (none for a lone serve)
  std::optional<BallRecord> truth;
  double lead_time = 0.0;
  Xy target{};
  std::vector<ObjectiveRecord> objectives;
  bool feasible = false;
  std::optional<std::string> reason;  // why not feasible
  double time = 0.0;                  // T after the bounce [s]
  Xyz racket_velocity{};
  Xy racket_angles{};  // planned [ψ, θ] [rad]
  std::optional<Xy> predicted_landing;
  std::optional<Xy> world_landing;
  std::optional<double> error;  // |world landing − target| [m]
  std::optional<double> predicted_error;
  std::optional<double> cost;
  std::int64_t evaluations = 0;
  double plan_time = 0.0;  // [s]
  bool replanned = false;
  int frames = 0;
  int plans = 1;
  std::optional<EstimateErrorRecord> estimate_error;
  std::optional<bool> hit;
  std::optional<std::string> miss;
  std::optional<bool> on_opponent_half;
};

struct StrikePage {
  std::vector<StrikeRecord> strikes;
  std::optional<std::string> next_page_token;  // nullopt on the last page
};

struct CameraRecord {
  double hz = 0.0;
  double sigma = 0.0;
  double latency = 0.0;
  bool operator==(const CameraRecord&) const = default;
};

struct RobotLossesRecord {
  int infeasible = 0, missed = 0, out = 0, net = 0;
  bool operator==(const RobotLossesRecord&) const = default;
};

// One match (a row of `matches` with its finished games).
struct MatchRecord {
  std::int64_t id = 0;
  std::string status;
  std::string strategy;
  std::string params;  // the strategy's parameters as stored: a JSON object's text
  std::string opponent;
  int best_of = 0;
  std::uint64_t seed = 0;
  std::string pace;
  std::string preset;
  std::string robot;                             // the robot's name
  std::optional<std::string> robot_description;  // its description as stored (JSON text)
  std::string sensing;
  std::optional<CameraRecord> camera;  // nullopt in state sensing
  std::string started_at;
  std::optional<std::string> finished_at;
  std::optional<std::string> winner;
  std::vector<std::pair<int, int>> games;  // finished games' scores [robot, opponent], by index
  std::pair<int, int> score;               // the game in play
  int rallies = 0;
  int robot_strikes = 0;
  int robot_returns_on_table = 0;
  std::optional<double> mean_landing_error;
  std::optional<RobotLossesRecord> robot_losses;
  std::optional<EstimateErrorRecord> median_estimate_error;
  std::optional<double> median_plans;
  std::optional<std::string> event_hash;
  bool operator==(const MatchRecord&) const = default;  // field for field (tests)
};

struct MatchPage {
  std::vector<MatchRecord> matches;
  std::optional<std::string> next_page_token;
};

// What played a rally (schema/NNNN_attribution.sql): the strategy, its parameters and the coach's
// objectives. `objectives` is nullopt for a rally stored before the attribution migration (not
// known).
struct Attribution {
  std::string strategy;
  std::string params = "{}";  // a JSON object's text
  std::optional<std::vector<ObjectiveRecord>> objectives;
};

// One rally of a match with its robot strikes (their `rally` and `game` are the rally's).
struct RallyRecord {
  int index = 0;
  int game = 0;
  std::string server;  // "robot" | "opponent"
  std::string winner;
  std::string reason;
  std::string detail;
  std::pair<int, int> score;  // the game's score after it
  Attribution played_with;
  std::vector<StrikeRecord> strikes;
};

struct RallyPage {
  std::vector<RallyRecord> rallies;
  std::optional<std::string> next_page_token;
};

// A match with its rallies, read in one snapshot.
struct MatchDetail {
  MatchRecord match;
  std::vector<RallyRecord> rallies;
};

// One training session (a row of `training_sessions`); its balls are list_training_balls'.
struct TrainingSessionRecord {
  std::int64_t id = 0;
  std::string status;
  Json drill;  // the Drill as given
  std::string strategy;
  Json params;  // the strategy's parameters
  std::uint64_t seed = 0;
  std::string preset;
  std::string robot;
  std::optional<std::string> robot_description;  // JSON text, as MatchRecord's
  std::string sensing;
  std::optional<CameraRecord> camera;
  std::string started_at;
  std::optional<std::string> finished_at;
  std::optional<int> fed, returned;
  std::optional<double> return_rate, mean_error, median_error, p90_error;
  std::optional<EstimateErrorRecord> median_estimate_error;
  std::optional<std::vector<std::vector<int>>> landing_map;
};

struct TrainingSessionPage {
  std::vector<TrainingSessionRecord> sessions;
  std::optional<std::string> next_page_token;
};

// The coach's objectives as last saved (updated_at nullopt and no objectives when never set).
struct ObjectivesRecord {
  std::vector<ObjectiveRecord> objectives;
  std::optional<std::string> updated_at;
};

// The heat map's grid over the opponent's half (docs/api.md Stats): 6 columns (x) by 4 rows (y
// from the net), row 0 at the net.
struct HeatGrid {
  static constexpr int kColumns = 6, kRows = 4;
  static constexpr double kX0 = -0.7625, kX1 = 0.7625, kY0 = 0.0, kY1 = 1.37;
};

// The aggregates of one strategy or opponent (docs/api.md Stats).
struct StatsRecord {
  std::string key;
  int matches = 0, finished = 0, wins = 0;
  int robot_strikes = 0, returns_on_table = 0;
  std::optional<double> mean_landing_error, median_landing_error;
  std::vector<std::pair<int, int>> rally_length_histogram;  // (strikes, rallies), by strikes
  std::array<std::array<int, HeatGrid::kColumns>, HeatGrid::kRows> heat{};  // [row][column]
};

// GET /api/stats: the asked groups, each sorted by key (nullopt: not asked).
struct StatsRecords {
  std::optional<std::vector<StatsRecord>> by_strategy;
  std::optional<std::vector<StatsRecord>> by_opponent;
};

// One ball of a training session (a row of `training_balls`).
struct TrainingBallRecord {
  int index = 0;
  int ball = 0;
  int repetition = 0;
  double time = 0.0;
  bool fed = false;
  Xy aim_bounce_point{};
  double aim_speed = 0.0;
  Xyz aim_spin{};
  bool feasible = false;
  bool hit = false;
  bool returned = false;
  Xy target{};
  Xy racket_angles{};
  int frames = 0;
  int plans = 1;
  std::optional<EstimateErrorRecord> estimate_error;
  std::optional<Xy> landing;    // only when hit
  std::optional<double> error;  // only when hit [m]
  std::string reason;           // "" when none
  double evaluations = 0.0;
};

struct TrainingBallPage {
  std::vector<TrainingBallRecord> balls;
  std::optional<std::string> next_page_token;
};

}  // namespace pingpong::store
