#include "learner/maddpg_trainer.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "actor/policy_runtime.h"
#include "common/rng.h"
#include "learner/compute_threads.h"
#include "learner/networks.h"

namespace flotilla::learner {
namespace {

TEST(NetworksTest, SoftUpdateMovesTargetsByTau) {
  torch::manual_seed(1);
  Mlp source(MlpOptions{3, 2, {4}, true});
  Mlp target(MlpOptions{3, 2, {4}, true});
  const torch::Tensor before = target->layers[0]->weight.clone();
  SoftUpdate(*target, *source, 0.25);
  const torch::Tensor want = 0.25 * source->layers[0]->weight + 0.75 * before;
  EXPECT_TRUE(torch::allclose(target->layers[0]->weight, want, 1e-6, 1e-7));
  HardUpdate(*target, *source);
  EXPECT_TRUE(torch::equal(target->layers[1]->bias, source->layers[1]->bias));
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
  Mlp critic(MlpOptions{3 + 2, 1, {}, false});
  Mlp actor(MlpOptions{3, 2, {}, true});
  const torch::Tensor o = torch::randn({4, 3});
  const torch::Tensor mu = actor->forward(o);
  const torch::Tensor loss = -critic->forward(torch::cat({o, mu}, 1)).mean();
  loss.backward();
  const torch::Tensor w_a = critic->layers[0]->weight.detach().slice(1, 3, 5).squeeze(0);  // [2]
  const torch::Tensor m = mu.detach();
  torch::Tensor want = torch::zeros({2, 3});
  for (int b = 0; b < 4; ++b) {
    for (int j = 0; j < 2; ++j) {
      const float g =
          -w_a[j].item<float>() * (1 - m[b][j].item<float>() * m[b][j].item<float>()) / 4;
      for (int c = 0; c < 3; ++c) want[j][c] += g * o[b][c].item<float>();
    }
  }
  EXPECT_TRUE(torch::allclose(actor->layers[0]->weight.grad(), want, 1e-5, 1e-6));
  EXPECT_EQ(critic->layers[0]->weight.grad().defined(), true);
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
  const ReplayShape shape{1, 2, 1};
  ReplayTable table(shape, 5000, 1);
  FillBandit(table, 5000, 2);
  TrainerConfig c;
  c.batch_size = 128;
  c.actor_hidden = {16};
  c.critic_hidden = {32, 32};
  c.critic_lr = 3e-3;
  c.actor_lr = 3e-3;
  MaddpgTrainer trainer(c, shape, 3);
  for (int u = 0; u < 1500; ++u) trainer.Update(table, 0);
  const std::vector<float> a = trainer.Act({0.3f, -0.2f}, 1);
  EXPECT_NEAR(a[0], 0.5f, 0.1f);
  EXPECT_EQ(trainer.updates(), 1500);
}

TEST(MaddpgTrainerTest, ReportsPolicyLagOfTheSampledData) {
  const ReplayShape shape{1, 2, 1};
  ReplayTable table(shape, 100, 1);
  FillBandit(table, 100, 2);  // all produced by version 0
  TrainerConfig c;
  c.batch_size = 16;
  MaddpgTrainer trainer(c, shape, 3);
  const UpdateStats s = trainer.Update(table, 7);
  EXPECT_DOUBLE_EQ(s.lag_mean, 7.0);
  EXPECT_EQ(s.lag_max, 7u);
  EXPECT_TRUE(std::isfinite(s.critic_loss));
}

TEST(MaddpgTrainerTest, TheEigenRuntimeActsLikeTheLibTorchActors) {
  const ReplayShape shape{3, 18, 2};
  MaddpgTrainer trainer(TrainerConfig(), shape, 5);
  Rng rng(9, 0);
  const int n = 33;
  std::vector<float> obs(n * 3 * 18);
  for (float& o : obs) o = rng.Uniform(-3, 3);
  const std::vector<float> want = trainer.Act(obs, n);
  actor::PolicyRuntime runtime(trainer.Policy(), 1, n);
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
  const ReplayShape shape{1, 2, 1};
  TrainerConfig c;
  c.batch_size = 32;
  ReplayTable warm(shape, 500, 1);
  FillBandit(warm, 500, 2);
  MaddpgTrainer a(c, shape, 3);
  for (int u = 0; u < 5; ++u) a.Update(warm, 0);
  char tmpl[] = "/tmp/flotilla_ckpt_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string path = dir + "/trainer.pt";
  ASSERT_TRUE(a.Save(path).ok());
  MaddpgTrainer b(c, shape, /*seed=*/99);  // other initial weights, replaced by Load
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
  const ReplayShape shape{1, 2, 1};
  TrainerConfig c;
  c.batch_size = 16;
  char tmpl[] = "/tmp/flotilla_ckpt_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  MaddpgTrainer t(c, shape, 3);
  const PolicyParams before = t.Policy();
  const std::string garbage = dir + "/garbage.pt";
  FILE* f = std::fopen(garbage.c_str(), "wb");
  std::fputs("not a checkpoint", f);
  std::fclose(f);
  const Status s = t.Load(garbage);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(garbage), std::string::npos);
  EXPECT_FALSE(t.Load(dir + "/missing.pt").ok());
  TrainerConfig wider = c;
  wider.actor_hidden = {32, 32};
  MaddpgTrainer other(wider, shape, 4);
  ASSERT_TRUE(other.Save(dir + "/wider.pt").ok());
  EXPECT_FALSE(t.Load(dir + "/wider.pt").ok());
  EXPECT_TRUE(SamePolicy(before, t.Policy()));
  EXPECT_EQ(t.updates(), 0);
  std::system(("rm -rf '" + dir + "'").c_str());
}

TEST(MaddpgTrainerTest, DdpgCriticsSeeOnlyTheirOwnAgent) {
  const ReplayShape shape{2, 4, 2};
  ReplayTable table(shape, 64, 1);
  std::vector<float> o(2 * 4, 0.1f), a(2 * 2, 0.2f), r(2, 1.0f);
  std::vector<uint8_t> d(2, 0);
  for (int i = 0; i < 64; ++i)
    table.Insert({o.data(), a.data(), r.data(), o.data(), d.data(), 1, 0, 0});
  TrainerConfig c;
  c.centralised = false;
  c.batch_size = 8;
  MaddpgTrainer ddpg(c, shape, 1);
  EXPECT_TRUE(std::isfinite(ddpg.Update(table, 0).critic_loss));
}

}  // namespace
}  // namespace flotilla::learner
