#include "tools/cli/learning_curve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "tests/support/dds_test_support.h"

namespace flotilla::tools {
namespace {

std::string WriteCsv(const testing::TempDir& dir, const std::string& name,
                     const std::string& rows) {
  const std::string path = dir.path() + "/" + name;
  std::ofstream(path) << "wall_s,updates,eval_success_rate\n" << rows;
  return path;
}

TEST(LearningCurveTest, ReadsRowsWhereBothColumnsAreSet) {
  testing::TempDir dir;
  const std::string path = WriteCsv(dir, "m.csv", "1,10,\n2,20,0.5\n3,30,0.75\n");
  Result<RunSeries> s = ReadSeries(path, "updates", "eval_success_rate");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s.value().x, (std::vector<double>{20, 30}));
  EXPECT_EQ(s.value().y, (std::vector<double>{0.5, 0.75}));
  Result<RunSeries> missing = ReadSeries(path, "actor_episodes", "eval_success_rate");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no column 'actor_episodes'"), std::string::npos);
  EXPECT_FALSE(ReadSeries(dir.path() + "/none.csv", "updates", "eval_success_rate").ok());
}

TEST(LearningCurveTest, AveragesRunsOnTheSharedRangeWithAStudentTBand) {
  RunSeries a{"a", {0, 10}, {0, 1}};    // y = x / 10
  RunSeries b{"b", {0, 20}, {1, 3}};    // y = 1 + x / 10
  RunSeries c{"c", {5, 10}, {0.5, 1}};  // starts later: the range is [5, 10]
  Result<std::vector<CurvePoint>> curve = MeanCurve({a, b, c}, 3);
  ASSERT_TRUE(curve.ok()) << curve.status().message();
  ASSERT_EQ(curve.value().size(), 3u);
  const CurvePoint& first = curve.value()[0];
  EXPECT_DOUBLE_EQ(first.x, 5);
  EXPECT_DOUBLE_EQ(first.mean, (0.5 + 1.5 + 0.5) / 3);
  // Sample sd of {0.5, 1.5, 0.5} is sqrt(1/3); half-width t(2) * sd / sqrt(3) = 4.303 / 3.
  EXPECT_NEAR(first.high - first.mean, 4.303 / 3, 1e-9);
  EXPECT_NEAR(first.mean - first.low, 4.303 / 3, 1e-9);
  EXPECT_DOUBLE_EQ(curve.value()[2].x, 10);
  EXPECT_DOUBLE_EQ(curve.value()[2].mean, (1 + 2 + 1) / 3.0);
}

// Two seeds at 0 and 1: t(1) = 12.7 gives a band of mean +- 6.35, which a rate cannot reach.
TEST(LearningCurveTest, AShareColumnsBandIsClippedToZeroAndOne) {
  const RunSeries a{"a", {0, 10}, {0, 0}};
  const RunSeries b{"b", {0, 10}, {1, 1}};
  Result<std::vector<CurvePoint>> open = MeanCurve({a, b}, 2);
  ASSERT_TRUE(open.ok());
  EXPECT_LT(open.value()[0].low, -1);
  EXPECT_GT(open.value()[0].high, 2);
  const std::optional<YBounds> share = BoundsOfColumn("eval_success_rate");
  ASSERT_TRUE(share.has_value());
  Result<std::vector<CurvePoint>> clipped = MeanCurve({a, b}, 2, false, share);
  ASSERT_TRUE(clipped.ok());
  EXPECT_DOUBLE_EQ(clipped.value()[0].mean, 0.5);
  EXPECT_DOUBLE_EQ(clipped.value()[0].low, 0);
  EXPECT_DOUBLE_EQ(clipped.value()[0].high, 1);
  EXPECT_TRUE(BoundsOfColumn("actor_throttled_share").has_value());
  EXPECT_FALSE(BoundsOfColumn("eval_mean_return").has_value());
  EXPECT_FALSE(BoundsOfColumn("rate_of_x").has_value());
}

TEST(LearningCurveTest, OneRunHasNoBandAndDisjointRunsAreAnError) {
  Result<std::vector<CurvePoint>> one = MeanCurve({{"a", {0, 1}, {2, 4}}}, 2);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one.value()[1].low, one.value()[1].high);
  EXPECT_FALSE(MeanCurve({{"a", {0, 1}, {0, 0}}, {"b", {2, 3}, {0, 0}}}, 2).ok());
  Result<std::vector<CurvePoint>> short_run = MeanCurve({{"short", {1}, {1}}}, 2);
  ASSERT_FALSE(short_run.ok());
  EXPECT_NE(short_run.status().message().find("short"), std::string::npos);
}

// A curriculum run: the final scenario's x continues where the stage ended.
TEST(LearningCurveTest, ARunWithCurriculumStagesContinuesItsXAcrossThem) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir.path() + "/stage-1-open");
  WriteCsv(dir, "stage-1-open/metrics.csv", "1,100,0.5\n2,200,1\n");
  WriteCsv(dir, "metrics.csv", "1,50,0\n2,150,0.25\n");
  Result<RunSeries> final_only = ReadRun(dir.path(), "updates", "eval_success_rate", false);
  ASSERT_TRUE(final_only.ok()) << final_only.status().message();
  EXPECT_EQ(final_only.value().x, (std::vector<double>{250, 350}));
  EXPECT_EQ(final_only.value().y, (std::vector<double>{0, 0.25}));
  Result<RunSeries> all = ReadRun(dir.path(), "updates", "eval_success_rate", true);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all.value().x, (std::vector<double>{100, 200, 250, 350}));
}

TEST(LearningCurveTest, ALogAxisSpacesPointsEvenlyInLogX) {
  RunSeries a{"a", {10, 1000}, {0, 1}};
  Result<std::vector<CurvePoint>> curve = MeanCurve({a}, 3, /*log_x=*/true);
  ASSERT_TRUE(curve.ok());
  EXPECT_NEAR(curve.value()[1].x, 100, 1e-9);
  RunSeries from_zero{"z", {0, 10}, {0, 1}};
  EXPECT_FALSE(MeanCurve({from_zero}, 3, true).ok());
}

TEST(LearningCurveTest, FirstReachIsTheFirstXAtOrAboveTheLevel) {
  const RunSeries r{"r", {5, 10, 15, 20}, {-20, -13.5, -14, -10}};
  EXPECT_EQ(FirstReach(r, -13.5), 10.0);  // reaching it exactly counts
  EXPECT_EQ(FirstReach(r, -11), 20.0);    // a later dip below does not undo the first reach
  EXPECT_FALSE(FirstReach(r, -9).has_value());
  EXPECT_FALSE(FirstReach(RunSeries{}, 0).has_value());
}

}  // namespace
}  // namespace flotilla::tools
