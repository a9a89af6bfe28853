// The PostgreSQL migrations (issue 20; schema/postgresql/): the same names and versions as
// schema/'s, each applies in order on an empty database of a throw-away PostgreSQL
// (tests/support/postgres_server.hpp), and after the last one every table has exactly the columns
// of the SQLite file's, in the same order, with the matching types (INTEGER / BIGINT, REAL /
// DOUBLE PRECISION, TEXT / TEXT) and nullability.
#include <gtest/gtest.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "server/store/database/postgres.hpp"
#include "server/store/migrations.hpp"
#include "server/store/store.hpp"
#include "tests/support/postgres_server.hpp"

namespace pingpong::store {
namespace {

struct ColumnInfo {
  std::string name, type;
  bool not_null = false;
  bool operator==(const ColumnInfo&) const = default;
};
using Tables = std::map<std::string, std::vector<ColumnInfo>>;

std::ostream& operator<<(std::ostream& os, const ColumnInfo& c) {
  return os << c.name << " " << c.type << (c.not_null ? " NOT NULL" : "");
}

TEST(PostgresSchema, HasTheSameMigrationsAsSqlite) {
  const auto& sqlite = migrations();
  const auto& postgres = postgres_migrations();
  ASSERT_EQ(postgres.size(), sqlite.size());
  for (std::size_t i = 0; i < sqlite.size(); ++i) {
    EXPECT_EQ(postgres[i].version, sqlite[i].version);
    EXPECT_STREQ(postgres[i].name, sqlite[i].name);
  }
}

// SQLite's tables after Store::open migrated a new file, in PostgreSQL's type names.
Tables sqlite_tables() {
  const auto dir = std::filesystem::temp_directory_path() / "pingpong_pg_schema_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto file = dir / "store.db";
  Store::open(file).reset();
  SQLite::Database db(file.string(), SQLite::OPEN_READONLY);
  Tables out;
  SQLite::Statement tables(db,
                           "SELECT name FROM sqlite_schema WHERE type = 'table' "
                           "AND name NOT LIKE 'sqlite_%' ORDER BY name");
  while (tables.executeStep()) {
    const std::string table = tables.getColumn(0).getString();
    SQLite::Statement cols(db,
                           "SELECT name, type, \"notnull\", pk FROM pragma_table_info(?) "
                           "ORDER BY cid");
    cols.bind(1, table);
    while (cols.executeStep()) {
      std::string type = cols.getColumn(1).getString();
      if (type == "INTEGER") type = "bigint";
      if (type == "REAL") type = "double precision";
      if (type == "TEXT") type = "text";
      // A primary key's column is NOT NULL in PostgreSQL whether or not it says so.
      const bool not_null = cols.getColumn(2).getInt() != 0 || cols.getColumn(3).getInt() != 0;
      out[table].push_back({cols.getColumn(0).getString(), type, not_null});
    }
  }
  std::filesystem::remove_all(dir);
  return out;
}

TEST(PostgresSchema, AppliesInOrderAndMatchesSqlitesTablesColumnForColumn) {
  pingpong::testing::PostgresServer server;
  if (!server.available()) GTEST_SKIP() << server.why_not();
  server.create_database("schema_test");
  auto db = database::open_postgres(server.url("schema_test"));
  for (const Migration& m : postgres_migrations()) {
    database::Transaction tx(*db);
    EXPECT_NO_THROW(db->exec(m.sql)) << m.name;
    tx.commit();
  }
  Tables postgres;
  database::Statement cols(*db,
                           "SELECT table_name, column_name, data_type, is_nullable "
                           "FROM information_schema.columns WHERE table_schema = 'public' "
                           "ORDER BY table_name, ordinal_position");
  while (cols.step()) {
    postgres[cols.column(0).as_text()].push_back(
        {cols.column(1).as_text(), cols.column(2).as_text(), cols.column(3).as_text() == "NO"});
  }
  const Tables sqlite = sqlite_tables();
  ASSERT_FALSE(sqlite.empty());
  EXPECT_EQ(postgres.size(), sqlite.size());
  for (const auto& [table, columns] : sqlite) {
    ASSERT_TRUE(postgres.count(table)) << "PostgreSQL has no table " << table;
    EXPECT_EQ(postgres.at(table), columns) << "table " << table;
  }
}

// The sweeps' marks (aborted_by, looked up by a sweep replayed in doubt) have a partial index in
// both dialects (schema/0010_swept_index.sql), of the marked rows only.
TEST(PostgresSchema, BothDialectsIndexTheSweepsMarksOfTheMarkedRowsOnly) {
  const auto dir = std::filesystem::temp_directory_path() / "pingpong_pg_schema_index_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto file = dir / "store.db";
  Store::open(file).reset();
  {
    SQLite::Database sqlite(file.string(), SQLite::OPEN_READONLY);
    SQLite::Statement q(sqlite,
                        "SELECT count(*) FROM sqlite_schema WHERE type = 'index' AND name IN "
                        "('matches_by_sweep', 'training_sessions_by_sweep') AND sql LIKE "
                        "'%(aborted_by)%WHERE aborted_by IS NOT NULL'");
    ASSERT_TRUE(q.executeStep());
    EXPECT_EQ(q.getColumn(0).getInt(), 2) << "SQLite";
  }
  std::filesystem::remove_all(dir);

  pingpong::testing::PostgresServer server;
  if (!server.available()) GTEST_SKIP() << server.why_not();
  server.create_database("schema_index_test");
  auto db = database::open_postgres(server.url("schema_index_test"));
  for (const Migration& m : postgres_migrations()) {
    database::Transaction tx(*db);
    db->exec(m.sql);
    tx.commit();
  }
  EXPECT_EQ(database::query_int(*db,
                                "SELECT count(*) FROM pg_indexes WHERE indexname IN "
                                "('matches_by_sweep', 'training_sessions_by_sweep') AND indexdef "
                                "LIKE '%(aborted_by) WHERE (aborted_by IS NOT NULL)'"),
            2)
      << "PostgreSQL";
}

}  // namespace
}  // namespace pingpong::store
