#include <cblas.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/experiment.h"
#include "common/log.h"
#include "common/rng.h"
#include "common/rng_streams.h"
#include "learner/compute_threads.h"
#include "learner/maddpg_trainer.h"
#include "learner/shared_maddpg_trainer.h"
#include "tools/cli/commands.h"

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

// Multiply-adds of one MADDPG update as the trainer's passes do them (learner/mlp_pass.h),
// 2 FLOP each. Per agent and sample, with A and C an actor's and a critic's forward and A1,
// C1 their first layers: target actor A, target critic C, critic forward and backward
// C + C + (C - C1) (no gradient for the data), actor forward A, the critic through it
// C + (C - C1) (input gradients only), actor backward A + (A - A1), and the own-action
// term of the critic's first layer twice.
double UpdateFlops(const BenchLearnerFlags& f, const TrainerSettings& c) {
  auto macs = [](int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
    double sum = 0;
    int64_t prev = in;
    for (int64_t h : hidden) {
      sum += static_cast<double>(prev) * h;
      prev = h;
    }
    return sum + static_cast<double>(prev) * out;
  };
  auto first = [](int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
    return static_cast<double>(in) * (hidden.empty() ? out : hidden[0]);
  };
  const int64_t critic_in = static_cast<int64_t>(f.agents) * (f.obs + f.actions);
  const double a = macs(f.obs, c.actor_hidden, f.actions);
  const double a1 = first(f.obs, c.actor_hidden, f.actions);
  const double q = macs(critic_in, c.critic_hidden, 1);
  const double q1 = first(critic_in, c.critic_hidden, 1);
  const double own = 2.0 * f.actions * (c.critic_hidden.empty() ? 1 : c.critic_hidden[0]);
  return 2.0 * c.batch_size * f.agents * (4 * a - a1 + 6 * q - 2 * q1 + own);
}

// GFLOP/s of `threads` threads each multiplying [rows x 64] by [64 x 64] (the update's
// typical layer at its rows per worker) at once: what the GEMMs of an update can reach here.
double GemmLimitGflops(int threads, int64_t rows, double seconds) {
  const int64_t n = 64;
  std::atomic<int64_t> products{0};
  auto work = [&] {
    std::vector<float> a(static_cast<size_t>(rows * n), 0.5f), b(n * n, 0.25f),
        out(static_cast<size_t>(rows * n));
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    int64_t done = 0;
    while (std::chrono::steady_clock::now() < end) {
      for (int i = 0; i < 16; ++i) {
        cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, static_cast<int>(rows),
                    static_cast<int>(n), static_cast<int>(n), 1.0f, a.data(), static_cast<int>(n),
                    b.data(), static_cast<int>(n), 0.0f, out.data(), static_cast<int>(n));
      }
      done += 16;
    }
    products += done;
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return static_cast<double>(products.load()) * 2.0 * static_cast<double>(rows * n * n) / seconds /
         1e9;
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
  if (c.attention > 0) {
    // Its synthetic rows have no entity layout to attend over.
    return log::Fail(Status::BadInput(
        f.config + ": policy.attention: bench learner measures MLP actors only; drop the field"));
  }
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
  // policy.shared in the experiment: the shared actor and pooled critic (autograd), whose
  // FLOPs this command does not count.
  std::unique_ptr<learner::ReplayTrainer> made;
  if (c.shared) {
    made = std::make_unique<learner::SharedMaddpgTrainer>(c, shape);
  } else {
    made = std::make_unique<learner::MaddpgTrainer>(c, shape);
  }
  learner::ReplayTrainer& trainer = *made;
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
  if (c.shared) {
    if (f.json) {
      const nlohmann::ordered_json j = {
          {"bench", "learner"}, {"trainer", "shared"},   {"agents", f.agents},
          {"obs", f.obs},       {"batch", c.batch_size}, {"threads", c.threads},
          {"seconds", elapsed}, {"updates", updates},    {"updates_per_s", rate}};
      std::cout << j.dump() << "\n";
    } else {
      std::printf(
          "shared actor, pooled critic: %d agent rows, obs %d, batch %d, %d thread(s): "
          "%.1f updates/s\n",
          f.agents, f.obs, c.batch_size, c.threads, rate);
    }
    return 0;
  }
  const double gflops = rate * UpdateFlops(f, c) / 1e9;
  const int64_t rows_per_worker = c.batch_size / std::max(1, c.threads);
  const double limit_gflops = GemmLimitGflops(c.threads, rows_per_worker, 1.0);
  const double limit_rate = limit_gflops * 1e9 / UpdateFlops(f, c);
  if (f.json) {
    const nlohmann::ordered_json j = {{"bench", "learner"},
                                      {"agents", f.agents},
                                      {"obs", f.obs},
                                      {"batch", c.batch_size},
                                      {"threads", c.threads},
                                      {"blas_threads", blas},
                                      {"seconds", elapsed},
                                      {"updates", updates},
                                      {"updates_per_s", rate},
                                      {"gflop_per_update", UpdateFlops(f, c) / 1e9},
                                      {"gflops", gflops},
                                      {"gemm_limit_gflops", limit_gflops},
                                      {"limit_updates_per_s", limit_rate}};
    std::cout << j.dump() << "\n";
  } else {
    std::printf(
        "MADDPG K=%d obs %d batch %d, %d thread(s) (OpenBLAS %d): %.1f updates/s, "
        "%.3f GFLOP/update, %.1f GFLOP/s; GEMM limit %.1f GFLOP/s = %.0f updates/s (%.0f %%)\n",
        f.agents, f.obs, c.batch_size, c.threads, blas, rate, UpdateFlops(f, c) / 1e9, gflops,
        limit_gflops, limit_rate, 100.0 * rate / limit_rate);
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
