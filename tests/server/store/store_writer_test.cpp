// The store's writer thread when its connection is lost (issue 20, writer_thread.hpp), on a fake
// database whose connection breaks where a test says: before a job (a restarted server closed
// it), inside a transaction before COMMIT, during COMMIT after the rows were committed, or for
// as long as the server is down. What each job's Replay allows is checked row by row: replayed
// when nothing was committed, never replayed into a duplicate when in doubt (reported instead,
// or the job looks for its natural key), waited for within outage_wait, kept when deferred; and
// the batches of post_batched.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/store/database/connection.hpp"
#include "server/store/errors.hpp"
#include "server/store/writer_thread.hpp"

namespace pingpong::store {
namespace {

using std::chrono::milliseconds;

// The fake server: its committed rows (a row is a string), its restarts and its faults.
struct Server {
  std::mutex mutex;
  std::vector<std::string> rows;
  std::atomic<int> generation{0};  // a restart closes every connection of the one before
  std::atomic<bool> down{false};   // connecting fails
  std::atomic<int> connects{0};
  std::atomic<int> lose_in_transaction{0};  // the next N statements inside BEGIN lose it
  std::atomic<int> lose_after_commit{0};    // the next N COMMITs apply, then lose it

  int count(const std::string& row) {
    std::lock_guard lock(mutex);
    int n = 0;
    for (const auto& r : rows) n += r == row ? 1 : 0;
    return n;
  }
  void restart() { ++generation; }
};

class FakeConnection final : public database::Connection {
 public:
  explicit FakeConnection(Server& s) : server_(s), generation_(s.generation) {}
  std::unique_ptr<database::StatementImpl> prepare(const std::string&) override {
    throw database::Error("the fake has no statements");
  }
  // "INSERT x" writes the row x (in the transaction, or at once outside one).
  void exec(const std::string& sql) override {
    check();
    if (in_transaction_ && server_.lose_in_transaction > 0) {
      --server_.lose_in_transaction;
      lost("lost inside the transaction", false);
    }
    const std::string row = sql.substr(sql.find(' ') + 1);
    if (in_transaction_ && row == "lose") lost("lost inside the transaction, always", false);
    if (in_transaction_) {
      pending_.push_back(row);
    } else {
      std::lock_guard lock(server_.mutex);
      server_.rows.push_back(row);
    }
  }
  void begin() override {
    check();
    in_transaction_ = true;
  }
  void begin_snapshot() override { begin(); }
  void commit() override {
    check();
    {
      std::lock_guard lock(server_.mutex);
      server_.rows.insert(server_.rows.end(), pending_.begin(), pending_.end());
    }
    pending_.clear();
    in_transaction_ = false;
    if (server_.lose_after_commit > 0) {
      --server_.lose_after_commit;
      lost("lost during COMMIT", true);
    }
  }
  void rollback() override {
    pending_.clear();
    in_transaction_ = false;
  }
  bool broken() const override { return dead_; }
  bool alive() override { return !dead_ && generation_ == server_.generation && !server_.down; }

 private:
  void check() {
    if (dead_ || generation_ != server_.generation || server_.down) {
      lost("the server closed the connection", !in_transaction_);
    }
  }
  [[noreturn]] void lost(const char* what, bool in_doubt) {
    dead_ = true;
    pending_.clear();
    throw database::ConnectionLost(what, in_doubt);
  }
  Server& server_;
  int generation_;
  std::vector<std::string> pending_;
  bool in_transaction_ = false;
  bool dead_ = false;
};

class StoreWriterTest : public ::testing::Test {
 protected:
  void start(milliseconds outage_wait = milliseconds(10000)) {
    db_ = std::make_unique<FakeConnection>(server_);
    writer_.start(
        db_,
        [this]() -> std::unique_ptr<database::Connection> {
          if (server_.down) throw database::Error("connection refused");
          ++server_.connects;
          return std::make_unique<FakeConnection>(server_);
        },
        outage_wait);
  }
  // A job that writes `row` in one transaction.
  static Job insert(const std::string& row) {
    return [row](database::Connection& db) {
      database::Transaction tx(db);
      db.exec("INSERT " + row);
      tx.commit();
    };
  }
  // Retries `f` (a flush) until it no longer throws or 30 s have passed.
  template <class F>
  bool eventually(F f) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
      try {
        f();
        return true;
      } catch (const StoreError&) {
      }
      std::this_thread::sleep_for(milliseconds(20));
    }
    return false;
  }

  Server server_;
  std::unique_ptr<database::Connection> db_;
  WriterThread writer_{"fake"};  // after db_: stopped before it goes
};

TEST_F(StoreWriterTest, AWriteLostInsideItsTransactionIsReplayedOnANewConnection) {
  start();
  server_.lose_in_transaction = 1;
  EXPECT_NO_THROW(writer_.call([](database::Connection& db) { insert("r1")(db); }));
  EXPECT_EQ(server_.count("r1"), 1);
  EXPECT_EQ(server_.connects, 1);
  EXPECT_TRUE(writer_.connected());
  EXPECT_NO_THROW(writer_.flush());
}

TEST_F(StoreWriterTest, AConnectionTheServerClosedIsReplacedBeforeTheJob) {
  start();
  server_.restart();
  // An autocommit write: had it been sent on the closed connection, its fate would be unknown.
  EXPECT_NO_THROW(writer_.call([](database::Connection& db) { db.exec("INSERT a1"); }));
  EXPECT_EQ(server_.count("a1"), 1);
  EXPECT_EQ(server_.connects, 1);
}

TEST_F(StoreWriterTest, AWriteLostDuringItsCommitIsReportedNotReplayed) {
  start();
  server_.lose_after_commit = 1;
  try {
    writer_.call([](database::Connection& db) { insert("r1")(db); });
    ADD_FAILURE() << "no error";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("whether it was written is unknown"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(server_.count("r1"), 1) << "committed once, not replayed";
  // The writer carries on, on a new connection.
  EXPECT_NO_THROW(writer_.call([](database::Connection& db) { insert("r2")(db); }));
  EXPECT_EQ(server_.count("r2"), 1);
}

TEST_F(StoreWriterTest, AnIdempotentWriteReplayedInDoubtLooksForItsKeyFirst) {
  start();
  server_.lose_after_commit = 1;
  int runs = 0;
  EXPECT_NO_THROW(writer_.call(
      [&](database::Connection& db) {
        ++runs;
        if (writer_.replaying_in_doubt() && server_.count("r1") > 0) return;  // written
        insert("r1")(db);
      },
      Replay::kAlways));
  EXPECT_EQ(runs, 2);
  EXPECT_EQ(server_.count("r1"), 1);
  // A posted one the same way; nothing for flush to report.
  server_.lose_after_commit = 1;
  writer_.post(
      [&](database::Connection& db) {
        if (writer_.replaying_in_doubt() && server_.count("p1") > 0) return;
        insert("p1")(db);
      },
      Replay::kAlways);
  EXPECT_NO_THROW(writer_.flush());
  EXPECT_EQ(server_.count("p1"), 1);
}

TEST_F(StoreWriterTest, AWriteWaitsForADatabaseThatComesBackWithinOutageWait) {
  start(milliseconds(30000));
  server_.down = true;
  server_.restart();
  auto done = std::async(std::launch::async, [this] {
    writer_.call([](database::Connection& db) { insert("w1")(db); });
  });
  // Still waiting while the server is down (it cannot have written).
  EXPECT_EQ(done.wait_for(milliseconds(200)), std::future_status::timeout);
  EXPECT_EQ(server_.count("w1"), 0);
  server_.down = false;
  EXPECT_NO_THROW(done.get());
  EXPECT_EQ(server_.count("w1"), 1);
  EXPECT_TRUE(writer_.connected());
}

TEST_F(StoreWriterTest, PastOutageWaitWritesFailAtOnceAndDeferredOnesAreKeptUntilItIsBack) {
  start(milliseconds(100));
  server_.down = true;
  server_.restart();
  try {
    writer_.call([](database::Connection& db) { insert("f1")(db); });
    ADD_FAILURE() << "no error";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("the database is unavailable"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("connection refused"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(writer_.connected());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(writer_.call([](database::Connection& db) { insert("f2")(db); }), StoreError);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, milliseconds(3000)) << "failed at once";
  writer_.post(insert("d1"), Replay::kDeferred);
  writer_.post(insert("d2"), Replay::kDeferred);
  try {
    writer_.flush();
    ADD_FAILURE() << "flush did not say writes wait";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("2 write(s) wait for the database"), std::string::npos)
        << e.what();
  }
  server_.down = false;
  // Back: the next attempt (a probe, as GET /api/health sends) writes the kept ones, in order.
  EXPECT_TRUE(eventually([&] {
    writer_.probe();
    writer_.flush();
  }));
  EXPECT_TRUE(writer_.connected());
  EXPECT_EQ(server_.count("d1"), 1);
  EXPECT_EQ(server_.count("d2"), 1);
  EXPECT_EQ(server_.count("f1") + server_.count("f2"), 0);
  std::lock_guard lock(server_.mutex);
  EXPECT_EQ(server_.rows, (std::vector<std::string>{"d1", "d2"}));
}

// A kept job being written (out of the queue of kept jobs while it runs) is still kept(): a
// caller that finds its flush() refused and then asks (MatchRecorder::finish) does not take the
// end for written while it is being written.
TEST_F(StoreWriterTest, AKeptJobIsKeptUntilItHasRun) {
  start(milliseconds(100));
  server_.down = true;
  server_.restart();
  std::promise<void> running, release;
  std::shared_future<void> released = release.get_future().share();
  writer_.post(
      [&running, released](database::Connection& db) {
        running.set_value();
        released.wait();
        insert("end")(db);
      },
      Replay::kDeferred);
  EXPECT_THROW(writer_.flush(), StoreError);
  EXPECT_EQ(writer_.kept(), 1u);
  server_.down = false;
  // Back: a probe (once its backoff step has passed) writes the kept job first.
  std::future<void> run = running.get_future();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (run.wait_for(milliseconds(20)) != std::future_status::ready &&
         std::chrono::steady_clock::now() < deadline) {
    writer_.probe();
  }
  ASSERT_EQ(run.wait_for(milliseconds(0)), std::future_status::ready) << "never written";
  EXPECT_EQ(writer_.kept(), 1u) << "a kept job being written is not kept any more";
  release.set_value();
  EXPECT_TRUE(eventually([&] { writer_.flush(); }));
  EXPECT_EQ(writer_.kept(), 0u);
  EXPECT_EQ(server_.count("end"), 1);
}

// A kept job still not written at the stop (the database down) is told it was dropped with the
// writer's lock released: its callback may ask the writer (here kept(), which takes the lock)
// without deadlocking the stop.
TEST_F(StoreWriterTest, AKeptJobDroppedAtTheStopIsToldWithoutTheWritersLock) {
  start(milliseconds(100));
  server_.down = true;
  server_.restart();
  std::atomic<long> kept_when_told{-1};
  std::string why;
  std::atomic<bool> stop_said{false};
  writer_.post(insert("k"), Replay::kDeferred, [&](WriterThread::Drop cause, const std::string& w) {
    stop_said = cause == WriterThread::Drop::kStop;
    why = w;
    kept_when_told = static_cast<long>(writer_.kept());
  });
  EXPECT_THROW(writer_.flush(), StoreError);
  writer_.stop();
  EXPECT_EQ(kept_when_told, 1) << "not told";
  EXPECT_TRUE(stop_said) << "not told it was the stop";
  EXPECT_NE(why.find("the database was unavailable until the stop"), std::string::npos) << why;
  EXPECT_EQ(server_.count("k"), 0);
}

// A kept (deferred) job that loses the connection whenever it runs is dropped, reported, after
// kLossesPerJob losses as any other job, rather than kept at the front of the kept jobs for
// ever: the ones after it are written, and so are new ones.
TEST_F(StoreWriterTest, AKeptJobThatKeepsLosingItsConnectionIsDroppedAndTheOthersAreWritten) {
  start(milliseconds(100));
  server_.down = true;
  server_.restart();
  writer_.post(insert("lose"), Replay::kDeferred);  // the fake loses the connection at its row
  writer_.post(insert("d1"), Replay::kDeferred);
  EXPECT_THROW(writer_.flush(), StoreError);  // 2 write(s) wait for the database
  server_.down = false;
  std::string reported;
  EXPECT_TRUE(eventually([&] {
    writer_.probe();
    try {
      writer_.flush();
    } catch (const StoreError& e) {
      reported += std::string(e.what()) + "\n";
      throw;
    }
  })) << reported;
  EXPECT_NE(reported.find("the connection was lost 3 times under one write"), std::string::npos)
      << reported;
  EXPECT_EQ(server_.count("d1"), 1);
  EXPECT_EQ(server_.count("lose"), 0);
  EXPECT_NO_THROW(writer_.call([](database::Connection& db) { insert("after")(db); }));
  EXPECT_EQ(server_.count("after"), 1);
  EXPECT_NO_THROW(writer_.flush());
}

TEST_F(StoreWriterTest, AJobThatKeepsLosingItsConnectionFails) {
  start();
  server_.lose_in_transaction = 10;
  EXPECT_THROW(writer_.call([](database::Connection& db) { insert("x")(db); }), StoreError);
  EXPECT_EQ(server_.count("x"), 0);
  server_.lose_in_transaction = 0;
  EXPECT_NO_THROW(writer_.call([](database::Connection& db) { insert("y")(db); }));
}

// post_batched (PostgreSQL's notices): items queued one after another while the writer is busy
// go to one job; a job queued between them starts a new batch, so each item still runs after
// every job queued before it and before any queued after.
TEST_F(StoreWriterTest, ItemsQueuedTogetherGoInOneBatchInTheirOrderAmongTheOtherJobs) {
  start();
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::vector<std::string> seen;  // the writer thread's, read after flush
  writer_.post([released](database::Connection&) { released.wait(); });  // holds the queue
  static const char kKind = 0;
  const auto batch = [&seen](database::Connection&, const std::vector<std::string>& items) {
    std::string joined;
    for (const auto& i : items) joined += (joined.empty() ? "" : "+") + i;
    seen.push_back(joined);
  };
  writer_.post_batched(&kKind, "a", batch);
  writer_.post_batched(&kKind, "b", batch);
  writer_.post([&seen](database::Connection&) { seen.push_back("job"); });
  writer_.post_batched(&kKind, "c", batch);
  for (int i = 0; i < static_cast<int>(WriterThread::kBatchMax) + 1; ++i) {
    writer_.post_batched(&kKind, "d", batch);
  }
  release.set_value();
  writer_.flush();
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0], "a+b");
  EXPECT_EQ(seen[1], "job");
  EXPECT_EQ(seen[2].substr(0, 4), "c+d+");
  EXPECT_EQ(std::count(seen[2].begin(), seen[2].end(), '+') + 1,
            static_cast<long>(WriterThread::kBatchMax))
      << "a batch holds at most kBatchMax";
  EXPECT_EQ(seen[3], "d+d");
}

}  // namespace
}  // namespace pingpong::store
