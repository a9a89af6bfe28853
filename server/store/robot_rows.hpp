// The robot's columns of the store (schema/0002_wrist.sql): a match's or training session's
// robot (its name, and its description as JSON text), and the Robot object (docs/api.md) a row
// answers with. Internal to server/store.
#pragma once

#include <string>

#include <SQLiteCpp/SQLiteCpp.h>

#include "server/api/json_util.hpp"

namespace pingpong::store {

// Binds the robot's name at `index` and its description (api::encode_robot's JSON, or NULL for
// null) at `index + 1`.
void bind_robot(SQLite::Statement& st, int index, const std::string& name,
                const api::json& description);

// The Robot object of a row's two robot columns: the stored description, or for a row without
// one (written before migration 0002, or given only a name) the named robot's description; a
// name that is no named robot's, without a description, answers {"name": name}.
api::json robot_of_row(const SQLite::Column& name, const SQLite::Column& description);

}  // namespace pingpong::store
