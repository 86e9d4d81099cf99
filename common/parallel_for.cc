#include "common/parallel_for.h"

#include <stdexcept>

namespace flotilla {

ParallelFor::ParallelFor(int threads) : threads_(threads) {
  if (threads < 1) throw std::invalid_argument("ParallelFor: threads must be >= 1");
  workers_.reserve(threads - 1);
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { Worker(i); });
}

ParallelFor::~ParallelFor() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ParallelFor::Chunk(int index, size_t* begin, size_t* end) const {
  *begin = n_ * index / threads_;
  *end = n_ * (index + 1) / threads_;
}

void ParallelFor::RunErased(size_t n, void* ctx, Thunk thunk) {
  if (threads_ == 1) {
    thunk(ctx, 0, n);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    n_ = n;
    ctx_ = ctx;
    thunk_ = thunk;
    pending_ = threads_ - 1;
    ++generation_;
  }
  start_cv_.notify_all();
  size_t b, e;
  Chunk(0, &b, &e);
  thunk(ctx, b, e);
  std::unique_lock<std::mutex> lock(mu_);
  done_cv_.wait(lock, [this] { return pending_ == 0; });
}

void ParallelFor::Worker(int index) {
  uint64_t seen = 0;
  for (;;) {
    std::unique_lock<std::mutex> lock(mu_);
    start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    size_t b, e;
    Chunk(index, &b, &e);
    void* ctx = ctx_;
    Thunk thunk = thunk_;
    lock.unlock();
    thunk(ctx, b, e);
    lock.lock();
    if (--pending_ == 0) done_cv_.notify_one();
  }
}

}  // namespace flotilla
