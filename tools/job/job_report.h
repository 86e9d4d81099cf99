#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flotilla::tools {

// The Markdown of results.md, from `flotilla eval --json` and `flotilla bench --json` lines:
// pure formatting, so that what a job writes can be checked without running one.

// The header of every evaluation table.
std::string EvalTableHeader();

// The rows of one evaluation: APF's (one line) or a run's (a line per seed when `seed_rows`,
// then the IQM [95 % CI] with the worst seed when there are several). `names` labels each
// seed's line (e.g. "any-s3 (policy.pb)").
std::vector<std::string> EvalRows(const std::string& label, const std::vector<std::string>& names,
                                  const std::vector<nlohmann::json>& lines, bool seed_rows);

// The value of `metric` a sweep plot draws from one evaluation: {value, low, high, worst};
// for one line (APF, a single seed) all four are its value.
struct SweepValue {
  double value = 0, low = 0, high = 0, worst = 0;
};
SweepValue SweepOf(const std::vector<nlohmann::json>& lines, const std::string& metric);

// One benchmark report over its runs: "| label | measure | median | every run |". With
// `divided_by`, each run's field / divided_by as a percentage.
std::string BenchRow(const std::string& bench, const std::string& measure,
                     const std::vector<nlohmann::json>& runs, const std::string& field,
                     const std::string& divided_by);

// A number with three decimals ("0.930"), or "-" when missing.
std::string Fixed3(const nlohmann::json& v);

}  // namespace flotilla::tools
