#include "common/windowed_rate.h"

namespace flotilla {

WindowedRate::WindowedRate(Clock::time_point start, double start_total, double window_s)
    : window_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(window_s))),
      start_(start, start_total) {
  samples_.push_back(start_);
}

void WindowedRate::Add(Clock::time_point now, double total) {
  if (now < samples_.back().first) now = samples_.back().first;
  samples_.emplace_back(now, total);
  // Keep one sample at or before the window's start, so the window is spanned whole.
  while (samples_.size() > 2 && samples_[1].first <= now - window_) samples_.pop_front();
}

double WindowedRate::PerSecond() const {
  const auto& [t0, v0] = samples_.front();
  const auto& [t1, v1] = samples_.back();
  const double dt = Seconds(t1 - t0);
  return dt > 0 ? (v1 - v0) / dt : 0;
}

double WindowedRate::Average() const {
  const auto& [t1, v1] = samples_.back();
  const double dt = Seconds(t1 - start_.first);
  return dt > 0 ? (v1 - start_.second) / dt : 0;
}

}  // namespace flotilla
