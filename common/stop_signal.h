#pragma once

#include <atomic>
#include <thread>

namespace flotilla {

// Turns SIGINT/SIGTERM into a stop flag without a global: the signals are blocked in every
// thread (construct this first in main, before other threads start) and one thread waits
// for them with sigwait.
class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  const std::atomic<bool>& flag() const { return stop_; }
  bool stopped() const { return stop_.load(); }
  // Which signal arrived (0 if none).
  int signal() const { return signal_.load(); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<int> signal_{0};
  std::thread waiter_;
};

}  // namespace flotilla
