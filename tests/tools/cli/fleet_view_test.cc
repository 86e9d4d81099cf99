#include "tools/cli/fleet_view.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>

namespace flotilla::tools {
namespace {

using Clock = FleetView::Clock;
using std::chrono::seconds;

flotilla_msg_ActorStatus ActorSample(uint32_t id, uint64_t version) {
  flotilla_msg_ActorStatus s;
  std::memset(&s, 0, sizeof(s));
  s.run = const_cast<char*>("r");
  s.host = const_cast<char*>("host-b");
  s.pid = 4242;
  s.actor_id = id;
  s.env_steps_per_s = 1000;
  s.transitions_sent = 5000;
  s.transitions_queued = 7;
  s.policy_version = version;
  return s;
}

flotilla_msg_LearnerStatus LearnerSample(uint64_t version) {
  flotilla_msg_LearnerStatus s;
  std::memset(&s, 0, sizeof(s));
  s.run = const_cast<char*>("r");
  s.host = const_cast<char*>("host-a");
  s.pid = 77;
  s.policy_version = version;
  s.updates = version;
  s.eval_success_rate = -1;
  s.samples_per_insert = 8;
  return s;
}

TEST(FleetViewTest, ShowsEveryProcessWithItsLagAndTotals) {
  FleetView view(seconds(3));
  const Clock::time_point t0{};
  flotilla_msg_LearnerStatus pacing = LearnerSample(120);
  pacing.actor_pace = 2500;
  view.Observe(pacing, t0);
  flotilla_msg_ActorStatus paced = ActorSample(1, 100);
  paced.learner_pace = 2500;
  view.Observe(paced, t0);
  view.Observe(ActorSample(2, 120), t0);
  const std::vector<std::string> lines = view.JsonLines(t0 + seconds(1));
  ASSERT_EQ(lines.size(), 4u);
  const auto learner = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(learner["role"], "learner");
  EXPECT_EQ(learner["host"], "host-a");
  EXPECT_EQ(learner["pid"], 77);
  EXPECT_EQ(learner["actor_pace"], 2500.0);
  const auto a1 = nlohmann::json::parse(lines[1]);
  EXPECT_EQ(a1["host"], "host-b");
  EXPECT_EQ(a1["policy_lag"], 20);
  EXPECT_EQ(a1["alive"], true);
  EXPECT_EQ(a1["learner_pace"], 2500.0);
  EXPECT_EQ(nlohmann::json::parse(lines[2])["policy_lag"], 0);
  const auto totals = nlohmann::json::parse(lines[3]);
  EXPECT_EQ(totals["actors_alive"], 2);
  EXPECT_EQ(totals["env_steps_per_s"], 2000.0);
  EXPECT_EQ(totals["transitions_sent"], 10000u);
  const std::string table = view.Table(t0 + seconds(1));
  EXPECT_NE(table.find("host-b"), std::string::npos) << table;
  EXPECT_NE(table.find("4242"), std::string::npos);
  EXPECT_NE(table.find("2 of 2 actor(s) alive"), std::string::npos) << table;
  EXPECT_NE(table.find("paces actors to 2500/s each"), std::string::npos) << table;
  EXPECT_NE(table.find("paced to 2500/s"), std::string::npos) << table;
}

TEST(FleetViewTest, EveryRankOfALearnerGroupHasItsOwnRow) {
  FleetView view(seconds(3));
  const Clock::time_point t0{};
  for (uint32_t rank : {0u, 1u}) {
    flotilla_msg_LearnerStatus s = LearnerSample(50);
    s.pid = static_cast<int32_t>(100 + rank);
    s.rank = rank;
    s.world_size = 2;
    view.Observe(s, t0);
  }
  const std::vector<std::string> lines = view.JsonLines(t0 + seconds(1));
  ASSERT_EQ(lines.size(), 3u);  // two learners and the totals
  EXPECT_EQ(nlohmann::json::parse(lines[0])["rank"], 0);
  EXPECT_EQ(nlohmann::json::parse(lines[1])["rank"], 1);
  EXPECT_EQ(nlohmann::json::parse(lines[1])["world_size"], 2);
  const std::string table = view.Table(t0 + seconds(1));
  EXPECT_NE(table.find("rank 1 of 2"), std::string::npos) << table;
  EXPECT_NE(table.find("2 learner(s)"), std::string::npos) << table;
}

TEST(FleetViewTest, AProcessNotHeardFromIsShownGoneWithItsLastFigures) {
  FleetView view(seconds(3));
  const Clock::time_point t0{};
  view.Observe(ActorSample(1, 100), t0);
  view.Observe(ActorSample(2, 100), t0 + seconds(4));
  const auto now = t0 + seconds(5);
  EXPECT_EQ(view.actors_alive(now), 1);
  const auto a1 = nlohmann::json::parse(view.JsonLines(now)[0]);
  EXPECT_EQ(a1["alive"], false);
  EXPECT_EQ(a1["last_seen_s"], 5.0);
  EXPECT_EQ(a1["transitions_sent"], 5000u);
  EXPECT_NE(view.Table(now).find("gone 5s"), std::string::npos) << view.Table(now);
}

}  // namespace
}  // namespace flotilla::tools
