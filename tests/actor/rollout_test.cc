// The actor's env loop without DDS: what it emits for the learner.
#include "actor/rollout.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/experiment.h"
#include "policy/random_policy.h"
#include "tests/support/shipped_scenario.h"

namespace flotilla::actor {
namespace {

sim::ScenarioConfig Scenario() { return testing::ShippedScenario("paper_2usv"); }

ActorSettings Settings(int warmup) {
  ActorSettings a = DefaultExperiment().actor;
  a.envs = 4;
  a.exploration.warmup_steps = warmup;
  a.batch_bytes = 4096;
  return a;
}

TEST(RolloutTest, EmitsEveryEnvStepOnceInBatchesOfOneVersion) {
  const sim::ScenarioConfig cfg = Scenario();
  std::vector<dds::OwnedBatch> out;
  Rollout r(cfg, Settings(/*warmup=*/40), /*actor_id=*/1,
            [&](dds::OwnedBatch b) { out.push_back(std::move(b)); });
  EXPECT_FALSE(r.needs_policy());
  for (int i = 0; i < 10; ++i) r.Step();  // 40 env steps: warm-up
  EXPECT_TRUE(r.needs_policy());
  r.SetPolicy(std::make_shared<policy::PolicyRuntime>(policy::RandomPolicy({r.spec(), {16}}, 1),
                                                      /*version=*/7, /*max_envs=*/4));
  EXPECT_FALSE(r.needs_policy());
  for (int i = 0; i < 10; ++i) r.Step();
  r.Flush();
  uint64_t transitions = 0, warmup = 0;
  const size_t k = static_cast<size_t>(cfg.num_usvs);
  for (const dds::OwnedBatch& b : out) {
    transitions += b.count;
    if (b.policy_version == 0) warmup += b.count;
    EXPECT_TRUE(b.policy_version == 0 || b.policy_version == 7);
    EXPECT_EQ(b.obs.size(), b.count * k * r.spec().obs_dim);
    EXPECT_LE(b.next_obs.size(), b.obs.size());  // elided rows are not sent
    EXPECT_EQ(b.rewards.size(), b.count * k);
    EXPECT_LE(b.count, r.per_batch());
    for (float x : b.actions) {
      EXPECT_GE(x, -1.0f);
      EXPECT_LE(x, 1.0f);
    }
  }
  EXPECT_EQ(transitions, 80u);
  EXPECT_EQ(warmup, 40u);
  EXPECT_EQ(r.env_steps(), 80);
}

TEST(RolloutTest, NextObservationIsTheFollowingObservationWithinAnEpisode) {
  const sim::ScenarioConfig cfg = Scenario();
  std::vector<dds::OwnedBatch> out;
  ActorSettings s = Settings(/*warmup=*/1000);
  s.envs = 1;
  Rollout r(cfg, s, 0, [&](dds::OwnedBatch b) { out.push_back(std::move(b)); });
  for (int i = 0; i < 5; ++i) r.Step();
  r.Flush();
  std::vector<float> obs, next;
  const size_t row = static_cast<size_t>(cfg.num_usvs) * r.spec().obs_dim;
  for (const dds::OwnedBatch& b : out) {
    obs.insert(obs.end(), b.obs.begin(), b.obs.end());
    // As the learner rebuilds it from the sample (elided rows from the next row's obs).
    flotilla_msg_TransitionBatch m{};
    dds::ViewAsSample(b, &m);
    m.num_agents = static_cast<uint32_t>(cfg.num_usvs);
    m.obs_dim = static_cast<uint32_t>(r.spec().obs_dim);
    std::vector<float> scratch;
    const float* n = dds::NextObservations(m, &scratch);
    next.insert(next.end(), n, n + b.count * row);
  }
  ASSERT_EQ(obs.size(), 5 * row);
  for (size_t t = 0; t + 1 < 5; ++t) {
    EXPECT_TRUE(std::equal(next.begin() + t * row, next.begin() + (t + 1) * row,
                           obs.begin() + (t + 1) * row))
        << "step " << t;
  }
}

}  // namespace
}  // namespace flotilla::actor
