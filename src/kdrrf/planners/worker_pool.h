// A fixed set of threads, each with its own mjData (the model is shared read-only), that run the
// items of batches: run(n, fn) calls fn(i, worker, data) for every i in [0, n), on worker number
// `worker` (in [0, threads()); data is that worker's mjData), and returns when all are done.
// post() queues a batch without waiting for it, so that the threads go on with it while the caller
// does other work; wait() then takes queued items itself until that batch is done. Items start in
// the order they were queued. Which thread runs which item is not fixed, so fn writes only item i's
// own result and draws no random number: then the results do not depend on the number of threads.
// The calling thread takes items too, so threads = 1 starts no thread at all.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "kdrrf/world/world.h"

namespace kdrrf {

class WorkerPool {
 public:
  using Item = std::function<void(int index, int worker, mjData* data)>;
  struct Batch;
  using Ticket = std::shared_ptr<Batch>;

  // Throws std::invalid_argument for threads < 1.
  WorkerPool(const World& world, int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(data_.size()); }
  // Runs fn on items 0 .. n-1; rethrows the first exception an item threw, after all items ended.
  void run(int n, Item fn);
  // Queues fn's items 0 .. n-1 behind those queued before; with one thread, nothing runs until
  // wait(). Only the caller's thread posts, waits and cancels.
  Ticket post(int n, Item fn);
  // Runs queued items (of any batch, in order: a later batch's while this one's last items end on
  // other threads) on the caller's thread until the ticket's batch is done; rethrows the first
  // exception one of its items threw.
  void wait(const Ticket& ticket);
  // Drops the batch's items not started yet and waits for the started ones; their exceptions are
  // dropped too (the results are not wanted).
  void cancel(const Ticket& ticket);

 private:
  void work(int worker);        // a pool thread's loop
  bool runOne(int worker);      // runs the first queued item, if any; false when none is queued

  std::vector<MjDataPtr> data_;  // one per thread, the caller's first
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable queued_, finished_;
  std::deque<Ticket> queue_;  // batches with items not started yet, in posting order
  bool stopping_ = false;
};

}  // namespace kdrrf
