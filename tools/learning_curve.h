#pragma once

#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla::tools {

// One run's measure against its progress, as metrics.csv records them.
struct RunSeries {
  std::string source;  // the file, for errors and legends
  std::vector<double> x, y;
};

// Reads columns `x` and `y` of a metrics.csv (rows where both are set, in file order).
// Errors name the file and the missing column.
Result<RunSeries> ReadSeries(const std::string& csv_path, const std::string& x,
                             const std::string& y);

// The mean of several runs (training seeds) at one x, and its 95 % confidence band (Student
// t over the runs; low = high = mean for a single run).
struct CurvePoint {
  double x = 0, mean = 0, low = 0, high = 0;
};

// The runs interpolated linearly onto `points` evenly spaced x values over the range every
// run covers, then averaged. Errors: a run with fewer than 2 points, or runs that share no
// x range.
Result<std::vector<CurvePoint>> MeanCurve(const std::vector<RunSeries>& runs, int points);

}  // namespace flotilla::tools
