#include "common/status.h"

#include <gtest/gtest.h>

#include "common/exit_code.h"

namespace flotilla {
namespace {

TEST(StatusTest, KindsMapToTheDocumentedExitCodes) {
  EXPECT_EQ(ExitCode(Status::Ok()), 0);
  EXPECT_EQ(ExitCode(Status::BadInput("x")), 2);
  EXPECT_EQ(ExitCode(Status::Io("x")), 1);
  EXPECT_EQ(ExitCode(Status::Transport("x")), 1);
  EXPECT_EQ(ExitCode(Status::Error("x")), 1);
}

TEST(StatusTest, APrefixKeepsTheKind) {
  const Status s = Status::BadInput("field: bad").Prefixed("file: ");
  EXPECT_EQ(s.message(), "file: field: bad");
  EXPECT_EQ(s.kind(), ErrorKind::kBadInput);
  EXPECT_TRUE(Status::Ok().Prefixed("x").ok());
}

}  // namespace
}  // namespace flotilla
