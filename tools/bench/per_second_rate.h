#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

namespace flotilla::tools {

// Counts arrivals (transitions) in whole seconds since the first one, so that the transport
// benchmark reports its rate the way ddsperf reports the reference beside it: the median of
// the complete seconds, the first left out (ddsperf's first second holds its discovery;
// ours holds the publishers' staggered starts and the stream's ramp-up).
class PerSecondRate {
 public:
  using Clock = std::chrono::steady_clock;

  void Add(Clock::time_point now, uint64_t n);

  // The median count of the complete seconds after the first (those that end by the last
  // arrival); nullopt when there is none (under 2 s from the first arrival to the last).
  std::optional<double> SteadyPerSecond() const;
  // Every arrival over the time from the first to the last.
  double WholeWindowPerSecond() const;
  // From the first arrival to the last, in seconds.
  double window_seconds() const;
  // How many seconds SteadyPerSecond() took the median of.
  size_t steady_seconds() const;

 private:
  Clock::time_point first_{}, last_{};
  uint64_t total_ = 0;
  // [s] arrivals in [first + s, first + s + 1); empty until the first arrival.
  std::vector<uint64_t> per_second_;
};

}  // namespace flotilla::tools
