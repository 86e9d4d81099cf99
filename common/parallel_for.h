#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace flotilla {

// Runs fn(begin, end) over [0, n) split into one contiguous chunk per thread, on persistent
// workers plus the calling thread. Chunks depend only on n and the thread count, and Run()
// allocates nothing, so it can sit inside an allocation-free step loop.
class ParallelFor {
 public:
  // threads >= 1; threads - 1 workers are started (none for 1).
  explicit ParallelFor(int threads);
  ~ParallelFor();
  ParallelFor(const ParallelFor&) = delete;
  ParallelFor& operator=(const ParallelFor&) = delete;

  int threads() const { return threads_; }

  // Blocks until every chunk is done. Not re-entrant; call from one thread.
  template <typename Fn>
  void Run(size_t n, Fn& fn) {
    RunErased(n, &fn, [](void* ctx, size_t b, size_t e) { (*static_cast<Fn*>(ctx))(b, e); });
  }

 private:
  using Thunk = void (*)(void*, size_t, size_t);
  void RunErased(size_t n, void* ctx, Thunk thunk);
  void Worker(int index);
  void Chunk(int index, size_t* begin, size_t* end) const;

  const int threads_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_cv_;
  std::condition_variable done_cv_;
  // Guarded by mu_.
  uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  size_t n_ = 0;
  void* ctx_ = nullptr;
  Thunk thunk_ = nullptr;
};

}  // namespace flotilla
