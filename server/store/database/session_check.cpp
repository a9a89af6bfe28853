#include "server/store/database/session_check.hpp"

#include <libpq-fe.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <string>
#include <string_view>

namespace pingpong::store::database {

// Every catalog object schema-qualified, here and in kCheck: pg_catalog comes first in name
// lookup only when search_path does not name it, so a role's or a URL's search_path that puts a
// schema before it (`ALTER ROLE … SET search_path = monitoring, pg_catalog`) would otherwise have
// its own pg_stat_activity (a wrapper view, say) or functions read instead, and a running
// statement taken for a gone one. The operators (=, <>, >, -, IN) are left bare: shadowing those
// takes an operator of the very same argument types, created on purpose.
const char* const kSessionQuery =
    "SELECT pg_catalog.pg_backend_pid(), pg_catalog.to_char(backend_start AT TIME ZONE 'UTC', "
    "'YYYY-MM-DD HH24:MI:SS.US') FROM pg_catalog.pg_stat_activity "
    "WHERE pid = pg_catalog.pg_backend_pid()";

namespace {

using Clock = std::chrono::steady_clock;

// The sessions of $1 (pids) and $2 (their backend_start, '' for any) that may still run a
// statement: their ordinals, from 1. A session whose backend_start this role may not see
// (NULL) is taken by its pid; its state is NULL too: it may run. ROWS FROM: a two-array unnest()
// is that shorthand only unqualified.
constexpr const char* kCheck =
    "SELECT w.ord FROM ROWS FROM (pg_catalog.unnest($1::pg_catalog.int4[]), "
    "pg_catalog.unnest($2::pg_catalog.text[])) WITH ORDINALITY AS w(pid, start, ord) "
    "WHERE EXISTS (SELECT 1 FROM pg_catalog.pg_stat_activity a WHERE a.pid = w.pid "
    "AND a.pid <> pg_catalog.pg_backend_pid() AND (w.start = '' OR a.backend_start IS NULL OR "
    "pg_catalog.to_char(a.backend_start AT TIME ZONE 'UTC', 'YYYY-MM-DD HH24:MI:SS.US') = w.start) "
    "AND (a.state IS NULL OR a.state NOT IN ('idle', 'idle in transaction', "
    "'idle in transaction (aborted)') OR a.state_change IS NULL "
    "OR a.state_change > pg_catalog.clock_timestamp() - interval '1 second'))";

// Waits until `fd` is ready for `events`, or `deadline`: false then.
bool ready(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    // Rounded up: a deadline less than 1 ms away is still waited for, not taken as past.
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return false;
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, INT_MAX)));
    if (r > 0 || (r < 0 && errno != EINTR)) return true;  // libpq says what an error was
  }
}

// Whether the other end of `fd` has sent bytes not read yet: the server has spoken.
bool has_input(int fd) {
  int n = 0;
  return ::ioctl(fd, FIONREAD, &n) == 0 && n > 0;
}

struct Finished {
  PGconn* c;
  ~Finished() { PQfinish(c); }
};

// The database `c` is for, as a log may name it: host, port and database name (never the
// password).
std::string named(PGconn* c) {
  const auto text = [](const char* v) { return v == nullptr ? std::string() : std::string(v); };
  return text(PQhost(c)) + ":" + text(PQport(c)) + "/" + text(PQdb(c));
}

// The check on `c` reached no verdict: CheckRefused naming its database, with libpq's reason.
[[noreturn]] void refused(PGconn* c, const std::string& what, const char* why) {
  std::string reason = why == nullptr ? std::string() : std::string(why);
  while (!reason.empty() && (reason.back() == '\n' || reason.back() == ' ')) reason.pop_back();
  for (char& ch : reason) {
    if (ch == '\n') ch = ' ';
  }
  throw CheckRefused("the database " + named(c) + ": " + what + (reason.empty() ? "" : ": ") +
                     reason);
}

std::string quoted(const std::string& value) {
  std::string out = "'";
  for (const char ch : value) {
    if (ch == '\'' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "'";
}

}  // namespace

std::vector<bool> sessions_may_run(const std::string& conninfo, std::chrono::milliseconds budget,
                                   const std::vector<Session>& sessions) {
  const auto start = Clock::now();
  auto deadline = start + budget;
  const std::vector<bool> unreachable(sessions.size(), false);
  if (sessions.empty()) return {};
  PGconn* c = PQconnectStart(conninfo.c_str());
  if (c == nullptr) throw CheckRefused("the check's connection could not be started (no memory)");
  const Finished finished{c};
  if (PQstatus(c) == CONNECTION_BAD) refused(c, "no connection", PQerrorMessage(c));
  // Silent or slow (docs/operations.md). Until the server has sent a byte on this connection,
  // nothing tells a silent path (a proxy, a NAT or a balancer that accepts the connection and
  // forwards nothing) from a server too loaded to start a session: past the budget, unreachable.
  // A byte from it (its answer to the SSL request, an authentication request, AuthenticationOk:
  // each sent by the session the server starts for this connection) shows a live server on a
  // working path; one that then does not finish the session's start or the query within the
  // budget is slow (loaded, or the query waiting on a lock), which says nothing of the watched
  // session: the server may well still be running its statement, and taken for gone, that would
  // be replayed, its work done twice. So the check goes on, up to kSlowBudgetFactor times its
  // budget, and then reaches no verdict (CheckRefused: answer_watchdog.hpp counts them, so that
  // a watched path gone silent behind a server always slow still ends).
  bool spoke = false;
  const auto heard = [&] {
    if (spoke || !has_input(PQsocket(c))) return;
    spoke = true;
    deadline = start + kSlowBudgetFactor * budget;
  };
  const auto timed_out = [&]() -> std::vector<bool> {
    if (!spoke) return unreachable;
    refused(c,
            "slow: the server answered the check's connection but gave no verdict within " +
                std::to_string((kSlowBudgetFactor * budget).count()) + " ms",
            nullptr);
  };
  // libpq's PQconnectPoll loop, each wait bounded by the deadline (libpq's connect_timeout is
  // PQconnectdb's, not this loop's).
  for (PostgresPollingStatusType s = PGRES_POLLING_WRITING; s != PGRES_POLLING_OK;) {
    if (s == PGRES_POLLING_FAILED) refused(c, "connection refused", PQerrorMessage(c));
    const bool reading = s == PGRES_POLLING_READING;
    if (!ready(PQsocket(c), reading ? POLLIN : POLLOUT, deadline)) return timed_out();
    if (reading) heard();
    s = PQconnectPoll(c);
  }
  if (!spoke) {  // the session is ready for a query: the server has spoken
    spoke = true;
    deadline = start + kSlowBudgetFactor * budget;
  }
  std::string pids = "{", starts = "{";
  for (std::size_t k = 0; k < sessions.size(); ++k) {
    const char* comma = k == 0 ? "" : ",";
    pids += comma + std::to_string(sessions[k].pid);
    starts += std::string(comma) + "\"" + sessions[k].backend_start + "\"";
  }
  pids += "}";
  starts += "}";
  const char* values[] = {pids.c_str(), starts.c_str()};
  if (PQsetnonblocking(c, 1) != 0 ||
      PQsendQueryParams(c, kCheck, 2, nullptr, values, nullptr, nullptr, 0) == 0) {
    refused(c, "the query could not be sent", PQerrorMessage(c));
  }
  for (int f; (f = PQflush(c)) != 0;) {
    if (f < 0) refused(c, "the query could not be sent", PQerrorMessage(c));
    if (!ready(PQsocket(c), POLLIN | POLLOUT, deadline)) return timed_out();
    if (PQconsumeInput(c) == 0) refused(c, "the connection failed", PQerrorMessage(c));
  }
  for (;;) {
    if (PQconsumeInput(c) == 0) refused(c, "the connection failed", PQerrorMessage(c));
    if (PQisBusy(c) == 0) break;
    if (!ready(PQsocket(c), POLLIN, deadline)) return timed_out();
  }
  PGresult* r = PQgetResult(c);
  if (PQresultStatus(r) != PGRES_TUPLES_OK) {
    const std::string why = r == nullptr ? PQerrorMessage(c) : PQresultErrorMessage(r);
    PQclear(r);
    refused(c, "the query failed", why.c_str());
  }
  std::vector<bool> running = unreachable;
  for (int row = 0; row < PQntuples(r); ++row) {
    const long ord = std::strtol(PQgetvalue(r, row, 0), nullptr, 10);
    if (ord >= 1 && ord <= static_cast<long>(running.size())) {
      running[static_cast<std::size_t>(ord - 1)] = true;
    }
  }
  PQclear(r);
  return running;
}

std::string peer_address(int fd) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  if (fd < 0 || ::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) return {};
  if (a.ss_family != AF_INET && a.ss_family != AF_INET6) return {};
  char host[NI_MAXHOST];
  if (::getnameinfo(reinterpret_cast<sockaddr*>(&a), n, host, sizeof host, nullptr, 0,
                    NI_NUMERICHOST) != 0) {
    return {};
  }
  return host;
}

std::string check_conninfo(const std::string& conninfo, const char* host, const char* port,
                           const std::string& hostaddr) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(conninfo.c_str(), &error);
  if (error != nullptr) PQfreemem(error);
  if (options == nullptr) return conninfo;
  std::string out;
  const auto add = [&](std::string_view key, const std::string& value) {
    if (!out.empty()) out += ' ';
    out += key;
    out += '=';
    out += quoted(value);
  };
  for (const PQconninfoOption* o = options; o->keyword != nullptr; ++o) {
    const std::string_view key = o->keyword;
    if (key == "host" || key == "port") continue;
    if (o->val == nullptr) continue;
    if (key == "hostaddr" &&
        (!hostaddr.empty() || std::string_view(o->val).find(',') != std::string_view::npos)) {
      continue;
    }
    add(key, o->val);
  }
  PQconninfoFree(options);
  if (host != nullptr && host[0] != '\0') add("host", host);
  if (port != nullptr && port[0] != '\0') add("port", port);
  if (!hostaddr.empty()) add("hostaddr", hostaddr);
  return out;
}

int connect_timeout_of(const std::string& conninfo) {
  const char* value = std::getenv("PGCONNECT_TIMEOUT");
  std::string own;
  char* error = nullptr;
  if (PQconninfoOption* options = PQconninfoParse(conninfo.c_str(), &error)) {
    for (const PQconninfoOption* o = options; o->keyword != nullptr; ++o) {
      if (std::string_view(o->keyword) == "connect_timeout" && o->val != nullptr) own = o->val;
    }
    PQconninfoFree(options);
  }
  if (error != nullptr) PQfreemem(error);
  if (!own.empty()) value = own.c_str();
  const long seconds = value == nullptr ? 0 : std::strtol(value, nullptr, 10);
  return seconds <= 0 ? 0 : static_cast<int>(std::max(seconds, 2L));
}

}  // namespace pingpong::store::database
