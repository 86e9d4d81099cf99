#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/exit_code.h"
#include "common/experiment.h"
#include "common/log.h"
#include "common/stats.h"
#include "common/subprocess.h"
#include "sim/scenario.h"
#include "tools/cli/commands.h"
#include "tools/cli/learning_curve.h"

namespace flotilla::tools {
namespace {

struct BenchLearnFlags {
  std::string config;
  std::vector<uint64_t> seeds = {1, 2, 3, 4, 5};
  double minutes = 5;
  int actors = 2;
  std::vector<double> returns = {-13.5, -11};
  std::string column = "actor_mean_return";
  std::string out;
  bool json = false;
};

constexpr int kResamples = 10000;
// Published, not measured here (docs/performance.md, "Learning speed on MPE"): where the
// reference Python MADDPG ends on MPE2 simple_spread with 3 agents, for a run to be read
// against.
constexpr const char* kMpeReference =
    "the Python MADDPG on MPE2 simple_spread (N = 3) plateaus at -13.1 to -13.6 per agent "
    "after 40 minutes (published, not measured here)";
constexpr const char* kDoneFile = "bench-learn-done";

// One seed's run: where it is and what its curve shows.
struct SeedResult {
  uint64_t seed = 0;
  std::string run_dir;
  std::vector<std::optional<double>> reached_s;  // per threshold
  double final_return = 0;
  double wall_s = 0;  // the run's training time (the last row's)
};

// Trains one seed with `flotilla train` unless an earlier invocation finished it.
Status TrainSeed(const BenchLearnFlags& f, uint64_t seed, const std::string& run_dir) {
  if (std::filesystem::exists(run_dir + "/" + kDoneFile)) {
    std::fprintf(stderr, "seed %llu: done before, in %s\n", static_cast<unsigned long long>(seed),
                 run_dir.c_str());
    return Status::Ok();
  }
  std::error_code ec;
  std::filesystem::remove_all(run_dir, ec);  // a run cut short starts again
  char minutes[32];
  std::snprintf(minutes, sizeof(minutes), "%.4g", f.minutes);
  std::fprintf(stderr, "seed %llu: flotilla train for %s min in %s\n",
               static_cast<unsigned long long>(seed), minutes, run_dir.c_str());
  auto train = Subprocess::Spawn(
      {SelfExecutable(), "train", "--config", f.config, "--seed", std::to_string(seed), "--minutes",
       minutes, "--actors", std::to_string(f.actors), "--run-dir", run_dir},
      /*capture_stdout=*/true);
  if (!train.ok()) return train.status();
  std::ofstream log(run_dir + ".train.log");
  log << train.value().ReadAll();
  if (const int code = train.value().Wait(); code != 0) {
    return Status::Error("seed " + std::to_string(seed) + ": flotilla train exited with " +
                         std::to_string(code) + " (its output: " + run_dir + ".train.log)");
  }
  std::ofstream(run_dir + "/" + kDoneFile) << "trained\n";
  return Status::Ok();
}

Result<SeedResult> Measure(const BenchLearnFlags& f, uint64_t seed, const std::string& run_dir) {
  Result<RunSeries> curve = ReadRun(run_dir, "wall_s", f.column, /*with_stages=*/true);
  if (!curve.ok()) return curve.status();
  const RunSeries& s = curve.value();
  if (s.y.empty()) {
    return Status::Error(run_dir + ": no '" + f.column +
                         "' in its metrics.csv yet (no actor reported an episode)");
  }
  SeedResult r{seed, run_dir, {}, s.y.back(), s.x.back()};
  for (double level : f.returns) r.reached_s.push_back(FirstReach(s, level));
  return r;
}

// The interquartile mean and its bootstrap interval of `values`, as JSON.
nlohmann::ordered_json Aggregate(const std::vector<double>& values) {
  const Interval ci = BootstrapIqmInterval(values, 0.95, kResamples, 1);
  return {{"iqm", InterquartileMean(values)}, {"ci_low", ci.low}, {"ci_high", ci.high}};
}

int RunBenchLearn(const BenchLearnFlags& f) {
  // A bad experiment fails here, not after the first seed's start.
  Result<ExperimentConfig> e = LoadExperiment(f.config);
  if (!e.ok()) return log::Fail(e.status());
  Result<sim::ScenarioConfig> scenario = sim::LoadScenario(e.value().scenario_path);
  if (!scenario.ok()) return log::Fail(scenario.status());
  const bool mpe3 = scenario.value().kind == sim::ScenarioConfig::Kind::kMpeSimpleSpread &&
                    scenario.value().num_usvs == 3;
  if (f.seeds.empty()) return log::Fail(Status::BadInput("--seeds: none given"));
  const std::string out =
      f.out.empty() ? "runs/bench-learn-" + std::filesystem::path(f.config).stem().string() : f.out;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return log::Fail(Status::Io(out + ": cannot create: " + ec.message()));
  std::vector<SeedResult> results;
  for (uint64_t seed : f.seeds) {
    const std::string run_dir = out + "/seed-" + std::to_string(seed);
    if (Status s = TrainSeed(f, seed, run_dir); !s.ok()) return log::Fail(s);
    Result<SeedResult> r = Measure(f, seed, run_dir);
    if (!r.ok()) return log::Fail(r.status());
    results.push_back(std::move(r).value());
  }
  nlohmann::ordered_json j = {
      {"bench", "learn"},   {"config", f.config}, {"seeds", f.seeds}, {"minutes", f.minutes},
      {"actors", f.actors}, {"column", f.column}, {"out", out}};
  std::vector<double> finals;
  nlohmann::ordered_json per_seed = nlohmann::ordered_json::array();
  for (const SeedResult& r : results) {
    nlohmann::ordered_json s = {
        {"seed", r.seed}, {"final_return", r.final_return}, {"wall_s", r.wall_s}};
    nlohmann::ordered_json times = nlohmann::ordered_json::array();
    for (const auto& t : r.reached_s) times.push_back(t ? nlohmann::ordered_json(*t) : nullptr);
    s["time_to_s"] = times;
    per_seed.push_back(s);
    finals.push_back(r.final_return);
  }
  j["per_seed"] = per_seed;
  nlohmann::ordered_json time_to = nlohmann::ordered_json::array();
  for (size_t t = 0; t < f.returns.size(); ++t) {
    // A seed that never reached the return counts as its whole training time: the
    // interval is then a lower bound, and `reached` says how many did.
    std::vector<double> times;
    int reached = 0;
    for (const SeedResult& r : results) {
      times.push_back(r.reached_s[t].value_or(r.wall_s));
      reached += r.reached_s[t].has_value();
    }
    nlohmann::ordered_json a = Aggregate(times);
    a["return"] = f.returns[t];
    a["reached"] = reached;
    time_to.push_back(a);
  }
  j["time_to_return_s"] = time_to;
  j["final_return"] = Aggregate(finals);
  if (mpe3) j["reference"] = kMpeReference;
  if (f.json) {
    std::cout << j.dump() << "\n";
    return kExitOk;
  }
  std::printf("%s: %zu seeds x %.4g min, %d actors; training return per agent (%s)\n",
              f.config.c_str(), results.size(), f.minutes, f.actors, f.column.c_str());
  for (const SeedResult& r : results) {
    std::printf("  seed %llu:", static_cast<unsigned long long>(r.seed));
    for (size_t t = 0; t < f.returns.size(); ++t) {
      if (r.reached_s[t]) {
        std::printf(" %g at %.0f s,", f.returns[t], *r.reached_s[t]);
      } else {
        std::printf(" %g not reached,", f.returns[t]);
      }
    }
    std::printf(" final %.2f (%s)\n", r.final_return, r.run_dir.c_str());
  }
  for (const auto& a : time_to) {
    std::printf(
        "  time to %g: IQM %.0f s [95%% CI %.0f, %.0f] (%d of %zu seeds reached it; the "
        "others count as their whole run)\n",
        a["return"].get<double>(), a["iqm"].get<double>(), a["ci_low"].get<double>(),
        a["ci_high"].get<double>(), a["reached"].get<int>(), results.size());
  }
  std::printf("  final return: IQM %.2f [95%% CI %.2f, %.2f]\n",
              j["final_return"]["iqm"].get<double>(), j["final_return"]["ci_low"].get<double>(),
              j["final_return"]["ci_high"].get<double>());
  if (mpe3) std::printf("  reference: %s\n", kMpeReference);
  return kExitOk;
}

}  // namespace

void AddBenchLearnCommand(CLI::App& bench, int* exit_code) {
  auto f = std::make_shared<BenchLearnFlags>();
  CLI::App* cmd = bench.add_subcommand(
      "learn",
      "Learning speed: flotilla train of one experiment for a fixed time per seed, then the "
      "time to given training returns and the final return (IQM and 95% CI over the seeds)");
  cmd->add_option("--config", f->config, "experiment .textproto")->required();
  cmd->add_option("--seeds", f->seeds, "training seeds, one run each")->capture_default_str();
  cmd->add_option("--minutes", f->minutes, "training time per seed")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 1440.0));
  cmd->add_option("--actors", f->actors, "actor processes per run")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--returns", f->returns, "training returns per agent to time")
      ->capture_default_str();
  cmd->add_option("--column", f->column, "the metrics.csv column the returns are read from")
      ->capture_default_str();
  cmd->add_option("--out", f->out,
                  "folder of the runs (seed-S each; a finished seed is not trained again); "
                  "default runs/bench-learn-<experiment>");
  cmd->add_flag("--json", f->json, "print one JSON object");
  cmd->callback([f, exit_code] { *exit_code = RunBenchLearn(*f); });
}

}  // namespace flotilla::tools
