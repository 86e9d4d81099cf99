#include "common/textproto.h"

#include <gtest/gtest.h>

#include "idl/experiment.pb.h"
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

TEST(TextProtoFileTest, AScenarioGivenForAnExperimentAndTheReverseAreNamed) {
  TextProtoFile f;
  proto::Experiment experiment;
  Status s = f.ParseText("name: \"s\"\nnum_usvs: 2\n", "s.textproto", &experiment);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("s.textproto:2:"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("this is a scenario file, and an experiment file is expected"),
            std::string::npos)
      << s.message();
  proto::Scenario scenario;
  s = f.ParseText("scenario_file: \"paper_2usv.textproto\"\n", "e.textproto", &scenario);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("this is an experiment file, and a scenario file is expected"),
            std::string::npos)
      << s.message();
  // A field that neither kind has gets no such hint.
  s = f.ParseText("num_usvs: 2\nbogus_field: 3\n", "x.textproto", &scenario);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().find("this is"), std::string::npos) << s.message();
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
