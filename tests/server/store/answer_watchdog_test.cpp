// The answer watchdog (server/store/database/answer_watchdog.hpp, issue 20) without PostgreSQL:
// the watched "connection" is one end of a socketpair and the check a fake the test answers.
// A watch whose answer comes while its check runs is left alone, whatever the check says, and its
// disarm() waits for no check (its own or another database's); one
// without an answer that the check says is not running has its socket shut down (the peer reads
// the end of the stream); one the check says may run is waited for and checked again; the
// expired watches of one database are checked together, once; the checks of different databases
// run at once (one held up delays no other's verdict), on no more threads than the bound, and the
// stop waits for the one under way and starts none queued; a check's budget is the
// connect_timeout, at most the wait; a watch whose check is refused three times in a row is taken
// as unreachable, the refusals logged.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "server/store/database/answer_watchdog.hpp"
#include "tests/support/log_capture.hpp"

namespace pingpong::store::database {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

// A socketpair: `watched` is the connection's end (its dup is what the watchdog holds), `peer`
// the server's.
class Pair {
 public:
  Pair() {
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0)
      throw std::runtime_error("socketpair");
    watched = fds[0];
    peer = fds[1];
  }
  ~Pair() {
    ::close(watched);
    ::close(peer);
  }
  // Whether the peer reads the end of the stream within `within` (the watched end shut down).
  bool peer_sees_end(milliseconds within) const {
    pollfd p{peer, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(within.count())) <= 0) return false;
    char c;
    return ::read(peer, &c, 1) == 0;
  }
  // Whether a byte still goes from the watched end to the peer. send() with MSG_NOSIGNAL: on an
  // end the watchdog shut down, write() would raise SIGPIPE and kill the test binary.
  bool open() const {
    const char c = 'x';
    if (::send(watched, &c, 1, MSG_NOSIGNAL) != 1) return false;
    pollfd p{peer, POLLIN, 0};
    char got = 0;
    return ::poll(&p, 1, 1000) == 1 && ::read(peer, &got, 1) == 1 && got == 'x';
  }
  int watched = -1;
  int peer = -1;
};

// A check the test drives: it records each call, and answers `running` for every session once
// released (at once unless `hold`; only the checks of `held` when it is given; those of a
// conninfo released alone by release(conninfo)). It counts the checks under way at once.
class FakeCheck {
 public:
  explicit FakeCheck(bool running, bool hold = false, std::string held = "")
      : running_(running), held_(hold), only_(std::move(held)) {}
  Check check() {
    return [this](const std::string& conninfo, milliseconds budget,
                  const std::vector<Session>& sessions) {
      std::unique_lock lock(mutex_);
      calls_.push_back({conninfo, budget, sessions, std::chrono::steady_clock::now()});
      most_at_once_ = std::max(most_at_once_, ++at_once_);
      changed_.notify_all();
      changed_.wait(lock, [&] {
        return !held_ || (!only_.empty() && conninfo != only_) || released_.count(conninfo) > 0;
      });
      --at_once_;
      if (!script_.empty()) {
        const bool refuse = script_.front();
        script_.pop_front();
        if (refuse) throw CheckRefused("the database db:5432/games: connection refused");
      }
      return std::vector<bool>(sessions.size(), running_);
    };
  }
  struct Call {
    std::string conninfo;
    milliseconds budget;
    std::vector<Session> sessions;
    std::chrono::steady_clock::time_point at;  // when it was called
  };
  // Waits until it has been called `n` times (false after `within`).
  bool called(std::size_t n, milliseconds within = seconds(5)) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, within, [&] { return calls_.size() >= n; });
  }
  // The next calls, in order: true refuses (throws CheckRefused), false answers `running`.
  void script(std::deque<bool> refusals) {
    std::lock_guard lock(mutex_);
    script_ = std::move(refusals);
  }
  void release() {
    std::lock_guard lock(mutex_);
    held_ = false;
    changed_.notify_all();
  }
  // Releases the checks of `conninfo` alone, the one held now and any later one.
  void release(const std::string& conninfo) {
    std::lock_guard lock(mutex_);
    released_.insert(conninfo);
    changed_.notify_all();
  }
  std::vector<Call> calls() {
    std::lock_guard lock(mutex_);
    return calls_;
  }
  std::size_t calls_of(const std::string& conninfo) {
    std::lock_guard lock(mutex_);
    return static_cast<std::size_t>(std::count_if(
        calls_.begin(), calls_.end(), [&](const Call& c) { return c.conninfo == conninfo; }));
  }
  // The most checks that were under way at once.
  int most_at_once() {
    std::lock_guard lock(mutex_);
    return most_at_once_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Call> calls_;
  std::deque<bool> script_;
  std::set<std::string> released_;
  bool running_;
  bool held_;
  std::string only_;
  int at_once_ = 0;
  int most_at_once_ = 0;
};

// Releases `fake`'s checks at the end of the scope: declared after the watchdog, before its
// destructor (which waits for the check under way), so that a test that fails on an ASSERT while a
// check is held ends instead of hanging.
class ReleasedAtEnd {
 public:
  explicit ReleasedAtEnd(FakeCheck& fake) : fake_(fake) {}
  ~ReleasedAtEnd() { fake_.release(); }
  ReleasedAtEnd(const ReleasedAtEnd&) = delete;
  ReleasedAtEnd& operator=(const ReleasedAtEnd&) = delete;

 private:
  FakeCheck& fake_;
};

Watched watched(int fd, int pid, const std::string& conninfo = "host=db") {
  Watched w;
  w.fd = fd;
  w.session.pid = pid;
  w.session.backend_start = "2026-01-01 00:00:00.000000";
  w.conninfo = conninfo;
  w.connect_timeout = 2;
  w.wait = milliseconds(100);
  return w;
}

constexpr milliseconds kTick{10};

// Arms `w` on `dog` for each of `watches`; returns once each deadline has passed (an instant the
// steady clock reaches, not a synchronisation: the deadlines are the arm()s' time plus the wait).
std::vector<std::uint64_t> arm_expired(AnswerWatchdog& dog, const std::vector<const Watched*>& ws) {
  std::vector<std::uint64_t> tickets;
  milliseconds longest{0};
  for (const Watched* w : ws) {
    tickets.push_back(dog.arm(*w));
    longest = std::max(longest, w->wait);
  }
  std::this_thread::sleep_until(std::chrono::steady_clock::now() + longest);
  return tickets;
}

// Finding 3 (issue 20's review): a long statement that ends while it is checked shows idle, its
// answer on the way; the check says "not running", and the connection must stay. The answer's
// disarm() comes while the check is held (it does not wait for it); a watch of the same database
// without an answer, shut down by the same verdict, tells when the watchdog has acted on it.
TEST(AnswerWatchdog, AWatchAnsweredWhileItIsCheckedIsNotShutDown) {
  Pair answered, silent;
  FakeCheck fake(/*running=*/false, /*hold=*/true);
  AnswerWatchdog dog(fake.check(), std::chrono::hours(1));  // ticks when the test says
  const Watched wa = watched(answered.watched, 42), ws = watched(silent.watched, 43);
  const auto tickets = arm_expired(dog, {&wa, &ws});
  dog.tick_now();
  ASSERT_TRUE(fake.called(1)) << "never checked";
  auto disarmed = std::async(std::launch::async, [&] { return dog.disarm(tickets[0]); });
  const bool prompt = disarmed.wait_for(seconds(5)) == std::future_status::ready;
  fake.release();
  EXPECT_TRUE(prompt) << "disarm() waited for the check under way";
  EXPECT_FALSE(disarmed.get()) << "an answered watch reported as fired";
  EXPECT_TRUE(silent.peer_sees_end(seconds(5))) << "the verdict was not acted on";
  EXPECT_TRUE(answered.open()) << "the socket of an answered watch was shut down";
  EXPECT_TRUE(dog.disarm(tickets[1]));
  ASSERT_EQ(fake.calls().size(), 1u);
  EXPECT_EQ(fake.calls()[0].sessions.size(), 2u);
}

// Issue 20's review: an answer is not held up by the check of another database's watches (a check
// may take seconds): host=a's and host=c's watches, checked, are disarmed while host=b's check is
// held.
TEST(AnswerWatchdog, ADisarmDoesNotWaitForAnotherDatabasesCheck) {
  Pair a, b, c;
  FakeCheck fake(/*running=*/true, /*hold=*/true, /*held=*/"host=b");
  AnswerWatchdog dog(fake.check(), std::chrono::hours(1));
  const ReleasedAtEnd released(fake);
  const Watched wa = watched(a.watched, 1, "host=a"), wb = watched(b.watched, 2, "host=b");
  const Watched wc = watched(c.watched, 3, "host=c");
  const auto tickets = arm_expired(dog, {&wa, &wb, &wc});
  dog.tick_now();
  ASSERT_TRUE(fake.called(3)) << "not every database checked";  // at once, in any order
  ASSERT_EQ(fake.calls_of("host=b"), 1u);
  auto disarmed = std::async(std::launch::async, [&] {
    const bool fired_a = dog.disarm(tickets[0]);
    const bool fired_c = dog.disarm(tickets[2]);
    return fired_a || fired_c;
  });
  const bool prompt = disarmed.wait_for(seconds(5)) == std::future_status::ready;
  fake.release();
  EXPECT_TRUE(prompt) << "disarm() waited for another database's check";
  EXPECT_FALSE(disarmed.get());
  EXPECT_FALSE(dog.disarm(tickets[1]));
  EXPECT_TRUE(a.open());
  EXPECT_TRUE(b.open());
  EXPECT_TRUE(c.open());
}

// Issue 20: a check that takes long (a slow server's takes up to kSlowBudgetFactor times its
// budget) holds up no other database's verdict: host=a's check is held (until released) while
// host=b's watch, armed after it began, expires, is checked and shut down. Nor is host=a checked
// again meanwhile: one check per database at a time.
TEST(AnswerWatchdog, ACheckUnderWayDelaysNoOtherDatabasesVerdict) {
  Pair a, b;
  FakeCheck fake(/*running=*/false, /*hold=*/true, /*held=*/"host=a");
  AnswerWatchdog dog(fake.check(), kTick);
  const ReleasedAtEnd released(fake);
  const Watched wa = watched(a.watched, 1, "host=a"), wb = watched(b.watched, 2, "host=b");
  const auto ta = dog.arm(wa);
  ASSERT_TRUE(fake.called(1)) << "host=a never checked";
  const auto tb = dog.arm(wb);
  EXPECT_TRUE(b.peer_sees_end(seconds(5))) << "host=b's verdict waited for host=a's check";
  EXPECT_EQ(fake.calls_of("host=a"), 1u) << "host=a checked again while its check was under way";
  EXPECT_TRUE(a.open()) << "host=a shut down before its check's verdict";
  fake.release();
  EXPECT_TRUE(a.peer_sees_end(seconds(5)));
  EXPECT_TRUE(dog.disarm(ta));
  EXPECT_TRUE(dog.disarm(tb));
}

// ... on a bounded number of threads: with 2, the third database's check waits for one of the two
// under way to end, and then runs.
TEST(AnswerWatchdog, NoMoreChecksRunAtOnceThanItsThreads) {
  Pair a, b, c;
  FakeCheck fake(/*running=*/true, /*hold=*/true);
  AnswerWatchdog dog(fake.check(), std::chrono::hours(1), /*max_checks=*/2);
  const ReleasedAtEnd released(fake);
  const Watched wa = watched(a.watched, 1, "host=a"), wb = watched(b.watched, 2, "host=b");
  const Watched wc = watched(c.watched, 3, "host=c");
  const auto tickets = arm_expired(dog, {&wa, &wb, &wc});
  dog.tick_now();
  ASSERT_TRUE(fake.called(2)) << "fewer checks at once than the threads";
  // A third one started past the bound would be called within this (a negative: a wait, bounded).
  EXPECT_FALSE(fake.called(3, milliseconds(300))) << "a third check ran with two under way";
  fake.release(fake.calls()[0].conninfo);
  EXPECT_TRUE(fake.called(3)) << "the queued check never ran once a thread was free";
  fake.release();
  EXPECT_EQ(fake.most_at_once(), 2);
  for (const auto ticket : tickets) EXPECT_FALSE(dog.disarm(ticket));
  EXPECT_TRUE(a.open());
  EXPECT_TRUE(b.open());
  EXPECT_TRUE(c.open());
}

// The stop (a test's watchdog; the process's is never destroyed) while a check is held: disarm()
// returns at once; the destructor waits for the check under way (its thread uses the watchdog)
// and returns once it ends, without starting the check queued behind it (one thread here).
TEST(AnswerWatchdog, TheStopWaitsForTheCheckUnderWayAndStartsNoOther) {
  Pair a, b;
  FakeCheck fake(/*running=*/false, /*hold=*/true);
  auto dog = std::make_unique<AnswerWatchdog>(fake.check(), std::chrono::hours(1),
                                              /*max_checks=*/1);
  const ReleasedAtEnd released(fake);
  const Watched wa = watched(a.watched, 1, "host=a"), wb = watched(b.watched, 2, "host=b");
  const auto tickets = arm_expired(*dog, {&wa, &wb});
  dog->tick_now();
  ASSERT_TRUE(fake.called(1));
  const bool a_first = fake.calls()[0].conninfo == "host=a";
  Pair& checked = a_first ? a : b;
  auto disarmed =
      std::async(std::launch::async, [&] { return dog->disarm(tickets[a_first ? 0 : 1]); });
  ASSERT_EQ(disarmed.wait_for(seconds(5)), std::future_status::ready)
      << "disarm() waited for the check under way";
  EXPECT_FALSE(disarmed.get());
  AnswerWatchdog* const stopping = dog.get();  // alive until its destructor has joined the check
  auto stopped = std::async(std::launch::async, [&] { dog.reset(); });
  // The stop under way (polled, not a fixed wait: the check is released only once it has begun;
  // a stop that ended already, the check not waited for, is not asked).
  const auto until = std::chrono::steady_clock::now() + seconds(5);
  while (stopped.wait_for(milliseconds(0)) == std::future_status::timeout &&
         !stopping->stopping() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(milliseconds(1));
  }
  ASSERT_EQ(stopped.wait_for(milliseconds(100)), std::future_status::timeout)
      << "the stop did not wait for the check under way";
  ASSERT_TRUE(stopping->stopping()) << "the stop did not begin";
  fake.release();
  EXPECT_EQ(stopped.wait_for(seconds(5)), std::future_status::ready)
      << "the stop outlasted the check under way";
  stopped.get();
  EXPECT_EQ(fake.calls().size(), 1u) << "a queued check started at the stop";
  EXPECT_TRUE(checked.open()) << "a watch disarmed during its check was shut down";
}

TEST(AnswerWatchdog, AWatchWithoutAnAnswerThatTheCheckFindsNotRunningIsShutDown) {
  Pair pair;
  FakeCheck fake(/*running=*/false);
  AnswerWatchdog dog(fake.check(), kTick);
  const Watched w = watched(pair.watched, 42);
  const auto start = std::chrono::steady_clock::now();
  const auto ticket = dog.arm(w);
  EXPECT_TRUE(pair.peer_sees_end(milliseconds(5000))) << "not shut down";
  EXPECT_GE(std::chrono::steady_clock::now() - start, w.wait) << "checked before its wait";
  EXPECT_TRUE(dog.disarm(ticket));
  ASSERT_EQ(fake.calls().size(), 1u);
  EXPECT_EQ(fake.calls()[0].conninfo, "host=db");
  ASSERT_EQ(fake.calls()[0].sessions.size(), 1u);
  EXPECT_EQ(fake.calls()[0].sessions[0].pid, 42);
  EXPECT_EQ(fake.calls()[0].sessions[0].backend_start, w.session.backend_start);
}

TEST(AnswerWatchdog, AWatchTheCheckSaysMayRunIsWaitedForAndCheckedAgain) {
  Pair pair;
  FakeCheck fake(/*running=*/true);
  AnswerWatchdog dog(fake.check(), kTick);
  const Watched w = watched(pair.watched, 42);
  const auto ticket = dog.arm(w);
  EXPECT_TRUE(fake.called(3)) << "not checked again every wait";
  EXPECT_TRUE(pair.open()) << "a statement that may still run had its connection shut down";
  EXPECT_FALSE(dog.disarm(ticket));
  EXPECT_TRUE(pair.open());
  // Each check renews the deadline: the next one comes a whole wait later, not at the next tick.
  const auto calls = fake.calls();
  ASSERT_GE(calls.size(), 3u);
  for (std::size_t k = 1; k < calls.size(); ++k) {
    EXPECT_GE(calls[k].at - calls[k - 1].at, w.wait) << "check " << k << " came early";
  }
}

// Finding 7: k watches stuck on one database are checked together (one connection), not one
// after another.
TEST(AnswerWatchdog, TheExpiredWatchesOfOneDatabaseAreCheckedTogether) {
  Pair a, b, c;
  FakeCheck fake(/*running=*/false, /*hold=*/true);
  // No tick of its own within the test: all three are armed and expired before the one tick the
  // test asks for (tick_now()), however slowly the machine arms them.
  AnswerWatchdog dog(fake.check(), std::chrono::hours(1));
  const Watched wa = watched(a.watched, 1), wb = watched(b.watched, 2);
  const Watched wc = watched(c.watched, 3, "host=other");
  const auto tickets = arm_expired(dog, {&wa, &wb, &wc});
  const auto ta = tickets[0], tb = tickets[1], tc = tickets[2];
  EXPECT_TRUE(fake.calls().empty()) << "checked before the tick";
  dog.tick_now();
  ASSERT_TRUE(fake.called(1));
  fake.release();
  EXPECT_TRUE(a.peer_sees_end(seconds(5)));
  EXPECT_TRUE(b.peer_sees_end(seconds(5)));
  EXPECT_TRUE(c.peer_sees_end(seconds(5)));
  EXPECT_TRUE(dog.disarm(ta));
  EXPECT_TRUE(dog.disarm(tb));
  EXPECT_TRUE(dog.disarm(tc));
  const auto calls = fake.calls();
  ASSERT_EQ(calls.size(), 2u) << "one check per database";
  for (const auto& call : calls) {
    if (call.conninfo == "host=db") {
      ASSERT_EQ(call.sessions.size(), 2u);
      EXPECT_EQ(call.sessions[0].pid, 1);
      EXPECT_EQ(call.sessions[1].pid, 2);
    } else {
      EXPECT_EQ(call.conninfo, "host=other");
      ASSERT_EQ(call.sessions.size(), 1u);
      EXPECT_EQ(call.sessions[0].pid, 3);
    }
  }
}

// Review of issue 20: a check that is refused (authentication, too many clients, a proxy that
// accepts and closes, a failed query) says nothing, but not for ever: after kRefusalsUnreachable
// refusals in a row the watch is taken as unreachable (a statement on a silent path whose checks
// are refused would else wait for ever). The refusals are logged, rate-limited, naming the
// database.
TEST(AnswerWatchdog, AWatchWhoseCheckIsRefusedThreeTimesInARowIsTakenAsUnreachable) {
  pingpong::testing::LogCapture log;  // before the watchdog, whose thread logs
  Pair pair;
  FakeCheck fake(/*running=*/true);
  fake.script(std::deque<bool>(10, true));
  AnswerWatchdog dog(fake.check(), kTick);
  const Watched w = watched(pair.watched, 42);
  const auto ticket = dog.arm(w);
  EXPECT_TRUE(pair.peer_sees_end(seconds(5))) << "refused checks waited for for ever";
  EXPECT_TRUE(dog.disarm(ticket));
  EXPECT_EQ(fake.calls().size(), static_cast<std::size_t>(kRefusalsUnreachable));
  EXPECT_EQ(log.count("warning store: the answer watchdog's check was refused"), 1u)
      << "not rate-limited, or not logged";
  EXPECT_EQ(log.count("the database db:5432/games: connection refused"), 1u);
  // Logged by the watchdog's thread once it has shut the socket down: waited for.
  const std::string taken = "taken as unreachable: their checks were refused 3 times in a row";
  const auto give_up = std::chrono::steady_clock::now() + seconds(5);
  while (log.count(taken) == 0 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(milliseconds(1));
  }
  EXPECT_EQ(log.count(taken), 1u);
}

// A verdict between refusals starts their count again: refused twice, answered, refused twice,
// answered: never three in a row, the statement waited for.
TEST(AnswerWatchdog, ARefusalCountsOnlyInARow) {
  pingpong::testing::LogCapture log;
  Pair pair;
  FakeCheck fake(/*running=*/true);
  fake.script({true, true, false, true, true});
  AnswerWatchdog dog(fake.check(), kTick);
  const Watched w = watched(pair.watched, 42);
  const auto ticket = dog.arm(w);
  EXPECT_TRUE(fake.called(7));
  EXPECT_TRUE(pair.open()) << "taken as unreachable without three refusals in a row";
  EXPECT_FALSE(dog.disarm(ticket));
  EXPECT_EQ(log.count("without an answer taken as unreachable"), 0u);
}

TEST(AnswerWatchdog, ACheckMayTakeTheConnectTimeoutAtMostTheWait) {
  Watched w;
  w.connect_timeout = 2;
  w.wait = milliseconds(10000);
  EXPECT_EQ(check_budget(w), milliseconds(2000));
  w.wait = milliseconds(1500);
  EXPECT_EQ(check_budget(w), milliseconds(1500));
  w.connect_timeout = 0;  // none: a fixed cap
  w.wait = milliseconds(60000);
  EXPECT_EQ(check_budget(w), kCheckCap);
  w.wait = milliseconds(3000);
  EXPECT_EQ(check_budget(w), milliseconds(3000));
}

// A watch without a deadline (tcp_user_timeout=0) or a socket is never armed, never checked: a
// watch armed after it, checked and shut down, tells that the watchdog went past it.
TEST(AnswerWatchdog, AWatchWithoutAWaitIsNeverChecked) {
  Pair pair, later;
  FakeCheck fake(/*running=*/false);
  AnswerWatchdog dog(fake.check(), kTick);
  Watched w = watched(pair.watched, 42);
  w.wait = milliseconds(0);
  Watched no_socket = watched(-1, 43);
  {
    Watch watch(dog, w), without(dog, no_socket);
    const Watched sentinel = watched(later.watched, 44);
    Watch after(dog, sentinel);
    EXPECT_TRUE(later.peer_sees_end(seconds(5))) << "the watch armed after it was not checked";
    EXPECT_FALSE(watch.end());
    EXPECT_FALSE(without.end());
    EXPECT_TRUE(after.end());
  }
  ASSERT_EQ(fake.calls().size(), 1u);
  ASSERT_EQ(fake.calls()[0].sessions.size(), 1u);
  EXPECT_EQ(fake.calls()[0].sessions[0].pid, 44);
  EXPECT_TRUE(pair.open());
}

}  // namespace
}  // namespace pingpong::store::database
