#include "tools/job/job_runner.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/atomic_file.h"
#include "common/checksum.h"
#include "common/subprocess.h"
#include "tools/job/job_report.h"

namespace flotilla::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A first guess of one evaluation's and one benchmark run's minutes, before any is timed.
constexpr double kEvalGuessMin = 0.3;
constexpr double kBenchRunGuessMin = 0.15;
// How often a running training reports, and how often the job looks at it.
constexpr std::chrono::seconds kTrainReportEvery{60};
constexpr std::chrono::milliseconds kPollEvery{500};

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A gnuplot string literal: single quotes, a quote inside doubled.
std::string GnuplotQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string Joined(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string Slug(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    out += keep ? c : '_';
  }
  return out.substr(0, 48);
}

std::string Hex(uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string Stem(const std::string& file) { return fs::path(file).stem().string(); }

std::string LastLines(const std::string& path, int n) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    // A progress line rewritten with \r keeps only its last state.
    const size_t cr = l.rfind('\r', l.size() > 1 ? l.size() - 2 : 0);
    lines.push_back(cr == std::string::npos ? l : l.substr(cr + 1));
  }
  std::string out;
  for (size_t i = lines.size() > static_cast<size_t>(n) ? lines.size() - n : 0; i < lines.size();
       ++i) {
    out += "\n  " + lines[i];
  }
  return out;
}

// Runs `argv`, returns its stdout; a non-zero exit is an error naming the command.
Result<std::string> Capture(const std::vector<std::string>& argv) {
  Result<Subprocess> p = Subprocess::Spawn(argv, /*capture_stdout=*/true);
  if (!p.ok()) return p.status();
  std::string out = p.value().ReadAll();
  if (int rc = p.value().Wait(); rc != 0) {
    return Status::Error(Joined(argv) + ": failed (exit " + std::to_string(rc) +
                         "; its error is above)");
  }
  return out;
}

nlohmann::ordered_json Ordered(const std::vector<nlohmann::json>& lines) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const nlohmann::json& l : lines) a.push_back(nlohmann::ordered_json::parse(l.dump()));
  return a;
}

}  // namespace

std::string Duration(double minutes) {
  char buf[32];
  if (minutes < 1) {
    std::snprintf(buf, sizeof(buf), "%.0f s", std::max(0.0, minutes * 60));
  } else if (minutes < 60) {
    std::snprintf(buf, sizeof(buf), "%.0f min", minutes);
  } else {
    const int m = static_cast<int>(std::lround(minutes));
    std::snprintf(buf, sizeof(buf), "%d h %02d min", m / 60, m % 60);
  }
  return buf;
}

JobRunner::JobRunner(JobSpec spec, std::string out_dir, std::string flotilla, std::FILE* progress)
    : spec_(std::move(spec)),
      out_(fs::absolute(fs::path(out_dir)).lexically_normal().string()),
      flotilla_(std::move(flotilla)),
      progress_(progress) {
  AddSteps();
}

std::string JobRunner::RunDir(const std::string& run, uint64_t seed) const {
  return out_ + "/runs/" + run + "-s" + std::to_string(seed);
}

std::vector<std::string> JobRunner::PolicyPaths(const JobEvalSpec& e) const {
  std::vector<std::string> paths;
  const JobRunSpec* run = spec_.FindRun(e.run);
  if (run == nullptr) return paths;
  for (uint64_t seed : run->seeds) paths.push_back(RunDir(e.run, seed) + "/" + e.policy_file);
  return paths;
}

std::vector<std::string> JobRunner::EvalArgs(const JobEvalSpec& e) const {
  std::vector<std::string> args = {flotilla_,    "eval",
                                   "--config",   e.scenario,
                                   "--episodes", std::to_string(spec_.episodes),
                                   "--seed",     std::to_string(spec_.eval_seed),
                                   "--json"};
  if (e.run.empty()) {
    args.insert(args.end(), {"--controller", "apf"});
  } else {
    args.push_back("--policy");
    for (const std::string& p : PolicyPaths(e)) args.push_back(p);
  }
  return args;
}

// The cache is keyed by the whole command (minus the executable), so a changed episode
// count, seed list or scenario is evaluated again.
std::string JobRunner::EvalCache(const JobEvalSpec& e) const {
  std::vector<std::string> args = EvalArgs(e);
  args.erase(args.begin());
  // Policies by their place in the output folder, so a moved folder keeps its cache.
  for (std::string& a : args) {
    if (a.rfind(out_ + "/", 0) == 0) a = "OUT" + a.substr(out_.size());
  }
  Checksum sum;
  const std::string key = Joined(args);
  sum.Add(key.data(), key.size());
  return out_ + "/eval/" + Stem(e.scenario) + "-" + Slug(e.label) + "-" + Hex(sum.value()) +
         ".jsonl";
}

std::string JobRunner::BenchCache(const JobBenchSpec& b) const {
  Checksum sum;
  const std::string key = Joined(b.args) + " runs " + std::to_string(b.runs);
  sum.Add(key.data(), key.size());
  return out_ + "/bench/" + b.label + "-" + Hex(sum.value()) + ".jsonl";
}

void JobRunner::AddSteps() {
  for (const JobRunSpec& r : spec_.runs) {
    for (uint64_t seed : r.seeds) {
      const std::string dir = RunDir(r.name, seed);
      Step s;
      s.what = "train " + fs::path(dir).filename().string() + " (" + Stem(r.experiment) + ", " +
               Duration(r.minutes) + ")";
      // Start-up, the final evaluation and the policy export come on top of the wall time.
      s.estimate_min = r.minutes + 0.5;
      s.train = true;
      s.done = [dir] { return fs::exists(dir + "/done"); };
      s.run = [this, &r, seed] { return Train(r, seed); };
      steps_.push_back(std::move(s));
    }
  }
  for (const JobTableSpec& t : spec_.tables) {
    for (const JobBlockSpec& b : t.blocks) {
      for (const JobEvalSpec& e : b.evals) {
        Step s;
        s.what = "eval " + e.label + " on " + Stem(e.scenario);
        s.estimate_min = kEvalGuessMin;
        const std::string cache = EvalCache(e);
        s.done = [cache] { return fs::exists(cache); };
        s.run = [this, &e] { return Evaluate(e); };
        steps_.push_back(std::move(s));
      }
    }
  }
  for (const JobBenchSpec& b : spec_.benches) {
    Step s;
    s.what = "bench " + b.label + " (" + Joined(b.args) + ", " + std::to_string(b.runs) + " runs)";
    s.estimate_min = kBenchRunGuessMin * b.runs;
    const std::string cache = BenchCache(b);
    s.done = [cache] { return fs::exists(cache); };
    s.run = [this, &b] { return Bench(b); };
    steps_.push_back(std::move(s));
  }
}

std::vector<std::string> JobRunner::Plan() const {
  std::vector<std::string> lines;
  for (size_t i = 0; i < steps_.size(); ++i) {
    lines.push_back(std::to_string(i + 1) + "/" + std::to_string(steps_.size()) + " " +
                    (steps_[i].done() ? "done   " : "to do  ") + steps_[i].what);
  }
  lines.push_back("then: " + out_ + "/results.md, results.json and " +
                  std::to_string(spec_.sweeps.size() + spec_.curves.size() + spec_.renders.size()) +
                  " figure(s); about " + Duration(MinutesLeft(0)) + " of work left");
  return lines;
}

double JobRunner::MinutesLeft(size_t from) const {
  const double measured = other_steps_ > 0 ? other_minutes_ / other_steps_ : -1;
  double left = 0;
  for (size_t i = from; i < steps_.size(); ++i) {
    if (steps_[i].done()) continue;
    left += steps_[i].train || measured < 0 ? steps_[i].estimate_min : measured;
  }
  return left;
}

Status JobRunner::Train(const JobRunSpec& r, uint64_t seed) {
  const std::string dir = RunDir(r.name, seed);
  std::error_code ec;
  fs::remove_all(dir, ec);  // an unfinished run starts again from nothing
  fs::create_directories(dir, ec);
  if (ec) return Status::Io(dir + ": cannot create (" + ec.message() + ")");
  const std::string log = dir + "/train.log";
  const std::vector<std::string> train = {flotilla_,   "train",
                                          "--config",  r.experiment,
                                          "--actors",  std::to_string(r.actors),
                                          "--seed",    std::to_string(seed),
                                          "--minutes", std::to_string(r.minutes),
                                          "--run-dir", dir};
  std::string command = "exec";
  for (const std::string& a : train) command += " " + ShellQuote(a);
  command += " >" + ShellQuote(log) + " 2>&1";
  Result<Subprocess> p = Subprocess::Spawn({"/bin/sh", "-c", command}, /*capture_stdout=*/false);
  if (!p.ok()) return p.status();
  const Clock::time_point start = Clock::now();
  Clock::time_point reported = start;
  while (!p.value().Exited()) {
    std::this_thread::sleep_for(kPollEvery);
    if (Clock::now() - reported >= kTrainReportEvery) {
      reported = Clock::now();
      const double ran = std::chrono::duration<double>(reported - start).count() / 60;
      std::fprintf(progress_, "[job %s]   %s: %.0f of %.0f min (log %s)\n", spec_.name.c_str(),
                   fs::path(dir).filename().c_str(), ran, r.minutes, log.c_str());
      std::fflush(progress_);
    }
  }
  if (int rc = p.value().Wait(); rc != 0) {
    return Status::Error("training " + dir + " failed (exit " + std::to_string(rc) +
                         "); the end of " + log + ":" + LastLines(log, 3));
  }
  if (!r.keep_checkpoints) {
    fs::remove_all(dir + "/checkpoint", ec);
    for (const fs::directory_entry& d : fs::directory_iterator(dir, ec)) {
      if (d.is_directory() && d.path().filename().string().rfind("stage-", 0) == 0) {
        fs::remove_all(d.path() / "checkpoint", ec);
      }
    }
  }
  return WriteFileAtomically(dir + "/done", "");
}

Status JobRunner::Evaluate(const JobEvalSpec& e) const {
  const std::vector<std::string> policy_paths = PolicyPaths(e);
  for (const std::string& p : policy_paths) {
    if (!fs::exists(p)) {
      return Status::BadInput(p + ": no such policy (did run '" + e.run +
                              "' end? its train.log says why not)");
    }
  }
  const std::vector<std::string> args = EvalArgs(e);
  Result<std::string> out = Capture(args);
  if (!out.ok()) return out.status();
  // One line per policy, and the aggregate after several.
  const size_t policies = e.run.empty() ? 1 : policy_paths.size();
  const size_t expected = policies + (policies > 1 ? 1 : 0);
  size_t lines = 0;
  std::istringstream in(out.value());
  for (std::string l; std::getline(in, l);) {
    if (l.empty()) continue;
    if (!nlohmann::json::accept(l))
      return Status::Error(Joined(args) + ": printed a non-JSON line");
    ++lines;
  }
  if (lines != expected) {
    return Status::Error(Joined(args) + ": printed " + std::to_string(lines) + " lines, not " +
                         std::to_string(expected));
  }
  std::error_code ec;
  fs::create_directories(out_ + "/eval", ec);
  return WriteFileAtomically(EvalCache(e), out.value());
}

Status JobRunner::Bench(const JobBenchSpec& b) const {
  std::string all;
  for (int i = 0; i < b.runs; ++i) {
    std::vector<std::string> args = {flotilla_, "bench"};
    args.insert(args.end(), b.args.begin(), b.args.end());
    args.push_back("--json");
    Result<std::string> out = Capture(args);
    if (!out.ok()) return out.status();
    // The benchmark's result is its last JSON line.
    std::string last;
    std::istringstream in(out.value());
    for (std::string l; std::getline(in, l);) {
      if (!l.empty() && nlohmann::json::accept(l)) last = l;
    }
    if (last.empty()) return Status::Error(Joined(args) + ": printed no JSON line");
    all += last + "\n";
  }
  std::error_code ec;
  fs::create_directories(out_ + "/bench", ec);
  return WriteFileAtomically(BenchCache(b), all);
}

Result<std::vector<nlohmann::json>> JobRunner::ReadLines(const std::string& path) const {
  std::ifstream in(path);
  if (!in) return Status::Io(path + ": cannot read");
  std::vector<nlohmann::json> lines;
  for (std::string l; std::getline(in, l);) {
    if (l.empty()) continue;
    nlohmann::json j = nlohmann::json::parse(l, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) {
      return Status::BadInput(path + ": a line is not JSON (delete the file to evaluate again)");
    }
    lines.push_back(std::move(j));
  }
  return lines;
}

std::string JobRunner::Commit() const {
  const std::string dir = fs::path(spec_.path).parent_path().string();
  Result<std::string> out = Capture(
      {"/bin/sh", "-c", "git -C " + ShellQuote(dir) + " rev-parse --short HEAD 2>/dev/null"});
  if (!out.ok()) return "";
  std::string c = out.value();
  while (!c.empty() && (c.back() == '\n' || c.back() == '\r')) c.pop_back();
  return c;
}

Status JobRunner::Run() {
  started_ = Clock::now();
  std::error_code ec;
  fs::create_directories(out_, ec);
  if (ec) return Status::Io(out_ + ": cannot create (" + ec.message() + ")");
  for (size_t i = 0; i < steps_.size(); ++i) {
    Step& s = steps_[i];
    if (s.done()) continue;
    const double elapsed = std::chrono::duration<double>(Clock::now() - started_).count() / 60;
    std::fprintf(progress_, "[job %s] %zu/%zu %s | %s elapsed | about %s left\n",
                 spec_.name.c_str(), i + 1, steps_.size(), s.what.c_str(),
                 Duration(elapsed).c_str(), Duration(MinutesLeft(i)).c_str());
    std::fflush(progress_);
    const Clock::time_point t0 = Clock::now();
    if (Status st = s.run(); !st.ok()) return st;
    if (!s.train) {
      other_minutes_ += std::chrono::duration<double>(Clock::now() - t0).count() / 60;
      ++other_steps_;
    }
  }
  Result<EvalLines> evals = ReadEvaluations();
  if (!evals.ok()) return evals.status();
  if (Status st = WriteResults(evals.value()); !st.ok()) return st;
  for (const JobSweepSpec& s : spec_.sweeps) {
    if (Status st = WriteSweep(s, evals.value()); !st.ok()) return st;
  }
  for (const JobCurveSpec& c : spec_.curves) {
    if (Status st = WriteCurve(c); !st.ok()) return st;
  }
  for (const JobRenderSpec& r : spec_.renders) {
    if (Status st = WriteRender(r); !st.ok()) return st;
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - started_).count() / 60;
  std::fprintf(progress_, "[job %s] done in %s: %s/results.md\n", spec_.name.c_str(),
               Duration(elapsed).c_str(), out_.c_str());
  return Status::Ok();
}

Result<JobRunner::EvalLines> JobRunner::ReadEvaluations() const {
  EvalLines all;
  for (const JobTableSpec& t : spec_.tables) {
    for (const JobBlockSpec& b : t.blocks) {
      for (const JobEvalSpec& e : b.evals) {
        const std::string cache = EvalCache(e);
        if (all.count(cache) != 0) continue;
        Result<std::vector<nlohmann::json>> lines = ReadLines(cache);
        if (!lines.ok()) return lines.status();
        all[cache] = std::move(lines).value();
      }
    }
  }
  return all;
}

Status JobRunner::WriteResults(const EvalLines& evals) const {
  std::ostringstream md;
  nlohmann::ordered_json all = {{"job", spec_.name}, {"file", spec_.path}};
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof(date), "%Y-%m-%d", std::gmtime(&now));
  const std::string commit = Commit();
  md << "# " << spec_.title << "\n\n";
  if (!spec_.text.empty()) md << spec_.text << "\n\n";
  md << "Written by `flotilla job " << fs::path(spec_.path).filename().string() << "` on " << date
     << (commit.empty() ? "" : " at commit " + commit);
  if (!spec_.tables.empty()) {
    md << "; " << spec_.episodes << " evaluation episodes from seed " << spec_.eval_seed
       << " per row, every controller of a scenario on the same episodes";
  }
  md << ".\n";
  all["date"] = date;
  all["commit"] = commit;
  all["tables"] = nlohmann::ordered_json::array();
  for (const JobTableSpec& t : spec_.tables) {
    md << "\n## " << t.title << "\n\n";
    if (!t.text.empty()) md << t.text << "\n\n";
    md << EvalTableHeader() << "\n";
    nlohmann::ordered_json jt = {{"title", t.title}, {"rows", nlohmann::ordered_json::array()}};
    for (const JobBlockSpec& b : t.blocks) {
      for (const JobEvalSpec& e : b.evals) {
        const std::vector<nlohmann::json>& lines = evals.at(EvalCache(e));
        std::vector<std::string> names;
        if (const JobRunSpec* run = spec_.FindRun(e.run)) {
          for (uint64_t seed : run->seeds) {
            names.push_back(e.run + "-s" + std::to_string(seed) + " (" + e.policy_file + ")");
          }
        }
        for (const std::string& row : EvalRows(e.label, names, lines, e.seed_rows)) {
          md << row << "\n";
        }
        jt["rows"].push_back({{"each", b.each},
                              {"label", e.label},
                              {"run", e.run},
                              {"policy_file", e.policy_file},
                              {"scenario_file", e.scenario},
                              {"evaluations", Ordered(lines)}});
      }
    }
    all["tables"].push_back(std::move(jt));
  }
  if (!spec_.benches.empty()) {
    md << "\n## Benchmarks\n\nThe median over each benchmark's runs, and every run, all in this "
          "one sitting.\n\n| benchmark | measure | median | runs |\n| --- | --- | --- | --- |\n";
    all["benches"] = nlohmann::ordered_json::array();
    for (const JobBenchSpec& b : spec_.benches) {
      Result<std::vector<nlohmann::json>> runs = ReadLines(BenchCache(b));
      if (!runs.ok()) return runs.status();
      for (const JobBenchReportSpec& r : b.reports) {
        md << BenchRow(b.label, r.label, runs.value(), r.field, r.divided_by) << "\n";
      }
      all["benches"].push_back(
          {{"label", b.label}, {"args", b.args}, {"runs", Ordered(runs.value())}});
    }
  }
  const size_t figures = spec_.sweeps.size() + spec_.curves.size() + spec_.renders.size();
  if (figures > 0) {
    md << "\n## Figures\n\n";
    for (const JobSweepSpec& s : spec_.sweeps) md << "![" << s.title << "](" << s.out << ")\n\n";
    for (const JobCurveSpec& c : spec_.curves) md << "![" << c.title << "](" << c.out << ")\n\n";
    for (const JobRenderSpec& r : spec_.renders) {
      md << "![" << r.run << " on " << Stem(r.scenario) << "](" << r.out << ")\n\n";
    }
  }
  if (Status s = WriteFileAtomically(out_ + "/results.md", md.str()); !s.ok()) return s;
  return WriteFileAtomically(out_ + "/results.json", all.dump(1) + "\n");
}

Status JobRunner::WriteSweep(const JobSweepSpec& s, const EvalLines& evals) const {
  const JobTableSpec& t = spec_.tables.at(s.table);
  const std::string stem = out_ + "/" + Stem(s.out);
  std::ostringstream dat, gp;
  dat << "# x, then per controller: value (IQM for a run), CI low, CI high, worst seed\n";
  for (const JobBlockSpec& b : t.blocks) {
    dat << b.each;
    for (const JobEvalSpec& e : b.evals) {
      const SweepValue v = SweepOf(evals.at(EvalCache(e)), s.metric);
      dat << " " << v.value << " " << v.low << " " << v.high << " " << v.worst;
    }
    dat << "\n";
  }
  if (Status st = WriteFileAtomically(stem + ".dat", dat.str()); !st.ok()) return st;
  const std::string data = GnuplotQuote(stem + ".dat");
  gp << "set terminal pngcairo size 960,600 enhanced font 'DejaVu Sans,11'\n"
     << "set output " << GnuplotQuote(out_ + "/" + s.out) << "\n"
     << "set title " << GnuplotQuote(s.title) << " noenhanced\n"
     << "set xlabel " << GnuplotQuote(s.xlabel) << " noenhanced\n"
     << "set ylabel " << GnuplotQuote(s.ylabel.empty() ? s.metric : s.ylabel) << " noenhanced\n"
     << "set key bottom left noenhanced\nset grid\nset xtics 1\nset offsets 0.2, 0.2, 0, 0\n"
     // Rates are shares of episodes.
     << (s.metric.size() > 5 && s.metric.compare(s.metric.size() - 5, 5, "_rate") == 0
             ? "set yrange [0:1.05]\n"
             : "")
     << "plot ";
  const std::vector<JobEvalSpec>& controllers = t.blocks.at(0).evals;
  for (size_t i = 0; i < controllers.size(); ++i) {
    const size_t col = 2 + 4 * i;
    gp << (i ? ", \\\n     " : "") << data << " ";
    if (controllers[i].run.empty()) {
      gp << "using 1:" << col << " with linespoints lw 2 lc " << i + 1 << " title "
         << GnuplotQuote(controllers[i].label);
    } else {
      gp << "using 1:" << col << ":" << col + 1 << ":" << col + 2 << " with yerrorlines lw 2 lc "
         << i + 1 << " title " << GnuplotQuote(controllers[i].label + " (IQM, 95 % CI)") << ", "
         << data << " using 1:" << col + 3 << " with linespoints dt 2 lc " << i + 1 << " title "
         << GnuplotQuote(controllers[i].label + " (worst seed)");
    }
  }
  gp << "\n";
  if (Status st = WriteFileAtomically(stem + ".gp", gp.str()); !st.ok()) return st;
  Result<std::string> drawn = Capture({"/usr/bin/gnuplot", stem + ".gp"});
  return drawn.ok() ? Status::Ok() : drawn.status();
}

Status JobRunner::WriteCurve(const JobCurveSpec& c) const {
  std::vector<std::string> args = {flotilla_, "plot", "--x",   c.x,
                                   "--y",     c.y,    "--out", out_ + "/" + c.out};
  for (const JobCurveSeriesSpec& s : c.series) {
    std::string dirs;
    for (uint64_t seed : spec_.FindRun(s.run)->seeds) {
      if (s.seed != 0 && seed != s.seed) continue;
      dirs += (dirs.empty() ? "" : ",") + RunDir(s.run, seed);
    }
    args.insert(args.end(), {"--curve", s.label + "=" + dirs});
  }
  if (!c.title.empty()) args.insert(args.end(), {"--title", c.title});
  if (!c.ylabel.empty()) args.insert(args.end(), {"--ylabel", c.ylabel});
  if (c.log_x) args.push_back("--logx");
  if (c.with_stages) args.push_back("--with-stages");
  Result<std::string> out = Capture(args);
  return out.ok() ? Status::Ok() : out.status();
}

Status JobRunner::WriteRender(const JobRenderSpec& r) const {
  const JobRunSpec* run = spec_.FindRun(r.run);
  const std::string policy = RunDir(r.run, run->seeds.at(0)) + "/" + r.policy_file;
  Result<std::string> out =
      Capture({flotilla_, "render", "--policy", policy, "--config", r.scenario, "--seed",
               std::to_string(r.seed), "--out", out_ + "/" + r.out});
  return out.ok() ? Status::Ok() : out.status();
}

}  // namespace flotilla::tools
