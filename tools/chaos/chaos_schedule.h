#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace flotilla::tools {

// One thing the soak does to the running system, `at_s` seconds after the start.
struct ChaosEvent {
  enum class Kind { kKillActor, kKillLearner, kCutLink, kRestoreLink };
  double at_s = 0;
  Kind kind = Kind::kKillActor;
  int actor = 0;  // kKillActor: which (1..actors)
  int rank = 0;   // kKillLearner: which learner of the group (0 with one learner)
  std::string Describe() const;
};

struct ChaosPlan {
  double duration_s = 900;
  int actors = 3;
  double actor_kill_min_s = 20, actor_kill_max_s = 40;  // between actor kills
  int learner_kills = 2;
  int learners = 1;   // the learner group's size: kill k hits rank k mod learners
  double cut_s = 10;  // one link cut of this length (0: none)
  uint64_t seed = 1;
};

// The soak's timetable, drawn from plan.seed: a random actor killed every
// [actor_kill_min_s, actor_kill_max_s] seconds, the learner killed learner_kills times spread
// over the middle of the run, one cut of cut_s seconds half-way; nothing in the last 15 %,
// so the run ends trained and measured. Sorted by time.
std::vector<ChaosEvent> PlanChaos(const ChaosPlan& plan);

}  // namespace flotilla::tools
