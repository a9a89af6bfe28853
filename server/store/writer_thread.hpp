// The store's writer thread: ONE writer connection, a queue of jobs run on its own thread, the
// connection's prepared statements cached. Internal to server/store.
#pragma once

#include "server/store/database/connection.hpp"

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>

namespace pingpong::store {

using Job = std::function<void(database::Connection&)>;

class WriterThread {
 public:
  // `where`: the file's name, for the messages.
  explicit WriterThread(std::string where) : where_(std::move(where)) {}
  ~WriterThread() { stop(); }
  WriterThread(const WriterThread&) = delete;
  WriterThread& operator=(const WriterThread&) = delete;

  // Starts the thread on `db` (which must outlive stop()).
  void start(database::Connection& db);
  // Queues a job. A job that throws is printed on standard error and reported by flush().
  void post(Job job);
  // Runs `f` on the writer thread and waits for its result (exceptions are rethrown here).
  template <class F>
  auto call(F f) -> decltype(f(std::declval<database::Connection&>())) {
    using R = decltype(f(std::declval<database::Connection&>()));
    auto task = std::make_shared<std::packaged_task<R(database::Connection&)>>(std::move(f));
    auto result = task->get_future();
    post([task](database::Connection& db) { (*task)(db); });
    return result.get();
  }
  // Waits until every queued job has run; StoreError if one failed since the last flush.
  void flush();
  // Drains the queue and joins the thread.
  void stop();

  // A prepared statement of the writer connection (on the writer thread only), cached; reset
  // and unbound.
  database::Statement& stmt(database::Connection& db, const std::string& sql);

 private:
  void run(database::Connection& db);

  std::string where_;
  std::unordered_map<std::string, std::unique_ptr<database::Statement>> statements_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<Job> jobs_;
  int running_ = 0;
  bool stopping_ = false;
  std::string error_;
  std::thread thread_;
};

}  // namespace pingpong::store
