#include "tools/chaos/chaos_schedule.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace flotilla::tools {
namespace {

using K = ChaosEvent::Kind;

TEST(ChaosScheduleTest, KillsActorsEveryTwentyToFortySecondsTheLearnerTwiceAndCutsOnce) {
  ChaosPlan plan;  // 15 minutes, 3 actors, the numbers
  const std::vector<ChaosEvent> events = PlanChaos(plan);
  int learner = 0, cuts = 0, restores = 0;
  double last_actor_kill = 0;
  for (const ChaosEvent& e : events) {
    EXPECT_LE(e.at_s, 0.85 * plan.duration_s);
    switch (e.kind) {
      case K::kKillActor:
        EXPECT_GE(e.actor, 1);
        EXPECT_LE(e.actor, 3);
        EXPECT_GE(e.at_s - last_actor_kill, 20.0);
        EXPECT_LE(e.at_s - last_actor_kill, 40.0);
        last_actor_kill = e.at_s;
        break;
      case K::kKillLearner:
        ++learner;
        break;
      case K::kCutLink:
        ++cuts;
        break;
      case K::kRestoreLink:
        ++restores;
        break;
    }
  }
  EXPECT_EQ(learner, 2);
  EXPECT_EQ(cuts, 1);
  EXPECT_EQ(restores, 1);
  for (size_t i = 1; i < events.size(); ++i) EXPECT_LE(events[i - 1].at_s, events[i].at_s);
}

TEST(ChaosScheduleTest, TheLearnerKillsTakeTheGroupsRanksInTurn) {
  ChaosPlan plan;
  plan.learners = 2;
  plan.learner_kills = 3;
  std::vector<int> ranks;
  for (const ChaosEvent& e : PlanChaos(plan)) {
    if (e.kind == K::kKillLearner) ranks.push_back(e.rank);
  }
  EXPECT_EQ(ranks, (std::vector<int>{0, 1, 0}));
  ChaosEvent kill{100, K::kKillLearner, 0, 1};
  EXPECT_NE(kill.Describe().find("SIGKILL learner rank 1"), std::string::npos) << kill.Describe();
}

TEST(ChaosScheduleTest, TheSameSeedGivesTheSameTimetableAndAnotherSeedAnother) {
  ChaosPlan a, b;
  b.seed = 2;
  const auto x = PlanChaos(a), y = PlanChaos(a), z = PlanChaos(b);
  ASSERT_EQ(x.size(), y.size());
  for (size_t i = 0; i < x.size(); ++i) EXPECT_EQ(x[i].Describe(), y[i].Describe());
  bool differs = x.size() != z.size();
  for (size_t i = 0; !differs && i < x.size(); ++i) differs = x[i].Describe() != z[i].Describe();
  EXPECT_TRUE(differs);
}

TEST(ChaosScheduleTest, TheCutLastsAsLongAsAsked) {
  ChaosPlan plan;
  plan.cut_s = 10;
  double cut = -1, restore = -1;
  for (const ChaosEvent& e : PlanChaos(plan)) {
    if (e.kind == K::kCutLink) cut = e.at_s;
    if (e.kind == K::kRestoreLink) restore = e.at_s;
  }
  EXPECT_DOUBLE_EQ(restore - cut, 10.0);
}

}  // namespace
}  // namespace flotilla::tools
