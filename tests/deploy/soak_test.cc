// The short chaos soak of CI: `flotilla soak` for 2.5 minutes (real processes, network
// namespaces, SIGKILLed actors and learner, a cut link), and its books must balance.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"
#include "tools/netns/netns_hosts.h"

namespace flotilla {
namespace {

TEST(SoakTest, AShortSoakLosesNoAcknowledgedTransition) {
  const std::string why = tools::NetnsHosts::Unavailable();
  if (!why.empty()) GTEST_SKIP() << why;
  testing::TempDir dir;
  auto p = Subprocess::Spawn(
      {std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla", "soak", "--config",
       std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/experiment_paper_2usv.textproto",
       "--run-dir", dir.path() + "/run", "--minutes", "2.5", "--eval-episodes", "100",
       "--require-target", "false", "--json"},
      /*capture_stdout=*/true);
  ASSERT_TRUE(p.ok()) << p.status().message();
  const std::string out = p.value().ReadAll();
  const int code = p.value().Wait();
  std::istringstream lines(out);
  nlohmann::json result;
  for (std::string line; std::getline(lines, line);) {
    nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("problems")) result = j;
  }
  ASSERT_TRUE(result.is_object()) << out;
  EXPECT_EQ(code, 0) << out;
  EXPECT_TRUE(result["problems"].empty()) << result.dump();
  // The timetable of 2.5 minutes: 4 actor kills, 2 learner kills, the cut and its end.
  EXPECT_GE(result["events"].get<int>(), 7) << out;
  EXPECT_GE(result["killed_lives"].get<int>(), 3) << out;
  EXPECT_GE(result["in_learner"].get<uint64_t>(), result["acked"].get<uint64_t>());
  EXPECT_GT(result["acked"].get<uint64_t>(), 50000u);
}

}  // namespace
}  // namespace flotilla
