#include "kdrrf/planners/worker_pool.h"

#include <stdexcept>

namespace kdrrf {

WorkerPool::WorkerPool(const World& world, int threads) {
  if (threads < 1) throw std::invalid_argument("a worker pool needs at least one thread");
  for (int t = 0; t < threads; ++t) data_.push_back(world.makeData());
  for (int t = 1; t < threads; ++t) threads_.emplace_back([this, t] { work(t); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::run(int n, const Item& fn) {
  if (n <= 0) return;
  if (threads_.empty()) {
    for (int i = 0; i < n; ++i) fn(i, 0, data_[0].get());
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    item_ = &fn;
    size_ = n, next_ = 0, unfinished_ = n;
    error_ = nullptr;
    ++batch_;
  }
  start_.notify_all();
  drain(0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return unfinished_ == 0; });
  item_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

void WorkerPool::drain(int worker) {
  for (;;) {
    int i = 0;
    const Item* fn = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!item_ || next_ >= size_) return;
      i = next_++;
      fn = item_;
    }
    try {
      (*fn)(i, worker, data_[worker].get());
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    bool last = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last = --unfinished_ == 0;
    }
    if (last) done_.notify_all();
  }
}

void WorkerPool::work(int worker) {
  long seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stopping_ || batch_ != seen; });
      if (stopping_) return;
      seen = batch_;
    }
    drain(worker);
  }
}

}  // namespace kdrrf
