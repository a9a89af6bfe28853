// Moving a history from one store into another (issue 20, `pingpong migrate-db FROM TO`): every
// table the history is made of, row for row with its id, column for column as the target's schema
// names them, in one transaction on the target (all or nothing) from one snapshot of the source.
// Both stores are at this program's schema version (open_target migrated them), so the columns
// are the same in both dialects (postgres_schema_test checks it); values keep their type
// (integers, doubles to the last bit, text). PostgreSQL's identity sequences then continue
// after the largest id copied.
#include <cctype>
#include <string>
#include <utility>
#include <vector>

#include "server/store/store_impl.hpp"

namespace pingpong::store {

namespace {

// The history's tables, parents before children (the foreign keys). `servers` is not history.
constexpr const char* kTables[] = {
    "matches",          "games",      "rallies",           "strikes",       "match_events",
    "strategy_configs", "objectives", "training_sessions", "training_balls"};

enum class Kind { kInteger, kReal, kText };

struct ColumnInfo {
  std::string name;
  Kind kind;
};

Kind kind_of(std::string type) {
  for (auto& c : type) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (type.find("INT") != std::string::npos) return Kind::kInteger;
  if (type.find("REAL") != std::string::npos || type.find("DOUBLE") != std::string::npos ||
      type.find("FLOAT") != std::string::npos || type.find("NUMERIC") != std::string::npos) {
    return Kind::kReal;
  }
  return Kind::kText;
}

std::vector<ColumnInfo> columns_of(database::Connection& db, bool postgres,
                                   const std::string& table) {
  std::vector<ColumnInfo> out;
  if (postgres) {
    database::Statement q(db,
                          "SELECT column_name, data_type FROM information_schema.columns WHERE "
                          "table_schema = current_schema() AND table_name = ? ORDER BY "
                          "ordinal_position");
    q.bind(1, table);
    while (q.step()) out.push_back({q.column(0).as_text(), kind_of(q.column(1).as_text())});
  } else {
    database::Statement q(db, "SELECT name, type FROM pragma_table_info(?) ORDER BY cid");
    q.bind(1, table);
    while (q.step()) out.push_back({q.column(0).as_text(), kind_of(q.column(1).as_text())});
  }
  return out;
}

std::string joined(const std::vector<ColumnInfo>& columns, const std::string& each) {
  std::string out;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) out += ", ";
    out += each.empty() ? columns[i].name : each;
  }
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::int64_t>> Store::copy_history_into(Store& target) const {
  if (&target == this) throw StoreError("migrate-db: FROM and TO are the same store");
  target.flush();
  auto source = impl_->reader();
  database::Transaction snapshot(*source, database::Transaction::kSnapshot);
  // Each side idles in its transaction while the other reads or writes a whole table:
  // PostgreSQL's idle_in_transaction_session_timeout must not end either (no_idle_timeout).
  no_idle_timeout(*source, impl_->postgres_);
  std::vector<std::pair<std::string, std::int64_t>> copied;
  target.impl_->writer_.call([&](database::Connection& db) {
    const bool pg = target.impl_->postgres_;
    std::int64_t held = 0;
    for (const char* t : {"matches", "training_sessions", "strategy_configs", "objectives"}) {
      held += database::query_int(db, std::string("SELECT count(*) FROM ") + t);
    }
    if (held > 0) {
      throw StoreError(target.path().string() + ": already holds a history (" +
                       std::to_string(held) +
                       " matches, sessions and settings rows): migrate-db copies into an empty "
                       "database only");
    }
    database::Transaction tx(db);
    no_idle_timeout(db, pg);
    for (const char* table : kTables) {
      const auto columns = columns_of(db, pg, table);
      const auto from = columns_of(*source, impl_->postgres_, table);
      if (columns.empty() || columns.size() != from.size()) {
        throw StoreError(std::string("migrate-db: table ") + table +
                         " differs between the two stores' schemas");
      }
      database::Statement read(*source,
                               "SELECT " + joined(columns, "") + " FROM " + table + " ORDER BY 1");
      database::Statement write(db, std::string("INSERT INTO ") + table + " (" +
                                        joined(columns, "") + ") VALUES (" + joined(columns, "?") +
                                        ")");
      std::int64_t rows = 0;
      while (read.step()) {
        write.reset();
        write.clear_bindings();
        for (std::size_t i = 0; i < columns.size(); ++i) {
          const int c = static_cast<int>(i);
          const database::Column value = read.column(c);
          if (value.is_null()) {
            write.bind_null(c + 1);
          } else if (columns[i].kind == Kind::kInteger) {
            write.bind(c + 1, value.as_int64());
          } else if (columns[i].kind == Kind::kReal) {
            write.bind(c + 1, value.as_double());
          } else {
            write.bind(c + 1, value.as_text());
          }
        }
        write.exec();
        ++rows;
      }
      copied.emplace_back(table, rows);
      const bool has_id = columns.front().name == "id";
      if (pg && has_id) {  // the next id after the largest copied
        database::query_int(db, std::string("SELECT setval(pg_get_serial_sequence('") + table +
                                    "', 'id'), COALESCE(MAX(id), 0) + 1, false) FROM " + table);
      }
    }
    tx.commit();
  });
  return copied;
}

}  // namespace pingpong::store
