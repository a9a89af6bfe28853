#include "server/store/writer_thread.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "server/store/errors.hpp"

namespace pingpong::store {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::chrono::milliseconds kFirstBackoff{50};
constexpr std::chrono::milliseconds kMaxBackoff{2000};
constexpr int kLossesPerJob = 3;  // a job that loses its connection this often fails

std::string what_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "unknown error";
  }
}

}  // namespace

void WriterThread::start(std::unique_ptr<database::Connection>& db, Connect connect,
                         std::chrono::milliseconds outage_wait) {
  db_ = &db;
  connect_ = std::move(connect);
  outage_wait_ = outage_wait;
  thread_ = std::thread([this] { run(); });
}

void WriterThread::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
    if (jobs_.empty()) break;  // stopping, queue drained
    Queued q = std::move(jobs_.front());
    jobs_.pop_front();
    ++running_;
    lock.unlock();
    if (std::exception_ptr error = execute(q)) report(q, std::move(error));
    lock.lock();
    --running_;
    if (jobs_.empty() && running_ == 0) idle_.notify_all();
  }
  // Writes kept for the database: one last chance, then said to be lost.
  if (!deferred_.empty() && connect_) {
    lock.unlock();
    const bool written = ready_and_caught_up();
    lock.lock();
    if (!written && !deferred_.empty()) {
      spdlog::error(
          "store: {}: {} write(s) not made: the database was unavailable until the stop "
          "({})",
          where_, deferred_.size(), down_why_);
      // Told with the lock released: a callback may ask the writer (kept(), flush()), which
      // takes it (a job it posts now is not run). The jobs stay in deferred_ (flush() says so).
      std::vector<Dropped> told;
      for (const Queued& d : deferred_) {
        if (d.dropped) told.push_back(d.dropped);
      }
      const std::string why = "the database was unavailable until the stop (" + down_why_ + ")";
      lock.unlock();
      for (const Dropped& d : told) d(Drop::kStop, why);
      lock.lock();
    }
  }
  if (down_ && failed_in_outage_ > 0) {
    spdlog::error(
        "store: {}: {} write(s) failed while the database was unavailable, until the "
        "stop (reported to their callers)",
        where_, failed_in_outage_);
  }
}

void WriterThread::report(Queued& q, std::exception_ptr error) {
  if (down_ && !q.probe) ++failed_in_outage_;
  if (q.failed) {
    q.failed(std::move(error));
    return;
  }
  const std::string why = what_of(error);
  if (q.dropped) {
    q.dropped(q.no_room                   ? Drop::kNoRoom
              : q.losses >= kLossesPerJob ? Drop::kLost
                                          : Drop::kFailed,
              why);
  } else if (!down_) {
    spdlog::error("store: {}: a write failed: {}", where_, why);
  }
  std::lock_guard lock(mutex_);
  if (error_.empty()) error_ = why;
}

std::exception_ptr WriterThread::execute(Queued& q) {
  for (;;) {
    if (connect_ && !ready_and_caught_up()) {
      if (q.replay == Replay::kDeferred) {
        std::lock_guard lock(mutex_);
        if (deferred_.size() < kDeferredKept) {
          deferred_.push_back(std::move(q));
          return nullptr;
        }
        q.no_room = true;
      }
      return std::make_exception_ptr(
          StoreUnavailable(where_ + ": the database is unavailable (" + down_why_ + ")"));
    }
    std::exception_ptr error;
    switch (attempt(q, error)) {
      case Outcome::kDone:
        return nullptr;
      case Outcome::kFailed:
        return error;
      case Outcome::kLost:
        if (++q.losses >= kLossesPerJob) return too_many_losses(q, error);
        break;  // again, on a new connection
    }
  }
}

// One run of the job on the present connection.
WriterThread::Outcome WriterThread::attempt(Queued& q, std::exception_ptr& error) {
  in_doubt_ = q.in_doubt;
  try {
    q.job(**db_);
    in_doubt_ = false;
    return Outcome::kDone;
  } catch (const database::ConnectionLost& e) {
    in_doubt_ = false;
    error = std::current_exception();
    if (!connect_) return Outcome::kFailed;
    lose(e.what());
    if (e.in_doubt()) {
      if (q.replay == Replay::kIfNotCommitted) {
        error = std::make_exception_ptr(StoreUnavailable(
            where_ +
            ": the connection was lost during the write's commit, so whether it was "
            "written is unknown; it is not replayed (" +
            e.what() + ")"));
        return Outcome::kFailed;
      }
      q.in_doubt = true;
    }
    return Outcome::kLost;
  } catch (...) {
    in_doubt_ = false;
    error = std::current_exception();
    return Outcome::kFailed;
  }
}

// A live connection: the present one unless it was found closed, else a new one, tried with a
// backoff while the outage is younger than outage_wait_, then once per backoff step.
bool WriterThread::ready() {
  auto& db = *db_;
  if (db && db->alive()) return true;
  if (db) lose("the server closed the connection");  // found before the job: nothing was sent
  for (;;) {
    const auto now = Clock::now();
    if (now >= next_attempt_) {
      try {
        db = connect_();
        recovered();
        return true;
      } catch (const std::exception& e) {
        down_why_ = e.what();
        next_attempt_ = now + backoff_;
        backoff_ = std::min(backoff_ * 2, kMaxBackoff);
      }
    }
    const auto give_up = down_since_ + outage_wait_;
    std::unique_lock lock(mutex_);
    if (stopping_ || Clock::now() >= give_up) return false;
    wake_.wait_until(lock, std::min(next_attempt_, give_up), [this] { return stopping_; });
  }
}

std::exception_ptr WriterThread::too_many_losses(const Queued& q, const std::exception_ptr& error) {
  return std::make_exception_ptr(
      ConnectionLostTooOften(where_ + ": the connection was lost " + std::to_string(q.losses) +
                             " times under one write: " + what_of(error)));
}

// Ends: each round that does not return lost the connection under the first kept job, which is
// dropped (reported) at its kLossesPerJob-th loss, and no job is kept meanwhile.
bool WriterThread::ready_and_caught_up() {
  for (;;) {
    if (!ready()) return false;
    bool lost = false;
    for (;;) {
      Queued d;
      {
        std::lock_guard lock(mutex_);
        if (deferred_.empty()) break;
        d = std::move(deferred_.front());
        deferred_.pop_front();
        writing_kept_ = true;  // still kept() until it has run
      }
      const auto written = [this] {
        std::lock_guard lock(mutex_);
        writing_kept_ = false;
      };
      std::exception_ptr error;
      const Outcome o = attempt(d, error);
      if (o == Outcome::kLost) {
        if (++d.losses >= kLossesPerJob) {
          // Kept at the front, it would hold up every write after it.
          report(d, too_many_losses(d, error));
          written();
        } else {
          std::lock_guard lock(mutex_);
          deferred_.push_front(std::move(d));
          writing_kept_ = false;
        }
        lost = true;
        break;  // on a new connection
      }
      if (o == Outcome::kFailed) report(d, std::move(error));
      written();
    }
    if (!lost) return true;
  }
}

void WriterThread::lose(const std::string& why) {
  statements_.clear();  // they belong to the connection
  db_->reset();
  connected_ = false;
  down_why_ = why;
  if (down_) return;
  down_ = true;
  down_since_ = Clock::now();
  next_attempt_ = down_since_;
  backoff_ = kFirstBackoff;
  failed_in_outage_ = 0;
  spdlog::warn("store: {}: lost the connection to the database ({}); reconnecting", where_, why);
}

void WriterThread::recovered() {
  connected_ = true;
  if (!down_) return;
  down_ = false;
  reconnected_ = true;
  reconnected_at_ = Clock::now();
  const double seconds = std::chrono::duration<double>(Clock::now() - down_since_).count();
  if (failed_in_outage_ > 0) {
    spdlog::warn(
        "store: {}: connected to the database again after {:.1f} s; {} write(s) failed "
        "meanwhile (reported to their callers)",
        where_, seconds, failed_in_outage_);
  } else {
    spdlog::info("store: {}: connected to the database again after {:.1f} s", where_, seconds);
  }
}

void WriterThread::enqueue(Queued q) {
  {
    std::lock_guard lock(mutex_);
    jobs_.push_back(std::move(q));
  }
  wake_.notify_one();
}

void WriterThread::post(Job job, Replay replay, Dropped dropped) {
  Queued q;
  q.job = std::move(job);
  q.replay = replay;
  q.dropped = std::move(dropped);
  enqueue(std::move(q));
}

void WriterThread::post_batched(const void* kind, std::string item, BatchJob run) {
  {
    std::lock_guard lock(mutex_);
    if (!jobs_.empty() && jobs_.back().batch_kind == kind &&
        jobs_.back().batch->size() < kBatchMax) {
      jobs_.back().batch->push_back(std::move(item));
      return;  // that job is queued, not started: the thread is not woken again for it
    }
    Queued q;
    q.replay = Replay::kAlways;
    q.batch = std::make_shared<std::vector<std::string>>();
    q.batch->push_back(std::move(item));
    q.batch_kind = kind;
    q.job = [items = q.batch, run = std::move(run)](database::Connection& db) { run(db, *items); };
    jobs_.push_back(std::move(q));
  }
  wake_.notify_one();
}

void WriterThread::probe() {
  if (connected_ || !connect_ || probe_queued_.exchange(true)) return;
  Queued q;
  q.replay = Replay::kAlways;
  q.job = [this](database::Connection&) { probe_queued_ = false; };
  q.failed = [this](std::exception_ptr) { probe_queued_ = false; };
  q.probe = true;  // not a write: not counted
  enqueue(std::move(q));
}

void WriterThread::flush() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [&] { return jobs_.empty() && running_ == 0; });
  if (!error_.empty()) {
    const std::string e = std::move(error_);
    error_.clear();
    throw StoreError(where_ + ": a write failed: " + e);
  }
  if (!deferred_.empty()) {
    throw StoreUnavailable(where_ + ": " + std::to_string(deferred_.size()) +
                           " write(s) wait for the database to come back");
  }
}

void WriterThread::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

database::Statement& WriterThread::stmt(database::Connection& db, const std::string& sql) {
  auto& slot = statements_[sql];
  if (!slot) slot = std::make_unique<database::Statement>(db, sql);
  slot->reset();
  slot->clear_bindings();
  return *slot;
}

}  // namespace pingpong::store
