#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/experiment.h"
#include "common/log.h"
#include "common/rng.h"
#include "common/rng_streams.h"
#include "learner/compute_threads.h"
#include "learner/maddpg_trainer.h"
#include "tools/commands.h"

namespace flotilla::tools {
namespace {

struct BenchLearnerFlags {
  std::string config;  // an experiment: its learner.trainer settings (default: the schema's)
  int agents = 3;
  int obs = 18;
  int actions = 2;
  std::optional<int> batch;    // overrides learner.trainer.batch_size
  std::optional<int> threads;  // overrides learner.threads
  double seconds = 5.0;
  bool json = false;
};

// Multiply-adds of one MADDPG update, counted as 2 FLOP each: target actions (K actor
// forwards), then per agent a target-critic forward, a critic forward and backward (3x), and
// the actor step through the critic (critic 3x, actor 3x).
double UpdateFlops(const BenchLearnerFlags& f, const TrainerSettings& c) {
  auto mlp = [&](int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
    double macs = 0;
    int64_t prev = in;
    for (int64_t h : hidden) {
      macs += static_cast<double>(prev) * h;
      prev = h;
    }
    macs += static_cast<double>(prev) * out;
    return 2.0 * c.batch_size * macs;
  };
  const double actor = mlp(f.obs, c.actor_hidden, f.actions);
  const double critic =
      mlp(static_cast<int64_t>(f.agents) * (f.obs + f.actions), c.critic_hidden, 1);
  return f.agents * actor + f.agents * (7 * critic + 3 * actor);
}

int RunBenchLearner(const BenchLearnerFlags& f) {
  // One torch and one OpenBLAS thread per op; --threads workers update agents in parallel.
  const int blas = learner::ConfigureComputeThreads(1);
  ExperimentConfig experiment = DefaultExperiment();
  if (!f.config.empty()) {
    Result<ExperimentConfig> loaded = LoadExperiment(f.config);
    if (!loaded.ok()) return log::Fail(loaded.status());
    experiment = std::move(loaded).value();
  }
  TrainerSettings c = experiment.learner.trainer;
  if (f.batch) c.batch_size = *f.batch;
  if (f.threads) c.threads = *f.threads;
  const EnvSpec shape{f.agents, f.obs, f.actions};
  const int64_t capacity = 100000;
  learner::ReplayTable table(shape, capacity, 1);
  // Synthetic but finite and varied data; the update's cost does not depend on its values.
  Rng rng(1, rng_stream::kBenchData);
  const int chunk = 1000;
  std::vector<float> o(chunk * f.agents * f.obs), a(chunk * f.agents * f.actions),
      r(chunk * f.agents);
  std::vector<uint8_t> d(chunk * f.agents);
  for (int64_t filled = 0; filled < capacity; filled += chunk) {
    for (float& x : o) x = rng.Uniform(-1, 1);
    for (float& x : a) x = rng.Uniform(-1, 1);
    for (float& x : r) x = rng.Uniform(-1, 0);
    for (uint8_t& x : d) x = rng.Below(50) == 0;
    table.Insert({o.data(), a.data(), r.data(), o.data(), d.data(), chunk, 0, 0});
  }
  learner::MaddpgTrainer trainer(c, shape);
  using Clock = std::chrono::steady_clock;
  for (int i = 0; i < 5; ++i) trainer.Update(table, 0);  // warm up allocator and caches
  const auto start = Clock::now();
  int64_t updates = 0;
  double elapsed = 0;
  do {
    trainer.Update(table, 0);
    ++updates;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < f.seconds);
  const double rate = updates / elapsed;
  const double gflops = rate * UpdateFlops(f, c) / 1e9;
  if (f.json) {
    const nlohmann::ordered_json j = {
        {"bench", "learner"},    {"agents", f.agents},
        {"obs", f.obs},          {"batch", c.batch_size},
        {"threads", c.threads},  {"blas_threads", blas},
        {"seconds", elapsed},    {"updates", updates},
        {"updates_per_s", rate}, {"gflop_per_update", UpdateFlops(f, c) / 1e9},
        {"gflops", gflops}};
    std::cout << j.dump() << "\n";
  } else {
    std::printf(
        "MADDPG K=%d obs %d batch %d, %d thread(s) (OpenBLAS %d): %.1f updates/s, "
        "%.3f GFLOP/update, %.1f GFLOP/s\n",
        f.agents, f.obs, c.batch_size, c.threads, blas, rate, UpdateFlops(f, c) / 1e9, gflops);
  }
  return 0;
}

}  // namespace

void AddBenchLearnerCommand(CLI::App& bench, int* exit_code) {
  auto f = std::make_shared<BenchLearnerFlags>();
  CLI::App* cmd =
      bench.add_subcommand("learner", "MADDPG updates/s (critic + actor step of every agent)");
  cmd->add_option("--agents", f->agents, "K")->capture_default_str()->check(CLI::Range(1, 16));
  cmd->add_option("--obs", f->obs, "observation size")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--actions", f->actions, "action size")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--config", f->config,
                  "experiment .textproto whose learner settings to use (default: the schema's "
                  "defaults, as a run without settings)");
  cmd->add_option("--batch", f->batch, "batch size (overrides learner.trainer.batch_size)")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--threads", f->threads,
                  "workers splitting each batch, each with one torch/OpenBLAS thread (overrides "
                  "learner.threads)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--seconds", f->seconds, "measuring time")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  cmd->add_flag("--json", f->json, "print one JSON object");
  cmd->callback([f, exit_code] { *exit_code = RunBenchLearner(*f); });
}

}  // namespace flotilla::tools
