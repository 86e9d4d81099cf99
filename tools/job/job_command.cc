#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/log.h"
#include "common/subprocess.h"
#include "tools/cli/commands.h"
#include "tools/job/job_runner.h"
#include "tools/job/job_spec.h"

namespace flotilla::tools {
namespace {

struct JobFlags {
  std::string file;
  std::string out;
  std::vector<uint64_t> seeds;
  bool dry_run = false;
};

int RunJob(const JobFlags& f) {
  Result<JobSpec> spec = LoadJob(f.file, f.seeds);
  if (!spec.ok()) return log::Fail(spec.status());
  const std::string out = f.out.empty() ? "runs/" + spec.value().name : f.out;
  JobRunner runner(std::move(spec).value(), out, SelfExecutable(), stderr);
  if (f.dry_run) {
    for (const std::string& line : runner.Plan()) std::printf("%s\n", line.c_str());
    return kExitOk;
  }
  if (Status s = runner.Run(); !s.ok()) return log::Fail(s);
  std::printf("%s/results.md\n", out.c_str());
  return kExitOk;
}

}  // namespace

void AddJobCommand(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<JobFlags>();
  CLI::App* cmd = app.add_subcommand(
      "job",
      "Run a job file (deploy/jobs/*.textproto): its training runs, evaluations beside APF and "
      "benchmarks, then results.md, results.json and figures; a rerun skips what is finished");
  cmd->add_option("FILE", f->file, "job .textproto (schema: idl/job.proto)")->required();
  cmd->add_option("--out", f->out,
                  "output folder; the same folder again resumes (default: runs/<job name>)");
  cmd->add_option("--seeds", f->seeds,
                  "training seeds of every run that names none, replacing the job's");
  cmd->add_flag("--dry-run", f->dry_run,
                "list the steps, each done or to do, and the time left; run nothing");
  cmd->callback([f, exit_code] { *exit_code = RunJob(*f); });
}

}  // namespace flotilla::tools
