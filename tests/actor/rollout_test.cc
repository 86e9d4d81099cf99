// The actor's env loop without DDS: what it emits for the learner.
#include "actor/rollout.h"

#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <vector>

#include "common/experiment.h"
#include "policy/random_policy.h"
#include "sim/scenario.h"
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

// A fleet padded to more agent rows sends what the unpadded fleet sends in its real rows,
// and zeros in the others: padding must not change what the learner learns from.
TEST(RolloutTest, APaddedFleetSendsTheUnpaddedFleetsTransitionsInItsRealRows) {
  auto mix = [](int slots) {
    const std::string text =
        "observation: SLOTS observed_neighbours: 2 observed_obstacles: 3" +
        std::string(slots > 0 ? " agent_slots: " + std::to_string(slots) : "") +
        " mix_scenario_files: \"" + FLOTILLA_SOURCE_DIR + "/deploy/configs/paper_2usv.textproto\"";
    Result<sim::ScenarioConfig> c = sim::ScenarioFromText(text, "mix.textproto");
    EXPECT_TRUE(c.ok()) << c.status().message();
    return c.value();
  };
  const sim::ScenarioConfig plain = mix(0), padded = mix(5);
  std::vector<dds::OwnedBatch> a, b;
  ActorSettings settings = Settings(/*warmup=*/0);
  settings.exploration.sigma_start = settings.exploration.sigma_end = 0.0f;
  Rollout ra(plain, settings, 1, [&](dds::OwnedBatch x) { a.push_back(std::move(x)); });
  Rollout rb(padded, settings, 1, [&](dds::OwnedBatch x) { b.push_back(std::move(x)); });
  ASSERT_EQ(ra.spec().num_agents, 2);
  ASSERT_EQ(rb.spec().num_agents, 5);
  const PolicyParams p = policy::RandomPolicy({ra.spec(), {16}, /*shared=*/true}, 3);
  ra.SetPolicy(std::make_shared<policy::PolicyRuntime>(p, 1, 4, 2));
  rb.SetPolicy(std::make_shared<policy::PolicyRuntime>(p, 1, 4, 5));
  for (int i = 0; i < 30; ++i) {
    ra.Step();
    rb.Step();
  }
  ra.Flush();
  rb.Flush();
  auto rows = [](const std::vector<dds::OwnedBatch>& batches, int k, int dim) {
    std::vector<std::vector<float>> obs, act, rew;
    for (const dds::OwnedBatch& x : batches) {
      for (uint32_t t = 0; t < x.count; ++t) {
        obs.emplace_back(x.obs.begin() + t * k * dim, x.obs.begin() + (t + 1) * k * dim);
        act.emplace_back(x.actions.begin() + t * k * 2, x.actions.begin() + (t + 1) * k * 2);
        rew.emplace_back(x.rewards.begin() + t * k, x.rewards.begin() + (t + 1) * k);
      }
    }
    return std::make_tuple(obs, act, rew);
  };
  const int dim = ra.spec().obs_dim;
  const auto [oa, aa, wa] = rows(a, 2, dim);
  const auto [ob, ab, wb] = rows(b, 5, dim);
  ASSERT_EQ(oa.size(), 120u);
  ASSERT_EQ(ob.size(), oa.size());
  // The runtime's products over 2 and 5 rows per env round differently in the last bit, and
  // the worlds drift apart by that much.
  for (size_t t = 0; t < oa.size(); ++t) {
    for (int i = 0; i < 2 * dim; ++i) ASSERT_NEAR(ob[t][i], oa[t][i], 1e-3) << t << " " << i;
    for (int i = 2 * dim; i < 5 * dim; ++i) ASSERT_EQ(ob[t][i], 0.0f) << t << " " << i;
    for (int i = 0; i < 4; ++i) ASSERT_NEAR(ab[t][i], aa[t][i], 1e-3) << t << " " << i;
    for (int i = 0; i < 2; ++i) ASSERT_NEAR(wb[t][i], wa[t][i], 1e-3) << t << " " << i;
    for (int i = 2; i < 5; ++i) ASSERT_EQ(wb[t][i], 0.0f) << t << " " << i;
  }
}

}  // namespace
}  // namespace flotilla::actor
