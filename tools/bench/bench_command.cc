#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/log.h"
#include "common/rng.h"
#include "common/rng_streams.h"
#include "sim/scenario.h"
#include "sim/vec_env.h"
#include "tools/cli/commands.h"

namespace flotilla::tools {
namespace {

struct BenchSimFlags {
  std::string config;
  int envs = 256;
  double seconds = 3.0;
  uint64_t seed = 1;
  bool json = false;
};

// Single-thread env steps per second of a VecEnv driven by uniform random actions
// (the action draw is part of the measured loop, as it is for an actor in warm-up).
int RunBenchSim(const BenchSimFlags& f) {
  Result<sim::ScenarioConfig> loaded = sim::LoadScenario(f.config);
  if (!loaded.ok()) {
    return log::Fail(loaded.status());
  }
  const sim::ScenarioConfig& cfg = loaded.value();
  sim::VecEnv env(cfg, f.envs, f.seed, /*threads=*/1);
  env.Reset();
  std::vector<float> actions(static_cast<size_t>(f.envs) * env.num_agents() * env.action_dim());
  Rng rng(f.seed, rng_stream::kBenchActions);
  using Clock = std::chrono::steady_clock;
  auto run_for = [&](double seconds) {
    const auto start = Clock::now();
    int64_t steps = 0;
    double elapsed = 0;
    do {
      for (int rep = 0; rep < 16; ++rep) {
        for (float& a : actions) a = rng.Uniform(-1.0f, 1.0f);
        env.Step(actions.data());
      }
      steps += 16LL * f.envs;
      elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    } while (elapsed < seconds);
    return std::make_pair(steps, elapsed);
  };
  run_for(std::min(0.3, f.seconds / 5));  // warm caches and branch predictors
  const auto [steps, elapsed] = run_for(f.seconds);
  const double rate = steps / elapsed;
  if (f.json) {
    const nlohmann::ordered_json j = {
        {"bench", "sim"}, {"scenario", cfg.name}, {"envs", f.envs},     {"usvs", cfg.num_usvs},
        {"threads", 1},   {"seconds", elapsed},   {"env_steps", steps}, {"env_steps_per_s", rate}};
    std::cout << j.dump() << "\n";
  } else {
    std::printf("%s: %d envs x %d USVs, 1 thread, %.1f s: %.0f env-steps/s (%.1f ns/step)\n",
                cfg.name.c_str(), f.envs, cfg.num_usvs, elapsed, rate, 1e9 / rate);
  }
  return kExitOk;
}

}  // namespace

CLI::App* AddBenchCommand(CLI::App& app, int* exit_code) {
  CLI::App* bench = app.add_subcommand("bench", "Measure throughput (benchmarks, not tests)");
  bench->require_subcommand(1);
  auto flags = std::make_shared<BenchSimFlags>();
  CLI::App* sim_cmd =
      bench->add_subcommand("sim", "Single-thread simulator env-steps/s with random actions");
  sim_cmd->add_option("--config", flags->config, "scenario .textproto")->required();
  sim_cmd->add_option("--envs", flags->envs, "environments stepped together")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 22));
  sim_cmd->add_option("--seconds", flags->seconds, "measuring time")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 3600.0));
  sim_cmd->add_option("--seed", flags->seed, "seed")->capture_default_str();
  sim_cmd->add_flag("--json", flags->json, "print one JSON object");
  sim_cmd->callback([flags, exit_code] { *exit_code = RunBenchSim(*flags); });
  return bench;
}

}  // namespace flotilla::tools
