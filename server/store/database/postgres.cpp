#include "server/store/database/postgres.hpp"

#include <fcntl.h>
#include <libpq-fe.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <pqxx/pqxx>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "server/store/database/answer_watchdog.hpp"
#include "server/store/database/session_check.hpp"

namespace pingpong::store::database {
namespace {

// Runs `f`, turning libpqxx's exceptions into the seam's Error (the server's message).
template <class F>
auto translated(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const pqxx::failure& e) {
    throw Error(e.what());
  } catch (const pqxx::usage_error& e) {
    throw Error(e.what());
  } catch (const pqxx::conversion_error& e) {
    throw Error(e.what());
  } catch (const pqxx::argument_error& e) {
    throw Error(e.what());
  } catch (const pqxx::range_error& e) {
    throw Error(e.what());
  } catch (const pqxx::internal_error& e) {
    throw Error(e.what());
  }
}

// A double as the shortest text that reads back as the same value; PostgreSQL's spellings of
// the non-finite ones.
std::string double_text(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// The process's answer watchdog (answer_watchdog.hpp), checking on PostgreSQL
// (session_check.hpp). Never destroyed: it may be in a check at exit.
AnswerWatchdog& watchdog() {
  static AnswerWatchdog* dog = new AnswerWatchdog(sessions_may_run);  // NOLINT: to the end
  return *dog;
}

std::string no_answer(const Watched& w) {
  return "no answer for " + std::to_string(w.wait.count()) +
         " ms (tcp_user_timeout), and a second connection found the database unreachable "
         "(or refusing the check, or too slow for it, 3 times in a row) or no longer running the "
         "statement";
}

// idle_in_transaction_session_timeout for the session of `c` (idle_transaction_timeout()), unless
// something set it before: the server's configuration, ALTER DATABASE / ROLE … SET, the URL's
// `options=-c …` or PGOPTIONS (its source is then not 'default'). A session-level setting: a
// transaction-pooling proxy would carry it to other clients' sessions (docs/operations.md).
// Answers the value in effect and its source.
// The catalog's view and function by their schema, as the watchdog's check names its own
// (session_check.cpp): a search_path that puts a schema of the same names first misleads neither.
constexpr const char* kBoundIdleTransactions =
    "SELECT CASE WHEN source = 'default' "
    "THEN pg_catalog.set_config('idle_in_transaction_session_timeout', $1, false) "
    "ELSE setting END, source "
    "FROM pg_catalog.pg_settings WHERE name = 'idle_in_transaction_session_timeout'";

// A timeout turned off where the store does not override it (source not 'default': the server's
// configuration file, ALTER SYSTEM / DATABASE / ROLE, PGOPTIONS, the URL's options) leaves a
// session orphaned behind a silent path holding a replayed write's rows for as long as the path
// holds it. Possibly on purpose (a transaction-pooling proxy, docs/operations.md), so said, not
// refused: once per conninfo in the process (its connections are opened again after each loss).
void warn_if_idle_transactions_unbounded(const std::string& conninfo, const pqxx::result& r) {
  if (r.size() != 1 || r[0][0].is_null() || std::string_view(r[0][0].c_str()) != "0") return;
  static std::mutex mutex;
  static std::unordered_set<std::string> warned;
  {
    const std::lock_guard lock(mutex);
    if (!warned.insert(conninfo).second) return;
  }
  spdlog::warn(
      "store: PostgreSQL's idle_in_transaction_session_timeout is 0 (off), set by its {} (the "
      "store sets it only where nothing else did): a session left behind a network path gone "
      "silent keeps the rows of a write the store replays locked for as long as that path holds "
      "it; unless a transaction-pooling proxy is in between, set it (ALTER ROLE … SET "
      "idle_in_transaction_session_timeout = '30s'; docs/operations.md)",
      r[0][1].is_null() ? "configuration" : r[0][1].c_str());
}

// What the watchdog needs of `c`, opened with `conninfo` (with_connection_defaults()'s): its
// session asked on itself (kSessionQuery, watched by its pid alone meanwhile), and the check
// pointed at the server it reached (at its address: the check looks no name up). The session's idle
// transactions bounded meanwhile (kBoundIdleTransactions), watched the same way.
Watched watched(pqxx::connection& c, const std::string& conninfo) {
  Watched w;
  w.conninfo = check_conninfo(conninfo, c.hostname(), c.port(), peer_address(c.sock()));
  w.session.pid = c.backendpid();
  if (c.sock() >= 0) w.fd = ::fcntl(c.sock(), F_DUPFD_CLOEXEC, 0);
  w.connect_timeout = connect_timeout_of(conninfo);
  w.wait = answer_wait(conninfo);
  try {
    Watch watch(watchdog(), w);
    pqxx::result bound;
    const pqxx::result r = translated([&] {
      pqxx::nontransaction t(c);
      const std::string idle = std::to_string(idle_transaction_timeout(conninfo).count());
      bound = t.exec_params(kBoundIdleTransactions, idle);
      return t.exec(kSessionQuery);
    });
    if (watch.end()) throw Error(no_answer(w));
    warn_if_idle_transactions_unbounded(conninfo, bound);
    if (r.size() == 1 && !r[0][1].is_null()) {
      w.session.pid = r[0][0].as<int>();
      w.session.backend_start = r[0][1].c_str();
    }
  } catch (...) {
    if (w.fd >= 0) ::close(w.fd);
    throw;
  }
  return w;
}

class PgConnection;

class PgStatement final : public StatementImpl {
 public:
  PgStatement(PgConnection& connection, std::string name, int parameters)
      : connection_(connection),
        name_(std::move(name)),
        params_(static_cast<std::size_t>(parameters)) {}
  void bind_int64(int index, std::int64_t value) override { slot(index) = std::to_string(value); }
  void bind_double(int index, double value) override {
    // NaN as NULL, as SQLite stores it.
    if (std::isnan(value)) {
      slot(index) = std::nullopt;
    } else {
      slot(index) = double_text(value);
    }
  }
  void bind_text(int index, const std::string& value) override { slot(index) = value; }
  void bind_null(int index) override { slot(index) = std::nullopt; }
  bool step() override {
    if (!ran_) run();
    return ++row_ < static_cast<long>(result_.size());
  }
  int exec() override {
    run();
    row_ = static_cast<long>(result_.size());
    return static_cast<int>(result_.affected_rows());
  }
  void reset() override {
    ran_ = false;
    result_ = pqxx::result();
    row_ = -1;
  }
  void clear_bindings() override {
    for (auto& p : params_) p = std::nullopt;
  }
  bool is_null(int column) const override { return field(column).is_null(); }
  std::int64_t int64_at(int column) const override {
    const auto f = field(column);
    if (f.is_null()) return 0;
    const std::string_view text(f.c_str(), f.size());
    std::int64_t v = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size()) {
      // A numeric or boolean column: read it as a number (an aggregate's NUMERIC, 't' / 'f').
      if (text == "t") return 1;
      if (text == "f") return 0;
      // Truncated toward zero, as SQLite reads a REAL as an integer.
      return static_cast<std::int64_t>(std::strtod(f.c_str(), nullptr));
    }
    return v;
  }
  double double_at(int column) const override {
    const auto f = field(column);
    return f.is_null() ? 0.0 : std::strtod(f.c_str(), nullptr);
  }
  std::string text_at(int column) const override {
    const auto f = field(column);
    return f.is_null() ? std::string() : std::string(f.c_str(), f.size());
  }

 private:
  std::optional<std::string>& slot(int index) {
    if (index < 1 || index > static_cast<int>(params_.size())) {
      throw Error("bind index " + std::to_string(index) + " out of range (the statement has " +
                  std::to_string(params_.size()) + " parameters)");
    }
    return params_[static_cast<std::size_t>(index - 1)];
  }
  pqxx::field field(int column) const {
    if (row_ < 0 || row_ >= static_cast<long>(result_.size())) throw Error("no current row");
    if (column < 0 || column >= static_cast<int>(result_.columns())) {
      throw Error("column " + std::to_string(column) + " out of range");
    }
    return result_[static_cast<pqxx::result::size_type>(row_)]
                  [static_cast<pqxx::row::size_type>(column)];
  }
  void run();

  PgConnection& connection_;
  std::string name_;
  std::vector<std::optional<std::string>> params_;
  pqxx::result result_;
  long row_ = -1;
  bool ran_ = false;
};

// libpqxx 6 may reconnect a broken connection by itself at its next use, which would run the
// rest of a transaction outside it: never (the writer replaces a lost connection itself).
void no_reactivation(pqxx::connection& c) {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  c.inhibit_reactivation(true);
#pragma GCC diagnostic pop
}

class PgConnection final : public Connection {
 public:
  explicit PgConnection(const std::string& url)
      : connection_(translated(
            [&] { return std::make_unique<pqxx::connection>(with_connection_defaults(url)); })),
        watched_(watched(*connection_, with_connection_defaults(url))) {
    no_reactivation(*connection_);
    work_ = std::make_unique<pqxx::nontransaction>(*connection_);
  }
  ~PgConnection() override {
    work_.reset();
    connection_.reset();
    if (watched_.fd >= 0) ::close(watched_.fd);
  }
  std::unique_ptr<StatementImpl> prepare(const std::string& sql) override {
    auto it = prepared_.find(sql);
    if (it == prepared_.end()) {
      int count = 0;
      const std::string text = numbered_placeholders(sql, &count);
      const std::string name = "s" + std::to_string(prepared_.size() + 1);
      guarded([&] { connection_->prepare(name, text); });
      it = prepared_.emplace(sql, Prepared{name, count}).first;
    }
    return std::make_unique<PgStatement>(*this, it->second.name, it->second.parameters);
  }
  void exec(const std::string& sql) override {
    guarded([&] { work_->exec(sql); });
  }
  void begin() override { open_transaction("BEGIN"); }
  void begin_snapshot() override {
    open_transaction("BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY");
  }
  void commit() override { close_transaction("COMMIT"); }
  void rollback() override { close_transaction("ROLLBACK"); }
  bool broken() const override { return lost_ || !connection_->is_open(); }
  // What the server sent the idle connection: a server that stops or restarts ends it (an error
  // message, then the end of the stream: two reads, neither waits).
  bool alive() override {
    if (lost_) return false;
    try {
      for (int i = 0; i < 2 && connection_->is_open(); ++i) connection_->get_notifs();
    } catch (const std::exception&) {
      return false;
    }
    return connection_->is_open();
  }

  pqxx::result run(const std::string& name, const std::vector<std::optional<std::string>>& params) {
    std::vector<const char*> values;
    values.reserve(params.size());
    for (const auto& p : params) values.push_back(p ? p->c_str() : nullptr);
    return guarded(
        [&] { return work_->exec_prepared(name, pqxx::prepare::make_dynamic_params(values)); });
  }

 private:
  struct Prepared {
    std::string name;
    int parameters = 0;
  };
  void open_transaction(const char* sql) {
    in_transaction_ = true;  // a loss during BEGIN committed nothing either
    exec(sql);
  }
  void close_transaction(const char* sql) {
    committing_ = std::string_view(sql) == "COMMIT";
    try {
      exec(sql);
    } catch (...) {
      committing_ = false;
      in_transaction_ = false;
      throw;
    }
    committing_ = false;
    in_transaction_ = false;
  }
  // translated(), and a lost connection as ConnectionLost: in doubt during COMMIT or outside a
  // transaction (an autocommit statement may have been applied), else not (the server rolls
  // back an open transaction whose connection is gone).
  // Each statement is watched for an answer (answer_watchdog.hpp): one the watchdog ended says so.
  template <class F>
  auto guarded(F&& f) -> decltype(f()) {
    Watch watch(watchdog(), watched_);
    // An answer that came as the watchdog shut the socket down: the result stands, the
    // connection is not used again.
    struct Settled {
      Watch& watch;
      bool& lost;
      ~Settled() {
        if (watch.end()) lost = true;
      }
    } settled{watch, lost_};
    try {
      return translated([&] {
        try {
          return f();
        } catch (const pqxx::broken_connection& e) {
          throw lost(watch.end() ? no_answer(watched_) + ": " + e.what() : e.what());
        }
      });
    } catch (const ConnectionLost&) {
      throw;
    } catch (const Error& e) {
      if (connection_->is_open() && !watch.end()) throw;
      throw lost(watch.end() ? no_answer(watched_) + ": " + e.what() : e.what());
    }
  }
  ConnectionLost lost(const std::string& what) {
    lost_ = true;  // whatever libpq says of it now: never used again
    return ConnectionLost("the connection to the database was lost: " + what,
                          committing_ || !in_transaction_);
  }
  std::unique_ptr<pqxx::connection> connection_;
  Watched watched_;
  std::unique_ptr<pqxx::nontransaction> work_;  // autocommit; BEGIN … COMMIT sent as SQL
  std::unordered_map<std::string, Prepared> prepared_;
  bool in_transaction_ = false;
  bool committing_ = false;
  bool lost_ = false;
};

void PgStatement::run() {
  result_ = connection_.run(name_, params_);
  ran_ = true;
  row_ = -1;
}

// Whether libpq would read a password out of `url` (user:password@, or ?password=), by libpq's
// own parser; false also for a URL it cannot parse (the connection then says why).
bool holds_password(const std::string& url) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(url.c_str(), &error);
  if (error != nullptr) PQfreemem(error);
  if (options == nullptr) return false;
  bool found = false;
  for (const PQconninfoOption* o = options; o->keyword != nullptr; ++o) {
    if (std::string_view(o->keyword) == "password" && o->val != nullptr && o->val[0] != '\0') {
      found = true;
    }
  }
  PQconninfoFree(options);
  return found;
}

void refuse_password(const std::string& url) {
  if (holds_password(url)) {
    // Not even the rest of the URL in the message: it goes to logs.
    throw Error("the database URL must not hold a password: use PGPASSWORD or ~/.pgpass");
  }
}

// The notifications of one channel, queued by libpqxx's receiver as they are read.
class PgListener final : public Listener {
 public:
  PgListener(const std::string& url, const std::string& channel)
      : connection_(translated(
            [&] { return std::make_unique<pqxx::connection>(with_connection_defaults(url)); })),
        watched_(watched(*connection_, with_connection_defaults(url))) {
    try {
      no_reactivation(*connection_);  // a lost connection is a new Listener's (the feed's)
      // LISTEN is sent when the receiver registers on an idle connection (libpqxx swallows a
      // broken connection there: checked); a first read makes sure. Both watched for an answer,
      // as any statement: a silent path would hold them for ever.
      Watch watch(watchdog(), watched_);
      try {
        translated([&] {
          receiver_ = std::make_unique<Receiver>(*connection_, channel, arrived_);
          connection_->get_notifs();
        });
      } catch (const Error& e) {
        if (watch.end()) {
          throw Error("the connection was lost while starting to listen: " + no_answer(watched_) +
                      ": " + e.what());
        }
        throw;
      }
      if (watch.end()) {
        throw Error("the connection was lost while starting to listen: " + no_answer(watched_));
      }
      if (!connection_->is_open()) throw Error("the connection was lost while starting to listen");
    } catch (...) {
      // No destructor for a constructor that throws: what it would do.
      receiver_.reset();
      if (watched_.fd >= 0) ::close(watched_.fd);
      watched_.fd = -1;
      throw;
    }
  }
  ~PgListener() override {
    receiver_.reset();
    connection_.reset();
    if (watched_.fd >= 0) ::close(watched_.fd);
  }
  std::vector<std::string> wait(std::chrono::milliseconds timeout) override {
    translated([&] {
      if (connection_->get_notifs() == 0 && timeout.count() > 0) {
        const long ms = static_cast<long>(timeout.count());
        connection_->await_notification(ms / 1000, (ms % 1000) * 1000);
      }
      if (!connection_->is_open()) throw Error("the connection to the database was lost");
      // A silent connection may be a dead one (no error ever comes on a half-open TCP
      // connection): a query now and then finds out.
      const auto now = std::chrono::steady_clock::now();
      if (!arrived_.empty()) {
        heard_ = now;
      } else if (now - heard_ > kProbeAfter) {
        // A silent path acknowledges the probe and never answers it: the watchdog shuts the
        // socket down, and libpqxx's error then says only that it is not connected. Said as a
        // statement's is (PgConnection::run): no answer for the wait, then libpqxx's words.
        Watch watch(watchdog(), watched_);
        std::string failed;
        try {
          pqxx::nontransaction probe(*connection_);
          probe.exec("SELECT 1");
        } catch (const pqxx::failure& e) {
          if (!watch.end()) throw;
          failed = std::string(": ") + e.what();
        }
        if (watch.end()) {
          throw Error("the connection to the database was lost: " + no_answer(watched_) + failed);
        }
        heard_ = now;
      }
    });
    std::vector<std::string> out;
    out.swap(arrived_);
    return out;
  }

 private:
  class Receiver final : public pqxx::notification_receiver {
   public:
    Receiver(pqxx::connection_base& c, const std::string& channel, std::vector<std::string>& to)
        : pqxx::notification_receiver(c, channel), to_(to) {}
    void operator()(const std::string& payload, int /*backend_pid*/) override {
      to_.push_back(payload);
    }

   private:
    std::vector<std::string>& to_;
  };
  static constexpr std::chrono::seconds kProbeAfter{10};
  std::vector<std::string> arrived_;
  std::chrono::steady_clock::time_point heard_ = std::chrono::steady_clock::now();
  std::unique_ptr<pqxx::connection> connection_;
  Watched watched_;
  std::unique_ptr<Receiver> receiver_;
};

}  // namespace

std::string numbered_placeholders(const std::string& sql, int* count) {
  std::string out;
  out.reserve(sql.size() + 16);
  int n = 0;
  char quote = 0;
  for (const char c : sql) {
    if (quote != 0) {
      if (c == quote) quote = 0;  // a doubled quote closes and reopens: the same state after
      out += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      out += c;
    } else if (c == '?') {
      out += '$' + std::to_string(++n);
    } else {
      out += c;
    }
  }
  if (count != nullptr) *count = n;
  return out;
}

std::string with_connection_defaults(const std::string& url) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(url.c_str(), &error);
  if (error != nullptr) PQfreemem(error);
  if (options == nullptr) return url;  // the connection says why it cannot be parsed
  std::unordered_map<std::string, bool> set;
  for (const PQconninfoOption* o = options; o->keyword != nullptr; ++o) {
    if (o->val != nullptr) set[o->keyword] = true;
  }
  PQconninfoFree(options);
  // libpq's own variable for the connect timeout counts as setting it.
  if (std::getenv("PGCONNECT_TIMEOUT") != nullptr) set["connect_timeout"] = true;
  const bool uri = url.rfind("postgresql://", 0) == 0 || url.rfind("postgres://", 0) == 0;
  std::string out = url;
  bool query = uri && url.find('?') != std::string::npos;
  for (const auto& [key, value] : kConnectionDefaults) {
    if (set.count(key) != 0) continue;
    if (uri) {
      out += query ? '&' : '?';
      query = true;
    } else {
      out += ' ';
    }
    out += key;
    out += '=';
    out += value;
  }
  return out;
}

std::chrono::milliseconds answer_wait(const std::string& conninfo) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(conninfo.c_str(), &error);
  if (error != nullptr) PQfreemem(error);
  if (options == nullptr) return std::chrono::milliseconds(0);
  long ms = 0;
  for (const PQconninfoOption* o = options; o->keyword != nullptr; ++o) {
    if (std::string_view(o->keyword) == "tcp_user_timeout" && o->val != nullptr) {
      ms = std::strtol(o->val, nullptr, 10);
    }
  }
  PQconninfoFree(options);
  return std::chrono::milliseconds(ms > 0 ? ms : 0);
}

std::chrono::milliseconds idle_transaction_timeout(const std::string& conninfo) {
  const auto wait = answer_wait(conninfo);
  if (wait.count() == 0) return std::chrono::seconds(30);
  // The setting is an int of ms: 3 times a tcp_user_timeout above INT_MAX / 3 (715,827,882 ms,
  // about 8 days) would be refused by set_config, and the connection with it.
  constexpr std::chrono::milliseconds kMost{INT_MAX};
  if (wait > kMost / 3) return kMost;
  return std::max<std::chrono::milliseconds>(3 * wait, std::chrono::seconds(5));
}

std::unique_ptr<Connection> open_postgres(const std::string& url) {
  refuse_password(url);
  try {
    return std::make_unique<PgConnection>(url);
  } catch (const Error& e) {
    throw Error(url + ": cannot connect: " + e.what());
  }
}

std::unique_ptr<Listener> listen_postgres(const std::string& url, const std::string& channel) {
  refuse_password(url);
  for (const char c : channel) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) {
      throw Error("a channel is letters, digits and _: \"" + channel + "\"");
    }
  }
  try {
    return std::make_unique<PgListener>(url, channel);
  } catch (const Error& e) {
    throw Error(url + ": cannot listen: " + e.what());
  }
}

}  // namespace pingpong::store::database
