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
    struct Result {
      const Group* group;
      std::vector<bool> running;
      bool refused = false;
    };
    std::vector<Result> results;
    std::vector<std::string> warnings;
    lock.unlock();
    for (const auto& [conninfo, g] : groups) {
      Result r{&g, {}};
      std::string why;
      try {
        r.running = check_(conninfo, g.budget, g.sessions);
      } catch (const std::exception& e) {
        r.refused = true;
        why = e.what();
      } catch (...) {
        r.refused = true;
        why = "the check failed";
      }
      if (r.refused) {
        // Rate-limited: a database that keeps refusing says so once every kRefusalLogEvery.
        Refusals& f = refusals_[conninfo];
        ++f.since;
        const auto at = Clock::now();
        if (!f.ever || at - f.logged >= kRefusalLogEvery) {
          warnings.push_back("store: the answer watchdog's check was refused (" +
                             std::to_string(f.since) + " time(s) since the last warning): " + why +
                             "; a statement without an answer whose check is refused " +
                             std::to_string(kRefusalsUnreachable) +
                             " times in a row is taken as unreachable");
          f.logged = at;
          f.ever = true;
          f.since = 0;
        }
      }
      r.running.resize(g.sessions.size(), true);
      results.push_back(std::move(r));
    }
    for (const auto& w : warnings) spdlog::warn("{}", w);
    warnings.clear();
    lock.lock();
    const auto after = Clock::now();
    int taken = 0;
    for (const auto& r : results) {
      const Group* g = r.group;
      for (std::size_t k = 0; k < g->tickets.size(); ++k) {
        Entry& e = entries_.at(g->tickets[k]);  // still there: disarm() waits for the check
        e.checking = false;
        if (e.answered) continue;  // its answer came during the check: the connection is fine
        bool running = r.running[k];
        if (r.refused) {
          running = ++e.refused < kRefusalsUnreachable;  // says nothing, up to a point
          if (!running) ++taken;
        } else {
          e.refused = 0;
        }
        if (running) {
          e.deadline = after + e.watched->wait;
        } else {
          ::shutdown(e.watched->fd, SHUT_RDWR);  // libpq's wait ends: the connection is lost
          e.fired = true;
        }
      }
    }
    if (taken > 0) {
      warnings.push_back("store: " + std::to_string(taken) +
                         " statement(s) without an answer taken as unreachable: their checks "
                         "were refused " +
                         std::to_string(kRefusalsUnreachable) + " times in a row");
    }
    checked_.notify_all();
    if (!warnings.empty()) {
      lock.unlock();
      for (const auto& w : warnings) spdlog::warn("{}", w);
      lock.lock();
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
