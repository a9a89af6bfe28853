// The SQLite backend of the database seam (connection.hpp), over SQLiteCpp. Internal to
// server/store.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "server/store/database/connection.hpp"

namespace pingpong::store::database {

enum class SqliteMode { kReadWrite, kReadOnly };

// Opens `file` (kReadWrite creates it) with a busy timeout; Error naming what failed.
std::unique_ptr<Connection> open_sqlite(const std::string& file, SqliteMode mode,
                                        std::chrono::milliseconds busy_timeout);

}  // namespace pingpong::store::database
