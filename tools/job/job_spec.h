#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla::tools {

// A job file (idl/job.proto) validated and expanded: every file an absolute path, every
// table's `each` template filled in, every run's seeds known. JobRunner executes it.
struct JobRunSpec {
  std::string name;
  std::string experiment;
  double minutes = 0;
  std::vector<uint64_t> seeds;
  int actors = 2;
  bool keep_checkpoints = false;
};

// One `flotilla eval` of one controller on one scenario: a run's policies (one per seed)
// or APF.
struct JobEvalSpec {
  std::string scenario;
  std::string label;
  std::string run;  // empty: APF
  std::string policy_file;
  bool seed_rows = true;
};

// The rows of one scenario (for one `each` value) of a table.
struct JobBlockSpec {
  std::string each;  // the value "{}" stood for, or empty
  std::vector<JobEvalSpec> evals;
};

struct JobTableSpec {
  std::string title, text;
  std::vector<JobBlockSpec> blocks;
};

struct JobSweepSpec {
  std::string out, metric, title, xlabel, ylabel;
  size_t table = 0;  // index into JobSpec::tables; one block per `each` value
};

struct JobCurveSeriesSpec {
  std::string label, run;
  uint64_t seed = 0;  // 0: every seed of the run
};

struct JobCurveSpec {
  std::string out, x, y, title, ylabel;
  bool log_x = false, with_stages = false;
  std::vector<JobCurveSeriesSpec> series;
};

struct JobRenderSpec {
  std::string out, run, policy_file, scenario;
  uint64_t seed = 2;
};

struct JobBenchReportSpec {
  std::string label, field, divided_by;
};

struct JobBenchSpec {
  std::string label;
  std::vector<std::string> args;
  int runs = 5;
  std::vector<JobBenchReportSpec> reports;
};

struct JobSpec {
  std::string path;  // the job file
  std::string name, title, text;
  int episodes = 500;
  uint64_t eval_seed = 1;
  std::vector<JobRunSpec> runs;
  std::vector<JobTableSpec> tables;
  std::vector<JobSweepSpec> sweeps;
  std::vector<JobCurveSpec> curves;
  std::vector<JobRenderSpec> renders;
  std::vector<JobBenchSpec> benches;

  const JobRunSpec* FindRun(const std::string& name) const;
};

// Reads, validates and expands a job file. `seeds`, when not empty, replaces the job's
// seeds (runs that name their own keep them). Errors name file:line and the field.
Result<JobSpec> LoadJob(const std::string& path, const std::vector<uint64_t>& seeds = {});

}  // namespace flotilla::tools
