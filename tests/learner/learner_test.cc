// Learner::Run in one process, without DDS: a real ReplayTable, RateLimiter and MaddpgTrainer
// on tiny networks, the DurableIngest with its journal, a real Checkpointer, Evaluator and
// files in a temporary run folder; the test feeds the ingest itself.
#include "learner/learner.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "learner/maddpg_trainer.h"
#include "learner/training_loop.h"
#include "sim/env_spec.h"
#include "tests/support/dds_test_support.h"
#include "tests/support/raw_batch.h"
#include "tests/support/shipped_scenario.h"

namespace flotilla::learner {
namespace {

// The ingest as the test drives it: each batch goes to the sink under the pause lock and is
// then counted, as TransitionIngest accepts and counts (two locks: a checkpoint taken while
// paused reads the counters).
class DirectSource : public BatchSource {
 public:
  explicit DirectSource(DurableIngest* sink) : sink_(sink) {}
  void Feed(const flotilla_msg_TransitionBatch& b) {
    std::lock_guard<std::mutex> accept(accept_mu_);
    sink_->Accept(b);
    std::lock_guard<std::mutex> lock(mu_);
    counters_.batches += 1;
    counters_.transitions += b.count;
  }
  dds::IngestCounters counters() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return counters_;
  }
  std::vector<dds::ActorRecord> actors() const override { return {}; }
  std::vector<dds::ActorRecord> ledger() const override { return {}; }
  Status WhilePaused(const std::function<Status()>& fn) override {
    std::lock_guard<std::mutex> accept(accept_mu_);
    pauses_.fetch_add(1);
    return fn();
  }
  int pauses() const { return pauses_.load(); }

 private:
  DurableIngest* sink_;
  std::mutex accept_mu_;  // held from a batch's arrival to its count, and by a pause
  mutable std::mutex mu_;
  dds::IngestCounters counters_;  // guarded by mu_
  std::atomic<int> pauses_{0};
};

struct Records : ProgressLogger {
  void Write(const ProgressRecord& r) override { records.push_back(r); }
  std::vector<ProgressRecord> records;
};

ExperimentConfig TinyExperiment() {
  ExperimentConfig e = DefaultExperiment();
  LearnerSettings& l = e.learner;
  l.replay_capacity = 4096;
  l.limiter = {/*samples_per_insert=*/4, /*min_size_to_sample=*/64, /*error_buffer=*/1e9};
  l.trainer.batch_size = 32;
  l.trainer.actor_hidden = {16};
  l.trainer.critic_hidden = {16};
  l.trainer.threads = 1;
  l.publish_every = 10;
  l.eval_every = 50;
  l.eval_episodes = 4;
  l.checkpoint_every = 100;
  l.checkpoint_replay = true;
  return e;
}

constexpr uint32_t kBatch = 64;  // transitions per fed batch

TEST(LearnerTest, RunTrainsOnFedBatchesPublishesEvaluatesAndCheckpointsWithAJournal) {
  testing::TempDir dir;
  const sim::ScenarioConfig scenario = testing::ShippedScenario("paper_2usv");
  const ExperimentConfig experiment = TinyExperiment();
  const EnvSpec spec = sim::MakeEnvSpec(scenario);
  const std::string run_dir = dir.path() + "/run";
  std::filesystem::create_directories(run_dir + "/checkpoint");
  LearnerOptions options;
  options.run = "r";
  options.run_dir = run_dir;
  options.max_updates = 250;

  LearnerParts p;
  const LearnerSettings& s = experiment.learner;
  p.replay = std::make_unique<ReplayTable>(spec, s.replay_capacity, s.seed);
  p.limiter = std::make_unique<RateLimiter>(s.limiter, s.trainer.batch_size);
  auto trainer = std::make_unique<MaddpgTrainer>(s.trainer, spec);
  MaddpgTrainer* t = trainer.get();
  p.trainer = std::move(trainer);
  p.checkpoints = std::make_unique<Checkpointer>(run_dir + "/checkpoint", experiment, scenario);
  p.durable = std::make_unique<DurableIngest>(p.replay.get(), p.limiter.get(), nullptr, spec,
                                              run_dir + "/checkpoint");
  ASSERT_TRUE(p.durable->StartFresh().ok());
  std::vector<uint64_t> published;
  p.io.publish_policy = [&published](const PolicyParams& params, uint64_t version) {
    EXPECT_EQ(params.agents.size(), 2u);
    published.push_back(version);
    return Status::Ok();
  };
  std::vector<uint64_t> status_updates;
  p.io.publish_status = [&status_updates](const flotilla_msg_LearnerStatus& st) {
    status_updates.push_back(st.updates);
  };
  p.io.take_actor_status = [](const std::function<void(const flotilla_msg_ActorStatus&)>&) {};
  p.loop = std::make_unique<TrainingLoop>(
      TrainingLoop::Parts{p.replay.get(), p.limiter.get(), t, p.io.publish_policy}, s.publish_every,
      0);
  p.evaluator = std::make_unique<Evaluator>(scenario, s.eval_episodes, s.eval_seed);
  auto best = BestPolicy::Open(run_dir + "/best_policy.pb", false);
  ASSERT_TRUE(best.ok());
  p.best = std::move(best).value();
  auto metrics = CsvLogger::Open(run_dir + "/metrics.csv", false);
  ASSERT_TRUE(metrics.ok());
  p.metrics = std::move(metrics).value();
  auto source = std::make_unique<DirectSource>(p.durable.get());
  DirectSource* feed = source.get();
  p.io.batches = std::move(source);
  DurableIngest* durable = p.durable.get();
  ReplayTable* replay = p.replay.get();

  // 250 updates of 32 samples at 4 samples per insert need 2,000 transitions (+ 64 first).
  uint64_t seq = 0;
  for (; seq < 40; ++seq) feed->Feed(testing::RawBatch("r", spec, kBatch, seq).msg);
  Records records;
  {
    Learner learner(scenario, experiment, options, &records, std::move(p));
    std::atomic<bool> stop{false};
    ASSERT_TRUE(learner.Run(stop).ok());
    EXPECT_EQ(t->updates(), 250);
    // After the final checkpoint: a batch acknowledged now is in the journal it names.
    feed->Feed(testing::RawBatch("r", spec, kBatch, seq++).msg);
    EXPECT_TRUE(durable->durable());
    EXPECT_EQ(replay->size(), 41 * int64_t{kBatch});
    // Checkpoints at the start, at 100 and 200 updates and at the end, each while paused.
    EXPECT_EQ(feed->pauses(), 4);
  }

  ASSERT_GE(records.records.size(), 3u);
  EXPECT_EQ(records.records.front().event, "start");
  EXPECT_EQ(records.records.back().event, "final");
  EXPECT_EQ(records.records.back().updates, 250);
  EXPECT_EQ(records.records.back().transitions, 40 * uint64_t{kBatch});
  int evals = 0, checkpoints = 0;
  for (const ProgressRecord& r : records.records) {
    evals += r.event == "eval" ? 1 : 0;
    checkpoints += r.event == "checkpoint" ? 1 : 0;
  }
  EXPECT_EQ(checkpoints, 4);
  EXPECT_GE(evals, 1);
  EXPECT_GE(records.records.back().eval_success_rate, 0.0);  // the final evaluation
  // At the start, every 10 updates and at the end, each a newer version.
  ASSERT_GE(published.size(), 25u);
  for (size_t i = 1; i < published.size(); ++i) EXPECT_GE(published[i], published[i - 1]);
  // Every status record went out as a LearnerStatus too.
  int statuses = 0;
  for (const ProgressRecord& r : records.records) statuses += r.event == "status" ? 1 : 0;
  EXPECT_GE(status_updates.size(), static_cast<size_t>(statuses));
  for (const char* f :
       {"/policy.pb", "/best_policy.pb", "/metrics.csv", "/checkpoint/manifest.textproto"}) {
    EXPECT_TRUE(std::filesystem::exists(run_dir + f)) << f;
  }

  // The checkpoint and its journal hold every batch: 40 in the table, 1 after it.
  ReplayTable restored(spec, 4096, 1);
  RateLimiter limiter(experiment.learner.limiter, experiment.learner.trainer.batch_size);
  MaddpgTrainer trainer2(experiment.learner.trainer, spec);
  RunCounters before;
  IngestState state;
  Checkpointer cp(run_dir + "/checkpoint", experiment, scenario);
  ASSERT_TRUE(cp.Restore({&trainer2, &restored, &limiter, &before, &state}).ok());
  EXPECT_EQ(restored.size(), 40 * int64_t{kBatch});
  EXPECT_EQ(before.updates, 250);
  DurableIngest again(&restored, &limiter, nullptr, spec, run_dir + "/checkpoint");
  dds::SequenceTracker ledger(state.ledger);
  uint64_t transitions = 0;
  ASSERT_TRUE(again.Resume(state, "r", cp.manifest_path(), &ledger, &transitions).ok());
  EXPECT_EQ(transitions, uint64_t{kBatch});
  EXPECT_EQ(restored.size(), 41 * int64_t{kBatch});
}

}  // namespace
}  // namespace flotilla::learner
