// The writer's group commit: operations waiting while a batch runs go into the next batch, one
// transaction for all of them, each in its own savepoint (a throwing operation is rolled back
// alone), and a caller's future is ready only after COMMIT.
#include "queue_fixture.hpp"

#include <future>

namespace wbtest {
namespace {

// holds the writer thread inside an operation until released, so that everything submitted
// meanwhile waits for the next batch
class Gate {
public:
  explicit Gate(Writer &w) {
    auto started = std::make_shared<std::promise<void>>();
    auto started_f = started->get_future();
    held_ = w.submit([started, open = open_.get_future().share()](Db &) {
      started->set_value();
      open.wait();
    });
    started_f.wait();
  }
  ~Gate() { release(); }
  Gate(const Gate &) = delete;
  Gate &operator=(const Gate &) = delete;
  void release() {
    if (released_)
      return;
    released_ = true;
    open_.set_value();
    held_.get();
  }

private:
  std::promise<void> open_;
  std::future<void> held_;
  bool released_ = false;
};

class WriterTest : public ::testing::Test {
protected:
  void SetUp() override { open(1024); }
  void open(int max_batch) {
    writer_.reset();
    writer_ = std::make_unique<Writer>(db_.path, max_batch);
    writer_->run([](Db &db) { db.exec("CREATE TABLE IF NOT EXISTS t(x INTEGER PRIMARY KEY)"); });
  }
  Writer &w() { return *writer_; }
  // from `threads` threads, n operations each inserting x (op throws after its insert when x
  // is `bad`); returns the futures indexed by x
  std::vector<std::future<int>> submit_inserts(int threads, int n, int bad = -1) {
    std::vector<std::future<int>> futs(static_cast<std::size_t>(threads * n));
    std::vector<std::thread> ts;
    for (int t = 0; t < threads; ++t)
      ts.emplace_back([&, t] {
        for (int i = 0; i < n; ++i) {
          const int x = t * n + i;
          futs[static_cast<std::size_t>(x)] = w().submit([x, bad](Db &db) {
            db.prepare("INSERT INTO t(x) VALUES (?)").bind(1, x).run();
            if (x == bad)
              throw std::runtime_error("operation " + std::to_string(x) + " failed");
            return x;
          });
        }
      });
    for (auto &t : ts)
      t.join();
    return futs;
  }
  std::int64_t rows() { return scalar(w(), "SELECT COUNT(*) FROM t"); }

  QueueDb db_;
  std::unique_ptr<Writer> writer_;
};

TEST_F(WriterTest, ThrowingOperationIsRolledBackAloneInItsBatch) {
  constexpr int kBad = 17;
  Gate gate(w());
  const auto before = w().stats();
  auto futs = submit_inserts(4, 10, kBad);
  gate.release();
  for (int x = 0; x < 40; ++x) {
    auto &f = futs[static_cast<std::size_t>(x)];
    if (x == kBad) {
      EXPECT_THROW(
          try { f.get(); } catch (const std::runtime_error &e) {
            EXPECT_STREQ(e.what(), "operation 17 failed");
            throw;
          },
          std::runtime_error);
    } else {
      EXPECT_EQ(f.get(), x);
    }
  }
  const auto after = w().stats();
  // the gate's batch and one batch for all 40 operations
  EXPECT_EQ(after.transactions - before.transactions, 2);
  EXPECT_EQ(after.operations - before.operations, 41);
  EXPECT_EQ(after.failed_commits, 0);
  EXPECT_EQ(rows(), 39);
  EXPECT_EQ(scalar(w(), "SELECT COUNT(*) FROM t WHERE x=" + std::to_string(kBad)), 0);
}

TEST_F(WriterTest, BatchesAreCappedAtMaxBatch) {
  open(4);
  Gate gate(w());
  const auto before = w().stats();
  auto futs = submit_inserts(1, 10);
  gate.release();
  for (auto &f : futs)
    f.get();
  const auto after = w().stats();
  EXPECT_EQ(after.transactions - before.transactions, 1 + 3); // 4 + 4 + 2
  EXPECT_EQ(rows(), 10);
}

TEST_F(WriterTest, ConcurrentSubmissionsShareTransactions) {
  JobQueue q(w(), Limits{});
  const auto before = w().stats();
  constexpr int kThreads = 4, kEach = 250;
  std::vector<std::thread> ts;
  for (int t = 0; t < kThreads; ++t)
    ts.emplace_back([&] {
      for (int i = 0; i < kEach; ++i)
        q.submit(opaque_run());
    });
  for (auto &t : ts)
    t.join();
  const auto after = w().stats();
  const auto ops = after.operations - before.operations,
             txs = after.transactions - before.transactions;
  EXPECT_EQ(ops, kThreads * kEach);
  EXPECT_LT(txs, ops) << "no two submissions ever shared a commit";
  EXPECT_EQ(scalar(w(), "SELECT COUNT(*) FROM runs"), kThreads * kEach);
}

TEST_F(WriterTest, FutureIsReadyOnlyAfterCommit) {
  // another connection sees the row as soon as the caller's future is ready
  Db reader(db_.path, wb::store::OpenOptions{.read_only = true});
  for (int x = 0; x < 20; ++x) {
    w().submit([x](Db &db) { db.prepare("INSERT INTO t(x) VALUES (?)").bind(1, x).run(); }).get();
    auto s = reader.prepare("SELECT COUNT(*) FROM t");
    ASSERT_TRUE(s.step());
    EXPECT_EQ(s.i64(0), x + 1);
  }
}

TEST_F(WriterTest, DestructorDrainsPendingOperations) {
  Gate gate(w());
  auto futs = submit_inserts(2, 25);
  // the writer is destroyed while its thread is held and 50 operations wait
  std::thread destroyer([this] { writer_.reset(); });
  sleep_s(0.05);
  gate.release();
  destroyer.join();
  for (int x = 0; x < 50; ++x)
    EXPECT_EQ(futs[static_cast<std::size_t>(x)].get(), x);
  open(1024);
  EXPECT_EQ(rows(), 50);
}

TEST_F(WriterTest, ValueAndVoidOperations) {
  EXPECT_EQ(w().run([](Db &db) {
    db.exec("INSERT INTO t(x) VALUES (1)");
    return std::string("done");
  }),
            "done");
  w().run([](Db &db) { db.exec("INSERT INTO t(x) VALUES (2)"); });
  EXPECT_THROW(w().run([](Db &db) { db.exec("INSERT INTO t(x) VALUES (2)"); }), wb::store::DbError);
  EXPECT_EQ(rows(), 2);
}

} // namespace
} // namespace wbtest
