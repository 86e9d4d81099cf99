#pragma once

#include <atomic>
#include <thread>

namespace flotilla {

// Turns SIGINT/SIGTERM into a stop flag. The handler only writes the signal number to a
// pipe (async-signal-safe), whichever thread the kernel picks (libraries such as OpenBLAS
// start threads before main, so blocking the signals in every thread is not possible); a
// waiter thread reads it and sets the flag. One per process, created at the top of main.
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
  int pipe_[2] = {-1, -1};
  std::thread waiter_;
};

}  // namespace flotilla
