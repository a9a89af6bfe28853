// The store's writer thread: ONE writer connection, a queue of jobs run on its own thread, the
// connection's prepared statements cached. Internal to server/store.
//
// PostgreSQL (issue 20): the connection is replaced when it is lost (the server restarted, the
// network broke). Before each job a connection found closed is replaced, so nothing is sent on
// it; a job whose connection is lost under it runs again on the new one when nothing of it can
// have been committed (lost inside its transaction, before COMMIT), or when its Replay says it is
// safe whatever happened. While the database is down, jobs wait for it with a bounded backoff
// (50 ms doubling to 2 s) for up to `outage_wait` from the loss; after that they fail at once
// (one connection attempt per backoff step) until it is back, except kDeferred ones, kept and
// written once it is. One warning when the connection is lost, one line when it is back (with
// how many writes failed meanwhile); not a line per write.
#pragma once

#include "server/store/database/connection.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <unordered_map>
#include <vector>

namespace pingpong::store {

using Job = std::function<void(database::Connection&)>;
// A new writer connection (PostgreSQL); throws when it cannot connect.
using Connect = std::function<std::unique_ptr<database::Connection>()>;

// What a job may do again on a new connection when the old one was lost under it.
enum class Replay {
  // Only when nothing of it can have been committed (lost before COMMIT was sent); when the
  // connection broke during its COMMIT (or during a statement outside a transaction) it fails,
  // reported: whether it was written is unknown, and it is not replayed into a duplicate.
  kIfNotCommitted,
  // Whatever happened: the job is idempotent (absolute updates, a notice whose receivers drop
  // repeats, an insert that first looks for its natural key when replaying_in_doubt()).
  kAlways,
  // kAlways, and nobody waits for it (posted): when the outage outlasts outage_wait it is kept
  // (up to kDeferredKept) and written, in order, once the database is back, before any later job;
  // one whose connection is lost under it 3 times in all (as any job) is dropped and reported.
  kDeferred,
};

class WriterThread {
 public:
  // `where`: the file's name (or the URL), for the messages.
  explicit WriterThread(std::string where) : where_(std::move(where)) {}
  ~WriterThread() { stop(); }
  WriterThread(const WriterThread&) = delete;
  WriterThread& operator=(const WriterThread&) = delete;

  // Starts the thread on `db` (which must outlive stop()). With `connect` (PostgreSQL), a lost
  // connection is replaced by one of connect()'s, stored in `db`.
  void start(std::unique_ptr<database::Connection>& db, Connect connect = {},
             std::chrono::milliseconds outage_wait = std::chrono::seconds(10));
  // Why a posted job was not made, for good: it threw (a statement's error), its connection was
  // lost under it kLossesPerJob times, no room was left to keep it through an outage, or the
  // database was still unavailable at the stop.
  // `cause` says which: kNoRoom and kStop drop the kept writes posted after it as well (the
  // stop: all of them; no room: those that find none either), kFailed and kLost only this one.
  enum class Drop { kFailed, kLost, kNoRoom, kStop };
  using Dropped = std::function<void(Drop cause, const std::string& why)>;
  // Queues a job. A job that throws is printed on standard error and reported by flush(); with
  // `dropped`, that is told instead of the line on standard error (flush() still reports it).
  void post(Job job, Replay replay = Replay::kIfNotCommitted, Dropped dropped = {});
  // A job that takes many items at once (PostgreSQL's notices: one statement for several).
  using BatchJob = std::function<void(database::Connection&, const std::vector<std::string>&)>;
  // Queues `item` for `run`: added to the last queued job when that is a batch of the same
  // `kind` not yet started and under kBatchMax items (it runs after every job queued before the
  // item, and before any queued after), else a new batch. Replayed as kAlways.
  void post_batched(const void* kind, std::string item, BatchJob run);
  static constexpr std::size_t kBatchMax = 16;
  // Runs `f` on the writer thread and waits for its result (exceptions are rethrown here, and
  // not printed: the caller reports them).
  template <class F>
  auto call(F f, Replay replay = Replay::kIfNotCommitted)
      -> decltype(f(std::declval<database::Connection&>())) {
    using R = decltype(f(std::declval<database::Connection&>()));
    auto promise = std::make_shared<std::promise<R>>();
    auto result = promise->get_future();
    Queued q;
    q.replay = replay;
    // Run again after a lost connection when the replay allows: its result is set once.
    q.job = [promise, f = std::move(f)](database::Connection& db) mutable {
      if constexpr (std::is_void_v<R>) {
        f(db);
        promise->set_value();
      } else {
        promise->set_value(f(db));
      }
    };
    q.failed = [promise](std::exception_ptr e) { promise->set_exception(std::move(e)); };
    enqueue(std::move(q));
    return result.get();
  }
  // Waits until every queued job has run; StoreError if one failed since the last flush, or
  // when writes are kept for a database that is not back.
  void flush();
  // Drains the queue and joins the thread.
  void stop();

  // A prepared statement of the writer connection (on the writer thread only), cached; reset
  // and unbound.
  database::Statement& stmt(database::Connection& db, const std::string& sql);
  // In a job: it runs again after its connection was lost while it may have been committed; an
  // insert looks for its natural key first (was it written?).
  bool replaying_in_doubt() const { return in_doubt_; }
  // Whether the writer's connection is up (false from a loss until a job reconnects).
  bool connected() const { return connected_; }
  // In a job: whether the connection came back from an outage less than `ago` ago.
  bool reconnected_within(std::chrono::milliseconds ago) const {
    return reconnected_ && std::chrono::steady_clock::now() - reconnected_at_ < ago;
  }
  // When not connected: queues a reconnection (a job that writes nothing), without waiting.
  void probe();
  static constexpr std::size_t kDeferredKept = 4096;
  // How many kDeferred jobs are kept for a database that is not back yet, the one being written
  // now included (taken out of the queue while it runs): 0 once every kept job has run.
  std::size_t kept() {
    std::lock_guard lock(mutex_);
    return deferred_.size() + (writing_kept_ ? 1 : 0);
  }

 private:
  struct Queued {
    Job job;
    Replay replay = Replay::kIfNotCommitted;
    bool in_doubt = false;  // a replay after a loss during its commit
    int losses = 0;         // how often its connection was lost under it (3 fail it)
    bool probe = false;     // probe()'s, which writes nothing
    // post_batched()'s: its items (added to while it waits in the queue) and their kind.
    std::shared_ptr<std::vector<std::string>> batch;
    const void* batch_kind = nullptr;
    // call()'s: handed the failure (not printed); a posted job's goes to the log and flush().
    std::function<void(std::exception_ptr)> failed;
    Dropped dropped;       // post()'s: told a posted job's failure, which it logs
    bool no_room = false;  // a kDeferred job refused: the kept jobs were kDeferredKept
  };
  enum class Outcome { kDone, kFailed, kLost };

  void enqueue(Queued q);
  void run();
  // Runs one job (again after a lost connection, as its replay allows); nullptr when done or
  // deferred, else the failure.
  std::exception_ptr execute(Queued& q);
  Outcome attempt(Queued& q, std::exception_ptr& error);
  void report(Queued& q, std::exception_ptr error);
  std::exception_ptr too_many_losses(const Queued& q, const std::exception_ptr& error);
  bool ready();                // a live connection, reconnecting within the outage's budget
  bool ready_and_caught_up();  // ready(), and the deferred jobs written
  void lose(const std::string& why);
  void recovered();

  std::string where_;
  std::unordered_map<std::string, std::unique_ptr<database::Statement>> statements_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<Queued> jobs_;
  std::deque<Queued> deferred_;  // under mutex_
  bool writing_kept_ = false;    // under mutex_: deferred_'s front is out of it, running
  int running_ = 0;
  bool stopping_ = false;
  std::string error_;
  std::thread thread_;

  std::unique_ptr<database::Connection>* db_ = nullptr;
  Connect connect_;
  std::chrono::milliseconds outage_wait_{10000};
  // The outage (the writer thread's alone).
  bool down_ = false;
  std::chrono::steady_clock::time_point down_since_, next_attempt_;
  std::chrono::milliseconds backoff_{0};
  std::string down_why_;
  int failed_in_outage_ = 0;
  bool reconnected_ = false;  // after an outage, at reconnected_at_
  std::chrono::steady_clock::time_point reconnected_at_;
  bool in_doubt_ = false;
  std::atomic<bool> connected_{true};
  std::atomic<bool> probe_queued_{false};
};

}  // namespace pingpong::store
