#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>

#include "actor/rollout.h"
#include "actor/tools/commands.h"
#include "actor/transition_batcher.h"
#include "common/json_line.h"
#include "common/policy_codec.h"
#include "sim/scenario.h"

namespace flotilla::tools {
namespace {

struct BenchActorFlags {
  std::string config;
  int envs = 256;
  double seconds = 3.0;
  bool json = false;
};

// Env steps/s of one actor's loop: random 64-64 policy on every env (Eigen), exploration
// noise, batching, and each batch laid out as a TransitionBatch sample with its checksum;
// only the network write is left out.
int RunBenchActor(const BenchActorFlags& f) {
  Result<sim::ScenarioConfig> loaded = sim::LoadScenario(f.config);
  if (!loaded.ok()) {
    std::cerr << "error: " << loaded.status().message() << "\n";
    return 2;
  }
  const sim::ScenarioConfig& cfg = loaded.value();
  uint64_t batches = 0, checksum_xor = 0;
  // Batches arrive sealed (checksum stamped); laying one out as a sample is pointer work.
  actor::Rollout rollout(cfg, actor::ExplorationConfig{0, 0.2f, 0.2f, 0}, f.envs, 1, 0, 49152,
                         [&](const actor::OwnedBatch& b) {
                           flotilla_msg_TransitionBatch m;
                           std::memset(&m, 0, sizeof(m));
                           actor::ViewAsSample(b, &m);
                           checksum_xor ^= m.checksum;
                           ++batches;
                         });
  const TransitionShape& shape = rollout.shape();
  const PolicyShape pshape{shape.num_agents, shape.obs_dim, shape.action_dim, {64, 64}};
  rollout.SetPolicy(std::make_shared<actor::PolicyRuntime>(RandomPolicy(pshape, 1), 1, f.envs));
  using Clock = std::chrono::steady_clock;
  auto run_for = [&](double seconds) {
    const auto start = Clock::now();
    const int64_t steps0 = rollout.env_steps();
    double elapsed = 0;
    do {
      for (int i = 0; i < 8; ++i) rollout.Step();
      elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    } while (elapsed < seconds);
    return std::make_pair(rollout.env_steps() - steps0, elapsed);
  };
  run_for(std::min(0.3, f.seconds / 5));
  const auto [steps, elapsed] = run_for(f.seconds);
  const double rate = steps / elapsed;
  if (f.json) {
    JsonLine j;
    j.Add("bench", "actor")
        .Add("scenario", cfg.name)
        .Add("envs", f.envs)
        .Add("hidden", "64-64")
        .Add("transitions_per_batch", static_cast<int64_t>(rollout.per_batch()))
        .Add("batches", static_cast<int64_t>(batches))
        .Add("seconds", elapsed)
        .Add("env_steps_per_s", rate);
    std::cout << j.str() << "\n";
  } else {
    std::printf(
        "%s: %d envs, 64-64 policy, %u transitions/batch, 1 thread, %.1f s: %.0f "
        "env-steps/s\n",
        cfg.name.c_str(), f.envs, rollout.per_batch(), elapsed, rate);
  }
  return checksum_xor == 0xFFFFFFFFFFFFFFFFULL ? 1 : 0;  // keeps the checksum work observable
}

}  // namespace

void AddBenchActorCommand(CLI::App& bench, int* exit_code) {
  auto flags = std::make_shared<BenchActorFlags>();
  CLI::App* cmd = bench.add_subcommand(
      "actor", "One actor's env-steps/s with 64-64 policy inference and batching, no network");
  cmd->add_option("--config", flags->config, "scenario .textproto")->required();
  cmd->add_option("--envs", flags->envs, "environments per actor")
      ->capture_default_str()
      ->check(CLI::Range(1, 65536));
  cmd->add_option("--seconds", flags->seconds, "measuring time")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 3600.0));
  cmd->add_flag("--json", flags->json, "print one JSON object");
  cmd->callback([flags, exit_code] { *exit_code = RunBenchActor(*flags); });
}

}  // namespace flotilla::tools
