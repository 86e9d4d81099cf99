#include "learner/best_policy.h"

#include <gtest/gtest.h>

#include <fstream>

#include "policy/random_policy.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::learner {
namespace {

EvalResult Scored(uint64_t version, double success, double collisions, uint64_t seed) {
  EvalResult r;
  r.version = version;
  r.summary.success_rate = success;
  r.summary.usv_collision_rate = collisions;
  r.params = policy::RandomPolicy({{2, 13, 2}, {16}}, seed);
  return r;
}

policy::PolicyMeta Meta() {
  policy::PolicyMeta m;
  m.scenario_name = "paper_2usv";
  m.observation = "LOCAL";
  m.num_usvs = 2;
  return m;
}

// The file the weights of `seed` were written to, read back.
bool Holds(const std::string& path, uint64_t seed, policy::PolicyMeta* meta) {
  Result<PolicyParams> p = policy::LoadPolicy(path, meta);
  if (!p.ok()) return false;
  const PolicyParams want = policy::RandomPolicy({{2, 13, 2}, {16}}, seed);
  return p.value().agents[0][0].weight == want.agents[0][0].weight;
}

TEST(BestPolicyTest, KeepsTheHighestSuccessThenTheFewestCollisionsThenTheNewest) {
  testing::TempDir dir;
  Result<BestPolicy> best = BestPolicy::Open(dir.path() + "/best_policy.pb", false);
  ASSERT_TRUE(best.ok()) << best.status().message();
  BestPolicy& b = best.value();
  const struct {
    uint64_t version;
    double success, collisions;
    bool kept;
  } offers[] = {{100, 0.5, 0.1, true},  {200, 0.9, 0.2, true}, {300, 0.8, 0.0, false},
                {400, 0.9, 0.3, false}, {500, 0.9, 0.1, true}, {600, 0.9, 0.1, true},
                {700, 0.85, 0.0, false}};
  for (const auto& o : offers) {
    Result<bool> kept = b.Offer(Scored(o.version, o.success, o.collisions, o.version), Meta());
    ASSERT_TRUE(kept.ok()) << kept.status().message();
    EXPECT_EQ(kept.value(), o.kept) << "version " << o.version;
  }
  policy::PolicyMeta meta;
  ASSERT_TRUE(Holds(b.path(), 600, &meta));
  EXPECT_EQ(meta.version, 600u);
  EXPECT_DOUBLE_EQ(meta.eval_success_rate, 0.9);
  EXPECT_DOUBLE_EQ(meta.eval_usv_collision_rate, 0.1);
  EXPECT_EQ(meta.scenario_name, "paper_2usv");
  EXPECT_EQ(b.version(), 600u);
}

TEST(BestPolicyTest, AResumedRunMustBeatItsEarlierBestAndAFreshRunReplacesIt) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/best_policy.pb";
  {
    BestPolicy b = BestPolicy::Open(path, false).value();
    ASSERT_TRUE(b.Offer(Scored(100, 0.8, 0.0, 1), Meta()).value());
  }
  BestPolicy resumed = BestPolicy::Open(path, true).value();
  EXPECT_DOUBLE_EQ(resumed.success_rate(), 0.8);
  EXPECT_FALSE(resumed.Offer(Scored(200, 0.7, 0.0, 2), Meta()).value());
  policy::PolicyMeta meta;
  EXPECT_TRUE(Holds(path, 1, &meta));
  BestPolicy fresh = BestPolicy::Open(path, false).value();
  EXPECT_TRUE(fresh.Offer(Scored(10, 0.1, 0.5, 3), Meta()).value());
  EXPECT_TRUE(Holds(path, 3, &meta));
}

TEST(BestPolicyTest, ACorruptBestPolicyOnResumeIsRefusedNamingIt) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/best_policy.pb";
  std::ofstream(path) << "not a policy";
  Result<BestPolicy> b = BestPolicy::Open(path, true);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find(path), std::string::npos) << b.status().message();
  EXPECT_NE(b.status().message().find("move it away"), std::string::npos);
}

}  // namespace
}  // namespace flotilla::learner
