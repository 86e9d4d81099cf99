// The short chaos soaks of CI: `flotilla soak` for 2.5 minutes (real processes, network
// namespaces, SIGKILLed actors and learners, a cut link), with one learner and with a group
// of two, and their books must balance.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"
#include "tools/netns/netns_hosts.h"

namespace flotilla {
namespace {

// `flotilla soak` for 2.5 minutes with `extra` flags: its JSON result line (null if none),
// and its output and exit code in `out` and `code`.
nlohmann::json RunSoak(const std::vector<std::string>& extra, std::string* out, int* code) {
  testing::TempDir dir;
  std::vector<std::string> argv = {
      std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla",
      "soak",
      "--config",
      std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/experiment_paper_2usv.textproto",
      "--run-dir",
      dir.path() + "/run",
      "--minutes",
      "2.5",
      "--eval-episodes",
      "100",
      "--require-target",
      "false",
      "--json"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  auto p = Subprocess::Spawn(argv, /*capture_stdout=*/true);
  EXPECT_TRUE(p.ok()) << p.status().message();
  if (!p.ok()) return nullptr;
  *out = p.value().ReadAll();
  *code = p.value().Wait();
  std::istringstream lines(*out);
  nlohmann::json result;
  for (std::string line; std::getline(lines, line);) {
    nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("problems")) result = j;
  }
  return result;
}

TEST(SoakTest, AShortSoakLosesNoAcknowledgedTransition) {
  const std::string why = tools::NetnsHosts::Unavailable();
  if (!why.empty()) GTEST_SKIP() << why;
  std::string out;
  int code = -1;
  const nlohmann::json result = RunSoak({}, &out, &code);
  ASSERT_TRUE(result.is_object()) << out;
  EXPECT_EQ(code, 0) << out;
  EXPECT_TRUE(result["problems"].empty()) << result.dump();
  // The timetable of 2.5 minutes: 4 actor kills, 2 learner kills, the cut and its end.
  EXPECT_GE(result["events"].get<int>(), 7) << out;
  EXPECT_GE(result["killed_lives"].get<int>(), 3) << out;
  EXPECT_GE(result["in_learner"].get<uint64_t>(), result["acked"].get<uint64_t>());
  EXPECT_GT(result["acked"].get<uint64_t>(), 50000u);
}

// Two learners as one group: the learner kills hit rank 0, then rank 1; each time the whole
// group resumes from its ranks' checkpoints and journals, and every shard's books balance.
TEST(SoakTest, AShortSoakOfALearnerGroupLosesNoAcknowledgedTransition) {
  const std::string why = tools::NetnsHosts::Unavailable();
  if (!why.empty()) GTEST_SKIP() << why;
  std::string out;
  int code = -1;
  const nlohmann::json result = RunSoak({"--learners", "2"}, &out, &code);
  ASSERT_TRUE(result.is_object()) << out;
  EXPECT_EQ(code, 0) << out;
  EXPECT_TRUE(result["problems"].empty()) << result.dump();
  EXPECT_EQ(result["learners"].get<int>(), 2);
  EXPECT_NE(out.find("SIGKILL learner rank 1"), std::string::npos) << out;
  // Three lives of each rank: the first, and one after each of the two kills.
  EXPECT_GE(result["learner_lives"].get<int>(), 6) << out;
  EXPECT_GE(result["in_learner"].get<uint64_t>(), result["acked"].get<uint64_t>());
  EXPECT_GT(result["acked"].get<uint64_t>(), 50000u);
}

}  // namespace
}  // namespace flotilla
