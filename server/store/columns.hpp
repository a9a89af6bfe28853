// The store's columns and rows: binding values into statements and reading rows back as the
// plain records of rows.hpp. The JSON text of the blob columns (a ball, objectives, a camera) is
// the store's own storage format, written and read here. Internal to server/store.
#pragma once

#include "server/store/database/connection.hpp"

#include <optional>
#include <string>
#include <vector>

#include "engine/match/match.hpp"
#include "server/store/rows.hpp"

namespace pingpong::store {

// ---- values ----

// A stored JSON blob (written by us: a failure is a corrupt row, an internal error).
Json parse_stored(const std::string& text);
// A blob's text: compact, shortest round-trip doubles, non-finite as null, bad UTF-8 replaced.
std::string blob_text(const Json& value);

std::optional<double> opt_real(const database::Column& c);
std::optional<std::string> opt_text(const database::Column& c);
std::optional<bool> opt_flag(const database::Column& c);
std::optional<Xy> opt_xy(const database::Column& x, const database::Column& y);
// nullopt when the first column (position) is NULL.
std::optional<EstimateErrorRecord> opt_estimate_error(const database::Column& position,
                                                      const database::Column& velocity,
                                                      const database::Column& spin);
std::optional<CameraRecord> camera_of(const database::Column& c);

std::string ball_text(const std::optional<BallRecord>& ball);  // "null" for none
std::optional<BallRecord> ball_of(const std::string& stored);
std::string objectives_text(const std::vector<ObjectiveRecord>& objectives);
std::vector<ObjectiveRecord> objectives_of(const std::string& stored);
std::string xyz_text(const Xyz& v);
Xyz xyz_of(const Json& v);

// Binds v at `index`, NULL for nullopt or a non-finite value.
void bind_opt(database::Statement& st, int index, const std::optional<double>& v);
// The name at `index`, the description's text (NULL for null) at `index + 1`.
void bind_robot(database::Statement& st, int index, const std::string& name,
                const Json& description);
// The sensing at `index`, the camera's text (NULL for null) at `index + 1`.
void bind_sensing(database::Statement& st, int index, const std::string& sensing,
                  const Json& camera);
// The three errors (position, velocity, spin) at `index`…`index + 2`; NULLs for nullopt.
void bind_estimate_error(database::Statement& st, int index,
                         const std::optional<match::EstimateError>& error);
// The four losses (infeasible, missed, out, net) at `index`…`index + 3`.
void bind_robot_losses(database::Statement& st, int index, const match::RobotLosses& losses);

// ---- rows ----

extern const char* const kMatchColumns;    // SELECT list of match_of
extern const char* const kStrikeColumns;   // SELECT list of strike_of
extern const char* const kSessionColumns;  // SELECT list of session_of

// A match row's mean landing error as read: the stored one (the end's), else the running mean
// of the committed rallies' landings (landing_error_sum / landed), else none.
std::optional<double> mean_landing_error_of(std::optional<double> stored, int landed,
                                            double landing_error_sum);

// The current row of a SELECT kMatchColumns, with its games (`games`: SELECT score_robot,
// score_opponent FROM games WHERE match_id = ? ORDER BY idx).
MatchRecord match_of(database::Statement& m, database::Statement& games);
// The current row of a SELECT kStrikeColumns (rally and game left 0).
StrikeRecord strike_of(database::Statement& s);
TrainingSessionRecord session_of(database::Statement& s);

// NotFound unless the row exists.
void require_match(database::Connection& db, std::int64_t id);
void require_session(database::Connection& db, std::int64_t id);

// Rallies of a match with index > after, oldest first, at most `limit` (all for limit < 0).
std::vector<RallyRecord> rallies_of(database::Connection& db, std::int64_t match_id,
                                    std::int64_t after, int limit);
// Strikes of a match after (rally, index) = `after` (all for rally < 0), at most `limit`.
std::vector<StrikeRecord> strikes_of(database::Connection& db, std::int64_t match_id,
                                     std::pair<std::int64_t, std::int64_t> after, int limit);
// Balls of a session with index > after, at most `limit` (all for < 0).
std::vector<TrainingBallRecord> balls_of(database::Connection& db, std::int64_t id,
                                         std::int64_t after, int limit);

}  // namespace pingpong::store
