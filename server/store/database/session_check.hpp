// The answer watchdog's check on PostgreSQL (issue 20; answer_watchdog.hpp): whether the sessions
// of watched connections may still be running a statement, asked on a second connection of its
// own with a deadline, and what it needs to know of a watched connection. Internal to
// server/store.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "server/store/database/answer_watchdog.hpp"

namespace pingpong::store::database {

// The SQL a connection runs on itself at open: its pid and its backend_start (as the check
// compares it), so that a pid reused by a later session is not taken for it.
extern const char* const kSessionQuery;

// For each of `sessions` of the server `conninfo` reaches (check_conninfo()'s), in order: false
// when the server could not be reached and asked within `budget` with not a byte from it (a
// connection that is not made, or made and never answered, in time: the path is silent), or when
// pg_stat_activity has no such session (its pid and backend_start, not the check's own) or shows
// it idle ('idle', 'idle in transaction', 'idle in transaction (aborted)') for more than 1 s (an
// answer just sent may still be on its way); true otherwise: a state this role may not see
// (NULL), 'disabled' (track_activities off), 'active' and the others. Throws CheckRefused
// (answer_watchdog.hpp), naming the database by host, port and name, when it reached no verdict:
// a connection refused (authentication, too many clients, a server or proxy that closes it: that
// tells nothing of the watched one by itself), a failed query, or a slow server: one that has
// answered the check's connection but not given the verdict within the budget (loaded, or
// waiting on a lock), given up to kSlowBudgetFactor times the budget first. Never longer than
// that (no name resolution with check_conninfo()'s hostaddr).
inline constexpr int kSlowBudgetFactor = 3;
std::vector<bool> sessions_may_run(const std::string& conninfo, std::chrono::milliseconds budget,
                                   const std::vector<Session>& sessions);

// `conninfo` (a URL or key=value) as key=value pointed at the server a connection of it reached:
// `host` and `port` (libpq's PQhost / PQport of that connection) instead of its lists, and that
// connection's `hostaddr` (peer_address(); empty: none, a Unix socket) instead of its own, so that
// the check looks no name up (libpq resolves no `host` given a `hostaddr`, and keeps `host` for
// TLS's verification and the password file); a list of hostaddr dropped (one is kept) when
// `hostaddr` is empty. Unchanged when libpq cannot parse it.
std::string check_conninfo(const std::string& conninfo, const char* host, const char* port,
                           const std::string& hostaddr);

// The numeric address (as libpq's hostaddr takes it) of the peer of TCP socket `fd`: the server
// a connection reached. Empty for another socket (a Unix one) or when it cannot be known.
std::string peer_address(int fd);

// A conninfo's connect_timeout in seconds, as libpq takes it (PGCONNECT_TIMEOUT when it sets
// none; at least 2 when set; 0: none).
int connect_timeout_of(const std::string& conninfo);

}  // namespace pingpong::store::database
