#include "policy/policy_runtime.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/rng.h"
#include "policy/random_policy.h"

namespace flotilla::policy {
namespace {

// The same network evaluated one env and one neuron at a time, in double precision.
std::vector<double> Reference(const PolicyParams& p, const std::vector<float>& obs, int envs) {
  const int k = static_cast<int>(p.agents.size());
  std::vector<double> out(static_cast<size_t>(envs) * k * p.action_dim);
  for (int e = 0; e < envs; ++e) {
    for (int a = 0; a < k; ++a) {
      std::vector<double> x(obs.begin() + (e * k + a) * p.obs_dim,
                            obs.begin() + (e * k + a + 1) * p.obs_dim);
      const auto& layers = p.agents[a];
      for (size_t l = 0; l < layers.size(); ++l) {
        const DenseLayer& d = layers[l];
        std::vector<double> y(d.rows);
        for (uint32_t r = 0; r < d.rows; ++r) {
          double s = d.bias[r];
          for (uint32_t c = 0; c < d.cols; ++c) s += d.weight[r * d.cols + c] * x[c];
          y[r] = l + 1 == layers.size() ? std::tanh(s) : std::max(0.0, s);
        }
        x = y;
      }
      for (uint32_t j = 0; j < p.action_dim; ++j) out[(e * k + a) * p.action_dim + j] = x[j];
    }
  }
  return out;
}

TEST(PolicyRuntimeTest, MatchesANaiveEvaluationOnRandomObservations) {
  const PolicyShape shape{{3, 18, 2}, {64, 64}};
  PolicyParams p = RandomPolicy(shape, 11);
  Rng rng(5, 0);
  for (auto& layers : p.agents) {
    for (DenseLayer& d : layers) {
      for (float& b : d.bias) b = rng.Uniform(-0.3f, 0.3f);
    }
  }
  for (int envs : {1, 7, 64}) {
    std::vector<float> obs(static_cast<size_t>(envs) * 3 * 18);
    for (float& o : obs) o = rng.Uniform(-2, 2);
    PolicyRuntime runtime(p, 1, 64);
    std::vector<float> actions(static_cast<size_t>(envs) * 3 * 2);
    runtime.Act(obs.data(), envs, actions.data());
    const std::vector<double> want = Reference(p, obs, envs);
    for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(actions[i], want[i], 1e-5) << i;
  }
}

TEST(PolicyRuntimeTest, OneSharedNetworkActsForAnyNumberOfAgentsAsEachCopyWould) {
  const PolicyShape shape{{4, 10, 2}, {16, 16}, /*shared=*/true};
  const PolicyParams shared = RandomPolicy(shape, 3);
  ASSERT_EQ(shared.agents.size(), 1u);
  Rng rng(6, 0);
  PolicyRuntime runtime(shared, 1, /*max_envs=*/5, /*rows=*/4);
  for (int k : {4, 2, 3}) {
    PolicyParams copies = shared;  // the same network once per agent
    copies.agents.assign(k, shared.agents[0]);
    const int envs = 5;
    std::vector<float> obs(static_cast<size_t>(envs) * k * 10);
    for (float& o : obs) o = rng.Uniform(-2, 2);
    std::vector<float> actions(static_cast<size_t>(envs) * k * 2);
    runtime.Act(obs.data(), envs, actions.data(), k);
    const std::vector<double> want = Reference(copies, obs, envs);
    for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(actions[i], want[i], 1e-5) << k;
  }
  std::vector<float> obs(5 * 10), actions(5 * 2);
  EXPECT_THROW(runtime.Act(obs.data(), 1, actions.data(), 5), std::invalid_argument);
  // Several networks act only for their own count.
  PolicyRuntime per_agent(RandomPolicy({{3, 10, 2}, {8}}, 1), 1, 1);
  EXPECT_THROW(per_agent.Act(obs.data(), 1, actions.data(), 2), std::invalid_argument);
}

TEST(PolicyRuntimeTest, RefusesMoreEnvsThanItWasSizedFor) {
  PolicyRuntime runtime(RandomPolicy({{1, 4, 2}, {8}}, 1), 1, 4);
  std::vector<float> obs(5 * 4), actions(5 * 2);
  EXPECT_THROW(runtime.Act(obs.data(), 5, actions.data()), std::invalid_argument);
}

}  // namespace
}  // namespace flotilla::policy
