// A fixed set of threads, each with its own mjData (the model is shared read-only), that run the
// items of a batch: run(n, fn) calls fn(i, worker, data) for every i in [0, n), on worker number
// `worker` (in [0, threads()); data is that worker's mjData), and returns when all are done. Items
// are started in index order. Which thread runs which item is not fixed, so fn writes only item i's own result and draws
// no random number: then the results do not depend on the number of threads. The calling thread
// takes items too, so threads = 1 starts no thread at all.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "kdrrf/world/world.h"

namespace kdrrf {

class WorkerPool {
 public:
  using Item = std::function<void(int index, int worker, mjData* data)>;

  // Throws std::invalid_argument for threads < 1.
  WorkerPool(const World& world, int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(data_.size()); }
  // Runs fn on items 0 .. n-1; rethrows the first exception an item threw, after all items ended.
  void run(int n, const Item& fn);

 private:
  void work(int worker);     // a thread's loop
  void drain(int worker);    // takes items of the current batch until none is left

  std::vector<MjDataPtr> data_;  // one per thread, the caller's first
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const Item* item_ = nullptr;
  int size_ = 0, next_ = 0, unfinished_ = 0;
  long batch_ = 0;
  bool stopping_ = false;
  std::exception_ptr error_;
};

}  // namespace kdrrf
