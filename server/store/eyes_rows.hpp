// The eyes' columns of the store (schema/0003_eyes.sql, issue 16): a match's or training
// session's sensing and camera, a strike's or training ball's estimate error at the strike, a
// match's robot losses. Binding them into statements and reading them back as docs/api.md's
// members. Internal to server/store.
#pragma once

#include <optional>
#include <string>

#include <SQLiteCpp/SQLiteCpp.h>

#include "engine/match/match.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::store {

// Binds `sensing` at `index` and the camera (its JSON, or NULL for null) at `index + 1`.
void bind_sensing(SQLite::Statement& st, int index, const std::string& sensing,
                  const api::json& camera);

// Binds the three errors (position, velocity, spin) at `index`…`index + 2`; NULLs for nullopt.
void bind_estimate_error(SQLite::Statement& st, int index,
                         const std::optional<match::EstimateError>& error);

// Binds the four losses (infeasible, missed, out, net) at `index`…`index + 3`.
void bind_robot_losses(SQLite::Statement& st, int index, const match::RobotLosses& losses);

// The stored camera JSON, or null.
api::json camera_of_row(const SQLite::Column& camera);

// {"position", "velocity", "spin"} of three REAL columns, or null when the first is NULL.
api::json estimate_error_of_row(const SQLite::Column& position, const SQLite::Column& velocity,
                                const SQLite::Column& spin);

// {"infeasible", "missed", "out", "net"} of four INTEGER columns, or null when the first is NULL
// (a match that is not over, or was stored before migration 0003).
api::json robot_losses_of_row(const SQLite::Column& infeasible, const SQLite::Column& missed,
                              const SQLite::Column& out, const SQLite::Column& net);

}  // namespace pingpong::store
