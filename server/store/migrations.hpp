// The schema's migrations (schema/NNNN_name.sql), compiled in: migrations()[i] has version i + 1.
#pragma once

#include <vector>

namespace pingpong::store {

struct Migration {
  int version;       // the NNNN of its file name
  const char* name;  // "0001_initial.sql"
  const char* sql;
};

const std::vector<Migration>& migrations();
// The same migrations in PostgreSQL's dialect (schema/postgresql/NNNN_name.sql, the same names).
const std::vector<Migration>& postgres_migrations();

}  // namespace pingpong::store
