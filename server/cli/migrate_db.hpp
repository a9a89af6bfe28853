// `pingpong migrate-db FROM TO` (issue 20): a whole history copied from one store into another,
// empty one (a SQLite file into a PostgreSQL, or either way), ids kept (Store::copy_history_into).
#pragma once

#include <iosfwd>
#include <string>

namespace pingpong::cli {

// Prints each table's rows copied on `out`; errors ("error: migrate-db: …", naming FROM or TO)
// on `err`. 0 when copied, 1 when not (nothing is written into TO then), 2 for bad arguments.
int run_migrate_db(const std::string& from, const std::string& to, std::ostream& out,
                   std::ostream& err);

}  // namespace pingpong::cli
