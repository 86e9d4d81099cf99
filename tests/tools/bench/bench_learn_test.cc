// `flotilla bench learn` as a user runs it: real `flotilla train` runs (learner and actors
// over loopback DDS) of a small MPE experiment, then the times and returns from their
// metrics.csv.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"

namespace flotilla {
namespace {

// Runs `flotilla args...`; returns its exit code and its standard output.
std::pair<int, std::string> Flotilla(std::vector<std::string> args) {
  args.insert(args.begin(), testing::FlotillaBinary());
  auto p = Subprocess::Spawn(args, /*capture_stdout=*/true);
  EXPECT_TRUE(p.ok()) << p.status().message();
  std::string out = p.value().ReadAll();
  return {p.value().Wait(), out};
}

// MPE simple_spread with 3 agents, small enough to update within seconds, and a metrics row
// every half second so a few seconds make a curve.
std::string WriteSmallMpeExperiment(const testing::TempDir& dir) {
  const std::string path = dir.path() + "/mpe.textproto";
  std::ofstream(path) << "name: \"mpe_small\"\n"
                      << "scenario_file: \"" << FLOTILLA_SOURCE_DIR
                      << "/deploy/configs/mpe_simple_spread.textproto\"\n"
                      << "actor { envs: 8 max_env_steps_per_s: 4000 status_period_s: 0.25 "
                      << "exploration { warmup_steps: 200 } }\n"
                      << "policy { hidden: 16 }\n"
                      << "learner { min_size_to_sample: 300 trainer { batch_size: 32 } "
                      << "eval_every: 100000 metrics_period_s: 0.5 }\n";
  return path;
}

TEST(BenchLearnTest, TimesEachReturnOverTheSeedsAndDoesNotTrainAFinishedSeedAgain) {
  testing::TempDir dir;
  const std::string exp = WriteSmallMpeExperiment(dir);
  const std::string out = dir.path() + "/out";
  const std::vector<std::string> args = {
      "bench", "learn",          "--config",      exp,     "--seeds", "1",     "2", "--minutes",
      "0.1",   "--returns=-1e6", "--returns=1e6", "--out", out,       "--json"};
  auto [code, text] = Flotilla(args);
  ASSERT_EQ(code, 0) << text;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  ASSERT_TRUE(j.is_object()) << text;
  ASSERT_EQ(j["per_seed"].size(), 2u) << text;
  for (const auto& s : j["per_seed"]) {
    EXPECT_GT(s["wall_s"].get<double>(), 0) << text;
    EXPECT_TRUE(s["time_to_s"][0].is_number()) << "every return is above -1e6: " << text;
    EXPECT_TRUE(s["time_to_s"][1].is_null()) << "no return is above 1e6: " << text;
  }
  EXPECT_EQ(j["time_to_return_s"][0]["reached"], 2) << text;
  EXPECT_EQ(j["time_to_return_s"][1]["reached"], 0) << text;
  const double iqm = j["final_return"]["iqm"].get<double>();
  EXPECT_LE(j["final_return"]["ci_low"].get<double>(), iqm) << text;
  EXPECT_GE(j["final_return"]["ci_high"].get<double>(), iqm) << text;
  EXPECT_NE(j.value("reference", "").find("Python MADDPG"), std::string::npos) << text;
  EXPECT_TRUE(std::filesystem::exists(out + "/seed-2/metrics.csv"));
  // Again on the same folder: the finished seeds are read, not trained, and give the same.
  auto [again_code, again] = Flotilla(args);
  ASSERT_EQ(again_code, 0) << again;
  EXPECT_EQ(nlohmann::json::parse(again, nullptr, false)["final_return"], j["final_return"]);
}

TEST(BenchLearnTest, AMissingExperimentIsRefusedBeforeAnyTraining) {
  testing::TempDir dir;
  auto [code, text] = Flotilla({"bench", "learn", "--config", dir.path() + "/missing.textproto",
                                "--out", dir.path() + "/out"});
  EXPECT_NE(code, 0) << text;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/out/seed-1"));
}

}  // namespace
}  // namespace flotilla
