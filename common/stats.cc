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

double StudentT975(int df) {
  static constexpr double kTable[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                        2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                        2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                        2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) throw std::invalid_argument("StudentT975: df must be >= 1");
  return df <= 30 ? kTable[df - 1] : 1.960;
}

}  // namespace flotilla
