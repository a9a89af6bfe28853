#include "server/store/database/answer_watchdog.hpp"

#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <algorithm>
#include <exception>
#include <string>
#include <system_error>
#include <utility>

namespace pingpong::store::database {

std::chrono::milliseconds check_budget(const Watched& w) {
  const std::chrono::milliseconds connect =
      w.connect_timeout > 0 ? std::chrono::seconds(w.connect_timeout) : kCheckCap;
  return std::min(connect, w.wait);
}

AnswerWatchdog::AnswerWatchdog(Check check, std::chrono::milliseconds tick, std::size_t max_checks)
    : check_(std::move(check)),
      tick_period_(tick),
      max_checks_(std::max<std::size_t>(max_checks, 1)) {}

AnswerWatchdog::~AnswerWatchdog() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  tick_.notify_all();
  work_.notify_all();
  // The ticking thread first: it alone starts checking threads, so workers_ is settled once it has
  // ended. A checking thread ends once its check under way (if any) has returned.
  if (thread_.joinable()) thread_.join();
  for (std::thread& t : workers_) t.join();
}

std::uint64_t AnswerWatchdog::arm(const Watched& w) {
  std::lock_guard lock(mutex_);
  if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
  const std::uint64_t ticket = ++tickets_;
  entries_.emplace(ticket, Entry{&w, Clock::now() + w.wait});
  return ticket;
}

bool AnswerWatchdog::disarm(std::uint64_t ticket) {
  // Never waits for a check: the watchdog touches a watch (and shuts its socket down) only while
  // it is armed, under the mutex; a check under way asks with copies of its sessions, and its
  // verdict is dropped for a watch disarmed meanwhile (its answer came: the connection is fine).
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(ticket);
  if (it == entries_.end()) return false;
  const bool fired = it->second.fired;
  entries_.erase(it);
  return fired;
}

void AnswerWatchdog::tick_now() {
  {
    std::lock_guard lock(mutex_);
    tick_now_ = true;
  }
  tick_.notify_all();
}

bool AnswerWatchdog::stopping() {
  std::lock_guard lock(mutex_);
  return stopping_;
}

void AnswerWatchdog::run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    tick_.wait_for(lock, tick_period_, [&] { return stopping_ || tick_now_; });
    tick_now_ = false;
    if (stopping_) break;
    // The expired watches without an answer, by how their database is reached, but for the
    // databases with a check queued or under way: one job each, for the checking threads.
    std::map<std::string, std::vector<std::uint64_t>> groups;
    const auto now = Clock::now();
    for (const auto& [ticket, e] : entries_) {
      if (!e.fired && now >= e.deadline && checking_.count(e.watched->conninfo) == 0) {
        groups[e.watched->conninfo].push_back(ticket);
      }
    }
    for (auto& [conninfo, tickets] : groups) {
      checking_.insert(conninfo);
      jobs_.push_back(Job{conninfo, std::move(tickets)});
    }
    // A thread for each job no idle one takes, up to max_checks_; the others wait their turn.
    // A thread that cannot be started (the process out of threads) is tried again next tick; its
    // job waits meanwhile (an exception here would end the process).
    for (std::size_t n = jobs_.size(); idle_ < n && workers_.size() < max_checks_;) {
      try {
        workers_.emplace_back([this] { work(); });
      } catch (const std::system_error& e) {
        spdlog::warn("store: the answer watchdog could not start a checking thread: {}", e.what());
        break;
      }
      ++idle_;  // waiting for a job from its start (under the mutex: it has not taken one yet)
    }
    if (!groups.empty()) work_.notify_all();
  }
}

void AnswerWatchdog::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    work_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
    if (stopping_) return;  // the jobs queued are not started: no one waits for their verdict
    const Job job = std::move(jobs_.front());
    jobs_.pop_front();
    --idle_;
    check(lock, job.conninfo, job.tickets);
    checking_.erase(job.conninfo);
    ++idle_;
  }
}

void AnswerWatchdog::check(std::unique_lock<std::mutex>& lock, const std::string& conninfo,
                           const std::vector<std::uint64_t>& expired) {
  std::vector<std::uint64_t> tickets;
  std::vector<Session> sessions;
  std::chrono::milliseconds budget{0};
  for (const std::uint64_t ticket : expired) {
    const auto it = entries_.find(ticket);
    if (it == entries_.end()) continue;  // disarmed while its job was queued
    tickets.push_back(ticket);
    sessions.push_back(it->second.watched->session);
    budget = std::max(budget, check_budget(*it->second.watched));
  }
  if (tickets.empty()) return;
  lock.unlock();
  std::vector<bool> running;
  bool refused = false;
  std::string why;
  try {
    running = check_(conninfo, budget, sessions);
  } catch (const std::exception& e) {
    refused = true;
    why = e.what();
  } catch (...) {
    refused = true;
    why = "the check failed";
  }
  running.resize(sessions.size(), true);
  lock.lock();
  // Rate-limited: a database that keeps refusing says so once every kRefusalLogEvery (logged with
  // the mutex released, as below: a log sink may be slow, and disarm() waits for no check).
  int warn_since = 0;  // refusals to warn of (0: no warning)
  if (refused) {
    Refusals& f = refusals_[conninfo];
    ++f.since;
    const auto at = Clock::now();
    if (!f.ever || at - f.logged >= kRefusalLogEvery) {
      warn_since = f.since;
      f.logged = at;
      f.ever = true;
      f.since = 0;
    }
  }
  const auto after = Clock::now();
  int taken = 0;
  for (std::size_t k = 0; k < tickets.size(); ++k) {
    const auto it = entries_.find(tickets[k]);
    if (it == entries_.end()) continue;  // its answer came during the check: the connection is fine
    Entry& e = it->second;
    bool may_run = running[k];
    if (refused) {
      may_run = ++e.refused < kRefusalsUnreachable;  // says nothing, up to a point
      if (!may_run) ++taken;
    } else {
      e.refused = 0;
    }
    if (may_run) {
      e.deadline = after + e.watched->wait;
    } else {
      ::shutdown(e.watched->fd, SHUT_RDWR);  // libpq's wait ends: the connection is lost
      e.fired = true;
    }
  }
  if (warn_since == 0 && taken == 0) return;
  lock.unlock();
  if (warn_since > 0) {
    spdlog::warn(
        "store: the answer watchdog's check was refused ({} time(s) since the last warning): "
        "{}; a statement without an answer whose check is refused {} times in a row is taken "
        "as unreachable",
        warn_since, why, kRefusalsUnreachable);
  }
  if (taken > 0) {
    spdlog::warn(
        "store: {} statement(s) without an answer taken as unreachable: their checks were "
        "refused {} times in a row",
        taken, kRefusalsUnreachable);
  }
  lock.lock();
}

Watch::Watch(AnswerWatchdog& dog, const Watched& w)
    : dog_(dog), on_(w.wait.count() > 0 && w.fd >= 0) {
  if (on_) ticket_ = dog_.arm(w);
}

bool Watch::end() {
  if (on_) {
    fired_ = dog_.disarm(ticket_);
    on_ = false;
  }
  return fired_;
}

}  // namespace pingpong::store::database
