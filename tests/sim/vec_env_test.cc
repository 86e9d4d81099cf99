#include "sim/vec_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>

#include "common/rng.h"
#include "tests/sim/test_worlds.h"

// Counts every heap allocation in this test binary, so a test can assert that a stretch of
// code allocates nothing.
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace flotilla::sim {
namespace {

// FNV-1a over raw bytes.
struct Hash {
  uint64_t h = 1469598103934665603ULL;
  void Add(const void* data, size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  }
};

// Steps a VecEnv of `envs` envs on `threads` threads; env e gets actions from its own RNG, so
// its stream does not depend on E. Returns one hash per env over obs, rewards and flags.
std::vector<uint64_t> StepHashes(const ScenarioConfig& cfg, int envs, int threads, int steps) {
  VecEnv v(cfg, envs, /*seed=*/77, threads);
  v.Reset();
  const int k = cfg.num_usvs;
  const size_t per_env_obs = static_cast<size_t>(k) * v.obs_dim();
  std::vector<Rng> action_rngs;
  for (int e = 0; e < envs; ++e) action_rngs.emplace_back(5, e);
  std::vector<float> actions(static_cast<size_t>(envs) * k * 2);
  std::vector<Hash> hashes(envs);
  for (int e = 0; e < envs; ++e) hashes[e].Add(v.obs() + e * per_env_obs, per_env_obs * 4);
  for (int s = 0; s < steps; ++s) {
    for (int e = 0; e < envs; ++e) {
      for (int a = 0; a < 2 * k; ++a) actions[e * 2 * k + a] = action_rngs[e].Uniform(-1, 1);
    }
    v.Step(actions.data());
    for (int e = 0; e < envs; ++e) {
      hashes[e].Add(v.obs() + e * per_env_obs, per_env_obs * sizeof(float));
      hashes[e].Add(v.rewards() + e * k, k * sizeof(float));
      hashes[e].Add(&v.terminal()[e], 1);
      hashes[e].Add(&v.truncated()[e], 1);
      if (v.done(e)) hashes[e].Add(v.final_obs(e), per_env_obs * sizeof(float));
    }
  }
  std::vector<uint64_t> out;
  for (const Hash& h : hashes) out.push_back(h.h);
  return out;
}

TEST(VecEnvTest, SameSeedSameResultsWhateverTheEnvCountOrThreads) {
  const ScenarioConfig cfg = testing::LoadDeployConfig("paper_4usv.textproto");
  const std::vector<uint64_t> base = StepHashes(cfg, 1, 1, 300);
  for (int envs : {2, 5, 8}) {
    for (int threads : {1, 2, 3}) {
      const std::vector<uint64_t> h = StepHashes(cfg, envs, threads, 300);
      EXPECT_EQ(h[0], base[0]) << envs << " envs, " << threads << " threads";
      if (envs >= 5) {
        const std::vector<uint64_t> ref = StepHashes(cfg, 5, 1, 300);
        for (int e = 0; e < 5; ++e) EXPECT_EQ(h[e], ref[e]) << "env " << e;
      }
    }
  }
}

TEST(VecEnvTest, EnvZeroMatchesTheRecordedGoldenHash) {
  // Recorded from this implementation (x86-64, no FMA contraction). A change here means the
  // simulator's numbers changed: if that was intended, re-record and say why in the commit.
  ScenarioConfig cfg = testing::LoadDeployConfig("paper_4usv.textproto");
  // The weight the hash was recorded with; the shipped scenario now uses 3 (a training
  // choice, not a change of the simulator).
  cfg.reward.threat_penalty = 1.0f;
  EXPECT_EQ(StepHashes(cfg, 3, 2, 300)[0], 0xc7501482af075658ULL)
      << std::hex << StepHashes(cfg, 3, 2, 300)[0];
}

TEST(VecEnvTest, EachFleetSizeMatchesItsHashFromBeforeTheFixedSizeCopies) {
  // Recorded with every loop bound read at run time (commit 13f88f2). The step now runs a
  // copy compiled for K = 2, 3 or 4 (sim/fixed_count.h), so these pin each copy, and K = 6
  // the runtime one, to the same numbers.
  const std::pair<const char*, uint64_t> recorded[] = {
      {"paper_2usv.textproto", 0x19331ebb52c0060fULL},
      {"paper_3usv.textproto", 0x5d51c8d6a7e6da31ULL},
      {"paper_6usv.textproto", 0xaf8a2653a323d053ULL},
  };
  for (const auto& [file, hash] : recorded) {
    const uint64_t h = StepHashes(testing::LoadDeployConfig(file), 3, 1, 300)[0];
    EXPECT_EQ(h, hash) << file << ": 0x" << std::hex << h;
  }
}

TEST(VecEnvTest, AMixRunsEachMemberInItsEnvsWithZeroRowsBeyondItsUsvs) {
  const ScenarioConfig mix = testing::LoadDeployConfig("fleet_size/mixed_2_4usv.textproto");
  const ScenarioConfig two = testing::LoadDeployConfig("fleet_size/slots_2usv.textproto");
  VecEnv v(mix, 3, 9), alone(two, 1, 9);
  ASSERT_EQ(v.num_agents(), 4);
  ASSERT_EQ(alone.num_agents(), 2);
  ASSERT_EQ(v.obs_dim(), alone.obs_dim());
  v.Reset();
  alone.Reset();
  const size_t d = v.obs_dim();
  Rng rng(3, 0);
  std::vector<float> actions(3 * 4 * 2), own(2 * 2);
  for (int step = 0; step < 60; ++step) {
    for (float& a : actions) a = rng.Uniform(-1, 1);
    std::copy_n(actions.begin(), own.size(), own.begin());  // env 0's two USVs
    v.Step(actions.data());
    alone.Step(own.data());
    // Env 0 is paper_2usv seeded like the lone VecEnv's env 0: rows 0-1 match it, whatever
    // the padded rows' actions were; rows 2-3 are zeros. Env 1 (3 USVs) pads one row.
    ASSERT_TRUE(std::equal(alone.obs(), alone.obs() + 2 * d, v.obs())) << "step " << step;
    ASSERT_EQ(v.rewards()[0], alone.rewards()[0]);
    for (size_t i = 2 * d; i < 4 * d; ++i) ASSERT_EQ(v.obs()[i], 0.0f) << i;
    for (size_t i = 4 * d + 3 * d; i < 8 * d; ++i) ASSERT_EQ(v.obs()[i], 0.0f) << i;
    ASSERT_EQ(v.rewards()[2], 0.0f);
    ASSERT_EQ(v.rewards()[7], 0.0f);
    EXPECT_EQ(v.obs()[4 * d], 1.0f);  // env 1, row 0: a USV
    EXPECT_EQ(v.env(2).num_usvs(), 4);
  }
}

TEST(VecEnvTest, AutoResetKeepsTheFinalObservationAndMetrics) {
  ScenarioConfig cfg = testing::LoadDeployConfig("paper_2usv.textproto");
  cfg.max_steps = 4;
  VecEnv v(cfg, 2, 3);
  v.Reset();
  std::vector<float> actions(2 * 2 * 2, 1.0f);
  for (int s = 0; s < 3; ++s) {
    v.Step(actions.data());
    EXPECT_FALSE(v.done(0));
  }
  const Env& env = v.env(0);
  v.Step(actions.data());
  ASSERT_TRUE(v.done(0));
  EXPECT_TRUE(v.truncated()[0]);
  EXPECT_EQ(v.finished(0).steps, 4);
  EXPECT_EQ(env.state().step, 0);  // already reset
  // The final observation holds the USVs' moved positions; obs() the fresh episode.
  EXPECT_NE(std::memcmp(v.final_obs(0), v.obs(), v.obs_dim() * sizeof(float)), 0);
  EXPECT_FLOAT_EQ(v.obs()[0], env.state().pos[0].x);
  // The last step's info outlives the reset, which cleared the env's own.
  EXPECT_NE(v.step_info(0).components[0][kDistance], 0.0f);
  EXPECT_EQ(env.last_info().components[0][kDistance], 0.0f);
}

TEST(VecEnvTest, StepAndAutoResetNeverAllocate) {
  for (const char* name : {"paper_4usv.textproto", "mpe_simple_spread.textproto"}) {
    ScenarioConfig cfg = testing::LoadDeployConfig(name);
    cfg.max_steps = 5;  // plenty of auto-resets
    for (int threads : {1, 2}) {
      VecEnv v(cfg, 16, 9, threads);
      v.Reset();
      std::vector<float> actions(16 * cfg.num_usvs * 2, 0.3f);
      v.Step(actions.data());  // first step may touch lazily initialised runtime state
      const long before = g_allocations.load();
      for (int s = 0; s < 200; ++s) v.Step(actions.data());
      EXPECT_EQ(g_allocations.load() - before, 0) << name << ", " << threads << " threads";
    }
  }
}

}  // namespace
}  // namespace flotilla::sim
