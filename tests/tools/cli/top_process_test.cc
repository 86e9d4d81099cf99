// Actors joining and leaving a live run, seen by the learner and by `flotilla top`: real
// processes on the loopback DDS configuration.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"
#include "tests/support/json_process.h"

namespace flotilla {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

uint64_t ActorTransitions(const json& learner_line, uint32_t id) {
  for (const json& a : learner_line.value("actors", json::array())) {
    if (a.value("actor_id", 0u) == id) return a.value("transitions", uint64_t{0});
  }
  return 0;
}

TEST(TopProcessTest, AnActorJoiningALiveRunIsTrainedOnAndShownAndOneLeavingIsShownGone) {
  testing::TempDir dir;
  const std::string exp = testing::WriteExperiment(
      dir, "paper_2usv.textproto",
      "envs: 8 max_env_steps_per_s: 2000 exploration { warmup_steps: 500 }");
  const std::string run = testing::UniqueRun("top");
  const std::string domain = std::to_string(testing::TestDomain());
  // Every process's output is read as it comes (testing::JsonProcess): none may block on a
  // full pipe while the test waits on another.
  auto spawn = [](std::vector<std::string> argv) {
    auto p = Subprocess::Spawn(std::move(argv), true);
    return p.ok() ? std::make_unique<testing::JsonProcess>(std::move(p).value()) : nullptr;
  };
  auto learner =
      spawn({std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner", "--config", exp, "--run",
             run, "--run-dir", dir.path() + "/run", "--domain", domain, "--json"});
  ASSERT_TRUE(learner);
  auto actor = [&](int id) {
    return spawn({testing::ActorBinary(), "--config", exp, "--run", run, "--actor-id",
                  std::to_string(id), "--domain", domain, "--json"});
  };
  auto first = actor(1);
  ASSERT_TRUE(first);
  ASSERT_TRUE(learner->WaitFor([](const json& l) { return l.value("updates", 0) > 100; },
                               std::chrono::seconds(60)));
  auto top = spawn({testing::FlotillaBinary(), "top", "--run", run, "--domain", domain, "--json",
                    "--interval", "0.2", "--gone-after", "2"});
  ASSERT_TRUE(top);

  // A second actor joins: its transitions reach the replay table within 3 s of its start.
  const auto joined = Clock::now();
  auto second = actor(2);
  ASSERT_TRUE(second);
  ASSERT_TRUE(learner->WaitFor([](const json& l) { return ActorTransitions(l, 2) > 0; },
                               std::chrono::seconds(10)))
      << "the learner never received the joining actor's data";
  const double took = std::chrono::duration<double>(Clock::now() - joined).count();
  EXPECT_LT(took, 3.0) << "the joining actor's data took " << took << " s to arrive";
  const pid_t second_pid = second->pid();
  EXPECT_TRUE(top->WaitFor(
      [&](const json& j) {
        return j.value("role", "") == "actor" && j.value("actor_id", 0) == 2 &&
               j.value("alive", false) && j.value("pid", 0) == second_pid;
      },
      std::chrono::seconds(10)))
      << "flotilla top never showed actor 2 alive with its pid";

  // It leaves: top shows it gone, the learner trains on with the first.
  second->Signal(SIGTERM);
  EXPECT_EQ(second->Finish(), 0);
  EXPECT_TRUE(top->WaitFor(
      [](const json& j) {
        return j.value("role", "") == "actor" && j.value("actor_id", 0) == 2 &&
               !j.value("alive", true);
      },
      std::chrono::seconds(10)))
      << "flotilla top never showed actor 2 gone";
  // The first actor's status can be late on a loaded box, so wait for a snapshot that has
  // heard it (a condition with a deadline, not the next snapshot).
  EXPECT_TRUE(top->WaitFor(
      [](const json& j) {
        return j.value("role", "") == "totals" && j.value("actors_alive", -1) == 1;
      },
      std::chrono::seconds(10)))
      << "flotilla top never showed the first actor alone alive";
  top->Signal(SIGTERM);
  EXPECT_EQ(top->Finish(), 0);
  first->Signal(SIGTERM);
  EXPECT_EQ(first->Finish(), 0);
  learner->Signal(SIGTERM);
  EXPECT_EQ(learner->Finish(), 0);
}

}  // namespace
}  // namespace flotilla
