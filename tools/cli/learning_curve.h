#pragma once

#include <optional>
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

// A run folder's series. With curriculum stages (RUN_DIR/stage-N-NAME/metrics.csv, as
// flotilla train writes them), x continues across the stages: each stage's x is offset by
// where the stages before it ended. The stages' own rows are included with `with_stages`;
// otherwise the series is the final scenario's rows only, starting where the stages ended.
Result<RunSeries> ReadRun(const std::string& run_dir, const std::string& x, const std::string& y,
                          bool with_stages);

// The first x at which y reaches `level` (y >= level), nullopt if it never does: e.g. the
// training time to a return.
std::optional<double> FirstReach(const RunSeries& s, double level);

// The mean of several runs (training seeds) at one x, and its 95 % confidence band (Student
// t over the runs; low = high = mean for a single run).
struct CurvePoint {
  double x = 0, mean = 0, low = 0, high = 0;
};

// The values a column can take; a band is clipped to them, because with few seeds a Student t
// band reaches far past what the measure can be (t = 12.7 at 2 seeds).
struct YBounds {
  double low = 0, high = 1;
};

// Columns that are shares of episodes or of time (metrics.csv's *_rate and *_share): [0, 1].
std::optional<YBounds> BoundsOfColumn(const std::string& y);

// The runs interpolated linearly onto `points` evenly spaced x values (evenly in log x with
// `log_x`) over the range every run covers, then averaged. Errors: a run with fewer than 2
// points, runs that share no x range, a log x range that reaches 0. With `bounds` the band is
// clipped to them.
Result<std::vector<CurvePoint>> MeanCurve(const std::vector<RunSeries>& runs, int points,
                                          bool log_x = false,
                                          std::optional<YBounds> bounds = std::nullopt);

}  // namespace flotilla::tools
