#pragma once

#include <cstdint>
#include <vector>

namespace flotilla {

// Aggregates over training seeds, the way Agarwal et al. (2021, "Deep RL at the edge of the
// statistical precipice", rliable) recommend reporting few-run results.

// The mean of the middle half: sorts, drops floor(n / 4) values at each end (as
// scipy.stats.trim_mean(x, 0.25)), averages the rest. n >= 1.
double InterquartileMean(std::vector<double> values);

struct Interval {
  double low = 0;
  double high = 0;
};

// Percentile-bootstrap confidence interval of the interquartile mean: `resamples` draws of n
// values with replacement, seeded, so the same values give the same interval. n >= 1.
Interval BootstrapIqmInterval(const std::vector<double>& values, double level, int resamples,
                              uint64_t seed);

// The 97.5 % quantile of Student's t with `df` degrees of freedom (df >= 1): the half-width
// of a 95 % confidence interval of a mean of df + 1 values is this times s / sqrt(n).
double StudentT975(int df);

}  // namespace flotilla
