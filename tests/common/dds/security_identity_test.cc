// LoadSecurityIdentity on material from deploy/security/make-certs.sh and on broken copies
// of it: each fault is reported naming the file (the process tests cover expired and
// foreign certificates end to end).
#include "common/dds/security.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::dds {
namespace {

class SecurityIdentityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    certs_ = dir_.path() + "/certs";
    auto p = Subprocess::Spawn(
        {"/bin/bash", std::string(FLOTILLA_SOURCE_DIR) + "/deploy/security/make-certs.sh", certs_},
        true);
    ASSERT_TRUE(p.ok());
    p.value().ReadAll();
    ASSERT_EQ(p.value().Wait(), 0);
  }
  testing::TempDir dir_;
  std::string certs_;
};

TEST_F(SecurityIdentityTest, EveryRoleLoadsWithAbsolutePaths) {
  for (const char* role : {"learner", "actor", "monitor"}) {
    auto id = LoadSecurityIdentity(certs_, role);
    ASSERT_TRUE(id.ok()) << id.status().message();
    EXPECT_EQ(id.value().cert, certs_ + "/" + role + ".cert.pem");
    EXPECT_EQ(id.value().ca.front(), '/');
  }
}

TEST_F(SecurityIdentityTest, AMissingFileAWrongKeyAndAnUnknownRoleAreNamed) {
  std::filesystem::remove(certs_ + "/actor.permissions.p7s");
  auto missing = LoadSecurityIdentity(certs_, "actor");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find(certs_ + "/actor.permissions.p7s: missing"),
            std::string::npos)
      << missing.status().message();

  std::filesystem::copy_file(certs_ + "/actor.key.pem", certs_ + "/learner.key.pem",
                             std::filesystem::copy_options::overwrite_existing);
  auto wrong_key = LoadSecurityIdentity(certs_, "learner");
  ASSERT_FALSE(wrong_key.ok());
  EXPECT_NE(wrong_key.status().message().find("learner.key.pem: does not belong to"),
            std::string::npos)
      << wrong_key.status().message();

  auto role = LoadSecurityIdentity(certs_, "admin");
  ASSERT_FALSE(role.ok());
  EXPECT_NE(role.status().message().find("'admin'"), std::string::npos);
}

}  // namespace
}  // namespace flotilla::dds
