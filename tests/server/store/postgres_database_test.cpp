// The PostgreSQL backend of the store's database seam (issue 20; server/store/database/): the
// placeholders' numbering, the password kept out of URLs, and, against a throw-away PostgreSQL
// (tests/support/postgres_server.hpp), what the store relies on from a backend: typed binds and
// NULLs round trip, INSERT … RETURNING id, a cached statement run again, a transaction rolled back
// by its scope, a snapshot, and errors that name the server's reason.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "server/store/database/postgres.hpp"
#include "server/store/store.hpp"
#include "tests/support/postgres_server.hpp"

namespace pingpong::store::database {
namespace {

TEST(PostgresPlaceholders, AreNumberedOutsideLiteralsAndQuotedNames) {
  int n = 0;
  EXPECT_EQ(
      numbered_placeholders("SELECT ?, '?', \"a?\", ? FROM t WHERE x = 'it''s ?' AND y = ?", &n),
      "SELECT $1, '?', \"a?\", $2 FROM t WHERE x = 'it''s ?' AND y = $3");
  EXPECT_EQ(n, 3);
  EXPECT_EQ(numbered_placeholders("VALUES ('running', ?)", &n), "VALUES ('running', $1)");
  EXPECT_EQ(n, 1);
}

TEST(PostgresUrl, IsRecognisedAndAPasswordInItIsRefused) {
  EXPECT_TRUE(Store::is_url("postgresql://u@h/db"));
  EXPECT_TRUE(Store::is_url("postgres://h/db"));
  EXPECT_FALSE(Store::is_url("history.db"));
  EXPECT_FALSE(Store::is_url("/var/lib/postgresql://x"));
  for (const std::string url : {"postgresql://coach:hunter2@127.0.0.1:1/db",
                                "postgresql://coach@127.0.0.1:1/db?password=hunter2",
                                "postgres://127.0.0.1:1/db?sslmode=disable&password=hunter2"}) {
    try {
      open_postgres(url);
      FAIL() << "a password in the URL was accepted: " << url;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find("hunter2"), std::string::npos) << what;
      EXPECT_NE(what.find("PGPASSWORD"), std::string::npos) << what;
    }
  }
  // An @ in the query is not a password: refused for the connection, not for holding one.
  try {
    open_postgres("postgresql://127.0.0.1:1/db?application_name=a@b");
    FAIL() << "connected to port 1";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find("PGPASSWORD"), std::string::npos) << e.what();
  }
}

// A connection gives up connecting after 5 s and finds a dead network within seconds, unless the
// URL says otherwise: the defaults go to the URL's query (its own `?…` kept), one a parameter
// the URL does not set.
TEST(PostgresUrl, GetsConnectAndKeepaliveTimeoutsUnlessItSetsThem) {
  // The parameter's values in the URL's query (or the key=value words), in order.
  const auto values = [](const std::string& url, const std::string& key) {
    const bool uri = url.rfind("postgresql://", 0) == 0;
    const std::size_t q = url.find('?');
    std::string rest = uri ? (q == std::string::npos ? "" : url.substr(q + 1)) : url;
    std::vector<std::string> found;
    std::size_t at = 0;
    while (at <= rest.size()) {
      std::size_t end = rest.find(uri ? '&' : ' ', at);
      if (end == std::string::npos) end = rest.size();
      const std::string item = rest.substr(at, end - at);
      if (item.rfind(key + "=", 0) == 0) found.push_back(item.substr(key.size() + 1));
      at = end + 1;
    }
    return found;
  };
  const auto value = [&](const std::string& url, const std::string& key) {
    const auto v = values(url, key);
    return v.size() == 1 ? v[0] : "found " + std::to_string(v.size()) + " times";
  };
  const std::string plain = with_connection_defaults("postgresql://coach@db.example:5432/pp");
  EXPECT_EQ(plain.rfind("postgresql://coach@db.example:5432/pp?", 0), 0u) << plain;
  for (const auto& [key, want] : kConnectionDefaults) {
    EXPECT_EQ(value(plain, key), want) << key << " in " << plain;
  }
  EXPECT_EQ(value(plain, "connect_timeout"), "5");
  EXPECT_EQ(value(plain, "keepalives"), "1");
  EXPECT_EQ(value(plain, "tcp_user_timeout"), "10000");

  const std::string own = with_connection_defaults(
      "postgresql:///pp?host=/run/postgresql&keepalives_idle=30&connect_timeout=2");
  EXPECT_EQ(value(own, "host"), "/run/postgresql") << own;
  EXPECT_EQ(value(own, "keepalives_idle"), "30") << own;
  EXPECT_EQ(value(own, "connect_timeout"), "2") << own;
  EXPECT_EQ(value(own, "keepalives_count"), "3") << own;
  EXPECT_EQ(value(own, "tcp_user_timeout"), "10000") << own;

  const std::string words = with_connection_defaults("host=/tmp dbname=pp tcp_user_timeout=500");
  EXPECT_EQ(value(words, "dbname"), "pp") << words;
  EXPECT_EQ(value(words, "tcp_user_timeout"), "500") << words;
  EXPECT_EQ(value(words, "keepalives_interval"), "2") << words;
  EXPECT_EQ(with_connection_defaults("postgresql://[bad"), "postgresql://[bad");
}

// The answer deadline (the watchdog, postgres_network_test) is the URL's tcp_user_timeout.
TEST(PostgresUrl, AStatementsAnswerIsWaitedForAsLongAsTheTcpUserTimeout) {
  using std::chrono::milliseconds;
  EXPECT_EQ(answer_wait(with_connection_defaults("postgresql://coach@db.example/pp")),
            milliseconds(10000));
  EXPECT_EQ(answer_wait("postgresql://coach@db.example/pp?tcp_user_timeout=3000"),
            milliseconds(3000));
  EXPECT_EQ(answer_wait("postgresql://coach@db.example/pp?tcp_user_timeout=0"), milliseconds(0))
      << "0 turns the check off";
  EXPECT_EQ(answer_wait("host=/tmp dbname=pp"), milliseconds(0)) << "none set: no check";
  EXPECT_EQ(answer_wait("postgresql://[bad"), milliseconds(0));
}

class PostgresDatabase : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = std::make_unique<pingpong::testing::PostgresServer>(); }
  static void TearDownTestSuite() { server_.reset(); }
  void SetUp() override {
    ASSERT_NE(server_, nullptr) << "the throw-away PostgreSQL could not be set up";
    if (!server_->available()) GTEST_SKIP() << server_->why_not();
    db_ = open_postgres(server_->url());
    db_->exec("DROP TABLE IF EXISTS t");
    db_->exec("CREATE TABLE t (id BIGSERIAL PRIMARY KEY, n BIGINT, x DOUBLE PRECISION, s TEXT)");
  }
  static std::unique_ptr<pingpong::testing::PostgresServer> server_;
  std::unique_ptr<Connection> db_;
};
std::unique_ptr<pingpong::testing::PostgresServer> PostgresDatabase::server_;

TEST_F(PostgresDatabase, TypedValuesAndNullsRoundTripAndInsertsReturnTheirId) {
  Statement ins(*db_, "INSERT INTO t (n, x, s) VALUES (?, ?, ?) RETURNING id");
  ins.bind(1, std::int64_t{-9007199254740993});
  ins.bind(2, 0.1 + 0.2);
  ins.bind(3, std::string("it's ünïcode ?"));
  ASSERT_TRUE(ins.step());
  const std::int64_t first = ins.column(0).as_int64();
  // The same statement again (the writer's cache does this): reset, new bindings.
  ins.reset();
  ins.clear_bindings();
  ins.bind(1, 7);
  ins.bind(2, std::numeric_limits<double>::infinity());
  ins.bind_null(3);
  ASSERT_TRUE(ins.step());
  EXPECT_EQ(ins.column(0).as_int64(), first + 1);

  Statement q(*db_, "SELECT n, x, s FROM t WHERE id >= ? ORDER BY id");
  q.bind(1, first);
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column(0).as_int64(), -9007199254740993);
  EXPECT_EQ(q.column(1).as_double(), 0.1 + 0.2);  // bit for bit: shortest round-trip text
  EXPECT_EQ(q.column(2).as_text(), "it's ünïcode ?");
  EXPECT_FALSE(q.column(2).is_null());
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column(0).as_int(), 7);
  EXPECT_EQ(q.column(1).as_double(), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(q.column(2).is_null());
  EXPECT_EQ(q.column(2).as_text(), "");  // NULL reads as SQLite's: empty, 0
  EXPECT_FALSE(q.step());
  EXPECT_EQ(query_int(*db_, "SELECT count(*) FROM t"), 2);
}

TEST_F(PostgresDatabase, ATransactionLeftUncommittedRollsBackAndACommittedOneStays) {
  {
    Transaction tx(*db_);
    Statement(*db_, "INSERT INTO t (n) VALUES (1)").exec();
  }
  EXPECT_EQ(query_int(*db_, "SELECT count(*) FROM t"), 0);
  {
    Transaction tx(*db_);
    Statement ins(*db_, "INSERT INTO t (n) VALUES (?)");
    ins.bind(1, 2);
    EXPECT_EQ(ins.exec(), 1);
    tx.commit();
  }
  EXPECT_EQ(query_int(*db_, "SELECT count(*) FROM t"), 1);
  // A snapshot reads, and refuses to write.
  Transaction snapshot(*db_, Transaction::kSnapshot);
  EXPECT_EQ(query_int(*db_, "SELECT sum(n) FROM t"), 2);
  EXPECT_THROW(Statement(*db_, "INSERT INTO t (n) VALUES (3)").exec(), Error);
}

TEST_F(PostgresDatabase, ErrorsNameTheServersReason) {
  try {
    Statement(*db_, "SELECT nope FROM t").step();
    FAIL() << "a bad column was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos) << e.what();
  }
  Statement ins(*db_, "INSERT INTO t (n) VALUES (?)");
  EXPECT_THROW(ins.bind(2, 1), Error);  // one parameter only
  try {
    open_postgres(server_->url("no_such_database"));
    FAIL() << "a missing database was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_database"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pingpong::store::database
