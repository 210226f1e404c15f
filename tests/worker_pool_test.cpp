// The worker pool (planners/worker_pool.h): every item of a batch runs once, on any thread count;
// a posted batch runs while the caller does other work and wait() returns when it is done; cancel()
// stops what has not started; an item's exception reaches wait(), a cancelled batch's does not.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "fixtures.h"
#include "kdrrf/planners/worker_pool.h"

namespace kdrrf {
namespace {

TEST(WorkerPool, RunsEveryItemOnceOnAnyThreadCount) {
  World world(testing::relocatingScene());
  for (int threads : {1, 2, 4}) {
    WorkerPool pool(world, threads);
    std::vector<std::atomic<int>> calls(200);
    std::vector<char> worker_seen(threads, 0);
    pool.run(200, [&](int i, int worker, mjData* d) {
      ASSERT_NE(d, nullptr);
      ASSERT_GE(worker, 0);
      ASSERT_LT(worker, threads);
      ++calls[i];
    });
    for (int i = 0; i < 200; ++i) EXPECT_EQ(calls[i].load(), 1) << "item " << i << ", " << threads << " threads";
  }
}

TEST(WorkerPool, PostedBatchesRunInOrderAndWaitReturnsWhenOneIsDone) {
  World world(testing::relocatingScene());
  for (int threads : {1, 2}) {
    WorkerPool pool(world, threads);
    std::atomic<int> first{0}, second{0};
    const WorkerPool::Ticket a = pool.post(50, [&](int, int, mjData*) { ++first; });
    const WorkerPool::Ticket b = pool.post(50, [&](int, int, mjData*) { ++second; });
    pool.wait(a);
    EXPECT_EQ(first.load(), 50) << threads << " threads";
    pool.wait(b);
    EXPECT_EQ(second.load(), 50) << threads << " threads";
    pool.wait(b);  // a second wait on a finished batch returns at once
  }
}

TEST(WorkerPool, CancelStopsWhatHasNotStarted) {
  World world(testing::relocatingScene());
  {
    // One thread: nothing runs until wait(), so a cancelled batch runs no item at all.
    WorkerPool pool(world, 1);
    std::atomic<int> ran{0};
    const WorkerPool::Ticket t = pool.post(10, [&](int, int, mjData*) { ++ran; });
    pool.cancel(t);
    pool.wait(t);
    EXPECT_EQ(ran.load(), 0);
  }
  {
    // Two threads: the pool thread starts the first item, which holds until the batch is
    // cancelled; the cancelled batch's other items never run, and a later batch still does.
    WorkerPool pool(world, 2);
    std::atomic<int> ran{0};
    std::atomic<bool> started{false}, release{false};
    const WorkerPool::Ticket t = pool.post(10, [&](int, int, mjData*) {
      ++ran;
      started = true;
      while (!release) std::this_thread::yield();
    });
    while (!started) std::this_thread::yield();
    std::thread releaser([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      release = true;
    });
    pool.cancel(t);  // returns once the started item has ended
    releaser.join();
    EXPECT_EQ(ran.load(), 1);
    std::atomic<int> later{0};
    pool.run(5, [&](int, int, mjData*) { ++later; });
    EXPECT_EQ(later.load(), 5);
    EXPECT_EQ(ran.load(), 1);
  }
}

TEST(WorkerPool, AnItemsExceptionReachesWaitButNotFromACancelledBatch) {
  World world(testing::relocatingScene());
  for (int threads : {1, 2}) {
    WorkerPool pool(world, threads);
    std::atomic<int> ran{0};
    EXPECT_THROW(pool.run(20,
                          [&](int i, int, mjData*) {
                            ++ran;
                            if (i == 7) throw std::runtime_error("item 7");
                          }),
                 std::runtime_error);
    EXPECT_EQ(ran.load(), 20) << "every item ran before the exception was rethrown";
    const WorkerPool::Ticket t = pool.post(3, [&](int, int, mjData*) { throw std::runtime_error("unwanted"); });
    EXPECT_NO_THROW(pool.cancel(t));
    EXPECT_THROW(WorkerPool(world, 0), std::invalid_argument);
  }
}

}  // namespace
}  // namespace kdrrf
