#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "actor/rollout.h"
#include "common/dds/transition_codec.h"
#include "common/experiment.h"
#include "common/log.h"
#include "policy/random_policy.h"
#include "sim/env_spec.h"
#include "sim/scenario.h"
#include "tools/cli/commands.h"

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
    return log::Fail(loaded.status());
  }
  const sim::ScenarioConfig& cfg = loaded.value();
  uint64_t batches = 0, checksum_xor = 0, payload_bytes = 0, transitions = 0;
  // A real actor's settings (the schema's defaults), past warm-up with constant noise.
  ActorSettings settings = DefaultExperiment().actor;
  settings.envs = f.envs;
  settings.exploration = {/*warmup_steps=*/0, /*sigma_start=*/0.2f, /*sigma_end=*/0.2f,
                          /*sigma_decay_steps=*/0};
  // Batches arrive sealed (checksum stamped); laying one out as a sample is pointer work.
  actor::Rollout rollout(cfg, settings, /*actor_id=*/0, [&](const dds::OwnedBatch& b) {
    flotilla_msg_TransitionBatch m;
    std::memset(&m, 0, sizeof(m));
    dds::ViewAsSample(b, &m);
    checksum_xor ^= m.checksum;
    ++batches;
    payload_bytes += b.bytes();
    transitions += b.count;
  });
  const PolicyShape shape{rollout.spec(), settings.policy_hidden, settings.policy_shared,
                          settings.policy_attention, sim::MakeEntityLayout(cfg)};
  rollout.SetPolicy(std::make_shared<policy::PolicyRuntime>(policy::RandomPolicy(shape, 1), 1,
                                                            f.envs, shape.env.num_agents));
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
    const nlohmann::ordered_json j = {
        {"bench", "actor"},
        {"scenario", cfg.name},
        {"envs", f.envs},
        {"hidden", settings.policy_hidden},
        {"usvs", cfg.num_usvs},
        {"obs_dim", rollout.spec().obs_dim},
        {"transitions_per_batch", rollout.per_batch()},
        {"bytes_per_transition",
         transitions > 0 ? static_cast<double>(payload_bytes) / static_cast<double>(transitions)
                         : 0.0},
        {"batches", batches},
        {"seconds", elapsed},
        {"env_steps_per_s", rate}};
    std::cout << j.dump() << "\n";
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
