#include "tools/chaos/chaos_schedule.h"

#include <algorithm>
#include <cstdio>
#include <random>

namespace flotilla::tools {

std::string ChaosEvent::Describe() const {
  char buf[96];
  switch (kind) {
    case Kind::kKillActor:
      std::snprintf(buf, sizeof(buf), "%7.1fs  SIGKILL actor %d", at_s, actor);
      break;
    case Kind::kKillLearner:
      if (rank == 0) {
        std::snprintf(buf, sizeof(buf), "%7.1fs  SIGKILL the learner", at_s);
      } else {
        std::snprintf(buf, sizeof(buf), "%7.1fs  SIGKILL learner rank %d", at_s, rank);
      }
      break;
    case Kind::kCutLink:
      std::snprintf(buf, sizeof(buf), "%7.1fs  cut the link of the actor host", at_s);
      break;
    case Kind::kRestoreLink:
      std::snprintf(buf, sizeof(buf), "%7.1fs  restore the link", at_s);
      break;
  }
  return buf;
}

std::vector<ChaosEvent> PlanChaos(const ChaosPlan& plan) {
  std::mt19937_64 rng(plan.seed);
  std::uniform_real_distribution<double> gap(plan.actor_kill_min_s, plan.actor_kill_max_s);
  std::uniform_int_distribution<int> which(1, plan.actors);
  const double last = 0.85 * plan.duration_s;
  std::vector<ChaosEvent> out;
  for (double t = gap(rng); t < last; t += gap(rng)) {
    out.push_back({t, ChaosEvent::Kind::kKillActor, which(rng)});
  }
  // The learner kills between 25 % and 75 % of the run, evenly spaced, taking the group's
  // ranks in turn.
  for (int k = 0; k < plan.learner_kills; ++k) {
    const double t = plan.duration_s * (0.25 + 0.5 * (k + 0.5) / plan.learner_kills);
    out.push_back({t, ChaosEvent::Kind::kKillLearner, 0, k % std::max(plan.learners, 1)});
  }
  if (plan.cut_s > 0) {
    const double t = plan.duration_s * 0.5 - plan.cut_s / 2;
    out.push_back({t, ChaosEvent::Kind::kCutLink, 0});
    out.push_back({t + plan.cut_s, ChaosEvent::Kind::kRestoreLink, 0});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const ChaosEvent& a, const ChaosEvent& b) { return a.at_s < b.at_s; });
  return out;
}

}  // namespace flotilla::tools
