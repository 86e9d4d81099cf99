#include "tools/job/job_spec.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/dds_test_support.h"

namespace flotilla::tools {
namespace {

const std::string kConfigs = std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/";

std::string WriteJob(const testing::TempDir& dir, const std::string& text) {
  const std::string path = dir.path() + "/job.textproto";
  std::ofstream(path) << text;
  return path;
}

TEST(JobSpecTest, EachFillsTheScenarioAndRunNamesInTurn) {
  testing::TempDir dir;
  const std::string path =
      WriteJob(dir,
               "name: \"j\"\nseeds: [4, 5]\n"
               "runs { name: \"k2\" experiment_file: \"" +
                   kConfigs +
                   "experiment_paper_2usv.textproto\" minutes: 1 }\n"
                   "runs { name: \"k3\" experiment_file: \"" +
                   kConfigs +
                   "experiment_paper_3usv.textproto\" minutes: 2 seeds: [9] }\n"
                   "tables { title: \"t\" scenario_files: \"" +
                   kConfigs +
                   "paper_{}usv.textproto\" each: [\"2\", \"3\"]\n"
                   "  controllers { label: \"learned\" run: \"k{}\" }\n"
                   "  controllers { label: \"APF\" apf: true scenario_file: \"" +
                   kConfigs + "paper_{}usv_open.textproto\" } }\n");
  // paper_2usv_open does not exist: the error names the controller's field and its line.
  Result<JobSpec> bad = LoadJob(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find(path +
                                        ":7: tables[0].controllers[1].scenario_file: "
                                        "no such file: " +
                                        kConfigs + "paper_2usv_open.textproto"),
            std::string::npos)
      << bad.status().message();

  std::ofstream(path, std::ios::trunc)
      << "name: \"j\"\nseeds: [4, 5]\n"
      << "runs { name: \"k2\" experiment_file: \"" << kConfigs
      << "experiment_paper_2usv.textproto\" minutes: 1 }\n"
      << "runs { name: \"k3\" experiment_file: \"" << kConfigs
      << "experiment_paper_3usv.textproto\" minutes: 2 seeds: [9] }\n"
      << "tables { title: \"t\" scenario_files: \"" << kConfigs
      << "paper_{}usv.textproto\" each: [\"2\", \"3\"]\n"
      << "  controllers { label: \"learned\" run: \"k{}\" }\n"
      << "  controllers { label: \"APF\" apf: true } }\n";
  Result<JobSpec> j = LoadJob(path, {7});
  ASSERT_TRUE(j.ok()) << j.status().message();
  ASSERT_EQ(j.value().runs.size(), 2u);
  EXPECT_EQ(j.value().runs[0].seeds, std::vector<uint64_t>({7}));  // --seeds replaces the job's
  EXPECT_EQ(j.value().runs[1].seeds, std::vector<uint64_t>({9}));  // a run's own are kept
  ASSERT_EQ(j.value().tables.size(), 1u);
  const std::vector<JobBlockSpec>& blocks = j.value().tables[0].blocks;
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_EQ(blocks[1].each, "3");
  EXPECT_EQ(blocks[1].evals[0].scenario, kConfigs + "paper_3usv.textproto");
  EXPECT_EQ(blocks[1].evals[0].run, "k3");
  EXPECT_EQ(blocks[1].evals[0].policy_file, "policy.pb");
  EXPECT_TRUE(blocks[1].evals[1].run.empty());  // APF
}

TEST(JobSpecTest, BadFieldsAreNamedWithTheirLine) {
  testing::TempDir dir;
  struct Case {
    std::string text, expected;
  };
  const std::string run = "runs { name: \"r\" experiment_file: \"" + kConfigs +
                          "experiment_paper_2usv.textproto\" minutes: 1 seeds: [1] }\n";
  const std::vector<Case> cases = {
      {"name: \"a b\"\n" + run, ":1: name: required: letters"},
      {"name: \"j\"\n" + run + "tables { title: \"t\" scenario_files: \"" + kConfigs +
           "paper_2usv.textproto\"\n controllers { label: \"x\" run: \"nope\" } }\n",
       ":4: tables[0].controllers[0].run: no run named 'nope'"},
      {"name: \"j\"\nruns { name: \"r\" experiment_file: \"missing.textproto\" minutes: 1 }\n",
       ":2: runs[0].experiment_file: no such file: " + dir.path() + "/missing.textproto"},
      {"name: \"j\"\nruns { name: \"r\" experiment_file: \"" + kConfigs +
           "experiment_paper_2usv.textproto\" minutes: 1 }\n",
       "runs[0].seeds: no seeds"},
      {"name: \"j\"\n" + run +
           "curve_plots { out: \"c.svg\" series { label: \"l\" run: \"r\" } }\n",
       ":3: curve_plots[0].out: required: a file name ending in .png"},
      {"name: \"j\"\n" + run + "benches { label: \"b\" args: \"sim\" }\n",
       ":3: benches[0].reports: give at least one field"},
      {"name: \"j\"\nbogus: 1\n", ":2:"},
  };
  for (const Case& c : cases) {
    const std::string path = WriteJob(dir, c.text);
    Result<JobSpec> j = LoadJob(path);
    ASSERT_FALSE(j.ok()) << c.text;
    EXPECT_NE(j.status().message().find(c.expected), std::string::npos)
        << j.status().message() << "\n(expected " << c.expected << ")";
  }
}

TEST(JobSpecTest, EveryShippedJobLoads) {
  int jobs = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(FLOTILLA_SOURCE_DIR) + "/deploy/jobs")) {
    Result<JobSpec> j = LoadJob(entry.path().string());
    EXPECT_TRUE(j.ok()) << entry.path() << ": " << j.status().message();
    ++jobs;
  }
  EXPECT_GE(jobs, 4);
}

}  // namespace
}  // namespace flotilla::tools
