#include "server/store/database/answer_watchdog.hpp"

#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <algorithm>
#include <exception>
#include <string>
#include <utility>

namespace pingpong::store::database {

std::chrono::milliseconds check_budget(const Watched& w) {
  const std::chrono::milliseconds connect =
      w.connect_timeout > 0 ? std::chrono::seconds(w.connect_timeout) : kCheckCap;
  return std::min(connect, w.wait);
}

AnswerWatchdog::AnswerWatchdog(Check check, std::chrono::milliseconds tick)
    : check_(std::move(check)), tick_period_(tick) {}

AnswerWatchdog::~AnswerWatchdog() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  tick_.notify_all();
  if (thread_.joinable()) thread_.join();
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

void AnswerWatchdog::run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    tick_.wait_for(lock, tick_period_, [&] { return stopping_ || tick_now_; });
    tick_now_ = false;
    if (stopping_) break;
    // The expired watches without an answer, by how their database is reached: one check each,
    // one after the other, each on the watches still armed when it starts.
    std::map<std::string, std::vector<std::uint64_t>> groups;
    const auto now = Clock::now();
    for (const auto& [ticket, e] : entries_) {
      if (!e.fired && now >= e.deadline) groups[e.watched->conninfo].push_back(ticket);
    }
    for (const auto& [conninfo, tickets] : groups) {
      if (stopping_) break;
      check(lock, conninfo, tickets);
    }
  }
}

void AnswerWatchdog::check(std::unique_lock<std::mutex>& lock, const std::string& conninfo,
                           const std::vector<std::uint64_t>& expired) {
  std::vector<std::uint64_t> tickets;
  std::vector<Session> sessions;
  std::chrono::milliseconds budget{0};
  for (const std::uint64_t ticket : expired) {
    const auto it = entries_.find(ticket);
    if (it == entries_.end()) continue;  // disarmed during an earlier group's check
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
  if (refused) {
    // Rate-limited: a database that keeps refusing says so once every kRefusalLogEvery.
    Refusals& f = refusals_[conninfo];  // the run thread's alone
    ++f.since;
    const auto at = Clock::now();
    if (!f.ever || at - f.logged >= kRefusalLogEvery) {
      spdlog::warn(
          "store: the answer watchdog's check was refused ({} time(s) since the last warning): "
          "{}; a statement without an answer whose check is refused {} times in a row is taken "
          "as unreachable",
          f.since, why, kRefusalsUnreachable);
      f.logged = at;
      f.ever = true;
      f.since = 0;
    }
  }
  lock.lock();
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
  if (taken > 0) {
    lock.unlock();
    spdlog::warn(
        "store: {} statement(s) without an answer taken as unreachable: their checks were "
        "refused {} times in a row",
        taken, kRefusalsUnreachable);
    lock.lock();
  }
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
