// The answer watchdog's check on PostgreSQL (server/store/database/session_check.hpp, issue 20)
// against the throw-away server (tests/support/postgres_server.hpp): which sessions may still be
// running a statement. Running (tracked or not) or idle for less than 1 s: may run; idle for
// longer, gone, or the same pid with another backend_start (a reused pid): not running. A server
// behind a silent path is unreachable within the budget; one that refuses reaches no verdict
// (CheckRefused, naming the database); a slow one (answering, its verdict held up on a lock) is
// given longer and then reaches no verdict either. The check looks no name up. Each test waits for
// the states it needs by asking pg_stat_activity, never by sleeping.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "server/store/database/connection.hpp"
#include "server/store/database/postgres.hpp"
#include "server/store/database/session_check.hpp"
#include "tests/support/blackhole_proxy.hpp"
#include "tests/support/postgres_server.hpp"

namespace pingpong::store::database {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

constexpr milliseconds kBudget{2000};

// A statement running on `busy` (session `pid`) until the end of the scope, which cancels it on
// `control`.
class Busy {
 public:
  Busy(Connection& busy, Connection& control, int pid) : control_(control), pid_(pid) {
    running_ = std::async(std::launch::async, [&busy] {
      try {
        busy.exec("SELECT pg_sleep(60)");
      } catch (const std::exception&) {  // cancelled
      }
    });
  }
  ~Busy() {
    control_.exec("SELECT pg_cancel_backend(" + std::to_string(pid_) + ")");
    running_.get();
  }
  Busy(const Busy&) = delete;
  Busy& operator=(const Busy&) = delete;

 private:
  Connection& control_;
  int pid_;
  std::future<void> running_;
};

// Holds up the check's query on `locker` until its ROLLBACK: an ACCESS EXCLUSIVE lock on the view
// pg_stat_activity alone (an ALTER VIEW of that system view, for the test's superuser, rolled
// back), which the query waits for. Not LOCK TABLE: on a view it locks the view's tables too,
// pg_authid among them, and a new session's authentication would wait on that, never answering.
void hold_up_the_check(Connection& locker) {
  locker.exec("SET allow_system_table_mods = on");
  locker.exec("BEGIN");
  locker.exec("ALTER VIEW pg_catalog.pg_stat_activity SET (security_barrier = false)");
}

class PostgresSessionCheck : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = std::make_unique<pingpong::testing::PostgresServer>(); }
  static void TearDownTestSuite() { server_.reset(); }
  void SetUp() override {
    ASSERT_NE(server_, nullptr) << "the throw-away PostgreSQL could not be set up";
    ASSERT_TRUE(server_->available()) << server_->why_not();
  }
  // A connection's session as it says it is (kSessionQuery).
  static Session session_of(Connection& c) {
    Statement q(c, kSessionQuery);
    Session s;
    if (q.step()) {
      s.pid = static_cast<int>(q.column(0).as_int64());
      s.backend_start = q.column(1).as_text();
    }
    return s;
  }
  static std::vector<bool> check(const std::vector<Session>& sessions) {
    return sessions_may_run(server_->url(), kBudget, sessions);
  }
  // Whether `count` (a query of one count) comes to more than 0 within 10 s, asked on `c` every
  // 10 ms.
  static bool eventually(Connection& c, const std::string& count) {
    const auto give_up = Clock::now() + seconds(10);
    for (;;) {
      Statement q(c, count);
      if (q.step() && q.column(0).as_int64() > 0) return true;
      if (Clock::now() > give_up) return false;
      std::this_thread::sleep_for(milliseconds(10));
    }
  }
  // pg_stat_activity's count of session `pid` in a state: `where`, on the server's clock.
  static std::string activity(int pid, const std::string& where) {
    return "SELECT count(*) FROM pg_stat_activity WHERE pid = " + std::to_string(pid) + " AND " +
           where;
  }
  static constexpr const char* kActive = "state = 'active'";
  static constexpr const char* kIdleOverASecond =
      "state = 'idle' AND state_change < clock_timestamp() - interval '1 second'";
  // The slow server of the two tests below: a session running a statement (slow_session_, on
  // busy_), and the check's query held up on locker_ until its ROLLBACK.
  void hold_up_a_busy_sessions_check() {
    control_ = open_postgres(server_->url());
    busy_ = open_postgres(server_->url());
    locker_ = open_postgres(server_->url());
    slow_session_ = session_of(*busy_);
    sleeping_ = std::make_unique<Busy>(*busy_, *control_, slow_session_.pid);
    ASSERT_TRUE(eventually(*control_, activity(slow_session_.pid, kActive)));
    hold_up_the_check(*locker_);
  }
  static std::unique_ptr<pingpong::testing::PostgresServer> server_;
  // hold_up_a_busy_sessions_check()'s, in this order: the statement is cancelled (on control_)
  // before its connections close.
  std::unique_ptr<Connection> control_, busy_, locker_;
  Session slow_session_;
  std::unique_ptr<Busy> sleeping_;
};
std::unique_ptr<pingpong::testing::PostgresServer> PostgresSessionCheck::server_;

// A TCP connection to `port` on `host` by its name (getaddrinfo, each address in turn); -1 when
// none is made.
int connect_by_name(const std::string& host, const std::string& port) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (::getaddrinfo(host.c_str(), port.c_str(), &hints, &found) != 0) return -1;
  int fd = -1;
  for (const addrinfo* a = found; a != nullptr && fd < 0; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd >= 0 && ::connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
      ::close(fd);
      fd = -1;
    }
  }
  ::freeaddrinfo(found);
  return fd;
}

TEST_F(PostgresSessionCheck, ASessionRunningAStatementMayRunAndAnIdleOneDoesNot) {
  auto control = open_postgres(server_->url());
  auto busy = open_postgres(server_->url());
  auto idle = open_postgres(server_->url());
  const Session b = session_of(*busy), i = session_of(*idle);
  ASSERT_NE(b.pid, 0);
  ASSERT_FALSE(b.backend_start.empty());
  const Busy sleeping(*busy, *control, b.pid);
  ASSERT_TRUE(eventually(*control, activity(b.pid, kActive)));
  ASSERT_TRUE(eventually(*control, activity(i.pid, kIdleOverASecond)));
  EXPECT_EQ(check({b, i}), (std::vector<bool>{true, false}));
}

// Review finding 3: a statement that has just ended shows idle while its answer may still be on
// the way: not counted as not running within 1 s of its end. The check's query must run within
// 1 s of `SELECT 1`'s end: a try whose check took longer than 500 ms (a loaded machine) proves
// nothing and is made again.
TEST_F(PostgresSessionCheck, ASessionIdleForLessThanASecondMayRun) {
  auto c = open_postgres(server_->url());
  const Session s = session_of(*c);
  bool timely = false;
  for (int attempt = 0; attempt < 20 && !timely; ++attempt) {
    c->exec("SELECT 1");
    const auto ended = Clock::now();
    const std::vector<bool> may = check({s});
    if (Clock::now() - ended > milliseconds(500)) continue;
    timely = true;
    EXPECT_EQ(may, std::vector<bool>{true});
  }
  ASSERT_TRUE(timely) << "no check within 500 ms of the statement's end in 20 tries";
  auto control = open_postgres(server_->url());
  ASSERT_TRUE(eventually(*control, activity(s.pid, kIdleOverASecond)));
  EXPECT_EQ(check({s}), std::vector<bool>{false});
}

// Review finding 2: with track_activities off the state is 'disabled': that says nothing.
TEST_F(PostgresSessionCheck, ASessionThatIsNotTrackedMayRun) {
  auto c = open_postgres(server_->url());
  const Session s = session_of(*c);
  c->exec("SET track_activities = off");  // the test's role is a superuser
  // Its state 'disabled' once the SET has ended: no more to wait for (it has no idle time).
  auto control = open_postgres(server_->url());
  ASSERT_TRUE(eventually(*control, activity(s.pid, "state = 'disabled'")));
  EXPECT_EQ(check({s}), std::vector<bool>{true});
}

// Review finding 4: the pid alone may be another session's (reused): the backend_start tells.
TEST_F(PostgresSessionCheck, ASessionIsItsPidAndItsBackendStart) {
  auto control = open_postgres(server_->url());
  auto c = open_postgres(server_->url());
  const Session s = session_of(*c);
  const Busy sleeping(*c, *control, s.pid);
  ASSERT_TRUE(eventually(*control, activity(s.pid, kActive)));
  Session reused = s;
  reused.backend_start = "2000-01-01 00:00:00.000000";
  Session pid_only = s;
  pid_only.backend_start.clear();
  Session gone;
  gone.pid = 999999;
  EXPECT_EQ(check({s, reused, pid_only, gone}), (std::vector<bool>{true, false, true, false}));
}

// Issue 20: the check, and the session's query of itself, name the catalog's objects with their
// schema: a search_path (here the role's) that puts before pg_catalog a schema with a
// pg_stat_activity of its own (showing no session) and a pg_backend_pid() (saying 0) misleads
// neither. Unqualified, the session would not find itself, and the check would take its running
// statement for a gone one.
TEST_F(PostgresSessionCheck, ASearchPathThatShadowsTheCatalogDoesNotMisleadTheCheck) {
  auto control = open_postgres(server_->url());
  // Dropped first: the throw-away server outlives one run under --gtest_repeat.
  control->exec("DROP SCHEMA IF EXISTS shadow CASCADE");
  control->exec("DROP ROLE IF EXISTS shadowed");
  control->exec("CREATE SCHEMA shadow");
  control->exec(
      "CREATE VIEW shadow.pg_stat_activity AS SELECT * FROM pg_catalog.pg_stat_activity "
      "WHERE false");
  control->exec(
      "CREATE FUNCTION shadow.pg_backend_pid() RETURNS integer LANGUAGE sql AS 'SELECT 0'");
  control->exec("CREATE ROLE shadowed LOGIN SUPERUSER");  // sees every session's state
  control->exec("ALTER ROLE shadowed SET search_path = shadow, pg_catalog");
  std::string url = server_->url();
  url.replace(url.find("pingpong@"), 9, "shadowed@");
  auto c = open_postgres(url);
  {
    Statement q(*c, "SHOW search_path");
    ASSERT_TRUE(q.step());
    ASSERT_EQ(q.column(0).as_text(), "shadow, pg_catalog")
        << "the role's search_path not in effect";
  }
  // The session as the test's own role sees it (no search_path of its own).
  Session seen;
  {
    Statement q(*control,
                "SELECT pid, to_char(backend_start AT TIME ZONE 'UTC', "
                "'YYYY-MM-DD HH24:MI:SS.US') FROM pg_stat_activity WHERE usename = 'shadowed'");
    ASSERT_TRUE(q.step());
    seen.pid = static_cast<int>(q.column(0).as_int64());
    seen.backend_start = q.column(1).as_text();
  }
  const Session s = session_of(*c);
  EXPECT_EQ(s.pid, seen.pid) << "the session's query of itself read the shadowing objects";
  EXPECT_EQ(s.backend_start, seen.backend_start);
  const Busy sleeping(*c, *control, seen.pid);
  ASSERT_TRUE(eventually(*control, activity(seen.pid, kActive)));
  EXPECT_EQ(sessions_may_run(url, kBudget, {seen}), std::vector<bool>{true})
      << "the check read the shadowing pg_stat_activity";
}

// Review finding 1: a check on a silent path gives up within its budget (the connection is
// accepted and never answered), and says unreachable.
TEST_F(PostgresSessionCheck, ACheckOnASilentPathGivesUpWithinItsBudget) {
  auto c = open_postgres(server_->url());
  const Session s = session_of(*c);
  pingpong::testing::BlackholeProxy proxy(server_->socket_path());
  proxy.blackhole(true);
  const std::string through = "host=127.0.0.1 port=" + std::to_string(proxy.port()) +
                              " user=pingpong dbname=postgres connect_timeout=0";
  const auto start = Clock::now();
  auto done = std::async(std::launch::async,
                         [&] { return sessions_may_run(through, milliseconds(1000), {s}); });
  const bool ended = done.wait_for(seconds(5)) == std::future_status::ready;
  proxy.blackhole(false);  // so that a check that hangs ends
  EXPECT_TRUE(ended) << "the check outlasted its budget by seconds";
  EXPECT_EQ(done.get(), std::vector<bool>{false});
  EXPECT_GE(Clock::now() - start, milliseconds(1000));
  EXPECT_GT(proxy.accepted(), 0) << "the check never reached the proxy";
}

// A refused check (a port bound, not listening: the connection is reset) reaches no verdict:
// CheckRefused, at once (not taken for a silent path), naming the database, never the password.
TEST_F(PostgresSessionCheck, ARefusedCheckThrowsNamingTheDatabase) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n), 0);
  const std::string port = std::to_string(ntohs(a.sin_port));
  const std::string refused =
      "host=127.0.0.1 port=" + port + " user=pingpong dbname=games password=s3cr3tpw";
  const auto start = Clock::now();
  std::string what;
  try {
    sessions_may_run(refused, kBudget, {Session{4242, ""}});
    ADD_FAILURE() << "a refused check gave a verdict";
  } catch (const CheckRefused& e) {
    what = e.what();
  }
  EXPECT_LT(Clock::now() - start, kBudget) << "a refusal taken as a silent path";
  EXPECT_NE(what.find("127.0.0.1:" + port + "/games"), std::string::npos) << what;
  EXPECT_EQ(what.find("s3cr3tpw"), std::string::npos) << what;
  ::close(fd);
}

// A server that refuses the session once the connection is made (here a database that does not
// exist, as a failed authentication or too many clients would) reaches no verdict either.
TEST_F(PostgresSessionCheck, ACheckTheServerRefusesThrows) {
  const std::string missing = server_->url("no_such_database");
  EXPECT_THROW(sessions_may_run(missing, kBudget, {Session{4242, ""}}), CheckRefused) << missing;
}

// Issue 20's review: a server that answers the check's connection but does not give the verdict
// within the budget (here the check waits on a lock on pg_stat_activity, as it might on a loaded
// server) is slow, not behind a silent path: taken for one, it would free a statement the server
// is running. It is given kSlowBudgetFactor times the budget, then reaches no verdict.
TEST_F(PostgresSessionCheck, ASlowServerIsNotTakenForASilentPath) {
  ASSERT_NO_FATAL_FAILURE(hold_up_a_busy_sessions_check());
  std::string what;
  try {
    // A budget of 1 s: the server's first byte (AuthenticationOk) within it even when loaded.
    const std::vector<bool> verdict =
        sessions_may_run(server_->url(), milliseconds(1000), {slow_session_});
    ADD_FAILURE() << "a check held up on a lock gave a verdict: " << verdict[0];
  } catch (const CheckRefused& e) {
    what = e.what();
  }
  locker_->exec("ROLLBACK");
  EXPECT_NE(what.find("slow: the server answered the check's connection but gave no verdict"),
            std::string::npos)
      << what;
}

// ... and a slow server's verdict that comes after the budget, within the longer one, counts.
TEST_F(PostgresSessionCheck, ASlowServersVerdictPastTheBudgetCounts) {
  ASSERT_NO_FATAL_FAILURE(hold_up_a_busy_sessions_check());
  // Released half a second past the budget: 3.5 s before the longer one (3 times) runs out.
  constexpr milliseconds kShort{2000};
  const auto start = Clock::now();
  auto done = std::async(std::launch::async,
                         [&] { return sessions_may_run(server_->url(), kShort, {slow_session_}); });
  // The budget out, and more: a check that gave up then would have returned by now.
  const bool early =
      done.wait_until(start + kShort + milliseconds(500)) == std::future_status::ready;
  locker_->exec("ROLLBACK");
  EXPECT_FALSE(early) << "the check gave up at its budget on a server that answered it";
  std::vector<bool> verdict;
  EXPECT_NO_THROW(verdict = done.get());
  EXPECT_EQ(verdict, std::vector<bool>{true});
}

// Issue 20's review: the check looks no name up (a lookup the budget would not bound). The
// watched connection reached its server by name; the check's conninfo has the address it reached
// as hostaddr, and a check by it reaches that server even when the name resolves to nothing.
TEST_F(PostgresSessionCheck, TheCheckGoesToTheAddressTheWatchedConnectionReached) {
  pingpong::testing::BlackholeProxy proxy(server_->socket_path());  // forwarding
  const std::string port = std::to_string(proxy.port());
  const int fd = connect_by_name("localhost", port);
  ASSERT_GE(fd, 0) << "localhost:" << port;
  const std::string address = peer_address(fd);
  ::close(fd);
  EXPECT_EQ(address, "127.0.0.1");
  const std::string by_name = "postgresql://pingpong@localhost:" + port + "/postgres";
  const std::string checked = check_conninfo(by_name, "localhost", port.c_str(), address);
  EXPECT_NE(checked.find("host='localhost'"), std::string::npos) << checked;
  EXPECT_NE(checked.find("hostaddr='127.0.0.1'"), std::string::npos) << checked;
  auto control = open_postgres(server_->url());
  auto c = open_postgres(server_->url());
  const Session s = session_of(*c);
  const Busy sleeping(*c, *control, s.pid);
  ASSERT_TRUE(eventually(*control, activity(s.pid, kActive)));
  const std::string nowhere =
      "host=no-such-host.invalid port=" + port + " user=pingpong dbname=postgres";
  const std::string unresolved =
      check_conninfo(nowhere, "no-such-host.invalid", port.c_str(), address);
  EXPECT_EQ(sessions_may_run(unresolved, kBudget, {s}), std::vector<bool>{true}) << unresolved;
}

// The address reached replaces the conninfo's own hostaddr (a list of them included); a
// connection over a Unix socket has none to carry, and the conninfo keeps its host alone.
TEST(SessionCheckConninfo, TheAddressReachedIsTheHostaddr) {
  EXPECT_EQ(check_conninfo("host=db,db2 hostaddr=10.0.0.1,10.0.0.2 dbname=games", "db", "5432",
                           "192.0.2.7"),
            "dbname='games' host='db' port='5432' hostaddr='192.0.2.7'");
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds), 0);
  EXPECT_EQ(peer_address(fds[0]), "");
  ::close(fds[0]);
  ::close(fds[1]);
  EXPECT_EQ(check_conninfo("host=/tmp port=5432 dbname=games", "/tmp", "5432", ""),
            "dbname='games' host='/tmp' port='5432'");
}

}  // namespace
}  // namespace pingpong::store::database
