#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/log.h"
#include "common/stats.h"
#include "sim/evaluate.h"
#include "sim/scenario.h"
#include "tools/cli/commands.h"
#include "tools/cli/controller_flag.h"

namespace flotilla::tools {
namespace {

struct EvalFlags {
  ControllerFlags which;
  int episodes = 100;
  bool json = false;
};

// The metrics `flotilla eval` reports, by name, as JSON keys and table rows.
struct Metric {
  const char* key;
  const char* label;
  double (*get)(const sim::EvalSummary&);
};
const std::vector<Metric>& Metrics() {
  static const std::vector<Metric> metrics = {
      {"success_rate", "success rate", [](const sim::EvalSummary& s) { return s.success_rate; }},
      {"usv_collision_rate", "USV collision rate",
       [](const sim::EvalSummary& s) { return s.usv_collision_rate; }},
      {"obstacle_collision_rate", "obstacle collision rate",
       [](const sim::EvalSummary& s) { return s.obstacle_collision_rate; }},
      {"threat_rate", "critical-area rate",
       [](const sim::EvalSummary& s) { return s.threat_rate; }},
      {"obstacle_critical_rate", "obstacle critical-area rate",
       [](const sim::EvalSummary& s) { return s.obstacle_critical_rate; }},
      {"disconnect_rate", "disconnect rate",
       [](const sim::EvalSummary& s) { return s.disconnect_rate; }},
      {"mean_return", "mean return per USV",
       [](const sim::EvalSummary& s) { return s.mean_return; }},
  };
  return metrics;
}

nlohmann::ordered_json SummaryJson(const sim::ScenarioConfig& scenario, const EvalFlags& f,
                                   size_t i, const sim::EvalSummary& s) {
  nlohmann::ordered_json j = {{"scenario", scenario.name},
                              {"controller", f.which.Label(i)},
                              {"episodes", s.episodes},
                              {"seed", f.which.seed}};
  for (const auto& [key, value] : sim::SummaryFields(s)) j[key] = value;
  return j;
}

void PrintTable(const sim::ScenarioConfig& scenario, const EvalFlags& f, size_t i,
                const sim::EvalSummary& s) {
  std::printf("%s, controller %s, %d episodes from seed %llu\n", scenario.name.c_str(),
              f.which.Name(i).c_str(), s.episodes, static_cast<unsigned long long>(f.which.seed));
  std::printf("  success rate             %.3f\n", s.success_rate);
  std::printf("  USV collision rate       %.3f  (episodes with any USV-USV contact)\n",
              s.usv_collision_rate);
  std::printf("  obstacle collision rate  %.3f\n", s.obstacle_collision_rate);
  std::printf("  critical-area rate       %.3f  (episodes with any intrusion)\n", s.threat_rate);
  std::printf("  obstacle critical area   %.3f  (episodes with a USV in an obstacle's)\n",
              s.obstacle_critical_rate);
  std::printf("  disconnect rate          %.3f  (episodes with the fleet split)\n",
              s.disconnect_rate);
  std::printf("  mean return per USV      %.3f  (", s.mean_return);
  for (int c = 0; c < sim::kNumRewardComponents; ++c) {
    std::printf("%s%s %.3f", c > 0 ? ", " : "", sim::kRewardComponentNames[c],
                s.component_return[c]);
  }
  std::printf(")\n");
  std::printf("  mean episode steps       %.1f\n", s.mean_steps);
  std::printf("  mean path length per USV %.3f m\n", s.mean_path_length);
}

// Across several policies (training seeds): the interquartile mean of each metric and its
// 95% percentile-bootstrap interval, as one more JSON line or table.
void PrintAggregate(const sim::ScenarioConfig& scenario, const EvalFlags& f,
                    const std::vector<sim::EvalSummary>& all) {
  constexpr int kResamples = 10000;
  nlohmann::ordered_json j = {
      {"scenario", scenario.name},        {"aggregate", "iqm"},   {"policies", all.size()},
      {"episodes", f.episodes},           {"seed", f.which.seed}, {"ci_level", 0.95},
      {"bootstrap_resamples", kResamples}};
  if (!f.json) {
    std::printf("\n%zu policies on the same %d episodes: interquartile mean [95%% bootstrap CI]\n",
                all.size(), f.episodes);
  }
  for (const Metric& m : Metrics()) {
    std::vector<double> v;
    for (const sim::EvalSummary& s : all) v.push_back(m.get(s));
    const double iqm = InterquartileMean(v);
    const Interval ci = BootstrapIqmInterval(v, 0.95, kResamples, f.which.seed);
    j[std::string(m.key) + "_iqm"] = iqm;
    j[std::string(m.key) + "_ci_low"] = ci.low;
    j[std::string(m.key) + "_ci_high"] = ci.high;
    if (!f.json) {
      std::printf("  %-24s %.3f [%.3f, %.3f]\n", m.label, iqm, ci.low, ci.high);
    }
  }
  if (f.json) std::cout << j.dump() << "\n";
}

int RunEval(const EvalFlags& f) {
  // Load every controller before the first episode: a bad file fails at once.
  std::vector<ControlledScenario> setups;
  for (size_t i = 0; i < f.which.count(); ++i) {
    Result<ControlledScenario> loaded = LoadControlled(f.which, i);
    if (!loaded.ok()) return log::Fail(loaded.status());
    setups.push_back(std::move(loaded).value());
  }
  // Progress on stderr, only for a person watching a long run.
  const bool show_progress = isatty(STDERR_FILENO) && f.episodes >= 1000;
  std::vector<sim::EvalSummary> all;
  for (size_t i = 0; i < setups.size(); ++i) {
    auto progress = [&](int done) {
      if (show_progress && (done % 500 == 0 || done == f.episodes)) {
        std::fprintf(stderr, "\r  %s: %d / %d episodes", f.which.Name(i).c_str(), done, f.episodes);
        if (done == f.episodes) std::fputc('\n', stderr);
      }
    };
    const sim::ScenarioConfig& scenario = setups[i].scenario;
    const sim::EvalSummary s =
        sim::Evaluate(scenario, *setups[i].controller, f.episodes, f.which.seed, progress);
    if (f.json) {
      std::cout << SummaryJson(scenario, f, i, s).dump() << "\n";
    } else {
      if (i > 0) std::printf("\n");
      PrintTable(scenario, f, i, s);
    }
    all.push_back(s);
  }
  if (all.size() > 1) PrintAggregate(setups[0].scenario, f, all);
  return kExitOk;
}

}  // namespace

void AddEvalCommand(CLI::App& app, int* exit_code) {
  auto flags = std::make_shared<EvalFlags>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Run a controller (or several policies) for N episodes and print the averaged episode "
      "metrics; several policies also get the interquartile mean and a 95% bootstrap CI");
  AddControllerFlags(cmd, &flags->which, "seed of the episodes (same seed, same episodes)",
                     /*max_policies=*/0);
  cmd->add_option("--episodes", flags->episodes, "episodes to run")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  cmd->add_flag("--json", flags->json,
                "one JSON object per controller (and one for the aggregate) instead of tables");
  cmd->callback([flags, exit_code] { *exit_code = RunEval(*flags); });
}

}  // namespace flotilla::tools
