// The answer deadline of the PostgreSQL backend (issue 20; postgres.cpp). TCP's timeouts
// (keepalives, tcp_user_timeout) find a broken path only when nothing acknowledges what is sent;
// a path that stays up and goes silent (a proxy, a NAT or a balancer in the way, a stuck server)
// acknowledges everything and answers nothing, and libpq would wait for ever. So a statement
// without an answer for its connection's `wait` is checked (Check: in postgres.cpp, a second
// connection asking pg_stat_activity); when the check says the session cannot still be running
// it (the database unreachable within the check's budget, the session gone or idle), the
// connection's socket is shut down and the statement fails as a lost connection. A statement the
// check says may still run is waited for, checked again every `wait`. A check that could not ask
// (CheckRefused: authentication, too many clients, a server or proxy that closes the connection,
// a failed query, a server that answered the check's connection but too slowly) says nothing:
// logged as a warning (at most one per database every kRefusalLogEvery), the statement waited for
// and checked again; but a watch whose check is refused kRefusalsUnreachable times in a row is
// taken as unreachable (else a statement on a silent path whose checks are refused would wait for
// ever). No libpq here: the check is injected, so this is tested with a socketpair
// (tests/server/store/answer_watchdog_test.cpp). Internal to server/store.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace pingpong::store::database {

// A backend session as it said it is at open: its pid, and its backend_start (as
// session_check's text; empty: not known, the pid alone identifies it).
struct Session {
  int pid = 0;
  std::string backend_start;
};

// A connection as the watchdog sees it: a duplicate of its socket (shut down when it is found
// dead; valid for the connection's life, whatever libpq does with its own), its session, how to
// reach that same server again, and how long a statement may go without an answer before that is
// checked (tcp_user_timeout; 0: never).
struct Watched {
  int fd = -1;
  Session session;
  std::string conninfo;     // the watched connection's host and port (session_check.hpp)
  int connect_timeout = 0;  // seconds (0: none)
  std::chrono::milliseconds wait{0};
};

// A check of the sessions reached by `conninfo`, within `budget`: for each of `sessions`, in
// order, whether it may still be running a statement (false: the database could not be reached
// within the budget, or the session is gone or idle). Throws CheckRefused when it could not ask.
// It may take longer than `budget` only when the server has answered it (session_check.hpp).
using Check =
    std::function<std::vector<bool>(const std::string& conninfo, std::chrono::milliseconds budget,
                                    const std::vector<Session>& sessions)>;

// A check that reached no verdict: what() names the database (never its password) and says why.
// Any other exception out of a check counts as a refusal too.
class CheckRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
inline constexpr int kRefusalsUnreachable = 3;
inline constexpr std::chrono::seconds kRefusalLogEvery{60};

// How long a check of `w` may take: its connect_timeout (kCheckCap when it has none), at most its
// `wait` (a check on a server that answered it but is slow: longer, session_check.hpp).
inline constexpr std::chrono::seconds kCheckCap{10};
std::chrono::milliseconds check_budget(const Watched& w);

// One thread ticking every `tick`: each tick, the expired watches without an answer are checked,
// one check per conninfo for all of its watches, and not while a check of that conninfo is under
// way (its watches expired meanwhile wait for the next tick after it): k stuck statements on one
// database cost it one connection, not k, nor more on a database already slow to answer. The
// checks of different databases run at once, on up to `max_checks` threads of their own (started
// as needed, kept), so that one database's check (a slow server's takes up to
// kSlowBudgetFactor times its budget, session_check.hpp) holds up no other's verdict; past them,
// checks wait in turn. The process's (postgres.cpp) is never destroyed (it may be in a check at
// exit); a test's is, once its watches are ended: the destructor waits for the checks under way
// and starts none queued.
inline constexpr std::size_t kMaxChecks = 4;
class AnswerWatchdog {
 public:
  explicit AnswerWatchdog(Check check,
                          std::chrono::milliseconds tick = std::chrono::milliseconds(100),
                          std::size_t max_checks = kMaxChecks);
  ~AnswerWatchdog();
  AnswerWatchdog(const AnswerWatchdog&) = delete;
  AnswerWatchdog& operator=(const AnswerWatchdog&) = delete;

  // Watches `w` (which must outlive the watch) from now: a ticket for disarm().
  std::uint64_t arm(const Watched& w);
  // Ends the watch (the statement has its answer, or failed): true when the watchdog found the
  // connection dead and shut its socket down. Never waits for a check, its own or another
  // database's: a check under way that finds the watch idle leaves a watch ended meanwhile (and
  // its socket) alone.
  bool disarm(std::uint64_t ticket);

  // Test seam (tests/server/store/answer_watchdog_test.cpp): the next tick now, whatever the tick
  // period.
  void tick_now();
  // Whether its stop (the destructor, on another thread) has begun: for a test to know the stop
  // is under way before it lets a check end.
  bool stopping();

 private:
  using Clock = std::chrono::steady_clock;
  // An armed watch: there from arm() to disarm(), which erases it.
  struct Entry {
    const Watched* watched;
    Clock::time_point deadline;
    bool fired = false;
    int refused = 0;  // checks refused in a row
  };
  // The refusals of one database's checks since its last warning.
  struct Refusals {
    Clock::time_point logged;
    bool ever = false;
    int since = 0;
  };
  // A check to make: the watches of `conninfo` expired at a tick.
  struct Job {
    std::string conninfo;
    std::vector<std::uint64_t> tickets;
  };
  void run();   // the ticking thread
  void work();  // a checking thread
  // Checks the watches `expired` (of `conninfo`) still armed, with `lock` (on mutex_) released
  // meanwhile, and acts on the verdict for those still armed then.
  void check(std::unique_lock<std::mutex>& lock, const std::string& conninfo,
             const std::vector<std::uint64_t>& expired);

  Check check_;
  std::chrono::milliseconds tick_period_;
  std::size_t max_checks_;
  // All below under mutex_; the threads are started under it and joined by the destructor alone.
  std::mutex mutex_;
  std::condition_variable tick_;
  std::condition_variable work_;  // a job queued, or the stop
  std::map<std::uint64_t, Entry> entries_;
  std::map<std::string, Refusals> refusals_;
  std::deque<Job> jobs_;
  std::set<std::string> checking_;  // the conninfos with a job queued or under way
  std::size_t idle_ = 0;            // checking threads waiting for a job
  std::uint64_t tickets_ = 0;
  bool tick_now_ = false;
  bool stopping_ = false;
  std::thread thread_;
  std::vector<std::thread> workers_;
};

// Watches `w` on `dog` for the scope's statement (when it has an answer deadline): end() says
// whether the watchdog ended the connection.
class Watch {
 public:
  Watch(AnswerWatchdog& dog, const Watched& w);
  ~Watch() { end(); }
  Watch(const Watch&) = delete;
  Watch& operator=(const Watch&) = delete;
  bool end();

 private:
  AnswerWatchdog& dog_;
  bool on_;
  bool fired_ = false;
  std::uint64_t ticket_ = 0;
};

}  // namespace pingpong::store::database
