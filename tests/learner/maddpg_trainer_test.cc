#include "learner/maddpg_trainer.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "common/experiment.h"
#include "common/rng.h"
#include "learner/compute_threads.h"
#include "learner/networks.h"
#include "policy/policy_runtime.h"

namespace flotilla::learner {
namespace {

TrainerSettings WithSeed(TrainerSettings c, uint64_t seed) {
  c.seed = seed;
  return c;
}

TEST(NetworksTest, SoftUpdateMovesTargetsByTau) {
  StackedMlp source(MlpOptions{2, 3, 2, {4}, true}, 1);
  StackedMlp target(MlpOptions{2, 3, 2, {4}, true}, 2);
  const torch::Tensor before = target->weights[0].clone();
  SoftUpdate(*target, *source, 0.25);
  const torch::Tensor want = 0.25 * source->weights[0] + 0.75 * before;
  EXPECT_TRUE(torch::allclose(target->weights[0], want, 1e-6, 1e-7));
  HardUpdate(*target, *source);
  EXPECT_TRUE(torch::equal(target->biases[1], source->biases[1]));
}

TEST(NetworksTest, TdTargetBootstrapsThroughTruncationButNotTermination) {
  const torch::Tensor r = torch::tensor({1.0f, 2.0f});
  const torch::Tensor terminal = torch::tensor({0.0f, 1.0f});  // the first was only truncated
  const torch::Tensor next_q = torch::tensor({10.0f, 10.0f});
  const torch::Tensor y = TdTarget(r, terminal, next_q, 0.9);
  EXPECT_FLOAT_EQ(y[0].item<float>(), 1.0f + 0.9f * 10.0f);
  EXPECT_FLOAT_EQ(y[1].item<float>(), 2.0f);
}

TEST(NetworksTest, ActorGradientThroughALinearCriticMatchesTheHandComputedOne) {
  // Critic Q(o, a) = w_o . o + w_a . a + b, actor mu(o) = tanh(W o + c).
  // d(-mean Q)/dW = -(1/B) sum_b (w_a * (1 - mu^2)) o^T.
  torch::manual_seed(2);
  StackedMlp critic(MlpOptions{1, 3 + 2, 1, {}, false}, 3);
  StackedMlp actor(MlpOptions{1, 3, 2, {}, true}, 4);
  const torch::Tensor o = torch::randn({4, 3});
  const torch::Tensor mu = actor->forward(o)[0];  // [4, 2]
  const torch::Tensor loss = -critic->forward(torch::cat({o, mu}, 1)).mean();
  loss.backward();
  // weight0 is [agent][in][out]: the action inputs are rows 3 and 4.
  const torch::Tensor w_a = critic->weights[0].detach()[0].slice(0, 3, 5).squeeze(1);  // [2]
  const torch::Tensor m = mu.detach();
  torch::Tensor want = torch::zeros({2, 3});
  for (int b = 0; b < 4; ++b) {
    for (int j = 0; j < 2; ++j) {
      const float g =
          -w_a[j].item<float>() * (1 - m[b][j].item<float>() * m[b][j].item<float>()) / 4;
      for (int c = 0; c < 3; ++c) want[j][c] += g * o[b][c].item<float>();
    }
  }
  // The actor's weight0 is [agent][in][out], the transpose of W.
  EXPECT_TRUE(torch::allclose(actor->weights[0].grad()[0].t(), want, 1e-5, 1e-6));
  EXPECT_EQ(critic->weights[0].grad().defined(), true);
}

TEST(NetworksTest, EachCentralisedCriticSeesItsOwnAgentActingByPolicyAndTheOthersAsSampled) {
  const torch::Tensor a = torch::rand({4, 3, 2});                        // [b, K, act]
  const torch::Tensor mu = torch::rand({3, 4, 2}).requires_grad_(true);  // [K, b, act]
  const torch::Tensor joint = OwnActionReplaced(a, mu);
  ASSERT_EQ(joint.sizes().vec(), (std::vector<int64_t>{3, 4, 3, 2}));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const torch::Tensor want = i == j ? mu[i] : a.select(1, j);
      EXPECT_TRUE(torch::equal(joint[i].select(1, j), want)) << i << "," << j;
    }
  }
  // Critic i's output depends on mu_i only: the gradient of its entries reaches mu[i].
  joint[1].sum().backward();
  EXPECT_EQ(mu.grad()[0].abs().sum().item<float>(), 0.0f);
  EXPECT_GT(mu.grad()[1].abs().sum().item<float>(), 0.0f);
  EXPECT_EQ(mu.grad()[2].abs().sum().item<float>(), 0.0f);
}

TEST(NetworksTest, GradientsAreClippedPerAgent) {
  std::vector<torch::Tensor> g = {torch::full({2, 3}, 1.0f), torch::full({2, 1}, 1.0f)};
  g[0][1].fill_(0.1f);
  g[1][1].fill_(0.1f);
  ClipGradNormPerAgent(g, 1.0);  // agent 0's norm is 2, agent 1's 0.2
  EXPECT_NEAR(g[0][0][0].item<float>(), 0.5f, 1e-5);
  EXPECT_NEAR(g[1][0][0].item<float>(), 0.5f, 1e-5);
  EXPECT_FLOAT_EQ(g[0][1][0].item<float>(), 0.1f);
}

// Fills a table with one-step episodes of a bandit: reward -(a - 0.5)^2 per action entry.
void FillBandit(ReplayTable& t, int n, uint64_t seed) {
  Rng rng(seed, 0);
  for (int i = 0; i < n; ++i) {
    float obs[2] = {0.3f, -0.2f}, next[2] = {0.3f, -0.2f};
    const float a = rng.Uniform(-1, 1);
    const float r = -(a - 0.5f) * (a - 0.5f);
    const uint8_t term = 1;
    t.Insert({obs, &a, &r, next, &term, 1, 0, 0});
  }
}

TEST(MaddpgTrainerTest, LearnsTheBestActionOfAOneStepBandit) {
  ConfigureComputeThreads(1);
  const EnvSpec shape{1, 2, 1};
  ReplayTable table(shape, 5000, 1);
  FillBandit(table, 5000, 2);
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 128;
  c.actor_hidden = {16};
  c.critic_hidden = {32, 32};
  c.critic_lr = 3e-3;
  c.actor_lr = 3e-3;
  MaddpgTrainer trainer(WithSeed(c, 3), shape);
  for (int u = 0; u < 1500; ++u) trainer.Update(table, 0);
  const std::vector<float> a = trainer.Act({0.3f, -0.2f}, 1);
  EXPECT_NEAR(a[0], 0.5f, 0.1f);
  EXPECT_EQ(trainer.updates(), 1500);
}

TEST(MaddpgTrainerTest, ReportsPolicyLagOfTheSampledData) {
  const EnvSpec shape{1, 2, 1};
  ReplayTable table(shape, 100, 1);
  FillBandit(table, 100, 2);  // all produced by version 0
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 16;
  MaddpgTrainer trainer(WithSeed(c, 3), shape);
  const UpdateStats s = trainer.Update(table, 7);
  EXPECT_DOUBLE_EQ(s.lag_mean, 7.0);
  EXPECT_EQ(s.lag_max, 7u);
  EXPECT_TRUE(std::isfinite(s.critic_loss));
}

TEST(MaddpgTrainerTest, TheEigenRuntimeActsLikeTheLibTorchActors) {
  const EnvSpec shape{3, 18, 2};
  MaddpgTrainer trainer(WithSeed(DefaultExperiment().learner.trainer, 5), shape);
  Rng rng(9, 0);
  const int n = 33;
  std::vector<float> obs(n * 3 * 18);
  for (float& o : obs) o = rng.Uniform(-3, 3);
  const std::vector<float> want = trainer.Act(obs, n);
  policy::PolicyRuntime runtime(trainer.Policy(), 1, n);
  std::vector<float> got(want.size());
  runtime.Act(obs.data(), n, got.data());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-5) << i;
}

bool SamePolicy(const PolicyParams& a, const PolicyParams& b) {
  if (a.agents.size() != b.agents.size()) return false;
  for (size_t i = 0; i < a.agents.size(); ++i) {
    for (size_t l = 0; l < a.agents[i].size(); ++l) {
      if (a.agents[i][l].weight != b.agents[i][l].weight) return false;
      if (a.agents[i][l].bias != b.agents[i][l].bias) return false;
    }
  }
  return true;
}

TEST(MaddpgTrainerTest, ACheckpointResumesToTheSameNextUpdateBitForBit) {
  ConfigureComputeThreads(1);
  const EnvSpec shape{1, 2, 1};
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 32;
  ReplayTable warm(shape, 500, 1);
  FillBandit(warm, 500, 2);
  MaddpgTrainer a(WithSeed(c, 3), shape);
  for (int u = 0; u < 5; ++u) a.Update(warm, 0);
  char tmpl[] = "/tmp/flotilla_ckpt_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string path = dir + "/trainer.pt";
  ASSERT_TRUE(a.Save(path).ok());
  MaddpgTrainer b(WithSeed(c, 99), shape);  // other initial weights, replaced by Load
  EXPECT_FALSE(SamePolicy(a.Policy(), b.Policy()));
  ASSERT_TRUE(b.Load(path).ok());
  EXPECT_EQ(b.updates(), 5);
  EXPECT_TRUE(SamePolicy(a.Policy(), b.Policy()));
  // The same next batch for both: identical tables with the same sampling seed.
  ReplayTable ta(shape, 500, 7), tb(shape, 500, 7);
  FillBandit(ta, 500, 8);
  FillBandit(tb, 500, 8);
  const UpdateStats sa = a.Update(ta, 5), sb = b.Update(tb, 5);
  EXPECT_EQ(sa.critic_loss, sb.critic_loss);
  EXPECT_EQ(sa.actor_loss, sb.actor_loss);
  EXPECT_TRUE(SamePolicy(a.Policy(), b.Policy()));  // Adam states came along too
  std::system(("rm -rf '" + dir + "'").c_str());
}

TEST(MaddpgTrainerTest, ACorruptOrMismatchedCheckpointIsRefusedAndNothingIsHalfLoaded) {
  const EnvSpec shape{1, 2, 1};
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 16;
  char tmpl[] = "/tmp/flotilla_ckpt_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  MaddpgTrainer t(WithSeed(c, 3), shape);
  const PolicyParams before = t.Policy();
  const std::string garbage = dir + "/garbage.pt";
  FILE* f = std::fopen(garbage.c_str(), "wb");
  std::fputs("not a checkpoint", f);
  std::fclose(f);
  const Status s = t.Load(garbage);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(garbage), std::string::npos);
  EXPECT_FALSE(t.Load(dir + "/missing.pt").ok());
  TrainerSettings wider = c;
  wider.actor_hidden = {32, 32};
  MaddpgTrainer other(WithSeed(wider, 4), shape);
  ASSERT_TRUE(other.Save(dir + "/wider.pt").ok());
  EXPECT_FALSE(t.Load(dir + "/wider.pt").ok());
  EXPECT_TRUE(SamePolicy(before, t.Policy()));
  EXPECT_EQ(t.updates(), 0);
  std::system(("rm -rf '" + dir + "'").c_str());
}

// A table of K agents whose agent 0 sees and does exactly what the single agent of a
// one-agent table does (the others get other data).
void FillAgents(ReplayTable& t, int agents, int n, uint64_t seed) {
  Rng own(seed, 0), others(seed, 1);
  for (int i = 0; i < n; ++i) {
    std::vector<float> o(agents * 4), a(agents * 2), r(agents), next(agents * 4);
    std::vector<uint8_t> d(agents, 0);
    for (int k = 0; k < agents; ++k) {
      Rng& rng = k == 0 ? own : others;
      for (int j = 0; j < 4; ++j) o[k * 4 + j] = rng.Uniform(-1, 1);
      for (int j = 0; j < 4; ++j) next[k * 4 + j] = rng.Uniform(-1, 1);
      for (int j = 0; j < 2; ++j) a[k * 2 + j] = rng.Uniform(-1, 1);
      r[k] = rng.Uniform(-1, 0);
      d[k] = rng.Uniform() < 0.2f;
    }
    t.Insert({o.data(), a.data(), r.data(), next.data(), d.data(), 1, 0, 0});
  }
}

TEST(MaddpgTrainerTest, StackedDdpgAgentsLearnExactlyAsTheyWouldAlone) {
  ConfigureComputeThreads(1);
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.centralised = false;
  c.batch_size = 64;
  c.actor_hidden = {16, 16};
  ReplayTable alone_table({1, 4, 2}, 300, 5), fleet_table({3, 4, 2}, 300, 5);
  FillAgents(alone_table, 1, 300, 6);
  FillAgents(fleet_table, 3, 300, 6);
  MaddpgTrainer alone(WithSeed(c, 8), {1, 4, 2}), fleet(WithSeed(c, 8), {3, 4, 2});
  for (int u = 0; u < 10; ++u) {
    alone.Update(alone_table, 0);
    fleet.Update(fleet_table, 0);
  }
  const std::vector<DenseLayer> a = alone.Policy().agents[0], b = fleet.Policy().agents[0];
  for (size_t l = 0; l < a.size(); ++l) {
    for (size_t i = 0; i < a[l].weight.size(); ++i) {
      ASSERT_NEAR(a[l].weight[i], b[l].weight[i], 1e-6) << "layer " << l << " weight " << i;
    }
  }
}

TEST(MaddpgTrainerTest, TwoWorkersSplittingTheBatchMakeTheSameUpdateAsOne) {
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 96;
  c.actor_hidden = {16, 16};
  ReplayTable t1({3, 4, 2}, 300, 5), t2({3, 4, 2}, 300, 5);
  FillAgents(t1, 3, 300, 6);
  FillAgents(t2, 3, 300, 6);
  MaddpgTrainer one(WithSeed(c, 8), {3, 4, 2});
  c.threads = 2;
  MaddpgTrainer two(WithSeed(c, 8), {3, 4, 2});
  for (int u = 0; u < 5; ++u) {
    const UpdateStats s1 = one.Update(t1, 0), s2 = two.Update(t2, 0);
    EXPECT_NEAR(s1.critic_loss, s2.critic_loss, 1e-5 * std::abs(s1.critic_loss));
  }
  const PolicyParams p1 = one.Policy(), p2 = two.Policy();
  for (size_t k = 0; k < 3; ++k) {
    for (size_t l = 0; l < p1.agents[k].size(); ++l) {
      for (size_t i = 0; i < p1.agents[k][l].weight.size(); ++i) {
        ASSERT_NEAR(p1.agents[k][l].weight[i], p2.agents[k][l].weight[i], 1e-5)
            << "agent " << k << " layer " << l;
      }
    }
  }
}

// Agent 0's update after one step on two tables that differ only in agent 1's observations
// and actions: identical for independent DDPG critics (each sees its own agent only),
// different for MADDPG's centralised ones (which see every agent).
std::vector<float> AgentZeroActorAfterOneUpdate(bool centralised, float agent1_value) {
  const EnvSpec shape{2, 4, 2};
  ReplayTable table(shape, 64, 1);
  Rng rng(3, 0);
  for (int i = 0; i < 64; ++i) {
    std::vector<float> o(2 * 4), n(2 * 4), a(2 * 2), r(2);
    for (float& x : o) x = rng.Uniform(-1, 1);
    for (float& x : n) x = rng.Uniform(-1, 1);
    for (float& x : a) x = rng.Uniform(-1, 1);
    for (float& x : r) x = rng.Uniform(-1, 0);
    for (int d = 0; d < 4; ++d) o[4 + d] = n[4 + d] = agent1_value * (d + 1);
    for (int d = 0; d < 2; ++d) a[2 + d] = agent1_value;
    std::vector<uint8_t> term(2, 0);
    table.Insert({o.data(), a.data(), r.data(), n.data(), term.data(), 1, 0, 0});
  }
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.centralised = centralised;
  c.batch_size = 16;
  c.seed = 1;
  MaddpgTrainer trainer(c, shape);
  trainer.Update(table, 0);
  trainer.Update(table, 0);  // the second actor step goes through an updated critic
  return trainer.Policy().agents[0][0].weight;
}

TEST(MaddpgTrainerTest, DdpgCriticsSeeOnlyTheirOwnAgent) {
  EXPECT_EQ(AgentZeroActorAfterOneUpdate(/*centralised=*/false, 0.5f),
            AgentZeroActorAfterOneUpdate(/*centralised=*/false, -0.7f));
  EXPECT_NE(AgentZeroActorAfterOneUpdate(/*centralised=*/true, 0.5f),
            AgentZeroActorAfterOneUpdate(/*centralised=*/true, -0.7f));
}

}  // namespace
}  // namespace flotilla::learner
