#include "tools/cli/learning_curve.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "common/stats.h"

namespace flotilla::tools {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// y at x on a run's polyline (x ascending), clamped to its ends.
double At(const RunSeries& r, double x) {
  const auto it = std::lower_bound(r.x.begin(), r.x.end(), x);
  if (it == r.x.begin()) return r.y.front();
  if (it == r.x.end()) return r.y.back();
  const size_t i = static_cast<size_t>(it - r.x.begin());
  const double x0 = r.x[i - 1], x1 = r.x[i];
  if (x1 == x0) return r.y[i];
  return r.y[i - 1] + (r.y[i] - r.y[i - 1]) * (x - x0) / (x1 - x0);
}

}  // namespace

Result<RunSeries> ReadSeries(const std::string& csv_path, const std::string& x,
                             const std::string& y) {
  std::ifstream in(csv_path);
  if (!in) return Status::BadInput(csv_path + ": cannot open (is it a run's metrics.csv?)");
  std::string line;
  if (!std::getline(in, line)) return Status::BadInput(csv_path + ": empty file");
  const std::vector<std::string> header = SplitCsv(line);
  auto column = [&](const std::string& name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int xi = column(x), yi = column(y);
  if (xi < 0 || yi < 0) {
    return Status::BadInput(csv_path + ": no column '" + (xi < 0 ? x : y) + "' (header: " + line +
                            ")");
  }
  RunSeries s;
  s.source = csv_path;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = SplitCsv(line);
    if (static_cast<int>(cells.size()) <= std::max(xi, yi)) continue;
    const std::string& xs = cells[xi];
    const std::string& ys = cells[yi];
    if (xs.empty() || ys.empty()) continue;  // not measured yet (e.g. no evaluation)
    char* end = nullptr;
    const double xv = std::strtod(xs.c_str(), &end);
    if (*end != '\0') continue;
    const double yv = std::strtod(ys.c_str(), &end);
    if (*end != '\0' || !std::isfinite(xv) || !std::isfinite(yv)) continue;
    if (!s.x.empty() && xv < s.x.back()) continue;  // x runs forward; a reset row is skipped
    s.x.push_back(xv);
    s.y.push_back(yv);
  }
  return s;
}

Result<RunSeries> ReadRun(const std::string& run_dir, const std::string& x, const std::string& y,
                          bool with_stages) {
  std::vector<std::pair<int, std::string>> stages;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(run_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("stage-", 0) != 0 || !entry.is_directory()) continue;
    stages.emplace_back(std::atoi(name.c_str() + 6), entry.path().string());
  }
  std::sort(stages.begin(), stages.end());
  RunSeries out;
  out.source = run_dir + "/metrics.csv";
  double offset = 0;
  for (const auto& [n, dir] : stages) {
    Result<RunSeries> rows = ReadSeries(dir + "/metrics.csv", x, x);
    if (!rows.ok()) return rows.status();
    if (with_stages) {
      Result<RunSeries> s = ReadSeries(dir + "/metrics.csv", x, y);
      if (!s.ok()) return s.status();
      for (size_t i = 0; i < s.value().x.size(); ++i) {
        out.x.push_back(s.value().x[i] + offset);
        out.y.push_back(s.value().y[i]);
      }
    }
    if (!rows.value().x.empty()) offset += rows.value().x.back();
  }
  Result<RunSeries> last = ReadSeries(run_dir + "/metrics.csv", x, y);
  if (!last.ok()) return last.status();
  for (size_t i = 0; i < last.value().x.size(); ++i) {
    out.x.push_back(last.value().x[i] + offset);
    out.y.push_back(last.value().y[i]);
  }
  return out;
}

std::optional<double> FirstReach(const RunSeries& s, double level) {
  for (size_t i = 0; i < s.y.size(); ++i) {
    if (s.y[i] >= level) return s.x[i];
  }
  return std::nullopt;
}

std::optional<YBounds> BoundsOfColumn(const std::string& y) {
  auto ends_with = [&y](const std::string& tail) {
    return y.size() >= tail.size() && y.compare(y.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends_with("_rate") || ends_with("_share")) return YBounds{0, 1};
  return std::nullopt;
}

Result<std::vector<CurvePoint>> MeanCurve(const std::vector<RunSeries>& runs, int points,
                                          bool log_x, std::optional<YBounds> bounds) {
  if (runs.empty() || points < 2) return Status::BadInput("MeanCurve: no runs or < 2 points");
  double lo = -INFINITY, hi = INFINITY;
  for (const RunSeries& r : runs) {
    if (r.x.size() < 2) {
      return Status::BadInput(r.source + ": fewer than 2 rows with both columns set");
    }
    lo = std::max(lo, r.x.front());
    hi = std::min(hi, r.x.back());
  }
  if (!(hi > lo)) return Status::BadInput("the runs share no range of the x column");
  if (log_x && !(lo > 0)) return Status::BadInput("a log x axis needs x > 0 (the runs start at 0)");
  std::vector<CurvePoint> curve;
  const double n = static_cast<double>(runs.size());
  for (int p = 0; p < points; ++p) {
    CurvePoint c;
    const double f = static_cast<double>(p) / (points - 1);
    c.x = log_x ? lo * std::pow(hi / lo, f) : lo + (hi - lo) * f;
    double sum = 0, sum2 = 0;
    for (const RunSeries& r : runs) {
      const double v = At(r, c.x);
      sum += v;
      sum2 += v * v;
    }
    c.mean = sum / n;
    c.low = c.high = c.mean;
    if (runs.size() > 1) {
      const double var = std::max(0.0, (sum2 - n * c.mean * c.mean) / (n - 1));
      const double half = StudentT975(static_cast<int>(runs.size()) - 1) * std::sqrt(var / n);
      c.low = c.mean - half;
      c.high = c.mean + half;
      if (bounds) {
        c.low = std::max(c.low, bounds->low);
        c.high = std::min(c.high, bounds->high);
      }
    }
    curve.push_back(c);
  }
  return curve;
}

}  // namespace flotilla::tools
