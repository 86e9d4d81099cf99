#include <signal.h>
#include <stdlib.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/experiment.h"
#include "common/log.h"
#include "common/rng.h"
#include "common/rng_streams.h"
#include "common/subprocess.h"
#include "learner/compute_threads.h"
#include "learner/learner_group.h"
#include "learner/maddpg_trainer.h"
#include "learner/shared_maddpg_trainer.h"
#include "learner/small_gemm.h"
#include "learner/vote_carrier.h"
#include "tools/bench/update_products.h"
#include "tools/cli/commands.h"
#include "tools/netns/netns_hosts.h"
#include "tools/process/group_flags.h"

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
  // A data-parallel group of this many bench processes on loopback (this one is rank 0 and
  // starts the others with --rank and --group-store).
  int world_size = 1;
  int rank = 0;
  std::string group_store;
  std::string group_bind;  // this rank's all-reduce address (default 127.0.0.1)
  // Each rank in a network namespace host of its own (root): the all-reduces cross veths
  // and a bridge instead of loopback.
  bool netns = false;
};

// The group's all-reduces, timed: what an update spends in them and how many bytes it sums.
class TimedReducer : public learner::ForwardingReducer {
 public:
  using ForwardingReducer::ForwardingReducer;
  Status AllReduceSum(float* data, size_t n) override {
    const auto start = std::chrono::steady_clock::now();
    Status s = inner()->AllReduceSum(data, n);
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    bytes_ += static_cast<double>(n * sizeof(float));
    ++calls_;
    return s;
  }
  void Reset() {
    seconds_ = 0;
    bytes_ = 0;
    calls_ = 0;
  }
  double seconds() const { return seconds_; }
  double bytes() const { return bytes_; }
  int64_t calls() const { return calls_; }

 private:
  double seconds_ = 0, bytes_ = 0;
  int64_t calls_ = 0;
};

// This process's arguments for rank `rank` joining the store at `store` (HOST:PORT) and
// binding its all-reduces to `bind`.
std::vector<std::string> PeerArgs(const BenchLearnerFlags& f, int rank, const std::string& store,
                                  const std::string& bind) {
  std::vector<std::string> a = {SelfExecutable(),
                                "bench",
                                "learner",
                                "--agents",
                                std::to_string(f.agents),
                                "--obs",
                                std::to_string(f.obs),
                                "--actions",
                                std::to_string(f.actions),
                                "--seconds",
                                std::to_string(f.seconds),
                                "--world-size",
                                std::to_string(f.world_size),
                                "--rank",
                                std::to_string(rank),
                                "--group-store",
                                store,
                                "--group-bind",
                                bind};
  if (!f.config.empty()) a.insert(a.end(), {"--config", f.config});
  if (f.batch) a.insert(a.end(), {"--batch", std::to_string(*f.batch)});
  if (f.threads) a.insert(a.end(), {"--threads", std::to_string(*f.threads)});
  if (f.netns) a.push_back("--netns");
  if (f.json) a.push_back("--json");
  return a;
}

// --netns: namespace hosts 1..R on a bridge, rank r started in host r + 1; rank 0 hosts the
// store at a fixed port, which no other process can hold inside these private namespaces.
// Prints rank 0's report.
int RunInNamespaces(const BenchLearnerFlags& f) {
  if (std::string why = NetnsHosts::Unavailable(); !why.empty()) {
    return log::Fail(Status::BadInput("--netns needs network namespaces: " + why));
  }
  char dir[] = "/tmp/flotilla-bench-netns-XXXXXX";
  if (mkdtemp(dir) == nullptr) {
    return log::Fail(
        Status::Io(std::string("cannot create a folder in /tmp: ") + std::strerror(errno)));
  }
  int exit = 0;
  {
    auto hosts = NetnsHosts::Create(f.world_size, dir);
    if (!hosts.ok()) return log::Fail(hosts.status());
    const std::string store = hosts.value()->Address(1) + ":29500";
    std::vector<Subprocess> ranks;
    for (int r = 0; r < f.world_size; ++r) {
      auto p = hosts.value()->Spawn(r + 1, PeerArgs(f, r, store, hosts.value()->Address(r + 1)),
                                    /*capture_stdout=*/r == 0);
      if (!p.ok()) return log::Fail(p.status());
      ranks.push_back(std::move(p).value());
    }
    const std::string report = ranks[0].ReadAll();
    for (Subprocess& p : ranks) {
      if (p.Wait() != 0) exit = kExitFailure;
    }
    std::cout << report << std::flush;
    if (exit != 0) log::Error("a bench learner rank failed; see its error above");
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return exit;
}

// FLOPs of one MADDPG update as the trainer's passes compute it (tools/bench/update_products.h).
double UpdateFlops(const BenchLearnerFlags& f, const TrainerSettings& c) {
  return ProductFlops(
      UpdateProducts(f.agents, f.obs, f.actions, c.actor_hidden, c.critic_hidden, c.batch_size));
}

// The summed GFLOP/s of `threads` threads that each take a pass from make_pass() (built on
// that thread, its operands its own) and run it over and over for `seconds`; a pass returns
// the FLOPs it did. Each thread's rate is over its own measured time.
template <typename MakePass>
double ThreadsGflops(int threads, double seconds, const MakePass& make_pass) {
  std::mutex mu;
  double gflops = 0;
  auto work = [&] {
    auto pass = make_pass();
    const auto start = std::chrono::steady_clock::now();
    const auto end = start + std::chrono::duration<double>(seconds);
    double flops = 0;
    auto now = start;
    while (now < end) {
      flops += pass();
      now = std::chrono::steady_clock::now();
    }
    const double took = std::chrono::duration<double>(now - start).count();
    const std::lock_guard<std::mutex> lock(mu);
    gflops += flops / took / 1e9;
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return gflops;
}

// GFLOP/s of `threads` threads each multiplying [rows x 64] by [64 x 64] (the update's
// typical layer at its rows per worker) at once with `gemm` (OpenBLAS, or the libxsmm kernels
// the update uses): what the GEMMs of an update can reach here.
using GemmFn = void (*)(bool, bool, int64_t, int64_t, int64_t, const float*, int64_t, const float*,
                        int64_t, float, float*, int64_t);
double GemmLimitGflops(GemmFn gemm, int threads, int64_t rows, double seconds) {
  const int64_t n = 64;
  return ThreadsGflops(threads, seconds, [&] {
    return [gemm, rows, n, a = std::vector<float>(static_cast<size_t>(rows * n), 0.5f),
            b = std::vector<float>(n * n, 0.25f),
            out = std::vector<float>(static_cast<size_t>(rows * n))]() mutable {
      for (int i = 0; i < 16; ++i) {
        gemm(false, false, rows, n, n, a.data(), n, b.data(), n, 0.0f, out.data(), n);
      }
      return 16 * 2.0 * static_cast<double>(rows * n * n);
    };
  });
}

// GFLOP/s of `threads` threads each running one worker's products of an update (its
// rows per worker) through SmallGemm, over and over, with nothing between them: what the
// update would reach if it were its products alone, on these shapes.
double ProductsAloneGflops(const std::vector<UpdateProduct>& products, int threads,
                           double seconds) {
  const double flops = ProductFlops(products);
  return ThreadsGflops(threads, seconds, [&] {
    struct Operands {
      std::vector<float> a, b, c;
    };
    std::vector<Operands> ops;
    for (const UpdateProduct& p : products) {
      ops.push_back({std::vector<float>(static_cast<size_t>(p.m * p.k), 0.5f),
                     std::vector<float>(static_cast<size_t>(p.k * p.n), 0.25f),
                     std::vector<float>(static_cast<size_t>(p.m * p.n), 0.0f)});
    }
    auto pass = [&products, flops, ops = std::move(ops)]() mutable {
      for (size_t i = 0; i < products.size(); ++i) {
        const UpdateProduct& p = products[i];
        for (int64_t t = 0; t < p.count; ++t) {
          learner::SmallGemm(p.trans_a, false, p.m, p.n, p.k, ops[i].a.data(),
                             p.trans_a ? p.m : p.k, ops[i].b.data(), p.n,
                             p.accumulate ? 1.0f : 0.0f, ops[i].c.data(), p.n);
        }
      }
      return flops;
    };
    pass();  // the kernels' JIT, outside the clock
    return pass;
  });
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
  const int global_batch = c.batch_size;
  if (c.batch_size % f.world_size != 0) {
    return log::Fail(Status::BadInput("--world-size " + std::to_string(f.world_size) +
                                      " does not divide the batch size " +
                                      std::to_string(c.batch_size)));
  }
  c.batch_size /= f.world_size;  // each rank's share of the global batch
  if (f.netns && f.world_size > 1 && f.group_store.empty()) return RunInNamespaces(f);
  // The group: rank 0 hosts the store and, unless they were started for it (--netns),
  // starts the other ranks once it listens.
  std::unique_ptr<learner::LearnerGroup> group;
  std::vector<std::unique_ptr<Subprocess>> peers;
  std::unique_ptr<TimedReducer> timed;
  std::unique_ptr<learner::VoteCarrier> votes;  // the trainer's reducer, as in the learner
  if (f.world_size > 1) {
    ::signal(SIGPIPE, SIG_IGN);  // a rank that died fails the next write with EPIPE
    learner::GroupSettings g;
    g.rank = f.rank;
    g.world_size = f.world_size;
    g.timeout = std::chrono::milliseconds(30000);
    if (!f.group_bind.empty()) g.bind_host = f.group_bind;
    if (!f.group_store.empty()) {
      GroupPlace store;
      if (!ParseStore(f.group_store, &store)) {
        return log::Fail(
            Status::BadInput("--group-store: '" + f.group_store + "' is not HOST:PORT"));
      }
      g.store_host = store.store_host;
      g.store_port = store.store_port;
    }
    Status spawned = Status::Ok();
    auto joined = learner::LearnerGroup::Join(g, [&](uint16_t port) {
      if (!f.group_store.empty()) return;  // the ranks were started together
      for (int r = 1; r < f.world_size && spawned.ok(); ++r) {
        auto p = Subprocess::Spawn(PeerArgs(f, r, "127.0.0.1:" + std::to_string(port), ""),
                                   /*capture_stdout=*/true);
        if (!p.ok()) {
          spawned = p.status();
          break;
        }
        peers.push_back(std::make_unique<Subprocess>(std::move(p).value()));
      }
    });
    if (!spawned.ok()) return log::Fail(spawned);
    if (!joined.ok()) return log::Fail(joined.status());
    group = std::move(joined).value();
    timed = std::make_unique<TimedReducer>(group.get());
    // As the learner: the per-agent trainer carries the vote, the shared one calls for it.
    if (!c.shared) votes = std::make_unique<learner::VoteCarrier>(timed.get());
  }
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
    made = std::make_unique<learner::SharedMaddpgTrainer>(c, shape, EntityLayout{}, timed.get());
  } else {
    made = std::make_unique<learner::MaddpgTrainer>(c, shape, votes.get());
  }
  learner::ReplayTrainer& trainer = *made;
  using Clock = std::chrono::steady_clock;
  for (int i = 0; i < 5; ++i) trainer.Update(table, 0);  // warm up allocator and caches
  if (timed) timed->Reset();
  const auto start = Clock::now();
  int64_t updates = 0;
  double elapsed = 0;
  auto seconds_since_start = [&] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  for (bool more = true; more;) {
    if (votes) {
      // As the training loop's votes, carried by the update's all-reduces: rank 0's clock
      // ends every rank's loop at one update.
      votes->Arm([&] {
        const bool go = f.rank == 0 && seconds_since_start() < f.seconds;
        return learner::VoteCarrier::Votes{go ? 1.0f : 0.0f, 0.0f};
      });
    }
    trainer.Update(table, 0);
    ++updates;
    elapsed = seconds_since_start();
    more = elapsed < f.seconds;
    if (votes) {
      votes->Disarm();
      if (!votes->carried().has_value()) {
        if (!timed->status().ok()) return log::Fail(timed->status());
        return log::Fail(Status::Error("the trainer's update made no all-reduce to vote in"));
      }
      more = (*votes->carried())[0] > 0;
    } else if (timed) {
      float go = f.rank == 0 && more ? 1.0f : 0.0f;
      if (Status s = timed->AllReduceSum(&go, 1); !s.ok()) return log::Fail(s);
      more = go > 0;
    }
  }
  if (timed && !timed->status().ok()) return log::Fail(timed->status());
  const double rate = updates / elapsed;
  for (auto& p : peers) {
    p->ReadAll();
    if (p->Wait() != 0) {
      return log::Fail(Status::Error("a bench learner rank failed (exit " +
                                     std::to_string(p->exit_code()) + ")"));
    }
  }
  if (f.rank > 0) return 0;  // rank 0 reports the group
  if (timed) {
    const double per_update_ms = 1000.0 * timed->seconds() / static_cast<double>(updates);
    const double bytes = timed->bytes() / static_cast<double>(updates);
    const double calls = static_cast<double>(timed->calls()) / static_cast<double>(updates);
    const char* network = f.netns ? "network namespaces" : "loopback";
    if (f.json) {
      const nlohmann::ordered_json j = {{"bench", "learner"},
                                        {"trainer", c.shared ? "shared" : "maddpg"},
                                        {"agents", f.agents},
                                        {"obs", f.obs},
                                        {"world_size", f.world_size},
                                        {"network", network},
                                        {"batch", global_batch},
                                        {"rank_batch", c.batch_size},
                                        {"threads", c.threads},
                                        {"seconds", elapsed},
                                        {"updates", updates},
                                        {"updates_per_s", rate},
                                        {"samples_per_s", rate * global_batch},
                                        {"allreduce_ms_per_update", per_update_ms},
                                        {"allreduce_bytes_per_update", bytes},
                                        {"allreduces_per_update", calls}};
      std::cout << j.dump() << "\n";
    } else {
      std::printf(
          "%s K=%d obs %d, %d ranks on %s, global batch %d (%d per rank), %d thread(s) "
          "each: %.1f updates/s, %.0f samples/s; all-reduce %.3f ms and %.0f bytes per update "
          "(%.1f calls)\n",
          c.shared ? "shared actor, pooled critic" : "MADDPG", f.agents, f.obs, f.world_size,
          network, global_batch, c.batch_size, c.threads, rate, rate * global_batch, per_update_ms,
          bytes, calls);
    }
    return 0;
  }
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
  const double update_flops = UpdateFlops(f, c);
  const double gflops = rate * update_flops / 1e9;
  const int64_t rows_per_worker = c.batch_size / std::max(1, c.threads);
  // The limit is the faster of the two libraries on that product, so that a faster kernel
  // raises the bar it is measured against.
  const double blas_gflops = GemmLimitGflops(&learner::BlasGemm, c.threads, rows_per_worker, 1.0);
  const double jit_gflops = GemmLimitGflops(
      [](bool ta, bool tb, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda,
         const float* b, int64_t ldb, float beta, float* out,
         int64_t ldc) { learner::SmallGemm(ta, tb, m, n, k, a, lda, b, ldb, beta, out, ldc); },
      c.threads, rows_per_worker, 1.0);
  const double limit_gflops = std::max(blas_gflops, jit_gflops);
  const double limit_rate = limit_gflops * 1e9 / update_flops;
  const double products_gflops = ProductsAloneGflops(
      UpdateProducts(f.agents, f.obs, f.actions, c.actor_hidden, c.critic_hidden, rows_per_worker),
      c.threads, 1.0);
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
                                      {"gflop_per_update", update_flops / 1e9},
                                      {"gflops", gflops},
                                      {"gemm_limit_gflops", limit_gflops},
                                      {"gemm_blas_gflops", blas_gflops},
                                      {"gemm_jit_gflops", jit_gflops},
                                      {"limit_updates_per_s", limit_rate},
                                      {"products_alone_gflops", products_gflops}};
    std::cout << j.dump() << "\n";
  } else {
    std::printf(
        "MADDPG K=%d obs %d batch %d, %d thread(s) (OpenBLAS %d): %.1f updates/s, "
        "%.3f GFLOP/update, %.1f GFLOP/s; GEMM limit %.1f GFLOP/s (OpenBLAS %.1f, libxsmm "
        "%.1f) = %.0f updates/s (%.0f %%); the update's products alone %.1f GFLOP/s (%.0f %% "
        "of the limit)\n",
        f.agents, f.obs, c.batch_size, c.threads, blas, rate, update_flops / 1e9, gflops,
        limit_gflops, blas_gflops, jit_gflops, limit_rate, 100.0 * rate / limit_rate,
        products_gflops, 100.0 * products_gflops / limit_gflops);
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
  cmd->add_option(
         "--world-size", f->world_size,
         "R processes of this bench as one data-parallel group on loopback or --netns (each "
         "batch / R rows, gradients all-reduced as in a learner group): reports "
         "updates/s, samples/s and the all-reduce time and bytes per update")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--netns", f->netns,
                "with --world-size: each rank in a network namespace host of its own (root), "
                "the all-reduces over veths and a bridge instead of loopback");
  cmd->add_option("--rank", f->rank, "(set by rank 0 for the ranks it starts)")
      ->group("")
      ->check(CLI::Range(0, 63));
  cmd->add_option("--group-store", f->group_store, "(set by rank 0 for the ranks it starts)")
      ->group("");
  cmd->add_option("--group-bind", f->group_bind, "(set by rank 0 for the ranks it starts)")
      ->group("");
  cmd->callback([f, exit_code] { *exit_code = RunBenchLearner(*f); });
}

}  // namespace flotilla::tools
