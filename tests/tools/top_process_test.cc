// Actors joining and leaving a live run, seen by the learner and by `flotilla top`: real
// processes on the loopback DDS configuration.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"

namespace flotilla {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// Reads JSON lines from p until pred holds for one (returned) or `within` passes (null).
json WaitForLine(Subprocess& p, const std::function<bool(const json&)>& pred,
                 std::chrono::milliseconds within) {
  const auto deadline = Clock::now() + within;
  while (Clock::now() < deadline && !p.at_eof()) {
    auto line = p.ReadLine(std::chrono::milliseconds(100));
    if (!line) continue;
    json j = json::parse(*line, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && pred(j)) return j;
  }
  return nullptr;
}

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
  auto learner = Subprocess::Spawn(
      {std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner", "--config", exp, "--run", run,
       "--run-dir", dir.path() + "/run", "--domain", domain, "--json"},
      true);
  ASSERT_TRUE(learner.ok()) << learner.status().message();
  auto actor = [&](int id) {
    return Subprocess::Spawn({testing::ActorBinary(), "--config", exp, "--run", run, "--actor-id",
                              std::to_string(id), "--domain", domain, "--json"},
                             true);
  };
  auto first = actor(1);
  ASSERT_TRUE(first.ok());
  ASSERT_FALSE(WaitForLine(
                   learner.value(), [](const json& l) { return l.value("updates", 0) > 100; },
                   std::chrono::seconds(60))
                   .is_null());
  auto top = Subprocess::Spawn({testing::FlotillaBinary(), "top", "--run", run, "--domain", domain,
                                "--json", "--interval", "0.2", "--gone-after", "2"},
                               true);
  ASSERT_TRUE(top.ok());

  // A second actor joins: its transitions reach the replay table within 3 s of its start.
  const auto joined = Clock::now();
  auto second = actor(2);
  ASSERT_TRUE(second.ok());
  const json l = WaitForLine(
      learner.value(), [](const json& l) { return ActorTransitions(l, 2) > 0; },
      std::chrono::seconds(10));
  ASSERT_FALSE(l.is_null()) << "the learner never received the joining actor's data";
  const double took = std::chrono::duration<double>(Clock::now() - joined).count();
  EXPECT_LT(took, 3.0) << "the joining actor's data took " << took << " s to arrive";
  const json shown = WaitForLine(
      top.value(),
      [&](const json& j) {
        return j.value("role", "") == "actor" && j.value("actor_id", 0) == 2 &&
               j.value("alive", false) && j.value("pid", 0) == second.value().pid();
      },
      std::chrono::seconds(10));
  EXPECT_FALSE(shown.is_null()) << "flotilla top never showed actor 2 alive with its pid";

  // It leaves: top shows it gone, the learner trains on with the first.
  second.value().Signal(SIGTERM);
  EXPECT_EQ(second.value().Wait(), 0);
  const json gone = WaitForLine(
      top.value(),
      [](const json& j) {
        return j.value("role", "") == "actor" && j.value("actor_id", 0) == 2 &&
               !j.value("alive", true);
      },
      std::chrono::seconds(10));
  EXPECT_FALSE(gone.is_null()) << "flotilla top never showed actor 2 gone";
  // The first actor's status can be late on a loaded box, so wait for a snapshot that has
  // heard it (a condition with a deadline, not the next snapshot).
  const json totals = WaitForLine(
      top.value(),
      [](const json& j) {
        return j.value("role", "") == "totals" && j.value("actors_alive", -1) == 1;
      },
      std::chrono::seconds(10));
  EXPECT_FALSE(totals.is_null()) << "flotilla top never showed the first actor alone alive";
  top.value().Signal(SIGTERM);
  EXPECT_EQ(top.value().Wait(), 0);
  first.value().Signal(SIGTERM);
  EXPECT_EQ(first.value().Wait(), 0);
  learner.value().Signal(SIGTERM);
  learner.value().ReadAll();
  EXPECT_EQ(learner.value().Wait(), 0);
}

}  // namespace
}  // namespace flotilla
