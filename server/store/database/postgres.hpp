// The PostgreSQL backend of the database seam (connection.hpp), over libpqxx (issue 20). One
// libpq connection per Connection; statements are prepared on it once per SQL text (the store's
// `?` placeholders numbered $1, $2, … outside string literals) and run with text parameters,
// NULL for bind_null. Transactions are the SQL ones (BEGIN / COMMIT / ROLLBACK); a snapshot is
// REPEATABLE READ, READ ONLY. Internal to server/store.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "server/store/database/connection.hpp"

namespace pingpong::store::database {

// Connects to `url` (postgresql://user@host:port/dbname; the password from PGPASSWORD or
// ~/.pgpass, never in the URL: one there is refused). Error naming what failed, without the URL's
// secrets.
std::unique_ptr<Connection> open_postgres(const std::string& url);

// A connection of its own that LISTENs on one channel (PostgreSQL's LISTEN/NOTIFY): the
// notifications sent on it by any session, in the order they were committed.
class Listener {
 public:
  virtual ~Listener() = default;
  // The payloads that have arrived, oldest first, after waiting up to `timeout` for the first
  // (empty when none came). Error when the connection is lost (open a new Listener: what was
  // sent meanwhile is not delivered).
  virtual std::vector<std::string> wait(std::chrono::milliseconds timeout) = 0;
};

// LISTEN on `channel` (an SQL identifier: letters, digits, _) of the database at `url` (as
// open_postgres). Error naming what failed.
std::unique_ptr<Listener> listen_postgres(const std::string& url, const std::string& channel);

// What a connection uses unless its URL sets it (libpq's names): a connection attempt gives up
// after 5 s, and a network that stops answering is found dead within about 11 s when idle
// (keepalives) and 10 s with data unacknowledged (tcp_user_timeout), not after the system's
// minutes. PGCONNECT_TIMEOUT in the environment counts as setting connect_timeout.
inline constexpr std::pair<const char*, const char*> kConnectionDefaults[] = {
    {"connect_timeout", "5"},     {"keepalives", "1"},       {"keepalives_idle", "5"},
    {"keepalives_interval", "2"}, {"keepalives_count", "3"}, {"tcp_user_timeout", "10000"}};
// `url` (a postgresql:// URL, or libpq's key=value form) with kConnectionDefaults added for the
// parameters it does not set (to its query string, `?` or `&`); unchanged when libpq cannot
// parse it.
std::string with_connection_defaults(const std::string& url);

// How long a statement may go without an answer before a second connection checks that the
// database is reachable and may still run it (answer_watchdog.hpp, session_check.hpp): the
// tcp_user_timeout of `conninfo` (with_connection_defaults()'s), in ms; 0 (never) when it is 0 or
// absent. A path that stays up and goes silent (a proxy or a NAT in the way) acknowledges what is
// sent, so TCP's own timeouts never fire there: this one does, and the statement fails as a lost
// connection once the check cannot reach the database within its deadline (connect_timeout, at
// most this wait) or finds the session gone or idle.
std::chrono::milliseconds answer_wait(const std::string& conninfo);

// How long a session of the store's may stay idle inside a transaction before the server ends it
// (PostgreSQL's idle_in_transaction_session_timeout, set on each connection at open unless the
// server, the database, the role or the URL's `options` set it already: theirs is kept, 0
// included): 3 times answer_wait(conninfo), at least 5 s, at most INT_MAX ms (the setting's
// largest); 30 s when the wait is 0. The store never idles inside a transaction of its own (each
// is opened and committed in one go) but in two that turn the timeout off for themselves:
// migrate-db's copy, whose two sides wait on each other, and the stats' READ ONLY snapshot, which
// reads every strike between its statements. So a session found idle in one is one whose client
// gave up on it: its next statement was lost on a silent path and the watchdog freed it after the
// wait and a check (at most about twice the wait), or the client is gone. Ending it releases the
// row locks it holds, which the write replayed on a new connection waits for.
std::chrono::milliseconds idle_transaction_timeout(const std::string& conninfo);

// `sql` with each `?` outside a '…' literal or a "…" identifier replaced by $1, $2, …; `count`
// receives how many.
std::string numbered_placeholders(const std::string& sql, int* count);

}  // namespace pingpong::store::database
