#include "tools/process/group_flags.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace flotilla::tools {
namespace {

// The flags as flotilla-learner parses them from `args`.
GroupFlags Parse(std::vector<std::string> args) {
  CLI::App app;
  GroupFlags f;
  AddGroupFlags(app, &f);
  args.insert(args.begin(), "flotilla-learner");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return f;
}

TEST(GroupFlagsTest, TheRankComesFromTheFlagElseFromTheHostNamesOrdinal) {
  auto flagged =
      ResolveGroupPlace(Parse({"--rank", "1", "--group-store", "10.0.0.1:29500"}), 2, "learner-0");
  ASSERT_TRUE(flagged.ok()) << flagged.status().message();
  EXPECT_EQ(flagged.value().rank, 1);
  EXPECT_EQ(flagged.value().store_host, "10.0.0.1");
  EXPECT_EQ(flagged.value().store_port, 29500);
  auto pod = ResolveGroupPlace(Parse({}), 4, "flotilla-learner-3");
  ASSERT_TRUE(pod.ok()) << pod.status().message();
  EXPECT_EQ(pod.value().rank, 3);
  EXPECT_EQ(pod.value().store_host, "127.0.0.1");
}

TEST(GroupFlagsTest, BadPlacesAreNamedWithTheFlagAndTheFix) {
  const struct {
    std::vector<std::string> args;
    std::string host;
    const char* error;
  } cases[] = {
      {{}, "vm", "--rank: required with learner.replicas 2"},
      {{"--rank", "2"}, "vm", "--rank: 2 is not below learner.replicas 2"},
      {{}, "learner-5", "--rank: 5 is not below"},
      {{"--rank", "0", "--group-store", "nohost"},
       "vm",
       "--group-store: 'nohost' is not HOST:PORT"},
      {{"--rank", "0", "--group-store", "h:99999"}, "vm", "is not HOST:PORT"},
      {{"--rank", "1", "--group-store", "h:0"}, "vm", "needs the port rank 0 printed"},
  };
  for (const auto& c : cases) {
    auto r = ResolveGroupPlace(Parse(c.args), 2, c.host);
    ASSERT_FALSE(r.ok()) << c.error;
    EXPECT_NE(r.status().message().find(c.error), std::string::npos) << r.status().message();
  }
  // Rank 0 may ask for any free port.
  EXPECT_TRUE(ResolveGroupPlace(Parse({"--rank", "0", "--group-store", "h:0"}), 2, "vm").ok());
}

}  // namespace
}  // namespace flotilla::tools
