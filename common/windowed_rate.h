#pragma once

#include <chrono>
#include <deque>
#include <utility>

namespace flotilla {

// The rate of a growing total that arrives in bursts (transitions in, updates, env steps, or
// seconds spent throttled, whose rate is a share of time), over the last `window` seconds
// and since the start. A per-period delta reads 0 between bursts and spikes in them; the
// window spans several bursts. Data path: Add(now, total) once per report -> the samples of
// the last window (plus the one just before it) -> PerSecond() and Average(), both up to the
// newest sample.
class WindowedRate {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr double kDefaultWindowS = 10;

  // The total is start_total at `start`.
  explicit WindowedRate(Clock::time_point start, double start_total = 0,
                        double window_s = kDefaultWindowS);

  // The total at `now` (not before the previous sample's time).
  void Add(Clock::time_point now, double total);
  // Growth per second over the window ending at the newest sample (or since the start, when
  // less than a window has passed); 0 before any time has passed.
  double PerSecond() const;
  // Growth per second from the start to the newest sample.
  double Average() const;

 private:
  static double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
  const Clock::duration window_;
  const std::pair<Clock::time_point, double> start_;
  std::deque<std::pair<Clock::time_point, double>> samples_;  // oldest first, the start first
};

}  // namespace flotilla
