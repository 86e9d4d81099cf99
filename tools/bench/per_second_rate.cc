#include "tools/bench/per_second_rate.h"

#include <algorithm>

namespace flotilla::tools {

void PerSecondRate::Add(Clock::time_point now, uint64_t n) {
  if (per_second_.empty()) first_ = now;
  last_ = std::max(last_, now);
  total_ += n;
  const auto s = static_cast<size_t>(std::chrono::duration<double>(now - first_).count());
  if (per_second_.size() <= s) per_second_.resize(s + 1, 0);
  per_second_[s] += n;
}

double PerSecondRate::window_seconds() const {
  return !per_second_.empty() ? std::chrono::duration<double>(last_ - first_).count() : 0.0;
}

size_t PerSecondRate::steady_seconds() const {
  // Seconds 1 .. floor(window) - 1 ended by the last arrival; second 0 is left out.
  const auto complete = static_cast<size_t>(window_seconds());
  return complete > 1 ? complete - 1 : 0;
}

std::optional<double> PerSecondRate::SteadyPerSecond() const {
  const size_t n = steady_seconds();
  if (n == 0) return std::nullopt;
  std::vector<uint64_t> counts(per_second_.begin() + 1, per_second_.begin() + 1 + n);
  std::sort(counts.begin(), counts.end());
  return n % 2 == 1 ? static_cast<double>(counts[n / 2])
                    : 0.5 * static_cast<double>(counts[n / 2 - 1] + counts[n / 2]);
}

double PerSecondRate::WholeWindowPerSecond() const {
  const double w = window_seconds();
  return w > 0 ? static_cast<double>(total_) / w : 0.0;
}

}  // namespace flotilla::tools
