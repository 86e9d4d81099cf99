#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace flotilla::dds {

// How long accepted transition batches took from the actor's write (the DDS source
// timestamp) to the ingest's validation: counts per bucket, for /metrics and --json. The
// two ends read their own wall clocks, so across hosts it is only as good as their NTP.
struct LatencyHistogram {
  // Upper bounds in seconds; one more bucket above the last.
  static constexpr std::array<double, 12> kBounds = {0.0005, 0.001, 0.002, 0.005, 0.01, 0.02,
                                                     0.05,   0.1,   0.2,   0.5,   1.0,  5.0};
  std::array<uint64_t, kBounds.size() + 1> counts{};
  uint64_t total = 0;
  double sum_s = 0;

  void Observe(double seconds) {
    if (!(seconds >= 0)) seconds = 0;  // a clock step back, or NaN
    size_t i = 0;
    while (i < kBounds.size() && seconds > kBounds[i]) ++i;
    ++counts[i];
    ++total;
    sum_s += seconds;
  }
};

}  // namespace flotilla::dds
