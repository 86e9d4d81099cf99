#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "common/log.h"
#include "sim/evaluate.h"
#include "sim/scenario.h"
#include "tools/commands.h"
#include "tools/controller_flag.h"

namespace flotilla::tools {
namespace {

struct EvalFlags {
  ControllerFlags which;
  int episodes = 100;
  bool json = false;
};

int RunEval(const EvalFlags& f) {
  Result<ControlledScenario> loaded = LoadControlled(f.which);
  if (!loaded.ok()) return log::Fail(loaded.status());
  ControlledScenario* setup = &loaded.value();
  const sim::ScenarioConfig& scenario = setup->scenario;
  // Progress on stderr, only for a person watching a long run.
  const bool show_progress = isatty(STDERR_FILENO) && f.episodes >= 1000;
  auto progress = [&](int done) {
    if (show_progress && (done % 500 == 0 || done == f.episodes)) {
      std::fprintf(stderr, "\r  %d / %d episodes", done, f.episodes);
      if (done == f.episodes) std::fputc('\n', stderr);
    }
  };
  const sim::EvalSummary s =
      sim::Evaluate(scenario, *setup->controller, f.episodes, f.which.seed, progress);
  if (f.json) {
    nlohmann::ordered_json j = {{"scenario", scenario.name},
                                {"controller", f.which.Label()},
                                {"episodes", s.episodes},
                                {"seed", f.which.seed},
                                {"success_rate", s.success_rate},
                                {"usv_collision_rate", s.usv_collision_rate},
                                {"obstacle_collision_rate", s.obstacle_collision_rate},
                                {"threat_rate", s.threat_rate},
                                {"disconnect_rate", s.disconnect_rate},
                                {"mean_return", s.mean_return},
                                {"mean_steps", s.mean_steps},
                                {"mean_path_length", s.mean_path_length}};
    for (int c = 0; c < sim::kNumRewardComponents; ++c) {
      j[std::string("return_") + sim::kRewardComponentNames[c]] = s.component_return[c];
    }
    std::cout << j.dump() << "\n";
  } else {
    std::printf("%s, controller %s, %d episodes from seed %llu\n", scenario.name.c_str(),
                (f.which.policy.empty() ? f.which.controller : f.which.policy).c_str(), s.episodes,
                static_cast<unsigned long long>(f.which.seed));
    std::printf("  success rate             %.3f\n", s.success_rate);
    std::printf("  USV collision rate       %.3f  (episodes with any USV-USV contact)\n",
                s.usv_collision_rate);
    std::printf("  obstacle collision rate  %.3f\n", s.obstacle_collision_rate);
    std::printf("  critical-area rate       %.3f  (episodes with any intrusion)\n", s.threat_rate);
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
  return kExitOk;
}

}  // namespace

void AddEvalCommand(CLI::App& app, int* exit_code) {
  auto flags = std::make_shared<EvalFlags>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Run a controller for N episodes and print the averaged episode metrics");
  AddControllerFlags(cmd, &flags->which, "seed of the episodes (same seed, same episodes)");
  cmd->add_option("--episodes", flags->episodes, "episodes to run")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  cmd->add_flag("--json", flags->json, "print one JSON object instead of a table");
  cmd->callback([flags, exit_code] { *exit_code = RunEval(*flags); });
}

}  // namespace flotilla::tools
