// The PostgreSQL backend of the database seam (connection.hpp), over libpqxx (issue 20). One
// libpq connection per Connection; statements are prepared on it once per SQL text (the store's
// `?` placeholders numbered $1, $2, … outside string literals) and run with text parameters,
// NULL for bind_null. Transactions are the SQL ones (BEGIN / COMMIT / ROLLBACK); a snapshot is
// REPEATABLE READ, READ ONLY. Internal to server/store.
#pragma once

#include <memory>
#include <string>

#include "server/store/database/connection.hpp"

namespace pingpong::store::database {

// Connects to `url` (postgresql://user@host:port/dbname; the password from PGPASSWORD or
// ~/.pgpass, never in the URL: one there is refused). Error naming what failed, without the URL's
// secrets.
std::unique_ptr<Connection> open_postgres(const std::string& url);

// `sql` with each `?` outside a '…' literal or a "…" identifier replaced by $1, $2, …; `count`
// receives how many.
std::string numbered_placeholders(const std::string& sql, int* count);

}  // namespace pingpong::store::database
