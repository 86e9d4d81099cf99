#include "policy/policy_runtime.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// A set network (common/policy_params.h) on one row, in double precision, softmax the
// textbook way: the runtime's streaming softmax must agree with it.
std::vector<double> SetReference(const std::vector<DenseLayer>& layers, const float* x) {
  auto affine = [](const DenseLayer& d, const std::vector<double>& in) {
    std::vector<double> y(d.rows);
    for (uint32_t r = 0; r < d.rows; ++r) {
      double s = d.bias[r];
      for (uint32_t c = 0; c < d.cols; ++c) s += d.weight[r * d.cols + c] * in[c];
      y[r] = s;
    }
    return y;
  };
  auto relu = [](std::vector<double> v) {
    for (double& a : v) a = std::max(0.0, a);
    return v;
  };
  const std::vector<double> own = relu(affine(layers[0], {x, x + layers[0].cols}));
  std::vector<double> z = own;
  size_t l = 1;
  for (; layers[l].kind == DenseLayer::kEntities; l += 2) {
    const DenseLayer& ent = layers[l];
    const std::vector<double> q = affine(layers[l + 1], own);
    std::vector<std::vector<double>> e;
    std::vector<double> score;
    for (uint32_t j = 0; j < ent.count; ++j) {
      const float* xj = x + ent.offset + j * ent.cols;
      if (xj[ent.cols - 1] <= 0.5f) continue;
      e.push_back(relu(affine(ent, {xj, xj + ent.cols})));
      double dot = 0;
      for (uint32_t h = 0; h < ent.rows; ++h) dot += q[h] * e.back()[h];
      score.push_back(dot / std::sqrt(static_cast<double>(ent.rows)));
    }
    std::vector<double> pool(ent.rows, 0.0);
    double total = 0;
    for (double sc : score) total += std::exp(sc);
    for (size_t j = 0; j < e.size(); ++j) {
      for (uint32_t h = 0; h < ent.rows; ++h) pool[h] += std::exp(score[j]) / total * e[j][h];
    }
    z.insert(z.end(), pool.begin(), pool.end());
  }
  for (; l < layers.size(); ++l) {
    z = affine(layers[l], z);
    for (double& a : z) a = l + 1 == layers.size() ? std::tanh(a) : std::max(0.0, a);
  }
  return z;
}

// 7 own features, 4 targets of 3 floats, 2 obstacles of 6, 4 USVs of 6: obs_dim 55.
PolicyShape SetShape() {
  PolicyShape s{{5, 55, 2}, {16, 16}, /*shared=*/true, /*attention=*/8, {}};
  s.entities.self_dim = 7;
  s.entities.groups = {{7, 4, 3}, {19, 2, 6}, {31, 4, 6}};
  return s;
}

// Rows with a random number of present entities per kind (mask 1, the rest all 0, as SLOTS
// writes them); `none` leaves every slot of the obstacles empty.
std::vector<float> SetRows(Rng& rng, const PolicyShape& shape, int rows, bool none) {
  std::vector<float> obs(static_cast<size_t>(rows) * shape.env.obs_dim, 0.0f);
  for (int r = 0; r < rows; ++r) {
    float* x = obs.data() + static_cast<size_t>(r) * shape.env.obs_dim;
    x[0] = 1.0f;
    for (uint32_t f = 1; f < shape.entities.self_dim; ++f) x[f] = rng.Uniform(-1, 1);
    for (size_t g = 0; g < shape.entities.groups.size(); ++g) {
      const EntityLayout::Group& gr = shape.entities.groups[g];
      const uint32_t present = none && g == 1 ? 0 : rng.Below(gr.count + 1);
      for (uint32_t j = 0; j < present; ++j) {
        float* e = x + gr.offset + j * gr.width;
        for (uint32_t f = 0; f + 1 < gr.width; ++f) e[f] = rng.Uniform(-2, 2);
        e[gr.width - 1] = 1.0f;
      }
    }
  }
  return obs;
}

TEST(PolicyRuntimeTest, ASetNetworkMatchesANaiveEvaluationForAnyNumberOfPresentEntities) {
  const PolicyShape shape = SetShape();
  PolicyParams p = RandomPolicy(shape, 9);
  Rng rng(8, 0);
  for (DenseLayer& d : p.agents[0]) {
    for (float& b : d.bias) b = rng.Uniform(-0.3f, 0.3f);
  }
  PolicyRuntime runtime(p, 1, /*max_envs=*/6, /*rows=*/5);
  for (int k : {5, 3, 1}) {
    for (bool none : {false, true}) {
      const int envs = 6;
      const std::vector<float> obs = SetRows(rng, shape, envs * k, none);
      std::vector<float> actions(static_cast<size_t>(envs) * k * 2);
      runtime.Act(obs.data(), envs, actions.data(), k);
      for (int r = 0; r < envs * k; ++r) {
        const std::vector<double> want = SetReference(p.agents[0], obs.data() + r * 55);
        for (int j = 0; j < 2; ++j) EXPECT_NEAR(actions[r * 2 + j], want[j], 1e-5) << k << " " << r;
      }
    }
  }
}

TEST(PolicyRuntimeTest, ASetNetworkIgnoresTheOrderOfEntitiesWithinAKind) {
  const PolicyShape shape = SetShape();
  const PolicyParams p = RandomPolicy(shape, 2);
  PolicyRuntime runtime(p, 1, 1, 1);
  Rng rng(3, 0);
  std::vector<float> obs = SetRows(rng, shape, 1, false);
  // Fill all four USV slots, then reverse them.
  for (int j = 0; j < 4; ++j) {
    for (int f = 0; f < 5; ++f) obs[31 + j * 6 + f] = rng.Uniform(-1, 1);
    obs[31 + j * 6 + 5] = 1.0f;
  }
  std::vector<float> a(2), b(2);
  runtime.Act(obs.data(), 1, a.data());
  std::vector<float> reversed = obs;
  for (int j = 0; j < 4; ++j) {
    std::copy_n(obs.begin() + 31 + j * 6, 6, reversed.begin() + 31 + (3 - j) * 6);
  }
  runtime.Act(reversed.data(), 1, b.data());
  EXPECT_NEAR(a[0], b[0], 1e-6);
  EXPECT_NEAR(a[1], b[1], 1e-6);
  // Moving one USV changes the action: the pool does read the entities.
  reversed[31] += 0.5f;
  runtime.Act(reversed.data(), 1, b.data());
  EXPECT_GT(std::fabs(a[0] - b[0]) + std::fabs(a[1] - b[1]), 1e-6);
}

TEST(PolicyRuntimeTest, RefusesAMalformedSetNetwork) {
  PolicyParams p = RandomPolicy(SetShape(), 2);
  p.agents[0][3].offset = 50;  // obstacles past the observation
  EXPECT_THROW(PolicyRuntime(p, 1, 1, 1), std::invalid_argument);
}

TEST(PolicyRuntimeTest, RefusesMoreEnvsThanItWasSizedFor) {
  PolicyRuntime runtime(RandomPolicy({{1, 4, 2}, {8}}, 1), 1, 4);
  std::vector<float> obs(5 * 4), actions(5 * 2);
  EXPECT_THROW(runtime.Act(obs.data(), 5, actions.data()), std::invalid_argument);
}

}  // namespace
}  // namespace flotilla::policy
