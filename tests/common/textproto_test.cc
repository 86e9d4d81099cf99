#include "common/textproto.h"

#include <gtest/gtest.h>

#include "idl/scenario.pb.h"

namespace flotilla {
namespace {

TEST(TextProtoFileTest, ReportsUnknownFieldWithLineAndColumn) {
  proto::Scenario msg;
  TextProtoFile f;
  const Status s = f.ParseText("num_usvs: 2\nbogus_field: 3\n", "x.textproto", &msg);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("x.textproto:2:"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("bogus_field"), std::string::npos) << s.message();
}

TEST(TextProtoFileTest, NamesTheLineOfANestedRepeatedField) {
  proto::Scenario msg;
  TextProtoFile f;
  ASSERT_TRUE(
      f.ParseText("num_usvs: 2\ntargets { x: 1 }\ntargets {\n  x: 2\n  y: 3\n}\n", "t", &msg).ok());
  EXPECT_EQ(f.Error("targets[1].y", "bad"), "t:5: targets[1].y: bad");
  EXPECT_EQ(f.Error("num_usvs", "bad"), "t:1: num_usvs: bad");
  // A field left at its default points at the file as a whole.
  EXPECT_EQ(f.Error("rho_c", "bad"), "t:1: rho_c: bad");
}

TEST(TextProtoFileTest, ReportsMissingFile) {
  proto::Scenario msg;
  TextProtoFile f;
  const Status s = f.ParseFile("/nonexistent/dir/s.textproto", &msg);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent/dir/s.textproto: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace flotilla
