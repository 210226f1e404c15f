#include "kdrrf/planners/worker_pool.h"

#include <stdexcept>

namespace kdrrf {

struct WorkerPool::Batch {
  Item fn;
  int size = 0, next = 0, unfinished = 0;
  std::exception_ptr error;
};

WorkerPool::WorkerPool(const World& world, int threads) {
  if (threads < 1) throw std::invalid_argument("a worker pool needs at least one thread");
  for (int t = 0; t < threads; ++t) data_.push_back(world.makeData());
  for (int t = 1; t < threads; ++t) threads_.emplace_back([this, t] { work(t); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    // Items not started are dropped; the owner of a ticket that is still queued has gone.
    for (const Ticket& b : queue_) b->unfinished -= b->size - b->next, b->size = b->next;
    queue_.clear();
  }
  queued_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::run(int n, Item fn) {
  if (n <= 0) return;
  if (threads_.empty()) {
    std::exception_ptr error;
    for (int i = 0; i < n; ++i) {
      try {
        fn(i, 0, data_[0].get());
      } catch (...) {
        if (!error) error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
    return;
  }
  wait(post(n, std::move(fn)));
}

WorkerPool::Ticket WorkerPool::post(int n, Item fn) {
  auto batch = std::make_shared<Batch>();
  batch->fn = std::move(fn);
  batch->size = batch->unfinished = std::max(0, n);
  if (n <= 0) return batch;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(batch);
  }
  queued_.notify_all();
  return batch;
}

bool WorkerPool::runOne(int worker) {
  Ticket batch;
  int i = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.empty()) return false;
    batch = queue_.front();
    i = batch->next++;
    if (batch->next >= batch->size) queue_.pop_front();
  }
  try {
    batch->fn(i, worker, data_[worker].get());
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!batch->error) batch->error = std::current_exception();
  }
  bool last = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last = --batch->unfinished == 0;
  }
  if (last) finished_.notify_all();
  return true;
}

void WorkerPool::wait(const Ticket& ticket) {
  if (!ticket) return;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (ticket->unfinished == 0) break;
      // Nothing left to take: the batch's last items run on other threads.
      if (queue_.empty()) {
        finished_.wait(lock, [&] { return ticket->unfinished == 0; });
        break;
      }
    }
    // The batch's own items first (they are ahead in the queue), then later batches' while its
    // last ones end elsewhere.
    runOne(0);
  }
  if (ticket->error) std::rethrow_exception(ticket->error);
}

void WorkerPool::cancel(const Ticket& ticket) {
  if (!ticket) return;
  std::unique_lock<std::mutex> lock(mutex_);
  if (ticket->next < ticket->size) {
    ticket->unfinished -= ticket->size - ticket->next;
    ticket->size = ticket->next;
    for (auto it = queue_.begin(); it != queue_.end(); ++it)
      if (*it == ticket) {
        queue_.erase(it);
        break;
      }
  }
  finished_.wait(lock, [&] { return ticket->unfinished == 0; });
}

void WorkerPool::work(int worker) {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      queued_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
    }
    while (runOne(worker)) {
    }
  }
}

}  // namespace kdrrf
