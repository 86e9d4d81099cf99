#include "tools/job/job_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace flotilla::tools {
namespace {

// The columns of an evaluation table: metric keys of `flotilla eval --json`.
const char* const kColumns[] = {"success_rate", "usv_collision_rate", "obstacle_collision_rate",
                                "obstacle_critical_rate", "mean_return"};

std::string Cell(const nlohmann::json& line, const std::string& key, bool interval) {
  if (!interval) return Fixed3(line.value(key, nlohmann::json()));
  return Fixed3(line.value(key + "_iqm", nlohmann::json())) + " [" +
         Fixed3(line.value(key + "_ci_low", nlohmann::json())) + ", " +
         Fixed3(line.value(key + "_ci_high", nlohmann::json())) + "]";
}

std::string Row(const std::string& scenario, const std::string& who, const nlohmann::json& line,
                bool interval) {
  std::string row = "| " + scenario + " | " + who + " |";
  for (const char* key : kColumns) row += " " + Cell(line, key, interval) + " |";
  return row;
}

bool IsAggregate(const nlohmann::json& line) { return line.value("aggregate", "") == "iqm"; }

std::string Number(double v) {
  char buf[64];
  if (std::fabs(v) >= 1e5) {
    std::snprintf(buf, sizeof(buf), "%.2f M", v / 1e6);
  } else if (std::fabs(v) >= 100) {
    std::snprintf(buf, sizeof(buf), "%.0f", v);
  } else {
    std::snprintf(buf, sizeof(buf), "%.3g", v);
  }
  return buf;
}

}  // namespace

std::string Fixed3(const nlohmann::json& v) {
  if (!v.is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", v.get<double>());
  return buf;
}

std::string EvalTableHeader() {
  return "| scenario | controller | success | USV collision | obstacle collision | obstacle "
         "critical area | mean return |\n| --- | --- | --- | --- | --- | --- | --- |";
}

std::vector<std::string> EvalRows(const std::string& label, const std::vector<std::string>& names,
                                  const std::vector<nlohmann::json>& lines, bool seed_rows) {
  std::vector<std::string> rows;
  std::vector<const nlohmann::json*> seeds;
  const nlohmann::json* aggregate = nullptr;
  for (const nlohmann::json& l : lines) {
    if (IsAggregate(l)) {
      aggregate = &l;
    } else {
      seeds.push_back(&l);
    }
  }
  if (seeds.empty()) return rows;
  const std::string scenario = seeds[0]->value("scenario", "?");
  if (aggregate == nullptr) {
    const std::string who = names.empty() ? label : label + ", " + names[0];
    rows.push_back(Row(scenario, who, *seeds[0], false));
    return rows;
  }
  double worst = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < seeds.size(); ++i) {
    worst = std::min(worst, seeds[i]->value("success_rate", worst));
    if (seed_rows) {
      rows.push_back(Row(scenario, i < names.size() ? names[i] : label, *seeds[i], false));
    }
  }
  rows.push_back(Row(scenario,
                     label + ", IQM [95% CI] over " + std::to_string(seeds.size()) +
                         " seeds (worst seed's success " + Fixed3(worst) + ")",
                     *aggregate, true));
  return rows;
}

SweepValue SweepOf(const std::vector<nlohmann::json>& lines, const std::string& metric) {
  SweepValue v;
  const nlohmann::json* aggregate = nullptr;
  double worst = std::numeric_limits<double>::infinity();
  for (const nlohmann::json& l : lines) {
    if (IsAggregate(l)) {
      aggregate = &l;
    } else {
      worst = std::min(worst, l.value(metric, worst));
    }
  }
  if (aggregate == nullptr) {
    // One controller's line: it is its own value, interval and worst seed.
    v.value = lines.empty() ? 0.0 : lines[0].value(metric, 0.0);
    v.low = v.high = v.worst = v.value;
    return v;
  }
  v.value = aggregate->value(metric + "_iqm", 0.0);
  v.low = aggregate->value(metric + "_ci_low", 0.0);
  v.high = aggregate->value(metric + "_ci_high", 0.0);
  v.worst = worst;
  return v;
}

std::string BenchRow(const std::string& bench, const std::string& measure,
                     const std::vector<nlohmann::json>& runs, const std::string& field,
                     const std::string& divided_by) {
  std::vector<double> values;
  for (const nlohmann::json& r : runs) {
    if (!r.contains(field) || !r[field].is_number()) continue;
    double v = r[field].get<double>();
    if (!divided_by.empty()) {
      if (!r.contains(divided_by) || !r[divided_by].is_number()) continue;
      const double d = r[divided_by].get<double>();
      if (d == 0) continue;
      v = 100.0 * v / d;
    }
    values.push_back(v);
  }
  std::string every;
  for (double v : values) every += (every.empty() ? "" : ", ") + Number(v);
  std::string median = "- (no run reported " + field + ")";
  if (!values.empty()) {
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    median = Number(sorted[sorted.size() / 2]) + (divided_by.empty() ? "" : " %");
  }
  return "| " + bench + " | " + measure + " | " + median + " | " + every + " |";
}

}  // namespace flotilla::tools
