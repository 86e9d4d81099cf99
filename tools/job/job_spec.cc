#include "tools/job/job_spec.h"

#include <cstdlib>
#include <filesystem>
#include <set>

#include "common/experiment.h"
#include "common/textproto.h"
#include "idl/job.pb.h"

namespace flotilla::tools {
namespace {

namespace fs = std::filesystem;

bool IsName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_';
    if (!ok) return false;
  }
  return true;
}

std::string Fill(std::string s, const std::string& value) {
  for (size_t at = s.find("{}"); at != std::string::npos; at = s.find("{}", at + value.size())) {
    s.replace(at, 2, value);
  }
  return s;
}

bool IsNumber(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end != nullptr && *end == '\0';
}

// The validation of one job file, with the folder its file names are relative to.
class JobReader {
 public:
  JobReader(const proto::Job& p, const TextProtoFile& file, std::string dir)
      : p_(p), check_(file), dir_(std::move(dir)) {}

  Result<JobSpec> Read(const std::string& path, const std::vector<uint64_t>& seeds) {
    JobSpec j;
    j.path = path;
    j.name = p_.name();
    j.title = p_.has_title() ? p_.title() : p_.name();
    j.text = p_.text();
    j.episodes = static_cast<int>(p_.episodes());
    j.eval_seed = p_.eval_seed();
    check_.Require(IsName(p_.name()), "name",
                   "required: letters, digits, '-' or '_' (the output folder is runs/<name>)");
    check_.Require(p_.episodes() >= 1 && p_.episodes() <= 1000000, "episodes",
                   "must be in [1, 1000000]");
    std::vector<uint64_t> job_seeds(p_.seeds().begin(), p_.seeds().end());
    if (!seeds.empty()) job_seeds = seeds;
    ReadRuns(job_seeds, &j);
    ReadTables(&j);
    ReadSweeps(&j);
    ReadCurves(&j);
    ReadRenders(&j);
    ReadBenches(&j);
    check_.Require(!j.runs.empty() || !j.benches.empty() || !j.tables.empty(), "runs",
                   "a job needs runs, tables or benches");
    if (!check_.ok()) return Status::BadInput(check_.error());
    return j;
  }

 private:
  std::string Resolve(const std::string& file) const {
    if (file.empty() || fs::path(file).is_absolute()) return file;
    return (fs::path(dir_) / file).lexically_normal().string();
  }

  void RequireFile(const std::string& file, const std::string& field) {
    check_.Require(!file.empty(), field, "required: a file relative to the job file's folder");
    if (!file.empty()) {
      check_.Require(fs::is_regular_file(Resolve(file)), field,
                     "no such file: " + Resolve(file) + " (relative to the job file's folder)");
    }
  }

  void ReadRuns(const std::vector<uint64_t>& job_seeds, JobSpec* j) {
    std::set<std::string> names;
    for (int i = 0; i < p_.runs_size(); ++i) {
      const proto::JobRun& r = p_.runs(i);
      const std::string f = "runs[" + std::to_string(i) + "].";
      check_.Require(IsName(r.name()), f + "name", "required: letters, digits, '-' or '_'");
      check_.Require(names.insert(r.name()).second, f + "name",
                     "'" + r.name() + "' names two runs");
      RequireFile(r.experiment_file(), f + "experiment_file");
      if (check_.ok()) {
        Result<ExperimentConfig> e = LoadExperiment(Resolve(r.experiment_file()));
        check_.Require(e.ok(), f + "experiment_file", e.ok() ? "" : e.status().message());
      }
      check_.Require(r.minutes() > 0 && r.minutes() <= 100000, f + "minutes",
                     "required: the wall time of each seed's run, > 0");
      check_.Require(r.actors() >= 1 && r.actors() <= 64, f + "actors", "must be in [1, 64]");
      JobRunSpec run{r.name(),
                     Resolve(r.experiment_file()),
                     r.minutes(),
                     {r.seeds().begin(), r.seeds().end()},
                     static_cast<int>(r.actors()),
                     r.keep_checkpoints()};
      if (run.seeds.empty()) run.seeds = job_seeds;
      check_.Require(!run.seeds.empty(), f + "seeds",
                     "no seeds: give the job's seeds, the run's, or --seeds");
      check_.Require(
          std::set<uint64_t>(run.seeds.begin(), run.seeds.end()).size() == run.seeds.size(),
          f + "seeds", "a seed appears twice");
      j->runs.push_back(std::move(run));
    }
  }

  void ReadTables(JobSpec* j) {
    std::set<std::string> titles;
    for (int t = 0; t < p_.tables_size(); ++t) {
      const proto::JobTable& pt = p_.tables(t);
      const std::string f = "tables[" + std::to_string(t) + "].";
      check_.Require(!pt.title().empty(), f + "title", "required: the table's heading");
      check_.Require(titles.insert(pt.title()).second, f + "title",
                     "'" + pt.title() + "' titles two tables");
      check_.Require(pt.scenario_files_size() > 0, f + "scenario_files", "give at least one");
      check_.Require(pt.controllers_size() > 0, f + "controllers", "give at least one");
      JobTableSpec table{pt.title(), pt.text(), {}};
      std::vector<std::string> values(pt.each().begin(), pt.each().end());
      if (values.empty()) values.push_back("");
      for (const std::string& v : values) {
        for (int s = 0; s < pt.scenario_files_size(); ++s) {
          JobBlockSpec block{v, {}};
          const std::string scenario = Fill(pt.scenario_files(s), v);
          RequireFile(scenario, f + "scenario_files[" + std::to_string(s) + "]");
          for (int c = 0; c < pt.controllers_size(); ++c) {
            const proto::JobController& pc = pt.controllers(c);
            const std::string fc = f + "controllers[" + std::to_string(c) + "].";
            check_.Require(!pc.label().empty(), fc + "label", "required: the row's name");
            check_.Require(pc.has_run() || pc.apf(), fc + "run",
                           "name a run of this job, or set apf: true");
            JobEvalSpec e;
            e.label = pc.label();
            e.seed_rows = pc.seed_rows();
            e.scenario = Resolve(scenario);
            if (pc.has_scenario_file()) {
              const std::string own = Fill(pc.scenario_file(), v);
              RequireFile(own, fc + "scenario_file");
              e.scenario = Resolve(own);
            }
            if (pc.has_run()) {
              e.run = Fill(pc.run(), v);
              e.policy_file = Fill(pc.policy_file(), v);
              check_.Require(j->FindRun(e.run) != nullptr, fc + "run",
                             "no run named '" + e.run + "' in this job");
            }
            block.evals.push_back(std::move(e));
          }
          table.blocks.push_back(std::move(block));
        }
      }
      j->tables.push_back(std::move(table));
    }
  }

  void ReadSweeps(JobSpec* j) {
    for (int i = 0; i < p_.sweep_plots_size(); ++i) {
      const proto::JobSweepPlot& ps = p_.sweep_plots(i);
      const std::string f = "sweep_plots[" + std::to_string(i) + "].";
      RequirePng(ps.out(), f + "out");
      JobSweepSpec s{ps.out(), ps.metric(), ps.title(), ps.xlabel(), ps.ylabel(), 0};
      bool found = false;
      for (int t = 0; t < p_.tables_size(); ++t) {
        if (p_.tables(t).title() != ps.table()) continue;
        found = true;
        s.table = static_cast<size_t>(t);
        check_.Require(p_.tables(t).scenario_files_size() == 1, f + "table",
                       "the table must have one scenario file (its rows per `each` value)");
        check_.Require(p_.tables(t).each_size() > 0, f + "table",
                       "the table needs `each` values: they are the x axis");
        for (const std::string& v : p_.tables(t).each()) {
          check_.Require(IsNumber(v), f + "table", "its each value '" + v + "' is not a number");
        }
      }
      check_.Require(found, f + "table", "no table titled '" + ps.table() + "'");
      j->sweeps.push_back(std::move(s));
    }
  }

  void ReadCurves(JobSpec* j) {
    const std::set<std::string> xs = {"actor_episodes", "wall_s", "env_transitions", "updates"};
    for (int i = 0; i < p_.curve_plots_size(); ++i) {
      const proto::JobCurvePlot& pc = p_.curve_plots(i);
      const std::string f = "curve_plots[" + std::to_string(i) + "].";
      RequirePng(pc.out(), f + "out");
      check_.Require(xs.count(pc.x()) == 1, f + "x",
                     "must be actor_episodes, wall_s, env_transitions or updates");
      check_.Require(pc.series_size() > 0, f + "series", "give at least one");
      JobCurveSpec c{pc.out(),    pc.x(),     pc.y(),           pc.title(),
                     pc.ylabel(), pc.log_x(), pc.with_stages(), {}};
      for (int s = 0; s < pc.series_size(); ++s) {
        const proto::JobCurveSeries& ps = pc.series(s);
        const std::string fsr = f + "series[" + std::to_string(s) + "].";
        check_.Require(!ps.label().empty(), fsr + "label", "required: the curve's legend");
        const JobRunSpec* run = j->FindRun(ps.run());
        check_.Require(run != nullptr, fsr + "run", "no run named '" + ps.run() + "' in this job");
        if (run != nullptr && ps.seed() != 0) {
          bool has = false;
          for (uint64_t seed : run->seeds) has = has || seed == ps.seed();
          check_.Require(has, fsr + "seed", "the run has no seed " + std::to_string(ps.seed()));
        }
        c.series.push_back({ps.label(), ps.run(), ps.seed()});
      }
      j->curves.push_back(std::move(c));
    }
  }

  void ReadRenders(JobSpec* j) {
    for (int i = 0; i < p_.renders_size(); ++i) {
      const proto::JobRender& pr = p_.renders(i);
      const std::string f = "renders[" + std::to_string(i) + "].";
      RequirePng(pr.out(), f + "out");
      check_.Require(j->FindRun(pr.run()) != nullptr, f + "run",
                     "no run named '" + pr.run() + "' in this job");
      RequireFile(pr.scenario_file(), f + "scenario_file");
      j->renders.push_back(
          {pr.out(), pr.run(), pr.policy_file(), Resolve(pr.scenario_file()), pr.seed()});
    }
  }

  void ReadBenches(JobSpec* j) {
    std::set<std::string> labels;
    for (int i = 0; i < p_.benches_size(); ++i) {
      const proto::JobBench& pb = p_.benches(i);
      const std::string f = "benches[" + std::to_string(i) + "].";
      check_.Require(IsName(pb.label()), f + "label", "required: letters, digits, '-' or '_'");
      check_.Require(labels.insert(pb.label()).second, f + "label",
                     "'" + pb.label() + "' labels two benches");
      check_.Require(pb.args_size() > 0, f + "args",
                     "required: the benchmark and its flags, e.g. args: \"learner\"");
      check_.Require(pb.runs() >= 1 && pb.runs() <= 1000, f + "runs", "must be in [1, 1000]");
      check_.Require(pb.reports_size() > 0, f + "reports", "give at least one field to report");
      JobBenchSpec b{pb.label(), {}, static_cast<int>(pb.runs()), {}};
      // A scenario or experiment file argument is relative to the job file, as every file is.
      for (const std::string& a : pb.args()) {
        const bool file = a.size() > 10 && a.compare(a.size() - 10, 10, ".textproto") == 0;
        b.args.push_back(file ? Resolve(a) : a);
      }
      for (int r = 0; r < pb.reports_size(); ++r) {
        const proto::JobBenchReport& pr = pb.reports(r);
        check_.Require(!pr.field().empty(), f + "reports[" + std::to_string(r) + "].field",
                       "required: a key of the benchmark's --json line");
        b.reports.push_back(
            {pr.label().empty() ? pr.field() : pr.label(), pr.field(), pr.divided_by()});
      }
      j->benches.push_back(std::move(b));
    }
  }

  void RequirePng(const std::string& out, const std::string& field) {
    const bool png = out.size() > 4 && out.compare(out.size() - 4, 4, ".png") == 0;
    check_.Require(png && out.find('/') == std::string::npos && out[0] != '.', field,
                   "required: a file name ending in .png (written in the output folder)");
  }

  const proto::Job& p_;
  FieldChecker check_;
  std::string dir_;
};

}  // namespace

const JobRunSpec* JobSpec::FindRun(const std::string& run_name) const {
  for (const JobRunSpec& r : runs) {
    if (r.name == run_name) return &r;
  }
  return nullptr;
}

Result<JobSpec> LoadJob(const std::string& path, const std::vector<uint64_t>& seeds) {
  proto::Job p;
  TextProtoFile file;
  if (Status s = file.ParseFile(path, &p); !s.ok()) return s;
  const std::string dir = fs::absolute(fs::path(path)).parent_path().lexically_normal().string();
  return JobReader(p, file, dir)
      .Read(fs::absolute(fs::path(path)).lexically_normal().string(), seeds);
}

}  // namespace flotilla::tools
