#include "server/store/database/answer_watchdog.hpp"

#include <sys/socket.h>

#include <algorithm>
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
  std::unique_lock lock(mutex_);
  const auto it = entries_.find(ticket);
  if (it == entries_.end()) return false;
  it->second.answered = true;  // a check under way leaves the socket alone now
  ++disarms_waiting_;
  checked_.wait(lock, [&] { return !it->second.checking; });
  --disarms_waiting_;
  const bool fired = it->second.fired;
  entries_.erase(it);
  return fired;
}

std::size_t AnswerWatchdog::disarms_waiting() {
  std::lock_guard lock(mutex_);
  return disarms_waiting_;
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
    // The expired watches without an answer, by how their database is reached: one check each.
    struct Group {
      std::chrono::milliseconds budget{0};
      std::vector<std::uint64_t> tickets;
      std::vector<Session> sessions;
    };
    std::map<std::string, Group> groups;
    const auto now = Clock::now();
    for (auto& [ticket, e] : entries_) {
      if (e.fired || e.answered || now < e.deadline) continue;
      e.checking = true;  // disarm() waits: the watch and its socket stay valid meanwhile
      Group& g = groups[e.watched->conninfo];
      g.budget = std::max(g.budget, check_budget(*e.watched));
      g.tickets.push_back(ticket);
      g.sessions.push_back(e.watched->session);
    }
    if (groups.empty()) continue;
    std::vector<std::pair<const Group*, std::vector<bool>>> results;
    lock.unlock();
    for (const auto& [conninfo, g] : groups) {
      std::vector<bool> running;
      try {
        running = check_(conninfo, g.budget, g.sessions);
      } catch (...) {
        running.clear();  // a check that fails says nothing: waited for, checked again
      }
      running.resize(g.sessions.size(), true);
      results.emplace_back(&g, std::move(running));
    }
    lock.lock();
    const auto after = Clock::now();
    for (const auto& [g, running] : results) {
      for (std::size_t k = 0; k < g->tickets.size(); ++k) {
        Entry& e = entries_.at(g->tickets[k]);  // still there: disarm() waits for the check
        e.checking = false;
        if (e.answered) continue;  // its answer came during the check: the connection is fine
        if (running[k]) {
          e.deadline = after + e.watched->wait;
        } else {
          ::shutdown(e.watched->fd, SHUT_RDWR);  // libpq's wait ends: the connection is lost
          e.fired = true;
        }
      }
    }
    checked_.notify_all();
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
