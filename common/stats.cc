#include "common/stats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/rng.h"
#include "common/rng_streams.h"

namespace flotilla {

double InterquartileMean(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("InterquartileMean: no values");
  std::sort(values.begin(), values.end());
  const size_t cut = values.size() / 4;
  double sum = 0;
  for (size_t i = cut; i < values.size() - cut; ++i) sum += values[i];
  return sum / static_cast<double>(values.size() - 2 * cut);
}

Interval BootstrapIqmInterval(const std::vector<double>& values, double level, int resamples,
                              uint64_t seed) {
  if (values.empty() || resamples < 1 || !(level > 0 && level < 1)) {
    throw std::invalid_argument("BootstrapIqmInterval: needs values, resamples, 0 < level < 1");
  }
  Rng rng(seed, rng_stream::kBootstrap);
  const uint32_t n = static_cast<uint32_t>(values.size());
  std::vector<double> draw(n), iqm(static_cast<size_t>(resamples));
  for (double& m : iqm) {
    for (double& d : draw) d = values[rng.Below(n)];
    m = InterquartileMean(draw);
  }
  std::sort(iqm.begin(), iqm.end());
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(resamples - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos));
    const size_t hi = std::min(lo + 1, iqm.size() - 1);
    return iqm[lo] + (pos - static_cast<double>(lo)) * (iqm[hi] - iqm[lo]);
  };
  return {at((1 - level) / 2), at(1 - (1 - level) / 2)};
}

}  // namespace flotilla
