#include "common/textproto.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "idl/experiment.pb.h"
#include "idl/scenario.pb.h"
#include "tests/support/dds_test_support.h"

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

void Write(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path) << text;
}

TEST(TextProtoFileTest, ABaseFileGivesTheFieldsTheFileDoesNotWrite) {
  testing::TempDir dir;
  Write(dir.path() + "/base.textproto",
        "name: \"base\"\nnum_usvs: 3\ntargets { x: 1 }\ntargets { x: 2 }\ntargets { x: 3 }\n"
        "reward { collision_penalty: 10 k_dis: 0.2 }\nrho_c: 0.8\n");
  Write(dir.path() + "/child.textproto",
        "base_file: \"base.textproto\"\nname: \"child\"\n"
        "targets { x: 7 }\nreward { k_dis: 0.5 }\n");
  proto::Scenario merged;
  TextProtoFile f;
  ASSERT_TRUE(f.ParseFile(dir.path() + "/child.textproto", &merged).ok());
  EXPECT_EQ(merged.name(), "child");
  EXPECT_EQ(merged.num_usvs(), 3u);       // from the base
  EXPECT_FLOAT_EQ(merged.rho_c(), 0.8f);  // from the base
  ASSERT_EQ(merged.targets_size(), 1);    // a repeated field replaces the base's list
  EXPECT_FLOAT_EQ(merged.targets(0).x(), 7.0f);
  EXPECT_FLOAT_EQ(merged.reward().k_dis(), 0.5f);  // a message merges field by field
  EXPECT_FLOAT_EQ(merged.reward().collision_penalty(), 10.0f);
  EXPECT_FALSE(merged.has_base_file());  // the result stands alone
  // Each field's error names the file and line where it is written.
  EXPECT_EQ(f.Error("targets[0].x", "bad"), dir.path() + "/child.textproto:3: targets[0].x: bad");
  EXPECT_EQ(f.Error("rho_c", "bad"), dir.path() + "/base.textproto:7: rho_c: bad");
  EXPECT_EQ(f.Error("reward.collision_penalty", "bad"),
            dir.path() + "/base.textproto:6: reward.collision_penalty: bad");
  EXPECT_EQ(f.Error("reward.k_dis", "bad"), dir.path() + "/child.textproto:4: reward.k_dis: bad");
  EXPECT_EQ(f.Error("sigma", "bad"), dir.path() + "/child.textproto:1: sigma: bad");
}

TEST(TextProtoFileTest, FileNamesABaseWritesStayTheSameFiles) {
  testing::TempDir dir;
  Write(dir.path() + "/configs/shared/base.textproto",
        "name: \"base\"\nscenario_file: \"../paper_2usv.textproto\"\n"
        "curriculum { scenario_file: \"open.textproto\" max_updates: 5 }\n");
  Write(dir.path() + "/configs/child.textproto",
        "base_file: \"shared/base.textproto\"\nname: \"child\"\n");
  proto::Experiment merged;
  TextProtoFile f;
  ASSERT_TRUE(f.ParseFile(dir.path() + "/configs/child.textproto", &merged).ok());
  EXPECT_EQ(merged.scenario_file(), "paper_2usv.textproto");
  ASSERT_EQ(merged.curriculum_size(), 1);
  EXPECT_EQ(merged.curriculum(0).scenario_file(), "shared/open.textproto");
}

TEST(TextProtoFileTest, AMissingOrCircularBaseIsNamedWithItsLine) {
  testing::TempDir dir;
  Write(dir.path() + "/a.textproto", "num_usvs: 2\nbase_file: \"b.textproto\"\n");
  Write(dir.path() + "/b.textproto", "base_file: \"a.textproto\"\n");
  Write(dir.path() + "/c.textproto", "base_file: \"nothing.textproto\"\n");
  Write(dir.path() + "/d.textproto", "base_file: \"e.textproto\"\n");
  Write(dir.path() + "/e.textproto", "num_usvs: 2\nbogus: 1\n");
  proto::Scenario m;
  Status s = TextProtoFile().ParseFile(dir.path() + "/a.textproto", &m);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(dir.path() + "/b.textproto:1: base_file: files that name each other"),
            std::string::npos)
      << s.message();
  s = TextProtoFile().ParseFile(dir.path() + "/c.textproto", &m);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(dir.path() + "/c.textproto:1: base_file: no such file: " + dir.path() +
                             "/nothing.textproto"),
            std::string::npos)
      << s.message();
  // A base's own syntax error names the base.
  s = TextProtoFile().ParseFile(dir.path() + "/d.textproto", &m);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(dir.path() + "/e.textproto:2:"), std::string::npos) << s.message();
}

TEST(TextProtoFileTest, AShippedVariantIsItsBaseWithTheFieldsItChanges) {
  // experiment_paper_2usv_ddpg is experiment_paper_2usv with independent critics.
  const std::string configs = std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/";
  proto::Experiment base, ddpg;
  ASSERT_TRUE(TextProtoFile().ParseFile(configs + "experiment_paper_2usv.textproto", &base).ok());
  ASSERT_TRUE(
      TextProtoFile().ParseFile(configs + "experiment_paper_2usv_ddpg.textproto", &ddpg).ok());
  EXPECT_FALSE(ddpg.learner().trainer().centralised());
  base.mutable_learner()->mutable_trainer()->set_centralised(false);
  base.set_name(ddpg.name());
  EXPECT_EQ(base.DebugString(), ddpg.DebugString());
}

}  // namespace
}  // namespace flotilla
