#include "server/store/writer_thread.hpp"

#include <spdlog/spdlog.h>
#include <iostream>

#include "server/store/errors.hpp"

namespace pingpong::store {

void WriterThread::start(database::Connection& db) {
  thread_ = std::thread([this, &db] { run(db); });
}

void WriterThread::run(database::Connection& db) {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
    if (jobs_.empty()) break;  // stopping, queue drained
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    ++running_;
    lock.unlock();
    try {
      job(db);
    } catch (const std::exception& e) {
      spdlog::error("store: {}: a write failed: {}", where_, e.what());
      lock.lock();
      if (error_.empty()) error_ = e.what();
      lock.unlock();
    }
    lock.lock();
    --running_;
    if (jobs_.empty() && running_ == 0) idle_.notify_all();
  }
}

void WriterThread::post(Job job) {
  {
    std::lock_guard lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  wake_.notify_one();
}

void WriterThread::flush() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [&] { return jobs_.empty() && running_ == 0; });
  if (!error_.empty()) {
    const std::string e = std::move(error_);
    error_.clear();
    throw StoreError(where_ + ": a write failed: " + e);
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
