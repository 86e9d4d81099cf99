// `flotilla job` end to end: a real job of two short training runs (real learner and actor
// processes on loopback), its evaluations beside APF, a benchmark and every kind of figure;
// then the same command again, which must redo nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"

namespace flotilla {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Ran {
  int code;
  std::string out;
};

// Runs `flotilla job ARGS`, its stderr (the progress lines) into stdout.
Ran Job(const std::vector<std::string>& args) {
  std::string command = testing::FlotillaBinary() + " job";
  for (const std::string& a : args) command += " '" + a + "'";
  auto p = Subprocess::Spawn({"/bin/sh", "-c", command + " 2>&1"}, /*capture_stdout=*/true);
  if (!p.ok()) return {-1, p.status().message()};
  std::string out = p.value().ReadAll();
  return {p.value().Wait(), out};
}

TEST(JobCommandTest, RunsEvaluatesWritesAndARerunRedoesNothing) {
  testing::TempDir dir;
  const std::string configs = std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/";
  // A small network and frequent metrics rows, on top of the shipped experiment.
  std::ofstream(dir.path() + "/experiment.textproto")
      << "base_file: \"" << configs << "experiment_paper_2usv.textproto\"\n"
      << "name: \"jobtest\"\nactor { envs: 4 exploration { warmup_steps: 200 } }\n"
      << "policy { hidden: 16 hidden: 16 }\n"
      << "learner { min_size_to_sample: 200 trainer { batch_size: 32 } eval_every: 50 "
      << "eval_episodes: 5 metrics_period_s: 0.5 }\n";
  const std::string scenario = configs + "paper_2usv.textproto";
  const std::string job = dir.path() + "/job.textproto";
  std::ofstream(job) << "name: \"jobtest\"\nseeds: [1, 2]\nepisodes: 20\n"
                     << "runs { name: \"tiny\" experiment_file: \"experiment.textproto\" "
                     << "minutes: 0.15 actors: 1 }\n"
                     << "tables { title: \"Two USVs\" scenario_files: \"" << configs
                     << "paper_{}usv.textproto\" each: [\"2\"]\n"
                     << "  controllers { label: \"learned\" run: \"tiny\" }\n"
                     << "  controllers { label: \"APF\" apf: true } }\n"
                     << "sweep_plots { out: \"sweep.png\" table: \"Two USVs\" xlabel: \"K\" }\n"
                     << "curve_plots { out: \"curve.png\" x: \"wall_s\" y: \"updates\" "
                     << "series { label: \"tiny\" run: \"tiny\" } }\n"
                     << "renders { out: \"traj.png\" run: \"tiny\" scenario_file: \"" << scenario
                     << "\" }\n"
                     << "benches { label: \"sim\" args: [\"sim\", \"--config\", \"" << scenario
                     << "\", \"--envs\", \"8\", \"--seconds\", \"0.2\"] runs: 2 "
                     << "reports { field: \"env_steps_per_s\" } }\n";
  const std::string out = dir.path() + "/out";

  const Ran first = Job({job, "--out", out});
  ASSERT_EQ(first.code, 0) << first.out;
  EXPECT_NE(first.out.find("[job jobtest] 1/5 train tiny-s1"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("left"), std::string::npos) << first.out;
  for (const char* f : {"runs/tiny-s1/done", "runs/tiny-s2/done", "runs/tiny-s1/policy.pb",
                        "runs/tiny-s2/train.log", "results.md", "results.json", "sweep.png",
                        "curve.png", "traj.png"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f << "\n" << first.out;
  }
  EXPECT_FALSE(fs::exists(out + "/runs/tiny-s1/checkpoint"));  // removed when the run ended
  const std::string md = Read(out + "/results.md");
  EXPECT_NE(md.find("## Two USVs"), std::string::npos) << md;
  EXPECT_NE(md.find("| paper_2usv | tiny-s1 (policy.pb) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| paper_2usv | learned, IQM [95% CI] over 2 seeds"), std::string::npos) << md;
  EXPECT_NE(md.find("| paper_2usv | APF |"), std::string::npos) << md;
  EXPECT_NE(md.find("| sim | env_steps_per_s |"), std::string::npos) << md;
  const nlohmann::json results = nlohmann::json::parse(Read(out + "/results.json"));
  ASSERT_EQ(results["tables"][0]["rows"].size(), 2u);
  // Two seeds' lines and their aggregate; APF's one line.
  EXPECT_EQ(results["tables"][0]["rows"][0]["evaluations"].size(), 3u);
  EXPECT_EQ(results["tables"][0]["rows"][1]["evaluations"][0]["episodes"], 20);
  EXPECT_EQ(results["benches"][0]["runs"].size(), 2u);

  // Everything is finished: the plan says so, and a rerun trains and evaluates nothing.
  const Ran plan = Job({job, "--out", out, "--dry-run"});
  ASSERT_EQ(plan.code, 0) << plan.out;
  EXPECT_EQ(plan.out.find("to do"), std::string::npos) << plan.out;
  EXPECT_NE(plan.out.find("5/5 done   bench sim"), std::string::npos) << plan.out;
  const fs::file_time_type trained = fs::last_write_time(out + "/runs/tiny-s1/train.log");
  const Ran again = Job({job, "--out", out});
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_EQ(again.out.find(" train "), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find(" eval "), std::string::npos) << again.out;
  EXPECT_EQ(fs::last_write_time(out + "/runs/tiny-s1/train.log"), trained);
  EXPECT_EQ(Read(out + "/results.md"), md);

  // A removed evaluation is the only thing done again.
  for (const auto& e : fs::directory_iterator(out + "/eval")) {
    if (e.path().filename().string().find("APF") != std::string::npos) fs::remove(e.path());
  }
  const Ran third = Job({job, "--out", out});
  ASSERT_EQ(third.code, 0) << third.out;
  EXPECT_NE(third.out.find("4/5 eval APF on paper_2usv"), std::string::npos) << third.out;
  EXPECT_EQ(third.out.find(" train "), std::string::npos) << third.out;
}

TEST(JobCommandTest, ABadJobFileIsOneLineAndExit2) {
  testing::TempDir dir;
  const std::string job = dir.path() + "/job.textproto";
  std::ofstream(job) << "name: \"j\"\nruns { name: \"r\" experiment_file: \"none.textproto\" "
                        "minutes: 1 seeds: [1] }\n";
  const Ran r = Job({job, "--dry-run"});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("flotilla: error: " + job + ":2: runs[0].experiment_file: no such file"),
            std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace flotilla
