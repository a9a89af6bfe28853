#include "server/cli/migrate_db.hpp"

#include <filesystem>
#include <ostream>

#include "server/store/store.hpp"

namespace pingpong::cli {

int run_migrate_db(const std::string& from, const std::string& to, std::ostream& out,
                   std::ostream& err) {
  namespace fs = std::filesystem;
  // A FROM file is never created: opening a store creates a missing one.
  if (!store::Store::is_url(from) && !fs::is_regular_file(from)) {
    err << "error: migrate-db: FROM: no such file: " << from << "\n";
    return 2;
  }
  if (!store::Store::is_url(to)) {
    const fs::path file(to);
    if (file.has_parent_path() && !fs::is_directory(file.parent_path())) {
      err << "error: migrate-db: TO: no such folder: " << file.parent_path().string() << "\n";
      return 2;
    }
  }
  std::unique_ptr<store::Store> source, target;
  store::StoreOptions options;
  options.sweep = false;  // the servers' to sweep
  try {
    source = store::Store::open_target(from, options);
  } catch (const std::exception& e) {
    err << "error: migrate-db: FROM: " << e.what() << "\n";
    return 1;
  }
  try {
    target = store::Store::open_target(to, options);
  } catch (const std::exception& e) {
    err << "error: migrate-db: TO: " << e.what() << "\n";
    return 1;
  }
  try {
    std::int64_t total = 0;
    for (const auto& [table, rows] : source->copy_history_into(*target)) {
      out << table << " " << rows << "\n";
      total += rows;
    }
    out << "copied " << total << " rows from " << source->path().string() << " into "
        << target->path().string() << "\n";
  } catch (const std::exception& e) {
    err << "error: migrate-db: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace pingpong::cli
