#include "core/common/worker_thread.h"

#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(WorkerThreadTest, RunsEachJobOnOneOtherThreadBeforeWaitReturns) {
  WorkerThread worker;
  std::vector<std::thread::id> ids;
  int sum = 0;
  for (int i = 1; i <= 100; ++i) {
    ASSERT_TRUE(worker.Start([&, i] {
      sum += i;
      ids.push_back(std::this_thread::get_id());
    }));
    worker.Wait();
    EXPECT_EQ(sum, i * (i + 1) / 2);  // The job is done when Wait() returns.
  }
  ASSERT_EQ(ids.size(), 100u);
  for (const std::thread::id& id : ids) {
    EXPECT_EQ(id, ids.front());  // The thread is kept, not made anew per job.
    EXPECT_NE(id, std::this_thread::get_id());
  }
}

TEST(WorkerThreadTest, RunsBesideTheCaller) {
  // The job waits for the caller and the caller for the job: it only ends if both run at once.
  WorkerThread worker;
  std::atomic<int> stage{0};
  ASSERT_TRUE(worker.Start([&] {
    stage = 1;
    while (stage.load() != 2) std::this_thread::yield();
  }));
  while (stage.load() != 1) std::this_thread::yield();
  stage = 2;
  worker.Wait();
  EXPECT_EQ(stage.load(), 2);
}

TEST(WorkerThreadTest, WaitWithoutAJobAndDestructionWithoutAThreadReturn) {
  WorkerThread never_started;
  never_started.Wait();
  WorkerThread started;
  ASSERT_TRUE(started.Start([] {}));
  // Destroyed without Wait(): the destructor lets the job finish and joins.
}

}  // namespace
}  // namespace vantage
