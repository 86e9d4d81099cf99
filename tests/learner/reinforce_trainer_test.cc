#include "learner/reinforce_trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/experiment.h"
#include "common/rng.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::learner {
namespace {

TrainerSettings Settings() {
  TrainerSettings s = DefaultExperiment().learner.trainer;
  s.algorithm = TrainerSettings::Algorithm::kReinforce;
  s.policy_sigma = 0.3f;
  s.actor_hidden = {16};
  s.critic_hidden = {16};
  s.actor_lr = 0.01;
  return s;
}

// One agent, one observation (always 1), one action: actions drawn around the policy's mean,
// returns higher the larger the action. The gradient must push the mean up.
EpisodeBatch Bandit(Rng& rng, int n) {
  EpisodeBatch b;
  b.steps = n;
  b.episodes = n;
  for (int i = 0; i < n; ++i) {
    b.obs.push_back(1.0f);
    const float a = std::max(-1.0f, std::min(1.0f, 0.3f * rng.Normal()));
    b.actions.push_back(a);
    b.returns.push_back(a);
  }
  return b;
}

TEST(ReinforceTrainerTest, MovesTheMeanTowardsActionsWithAboveAverageReturns) {
  ReinforceTrainer t(Settings(), EnvSpec{1, 1, 1});
  Rng rng(3, 0);
  for (int u = 0; u < 100; ++u) t.Update(Bandit(rng, 256));
  EXPECT_EQ(t.updates(), 100);
  // The policy's mean action for observation 1, evaluated from its exported layers.
  const PolicyParams p = t.Policy();
  std::vector<float> x = {1.0f};
  for (size_t l = 0; l < p.agents[0].size(); ++l) {
    const DenseLayer& layer = p.agents[0][l];
    std::vector<float> y(layer.rows, 0.0f);
    for (uint32_t r = 0; r < layer.rows; ++r) {
      y[r] = layer.bias[r];
      for (uint32_t c = 0; c < layer.cols; ++c) y[r] += layer.weight[r * layer.cols + c] * x[c];
      y[r] = l + 1 < p.agents[0].size() ? std::max(0.0f, y[r]) : std::tanh(y[r]);
    }
    x = y;
  }
  EXPECT_GT(x[0], 0.5f);
}

TEST(ReinforceTrainerTest, SavesAndLoadsItsStateAndRefusesAnotherShape) {
  testing::TempDir dir;
  ReinforceTrainer a(Settings(), EnvSpec{2, 3, 2});
  Rng rng(1, 0);
  EpisodeBatch b;
  b.steps = 4;
  for (int i = 0; i < 4 * 2 * 3; ++i) b.obs.push_back(rng.Uniform());
  for (int i = 0; i < 4 * 2 * 2; ++i) b.actions.push_back(rng.Uniform(-1, 1));
  for (int i = 0; i < 4 * 2; ++i) b.returns.push_back(rng.Uniform());
  a.Update(b);
  const std::string path = dir.path() + "/trainer.pt";
  ASSERT_TRUE(a.Save(path, nullptr).ok());
  ReinforceTrainer c(Settings(), EnvSpec{2, 3, 2});
  ASSERT_TRUE(c.Load(path, false).ok());
  EXPECT_EQ(c.updates(), 1);
  EXPECT_EQ(c.Policy().agents[1][0].weight, a.Policy().agents[1][0].weight);
  ReinforceTrainer other(Settings(), EnvSpec{2, 4, 2});
  const Status s = other.Load(path, false);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("trainer.pt"), std::string::npos) << s.message();
  EXPECT_EQ(other.updates(), 0);
}

}  // namespace
}  // namespace flotilla::learner
