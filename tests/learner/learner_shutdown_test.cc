// A Learner destroyed while an actor's batches stream in over a real loopback DDS domain:
// its ingest thread writes into the Learner's members until it is joined, so it must stop
// before any of them goes away (an ASan build reports the use after free otherwise; a Release
// build corrupted its heap and aborted at the end of every curriculum stage).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "common/dds/domain.h"
#include "common/dds/topics.h"
#include "common/dds/transition_codec.h"
#include "common/experiment.h"
#include "learner/learner.h"
#include "sim/env_spec.h"
#include "sim/scenario.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::learner {
namespace {

class DropRecords : public ProgressLogger {
 public:
  void Write(const ProgressRecord&) override {}
};

// A batch of `count` transitions of num_envs envs whose next_obs rows are elided where they
// repeat the same env's next obs, as actors send them: the ingest rebuilds them into the
// Learner's scratch buffer.
dds::OwnedBatch ElidedBatch(const EnvSpec& spec, uint32_t count, uint32_t num_envs) {
  dds::OwnedBatch b;
  b.count = count;
  b.num_envs = num_envs;
  const size_t row = static_cast<size_t>(spec.num_agents) * spec.obs_dim;
  b.obs.resize(count * row);
  b.next_obs.resize(count * row);
  for (uint32_t t = 0; t < count; ++t) {
    std::fill_n(b.obs.begin() + t * row, row, 0.01f * static_cast<float>(t));
    std::fill_n(b.next_obs.begin() + t * row, row, 0.01f * static_cast<float>(t + num_envs));
  }
  b.actions.assign(size_t{count} * static_cast<size_t>(spec.num_agents * spec.action_dim), 0.1f);
  b.rewards.assign(size_t{count} * static_cast<size_t>(spec.num_agents), 1.0f);
  b.terminal.assign(size_t{count} * static_cast<size_t>(spec.num_agents), 0);
  b.truncated.assign(size_t{count} * static_cast<size_t>(spec.num_agents), 0);
  b.ElideNextObs();
  b.Seal();
  return b;
}

TEST(LearnerShutdownTest, ALearnerDestroyedWhileBatchesArriveStopsItsIngestFirst) {
  testing::TempDir dir;
  const std::string exp_path = dir.path() + "/experiment.textproto";
  std::ofstream(exp_path)
      << "name: \"shutdown\"\n"
      << "scenario_file: \"" << FLOTILLA_SOURCE_DIR << "/deploy/configs/paper_2usv.textproto\"\n"
      << "policy { hidden: 8 }\n"
      << "learner { replay_capacity: 20000 min_size_to_sample: 1000 eval_episodes: 1 "
      << "trainer { batch_size: 32 } }\n";
  auto experiment = LoadExperiment(exp_path);
  ASSERT_TRUE(experiment.ok()) << experiment.status().message();
  auto scenario = sim::LoadScenario(experiment.value().scenario_path);
  ASSERT_TRUE(scenario.ok()) << scenario.status().message();
  const EnvSpec spec = sim::MakeEnvSpec(scenario.value());
  auto domain = dds::Domain::Open(testing::TestDomain());
  ASSERT_TRUE(domain.ok()) << domain.status().message();
  const dds::OwnedBatch batch = ElidedBatch(spec, 1024, 16);
  ASSERT_FALSE(batch.next_obs_rows.empty()) << "no next_obs row left out: no scratch rebuild";

  // Each round destroys a Learner in the middle of a stream: at any moment the ingest
  // thread may be between a batch's checks and its replay insert.
  for (int round = 0; round < 5; ++round) {
    LearnerOptions o;
    o.run = testing::UniqueRun("shutdown") + "-" + std::to_string(round);
    o.run_dir = dir.path() + "/run-" + std::to_string(round);
    o.max_updates = 20;
    DropRecords records;
    auto learner =
        Learner::Create(domain.value(), scenario.value(), experiment.value(), o, &records);
    ASSERT_TRUE(learner.ok()) << learner.status().message();

    auto pub = dds::RunPublisher(domain.value(), o.run);
    auto topic =
        dds::MakeTopic(domain.value(), &flotilla_msg_TransitionBatch_desc, dds::kTransitionsTopic);
    ASSERT_TRUE(pub.ok() && topic.ok());
    auto writer = dds::MakeWriter(pub.value(), topic.value(), dds::TransitionQos(1000));
    ASSERT_TRUE(writer.ok()) << writer.status().message();
    dds_publication_matched_status_t matched{};
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (matched.current_count == 0 && std::chrono::steady_clock::now() < deadline) {
      dds_get_publication_matched_status(writer.value().get(), &matched);
      if (matched.current_count == 0) std::this_thread::yield();
    }
    ASSERT_GT(matched.current_count, 0u);

    flotilla_msg_TransitionBatch m;
    std::memset(&m, 0, sizeof(m));
    dds::ViewAsSample(batch, &m);
    m.run = const_cast<char*>(o.run.c_str());
    m.actor_id = 1;
    m.actor_incarnation = 1;
    m.num_agents = spec.num_agents;
    m.obs_dim = spec.obs_dim;
    m.action_dim = spec.action_dim;
    ASSERT_FALSE(dds::ValidateBatch(m, o.run, spec)) << "the ingest would drop the batch";
    std::atomic<bool> stop{false};
    std::atomic<uint64_t> written{0};
    std::thread actor([&] {
      for (uint64_t seq = 0; !stop; ++seq) {
        m.sequence_number = seq;
        if (dds_write(writer.value().get(), &m) == DDS_RETCODE_OK) ++written;
      }
    });
    // A few updates, then the end of a run as at a stage end: the final evaluation and
    // checkpoint (the ingest paused meanwhile, so batches queue up), and the Learner is
    // destroyed at once while the writer goes on.
    const std::atomic<bool> never{false};
    Status run = learner.value()->Run(never);
    EXPECT_TRUE(run.ok()) << run.message();
    learner.value().reset();
    stop = true;
    actor.join();
  }
}

}  // namespace
}  // namespace flotilla::learner
