// Writes the seeds of the fuzz corpora into DIR/<target>/: a small valid replay-table file
// (shape 2 x 6 x 2, as replay_file_fuzz expects), an ingest journal of two batches of that
// shape (ingest_journal_fuzz), a small valid policy.pb, and a checkpoint
// of experiment_paper_2usv (its part files in DIR/checkpoint_files, its manifest as the
// seed). The text targets are seeded from deploy/configs/ instead. Usage: make_fuzz_seeds DIR
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "common/experiment.h"
#include "learner/checkpoint.h"
#include "learner/ingest_journal.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "policy/policy_file.h"
#include "sim/env_spec.h"
#include "sim/scenario.h"
#include "tests/support/raw_batch.h"

int main(int argc, char** argv) {
  using namespace flotilla;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  for (const char* target : {"replay_file_fuzz", "ingest_journal_fuzz", "policy_file_fuzz",
                             "checkpoint_manifest_fuzz"}) {
    std::error_code ec;
    std::filesystem::create_directories(dir + "/" + target, ec);
    if (ec) {
      std::fprintf(stderr, "make_fuzz_seeds: cannot create %s/%s: %s\n", dir.c_str(), target,
                   ec.message().c_str());
      return 1;
    }
  }
  learner::ReplayTable table(EnvSpec{2, 6, 2}, 64, 1);
  std::vector<float> obs(3 * 2 * 6, 0.5f), actions(3 * 2 * 2, -0.25f), rewards(3 * 2, 1.0f);
  std::vector<uint8_t> terminal(3 * 2, 0);
  terminal[5] = 1;
  table.Insert({obs.data(), actions.data(), rewards.data(), obs.data(), terminal.data(), 3, 7, 1});
  if (Status s = table.Save(dir + "/replay_file_fuzz/seed.bin", nullptr); !s.ok()) {
    std::fprintf(stderr, "make_fuzz_seeds: %s\n", s.message().c_str());
    return 1;
  }
  {
    // Two batches of actor 1 of the same shape, as the learner journals them.
    auto journal =
        learner::IngestJournal::Open(dir + "/ingest_journal_fuzz/seed.bin", EnvSpec{2, 6, 2});
    if (!journal.ok()) {
      std::fprintf(stderr, "make_fuzz_seeds: %s\n", journal.status().message().c_str());
      return 1;
    }
    for (uint64_t seq = 0; seq < 2; ++seq) {
      testing::RawBatch b("fuzz", EnvSpec{2, 6, 2}, 3, seq);
      b.msg.actor_id = 1;
      b.msg.actor_incarnation = 99;
      b.Seal();
      if (Status s = journal.value()->Append(b.msg); !s.ok()) {
        std::fprintf(stderr, "make_fuzz_seeds: %s\n", s.message().c_str());
        return 1;
      }
    }
  }
  PolicyParams p;
  p.obs_dim = 3;
  p.action_dim = 2;
  for (int a = 0; a < 2; ++a) {
    DenseLayer hidden{4, 3, std::vector<float>(12, 0.1f), std::vector<float>(4, 0.0f)};
    DenseLayer out{2, 4, std::vector<float>(8, -0.2f), std::vector<float>(2, 0.05f)};
    p.agents.push_back({hidden, out});
  }
  policy::PolicyMeta meta;
  meta.version = 3;
  meta.scenario_name = "seed";
  meta.num_usvs = 2;
  if (Status s = policy::SavePolicy(dir + "/policy_file_fuzz/seed.pb", p, meta); !s.ok()) {
    std::fprintf(stderr, "make_fuzz_seeds: %s\n", s.message().c_str());
    return 1;
  }
  // A checkpoint as the learner writes it, with a stand-in trainer archive.
  class SmallFile : public learner::Saveable {
   public:
    Status Save(const std::string& path, FileDigest* digest) const override {
      AtomicFile f(path);
      f.WriteValue(uint64_t{42});
      if (Status s = f.Commit(); !s.ok()) return s;
      *digest = f.digest();
      return Status::Ok();
    }
    Status Restore(const std::string&) override { return Status::Ok(); }
  } trainer;
  auto exp = LoadExperiment(std::string(FLOTILLA_SOURCE_DIR) +
                            "/deploy/configs/experiment_paper_2usv.textproto");
  if (!exp.ok()) return 1;
  auto scenario = sim::LoadScenario(exp.value().scenario_path);
  if (!scenario.ok()) return 1;
  const std::string files = dir + "/checkpoint_files";
  learner::Checkpointer cp(files, exp.value(), scenario.value());
  learner::ReplayTable replay(sim::MakeEnvSpec(scenario.value()), 1024, 1);
  learner::RateLimiter limiter(exp.value().learner.limiter, 64);
  learner::RunCounters run;
  run.updates = 100;
  if (Status s = cp.Write({&trainer, &replay, &limiter, &run}); !s.ok()) {
    std::fprintf(stderr, "make_fuzz_seeds: %s\n", s.message().c_str());
    return 1;
  }
  std::filesystem::rename(cp.manifest_path(), dir + "/checkpoint_manifest_fuzz/seed.textproto");
  return 0;
}
