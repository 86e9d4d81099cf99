#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

#include "common/json_line.h"
#include "common/rng.h"
#include "learner/compute_threads.h"
#include "learner/maddpg_trainer.h"
#include "learner/tools/commands.h"

namespace flotilla::tools {
namespace {

struct BenchLearnerFlags {
  int agents = 3;
  int obs = 18;
  int actions = 2;
  int batch = 1024;
  int threads = 1;
  double seconds = 5.0;
  bool json = false;
};

// Multiply-adds of one MADDPG update, counted as 2 FLOP each: target actions (K actor
// forwards), then per agent a target-critic forward, a critic forward and backward (3x), and
// the actor step through the critic (critic 3x, actor 3x).
double UpdateFlops(const BenchLearnerFlags& f, const learner::TrainerConfig& c) {
  auto mlp = [&](int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
    double macs = 0;
    int64_t prev = in;
    for (int64_t h : hidden) {
      macs += static_cast<double>(prev) * h;
      prev = h;
    }
    macs += static_cast<double>(prev) * out;
    return 2.0 * f.batch * macs;
  };
  const double actor = mlp(f.obs, c.actor_hidden, f.actions);
  const double critic =
      mlp(static_cast<int64_t>(f.agents) * (f.obs + f.actions), c.critic_hidden, 1);
  return f.agents * actor + f.agents * (7 * critic + 3 * actor);
}

int RunBenchLearner(const BenchLearnerFlags& f) {
  // One torch and one OpenBLAS thread per op; --threads workers update agents in parallel.
  const int blas = learner::ConfigureComputeThreads(1);
  const learner::ReplayShape shape{f.agents, f.obs, f.actions};
  const int64_t capacity = 100000;
  learner::ReplayTable table(shape, capacity, 1);
  // Synthetic but finite and varied data; the update's cost does not depend on its values.
  Rng rng(1, 0);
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
  learner::TrainerConfig c;
  c.batch_size = f.batch;
  c.threads = f.threads;
  learner::MaddpgTrainer trainer(c, shape, 1);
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
    JsonLine j;
    j.Add("bench", "learner")
        .Add("agents", f.agents)
        .Add("obs", f.obs)
        .Add("batch", f.batch)
        .Add("threads", f.threads)
        .Add("blas_threads", blas)
        .Add("seconds", elapsed)
        .Add("updates", static_cast<int64_t>(updates))
        .Add("updates_per_s", rate)
        .Add("gflop_per_update", UpdateFlops(f, c) / 1e9)
        .Add("gflops", gflops);
    std::cout << j.str() << "\n";
  } else {
    std::printf(
        "MADDPG K=%d obs %d batch %d, %d thread(s) (OpenBLAS %d): %.1f updates/s, "
        "%.3f GFLOP/update, %.1f GFLOP/s\n",
        f.agents, f.obs, f.batch, f.threads, blas, rate, UpdateFlops(f, c) / 1e9, gflops);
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
  cmd->add_option("--batch", f->batch, "batch size")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--threads", f->threads,
                  "workers updating agents in parallel (each with one torch/OpenBLAS thread)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--seconds", f->seconds, "measuring time")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  cmd->add_flag("--json", f->json, "print one JSON object");
  cmd->callback([f, exit_code] { *exit_code = RunBenchLearner(*f); });
}

}  // namespace flotilla::tools
