// The set-based shared actor (policy.attention) end to end on real observations: trained by
// SharedMaddpgTrainer, exported, and run by the actors' Eigen runtime in fleets of 3 and 7.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/dds/weights_codec.h"
#include "common/experiment.h"
#include "common/rng.h"
#include "learner/replay_table.h"
#include "learner/shared_maddpg_trainer.h"
#include "policy/policy_file.h"
#include "policy/policy_runtime.h"
#include "sim/env.h"
#include "sim/env_spec.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::learner {
namespace {

constexpr int kMaxK = 7;

// K USVs with slots for 6 others and 3 obstacles: one observation size for every K <= 7.
sim::ScenarioConfig Scenario(int k) {
  const std::string text = "num_usvs: " + std::to_string(k) +
                           " observation: SLOTS observed_neighbours: 6 observed_obstacles: 3"
                           " agent_slots: 7 random_targets: true target_size: 0.1"
                           " static_obstacles { center { x: 0.5 y: 0 } radius: 0.15 }"
                           " num_dynamic_obstacles: 1 drift_speed: 0.05 max_steps: 40";
  Result<sim::ScenarioConfig> cfg = sim::ScenarioFromText(text, "test");
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  return cfg.value();
}

TrainerSettings Settings() {
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 64;
  c.shared = true;
  c.attention = 16;
  c.actor_hidden = {32, 32};
  c.critic_hidden = {32, 32};
  c.seed = 3;
  return c;
}

// `steps` observation rows of env e of scenario cfg under random actions, padded to kMaxK
// rows: [steps][kMaxK][obs_dim].
std::vector<float> Rollout(const sim::ScenarioConfig& cfg, int steps, uint64_t e, Rng& rng,
                           std::vector<float>* actions = nullptr) {
  sim::Env env(cfg, 5, e);
  const int k = cfg.num_usvs, dim = env.obs_dim();
  std::vector<float> obs(static_cast<size_t>(steps) * kMaxK * dim, 0.0f), a(2 * k), r(k);
  std::vector<float> row(static_cast<size_t>(k) * dim);
  env.Reset(row.data());
  for (int t = 0; t < steps; ++t) {
    std::copy(row.begin(), row.end(), obs.begin() + static_cast<size_t>(t) * kMaxK * dim);
    for (float& x : a) x = rng.Uniform(-1, 1);
    if (actions != nullptr) {
      actions->resize(static_cast<size_t>(steps) * kMaxK * 2, 0.0f);
      std::copy(a.begin(), a.end(), actions->begin() + static_cast<size_t>(t) * kMaxK * 2);
    }
    if (env.Step(a.data(), row.data(), r.data()).done()) env.Reset(row.data());
  }
  return obs;
}

TEST(SetActorTest, AnExportedAttentionPolicyActsInFleetsOf3And7AsLibTorchDoes) {
  const sim::ScenarioConfig small = Scenario(3), large = Scenario(kMaxK);
  const EnvSpec spec = sim::MakeEnvSpec(large);
  ASSERT_EQ(spec, sim::MakeEnvSpec(small));
  const EntityLayout layout = sim::MakeEntityLayout(large);
  ASSERT_EQ(layout.groups.size(), 3u);
  SharedMaddpgTrainer trainer(Settings(), spec, layout);

  // Train on both fleets' transitions so the exported weights are not the initial ones.
  ReplayTable table(spec, 4000, 1);
  Rng rng(1, 0);
  for (const sim::ScenarioConfig* cfg : {&small, &large}) {
    std::vector<float> actions;
    const int n = 400;
    const std::vector<float> obs = Rollout(*cfg, n + 1, 0, rng, &actions);
    std::vector<float> rewards(static_cast<size_t>(n) * kMaxK, -0.1f);
    std::vector<uint8_t> terminal(static_cast<size_t>(n) * kMaxK, 0);
    table.Insert({obs.data(), actions.data(), rewards.data(),
                  obs.data() + static_cast<size_t>(kMaxK) * spec.obs_dim, terminal.data(), n, 0,
                  0});
  }
  const PolicyParams before = trainer.Policy();
  for (int u = 0; u < 20; ++u) trainer.Update(table, 1);
  const PolicyParams params = trainer.Policy();
  ASSERT_EQ(params.agents.size(), 1u);
  ASSERT_EQ(params.agents[0][0].kind, DenseLayer::kSelf);
  double moved = 0;
  for (size_t i = 0; i < params.agents[0][1].weight.size(); ++i) {
    moved += std::fabs(params.agents[0][1].weight[i] - before.agents[0][1].weight[i]);
  }
  EXPECT_GT(moved, 1e-3);

  // The actors take it over DDS: the message validates against the run's shape.
  const PolicyShape shape{spec, {32, 32}, true, 16, layout};
  std::vector<flotilla_msg_AgentPolicy> agents;
  std::vector<std::vector<flotilla_msg_Layer>> layers;
  flotilla_msg_PolicyWeights msg;
  const std::string run = "run";  // msg points into it
  dds::FillPolicyMessage(params, run, 20, &agents, &layers, &msg);
  ASSERT_TRUE(dds::ValidatePolicy(msg, "run", shape).ok())
      << dds::ValidatePolicy(msg, "run", shape).message();
  PolicyShape other = shape;
  other.entities.groups[1].count = 2;
  EXPECT_NE(dds::ValidatePolicy(msg, "run", other).message().find("layer 3"), std::string::npos)
      << dds::ValidatePolicy(msg, "run", other).message();

  // And through policy.pb, as flotilla eval loads it.
  testing::TempDir dir;
  ASSERT_TRUE(policy::SavePolicy(dir.path() + "/policy.pb", params, {20, "t", "SLOTS", 7}).ok());
  Result<PolicyParams> loaded = policy::LoadPolicy(dir.path() + "/policy.pb", nullptr);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();

  const int envs = 8;
  for (const sim::ScenarioConfig* cfg : {&small, &large}) {
    const int k = cfg->num_usvs;
    Rng noise(2, 0);
    const std::vector<float> padded = Rollout(*cfg, envs, 1, noise);
    std::vector<float> obs;  // [envs][k][dim]: the runtime sees the env's own K rows
    for (int e = 0; e < envs; ++e) {
      const auto first = padded.begin() + static_cast<size_t>(e) * kMaxK * spec.obs_dim;
      obs.insert(obs.end(), first, first + static_cast<size_t>(k) * spec.obs_dim);
    }
    const std::vector<float> want = trainer.Act(obs, envs, k);
    const PolicyParams& from_file = loaded.value();
    for (const PolicyParams* p : {&params, &from_file}) {
      policy::PolicyRuntime runtime(*p, 20, envs, kMaxK);
      std::vector<float> got(want.size());
      runtime.Act(obs.data(), envs, got.data(), k);
      for (size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(got[i], want[i], 1e-5) << k << " " << i;
    }
    // Padding rows up to 7 changes no USV's action (the masks leave them out).
    const std::vector<float> with_pad = trainer.Act(padded, envs, kMaxK);
    for (int e = 0; e < envs; ++e) {
      for (int j = 0; j < 2 * k; ++j) {
        ASSERT_NEAR(with_pad[(e * kMaxK) * 2 + j], want[(e * k) * 2 + j], 1e-6);
      }
    }
  }
}

TEST(SetActorTest, TheSetActorsCheckpointDoesNotLoadIntoAnMlpRun) {
  const sim::ScenarioConfig cfg = Scenario(kMaxK);
  const EnvSpec spec = sim::MakeEnvSpec(cfg);
  SharedMaddpgTrainer set(Settings(), spec, sim::MakeEntityLayout(cfg));
  testing::TempDir dir;
  const std::string path = dir.path() + "/trainer.pt";
  ASSERT_TRUE(set.Save(path, nullptr).ok());
  TrainerSettings mlp = Settings();
  mlp.attention = 0;
  SharedMaddpgTrainer plain(mlp, spec);
  const Status st = plain.Load(path, /*weights_only=*/true);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("shared_actor"), std::string::npos) << st.message();
  SharedMaddpgTrainer again(Settings(), spec, sim::MakeEntityLayout(cfg));
  EXPECT_TRUE(again.Load(path, false).ok());
}

}  // namespace
}  // namespace flotilla::learner
