#include "policy/policy_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "policy/random_policy.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::policy {
namespace {

TEST(PolicyFileTest, RoundTripsExactly) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/policy.pb";
  const PolicyParams p = RandomPolicy({{2, 13, 2}, {16, 16}}, 4);
  ASSERT_TRUE(SavePolicy(path, p, {42, "paper_2usv", "LOCAL", 2}).ok());
  PolicyMeta meta;
  Result<PolicyParams> back = LoadPolicy(path, &meta);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(meta.version, 42u);
  EXPECT_EQ(meta.scenario_name, "paper_2usv");
  EXPECT_EQ(back.value().agents[1][2].weight, p.agents[1][2].weight);
  EXPECT_EQ(back.value().agents[0][0].bias, p.agents[0][0].bias);
}

TEST(PolicyFileTest, RefusesTruncatedCorruptAndMissingFiles) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/policy.pb";
  ASSERT_TRUE(SavePolicy(path, RandomPolicy({{2, 13, 2}, {16}}, 4), {}).ok());
  std::stringstream whole;
  whole << std::ifstream(path, std::ios::binary).rdbuf();
  const std::string bytes = whole.str();
  std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  Result<PolicyParams> truncated = LoadPolicy(path, nullptr);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.status().message().find(path), std::string::npos);
  std::ofstream(path, std::ios::binary) << "not a policy at all";
  EXPECT_FALSE(LoadPolicy(path, nullptr).ok());
  Result<PolicyParams> missing = LoadPolicy(dir.path() + "/none.pb", nullptr);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("cannot open"), std::string::npos);
}

// Found by tests/fuzz/policy_file_fuzz: a file whose activation name was damaged loaded,
// and the runtime then threw on it (an abort in flotilla eval).
TEST(PolicyFileTest, RefusesTheFuzzersFileWithAnUnknownActivationNamingIt) {
  const std::string path = std::string(FLOTILLA_SOURCE_DIR) +
                           "/tests/fuzz/regressions/policy_file_unknown_activation.pb";
  Result<PolicyParams> p = LoadPolicy(path, nullptr);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find(path + ": activation '"), std::string::npos)
      << p.status().message();
}

}  // namespace
}  // namespace flotilla::policy
