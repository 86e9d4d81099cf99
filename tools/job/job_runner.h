#pragma once

#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/status.h"
#include "tools/job/job_spec.h"

namespace flotilla::tools {

// Runs a job: its training runs (real `flotilla train` processes, one at a time), the
// evaluations and benchmarks its tables name (`flotilla eval|bench --json`, cached as JSON
// lines), then writes results.md, results.json and the figures (`flotilla plot|render`,
// gnuplot) into the output folder. Resumable: a run with its `done` marker and an evaluation
// or benchmark with its cached lines are kept, so a rerun does only what is left.
class JobRunner {
 public:
  // `flotilla`: the executable whose commands the job runs; progress lines go to `progress`.
  JobRunner(JobSpec spec, std::string out_dir, std::string flotilla, std::FILE* progress);
  // Its steps point into its own spec.
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // One line per step, marked done or to do (`flotilla job --dry-run`).
  std::vector<std::string> Plan() const;
  Status Run();

 private:
  struct Step {
    std::string what;
    double estimate_min = 0;  // a first guess, until steps of its kind have been timed
    bool train = false;
    std::function<bool()> done;
    std::function<Status()> run;
  };

  void AddSteps();
  std::string RunDir(const std::string& run, uint64_t seed) const;
  std::vector<std::string> PolicyPaths(const JobEvalSpec& e) const;
  std::vector<std::string> EvalArgs(const JobEvalSpec& e) const;
  std::string EvalCache(const JobEvalSpec& e) const;
  std::string BenchCache(const JobBenchSpec& b) const;
  Status Train(const JobRunSpec& r, uint64_t seed);
  Status Evaluate(const JobEvalSpec& e) const;
  Status Bench(const JobBenchSpec& b) const;
  // Every evaluation's cached lines, by cache file, read once for the results and the sweeps.
  using EvalLines = std::map<std::string, std::vector<nlohmann::json>>;
  Result<std::vector<nlohmann::json>> ReadLines(const std::string& path) const;
  Result<EvalLines> ReadEvaluations() const;
  Status WriteResults(const EvalLines& evals) const;
  Status WriteSweep(const JobSweepSpec& s, const EvalLines& evals) const;
  Status WriteCurve(const JobCurveSpec& c) const;
  Status WriteRender(const JobRenderSpec& r) const;
  double MinutesLeft(size_t from) const;
  std::string Commit() const;

  JobSpec spec_;
  std::string out_, flotilla_;
  std::FILE* progress_;
  std::vector<Step> steps_;
  std::chrono::steady_clock::time_point started_;
  // Measured minutes per finished step that is not a training, for the time left.
  double other_minutes_ = 0;
  int other_steps_ = 0;
};

// "1 h 05 min" / "12 min" / "40 s".
std::string Duration(double minutes);

}  // namespace flotilla::tools
