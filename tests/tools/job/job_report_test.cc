#include "tools/job/job_report.h"

#include <gtest/gtest.h>

namespace flotilla::tools {
namespace {

nlohmann::json Line(double success, double ret) {
  return {{"scenario", "paper_2usv"},      {"success_rate", success},
          {"usv_collision_rate", 0.01},    {"obstacle_collision_rate", 0},
          {"obstacle_critical_rate", 0.5}, {"mean_return", ret}};
}

TEST(JobReportTest, SeedRowsThenTheirIqmWithTheWorstSeed) {
  nlohmann::json iqm = {{"scenario", "paper_2usv"}, {"aggregate", "iqm"}};
  for (const char* k : {"success_rate", "usv_collision_rate", "obstacle_collision_rate",
                        "obstacle_critical_rate", "mean_return"}) {
    iqm[std::string(k) + "_iqm"] = 0.9;
    iqm[std::string(k) + "_ci_low"] = 0.8;
    iqm[std::string(k) + "_ci_high"] = 1.0;
  }
  const std::vector<nlohmann::json> lines = {Line(1.0, 30.5), Line(0.8125, 29), iqm};
  const std::vector<std::string> rows =
      EvalRows("MADDPG", {"r-s1 (policy.pb)", "r-s2 (policy.pb)"}, lines, true);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], "| paper_2usv | r-s1 (policy.pb) | 1.000 | 0.010 | 0.000 | 0.500 | 30.500 |");
  EXPECT_EQ(rows[2],
            "| paper_2usv | MADDPG, IQM [95% CI] over 2 seeds (worst seed's success 0.812) | "
            "0.900 [0.800, 1.000] | 0.900 [0.800, 1.000] | 0.900 [0.800, 1.000] | "
            "0.900 [0.800, 1.000] | 0.900 [0.800, 1.000] |");
  EXPECT_EQ(EvalRows("MADDPG", {}, lines, false).size(), 1u);  // the IQM row only
  const SweepValue v = SweepOf(lines, "success_rate");
  EXPECT_DOUBLE_EQ(v.value, 0.9);
  EXPECT_DOUBLE_EQ(v.low, 0.8);
  EXPECT_DOUBLE_EQ(v.worst, 0.8125);
}

TEST(JobReportTest, OneLineIsOneRow) {
  const std::vector<std::string> rows = EvalRows("APF", {}, {Line(0.948, 34.21)}, true);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0], "| paper_2usv | APF | 0.948 | 0.010 | 0.000 | 0.500 | 34.210 |");
  const SweepValue v = SweepOf({Line(0.948, 34.21)}, "success_rate");
  EXPECT_DOUBLE_EQ(v.value, 0.948);
  EXPECT_DOUBLE_EQ(v.worst, 0.948);
  EXPECT_EQ(Fixed3(nlohmann::json()), "-");
}

TEST(JobReportTest, BenchRowsGiveTheMedianEveryRunAndShares) {
  const std::vector<nlohmann::json> runs = {{{"updates_per_s", 300.0}, {"limit", 400.0}},
                                            {{"updates_per_s", 100.0}, {"limit", 400.0}},
                                            {{"updates_per_s", 200.0}, {"limit", 400.0}}};
  EXPECT_EQ(BenchRow("learner", "updates/s", runs, "updates_per_s", ""),
            "| learner | updates/s | 200 | 300, 100, 200 |");
  EXPECT_EQ(BenchRow("learner", "share", runs, "updates_per_s", "limit"),
            "| learner | share | 50 % | 75, 25, 50 |");
  EXPECT_EQ(BenchRow("sim", "steps", {{{"env_steps_per_s", 6.78e6}}}, "env_steps_per_s", ""),
            "| sim | steps | 6.78 M | 6.78 M |");
  EXPECT_EQ(BenchRow("actor", "steps", {{{"env_steps_per_s", 755767.0}}}, "env_steps_per_s", ""),
            "| actor | steps | 0.76 M | 0.76 M |");
  EXPECT_NE(BenchRow("sim", "steps", runs, "missing", "").find("no run reported missing"),
            std::string::npos);
}

}  // namespace
}  // namespace flotilla::tools
