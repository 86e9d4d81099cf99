#include "common/subprocess.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>

namespace flotilla {
namespace {

using std::chrono::seconds;

TEST(SubprocessTest, CapturesStdoutLineByLineAndReportsTheExitCode) {
  auto p = Subprocess::Spawn({"/bin/sh", "-c", "echo one; echo two; exit 3"}, true);
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p.value().ReadLine(seconds(10)), "one");
  EXPECT_EQ(p.value().ReadLine(seconds(10)), "two");
  EXPECT_EQ(p.value().ReadLine(seconds(10)), std::nullopt);
  EXPECT_TRUE(p.value().at_eof());
  EXPECT_EQ(p.value().Wait(), 3);
}

TEST(SubprocessTest, PassesExtraEnvironmentEntries) {
  auto p = Subprocess::Spawn({"/bin/sh", "-c", "echo \"$FLOTILLA_TEST_VAR\""}, true,
                             {"FLOTILLA_TEST_VAR=hello"});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p.value().ReadAll(), "hello\n");
  EXPECT_EQ(p.value().Wait(), 0);
}

TEST(SubprocessTest, AKilledChildReportsItsSignal) {
  auto p = Subprocess::Spawn({"/bin/sleep", "30"}, false);
  ASSERT_TRUE(p.ok());
  EXPECT_FALSE(p.value().Exited());
  p.value().Signal(SIGKILL);
  EXPECT_EQ(p.value().Wait(), 128 + SIGKILL);
}

TEST(SubprocessTest, AMissingProgramIsAnErrorNamingIt) {
  auto p = Subprocess::Spawn({"/no/such/program"}, false);
  if (p.ok()) {
    // posix_spawn may report a missing file through the child's exit code instead.
    EXPECT_EQ(p.value().Wait(), 127);
  } else {
    EXPECT_NE(p.status().message().find("/no/such/program"), std::string::npos);
  }
}

}  // namespace
}  // namespace flotilla
