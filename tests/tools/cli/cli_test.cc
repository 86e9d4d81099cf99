// Runs the real `flotilla` binary as a user would and checks exit codes and output.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "policy/policy_file.h"
#include "policy/random_policy.h"
#include "tests/support/json_support.h"

namespace {

struct RunResult {
  int exit_code;
  std::string out;  // stdout and stderr together
};

// Runs build/bin/<binary> with args, stderr into stdout.
RunResult Run(const std::string& binary, const std::string& args) {
  const std::string cmd =
      std::string(FLOTILLA_BINARY_DIR) + "/bin/" + binary + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  RunResult r{-1, ""};
  if (p == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

RunResult Flotilla(const std::string& args) { return Run("flotilla", args); }
RunResult Learner(const std::string& args) { return Run("flotilla-learner", args); }

std::string Config(const std::string& name) {
  return std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/" + name;
}

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/flotilla_cli_XXXXXX";
    path_ = mkdtemp(tmpl);
  }
  ~TempDir() { std::system(("rm -rf '" + path_ + "'").c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

TEST(CliTest, EvalPrintsEveryMetricAsJson) {
  const RunResult r = Flotilla("eval --controller apf --config " + Config("paper_2usv.textproto") +
                               " --episodes 20 --seed 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* key :
       {"success_rate", "usv_collision_rate", "obstacle_collision_rate", "threat_rate",
        "disconnect_rate", "mean_return", "mean_steps", "mean_path_length"}) {
    EXPECT_NE(r.out.find(std::string("\"") + key + "\":"), std::string::npos) << key << r.out;
  }
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
}

TEST(CliTest, SameSeedGivesTheSameEvaluation) {
  const std::string args = "eval --controller random --config " + Config("paper_3usv.textproto") +
                           " --episodes 10 --seed 4 --json";
  EXPECT_EQ(Flotilla(args).out, Flotilla(args).out);
}

TEST(CliTest, ABadConfigExitsTwoWithFileLineAndField) {
  TempDir dir;
  const std::string path = dir.path() + "/bad.textproto";
  std::ofstream(path) << "num_usvs: 2\nusv_size: 0\n";
  const RunResult r = Flotilla("eval --config " + path + " --episodes 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(path + ":2: usv_size: must be a finite number > 0"), std::string::npos)
      << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

TEST(CliTest, AMissingConfigOrUnknownControllerExitsTwo) {
  EXPECT_EQ(Flotilla("eval --config /no/such.textproto").exit_code, 2);
  const RunResult r =
      Flotilla("eval --controller magic --config " + Config("paper_2usv.textproto"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--controller"), std::string::npos) << r.out;
  EXPECT_EQ(Flotilla("eval --episodes 3").exit_code, 2);  // --config is required
}

// A scenario whose actions are corrections to APF's would run APF twice under --controller
// apf: refused, naming the field; a random controller on it runs.
TEST(CliTest, ApfIsRefusedOnAScenarioThatAddsApfToTheActions) {
  const std::string residual = Config("any_fleet_residual/paper_4usv.textproto");
  const RunResult apf = Flotilla("eval --controller apf --episodes 2 --config " + residual);
  EXPECT_EQ(apf.exit_code, 2) << apf.out;
  EXPECT_NE(apf.out.find("action_base: APF"), std::string::npos) << apf.out;
  EXPECT_EQ(Flotilla("eval --controller random --episodes 2 --config " + residual).exit_code, 0);
}

TEST(CliTest, AValidationScenarioIsEvaluatedOnlyWhenItIsObservedAsTheTrainingOneIs) {
  TempDir dir;
  const std::string exp = dir.path() + "/exp.textproto";
  auto write = [&](const std::string& validation) {
    std::ofstream(exp) << "scenario_file: \"" << Config("any_fleet/train_mix.textproto")
                       << "\"\npolicy { shared: true attention: 16 }\n"
                       << "learner { validation_scenario_file: \"" << validation << "\" }\n";
  };
  write(Config("any_fleet/corner_8usv.textproto"));
  RunResult r = Learner("--config " + exp + " --run v --run-dir " + dir.path() + "/run --dry-run");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("validation scenario any_fleet_corner_8usv"), std::string::npos) << r.out;
  // A curriculum stage (another --scenario) evaluates on its own scenario.
  r = Learner("--config " + exp + " --run v --run-dir " + dir.path() +
              "/run --dry-run --scenario " + Config("any_fleet/paper_4usv.textproto"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.find("validation"), std::string::npos) << r.out;
  // Observed with other slots: refused, naming the field and the fix.
  write(Config("fleet_size/slots_8usv.textproto"));
  r = Learner("--config " + exp + " --run v --run-dir " + dir.path() + "/run --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("learner.validation_scenario_file:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("observe it the same way"), std::string::npos) << r.out;
  write(dir.path() + "/missing.textproto");
  r = Learner("--config " + exp + " --run v --run-dir " + dir.path() + "/run --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("missing.textproto"), std::string::npos) << r.out;
}

TEST(CliTest, HelpExitsZero) {
  for (const char* args : {"--help", "eval --help", "render --help", "bench sim --help"}) {
    const RunResult r = Flotilla(args);
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_NE(r.out.find("--"), std::string::npos) << args;
  }
}

TEST(CliTest, RenderWritesAPng) {
  TempDir dir;
  const std::string out = dir.path() + "/traj.png";
  const RunResult r = Flotilla("render --controller apf --config " +
                               Config("paper_4usv.textproto") + " --seed 2 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream png(out, std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  const RunResult bad =
      Flotilla("render --config " + Config("paper_2usv.textproto") + " --out /no/such/dir/x.png");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.out.find("/no/such/dir/x.png"), std::string::npos) << bad.out;
}

TEST(CliTest, EvalRefusesAPolicyForAnotherScenario) {
  TempDir dir;
  const std::string path = dir.path() + "/policy.pb";
  // A 3-agent policy cannot drive the 2-USV scenario.
  ASSERT_TRUE(flotilla::policy::SavePolicy(path,
                                           flotilla::policy::RandomPolicy({{3, 13, 2}, {8}}, 1),
                                           {1, "other", "LOCAL", 3})
                  .ok());
  const RunResult r =
      Flotilla("eval --policy " + path + " --config " + Config("paper_2usv.textproto"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("does not fit scenario 'paper_2usv'"), std::string::npos) << r.out;
  const RunResult ok = Flotilla("eval --policy " + path + " --config " +
                                Config("paper_3usv.textproto") + " --episodes 1");
  EXPECT_NE(ok.exit_code, 0);  // right K, wrong observation size (paper_3usv has obstacles)
}

TEST(CliTest, EvalRunsOneSharedPolicyInFleetsOfDifferentSize) {
  TempDir dir;
  const std::string path = dir.path() + "/policy.pb";
  // One network (policy.shared) for the fleet-size layout: 43 values per USV for any K.
  ASSERT_TRUE(flotilla::policy::SavePolicy(
                  path, flotilla::policy::RandomPolicy({{4, 43, 2}, {16}, /*shared=*/true}, 1),
                  {1, "mixed_2_4usv", "SLOTS", 4})
                  .ok());
  for (const char* scenario : {"fleet_size/slots_2usv.textproto", "fleet_size/slots_8usv.textproto",
                               "fleet_size/mixed_2_4usv.textproto"}) {
    const RunResult r = Flotilla("eval --policy " + path + " --config " + Config(scenario) +
                                 " --episodes 3 --json");
    ASSERT_EQ(r.exit_code, 0) << scenario << ": " << r.out;
    EXPECT_NE(r.out.find("\"success_rate\""), std::string::npos) << r.out;
  }
  // paper_2usv observes LOCAL: another layout, refused.
  const RunResult local =
      Flotilla("eval --policy " + path + " --config " + Config("paper_2usv.textproto"));
  EXPECT_EQ(local.exit_code, 2);
  EXPECT_NE(local.out.find("policy for any number of agents with SLOTS observation size 43"),
            std::string::npos)
      << local.out;
}

// Several policies (one per training seed) on the same episodes: a line each, then their
// interquartile mean and 95% bootstrap interval; each policy's line is what evaluating it
// alone prints.
TEST(CliTest, EvalOfSeveralPoliciesAddsTheirIqmAndConfidenceInterval) {
  TempDir dir;
  std::vector<std::string> paths;
  for (uint64_t seed : {1, 2, 3}) {
    paths.push_back(dir.path() + "/policy" + std::to_string(seed) + ".pb");
    ASSERT_TRUE(flotilla::policy::SavePolicy(
                    paths.back(), flotilla::policy::RandomPolicy({{2, 13, 2}, {8}}, seed),
                    {1, "paper_2usv", "LOCAL", 2})
                    .ok());
  }
  const std::string common =
      " --config " + Config("paper_2usv.textproto") + " --episodes 20 --json";
  const RunResult r =
      Flotilla("eval --policy " + paths[0] + " " + paths[1] + " --policy " + paths[2] + common);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::vector<std::string> lines;
  size_t start = 0;
  for (size_t nl; (nl = r.out.find('\n', start)) != std::string::npos; start = nl + 1) {
    lines.push_back(r.out.substr(start, nl - start));
  }
  ASSERT_EQ(lines.size(), 4u) << r.out;
  std::vector<double> returns;
  for (int i = 0; i < 3; ++i) {
    const RunResult alone = Flotilla("eval --policy " + paths[i] + common);
    EXPECT_EQ(alone.out, lines[i] + "\n");
    returns.push_back(flotilla::testing::JsonField(lines[i], "mean_return"));
  }
  const std::string& agg = lines[3];
  EXPECT_NE(agg.find("\"aggregate\":\"iqm\""), std::string::npos) << agg;
  EXPECT_EQ(flotilla::testing::JsonField(agg, "policies"), 3);
  // With 3 values the interquartile mean is the mean (nothing to trim).
  EXPECT_NEAR(flotilla::testing::JsonField(agg, "mean_return_iqm"),
              (returns[0] + returns[1] + returns[2]) / 3, 1e-9);
  const double low = flotilla::testing::JsonField(agg, "mean_return_ci_low");
  const double high = flotilla::testing::JsonField(agg, "mean_return_ci_high");
  EXPECT_LE(low, flotilla::testing::JsonField(agg, "mean_return_iqm"));
  EXPECT_GE(high, flotilla::testing::JsonField(agg, "mean_return_iqm"));
  EXPECT_GE(low, std::min({returns[0], returns[1], returns[2]}));
  EXPECT_LE(high, std::max({returns[0], returns[1], returns[2]}));
}

TEST(CliTest, PlotDrawsAPngWithItsDataAndScriptBesideIt) {
  TempDir dir;
  for (const char* run : {"a", "b"}) {
    const std::string run_dir = dir.path() + "/" + run;
    ASSERT_EQ(std::system(("mkdir -p '" + run_dir + "'").c_str()), 0);
    std::ofstream(run_dir + "/metrics.csv") << "wall_s,updates,eval_success_rate,actor_episodes\n"
                                            << "1,100,0.1,10\n2,200,0.5,20\n3,300,0.9,30\n";
  }
  const std::string out = dir.path() + "/fig.png";
  const RunResult r = Flotilla("plot --curve 'MADDPG=" + dir.path() + "/a," + dir.path() +
                               "/b' --curve 'one=" + dir.path() + "/a' --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream png(out, std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::ifstream tsv(dir.path() + "/fig.tsv");
  std::string first;
  std::getline(tsv, first);
  EXPECT_NE(first.find("MADDPG: mean of 2 run(s) of eval_success_rate"), std::string::npos)
      << first;
  const RunResult bad = Flotilla("plot --curve 'x=" + dir.path() + "/none' --out " + out);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("/none/metrics.csv"), std::string::npos) << bad.out;
}

TEST(CliTest, BenchSimReportsEnvStepsPerSecond) {
  const RunResult r = Flotilla("bench sim --config " + Config("mpe_simple_spread.textproto") +
                               " --envs 8 --seconds 0.1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const size_t at = r.out.find("\"env_steps_per_s\":");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GT(std::atof(r.out.c_str() + at + 18), 0.0);
}

}  // namespace
