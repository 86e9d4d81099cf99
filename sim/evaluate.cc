#include "sim/evaluate.h"

#include <algorithm>
#include <memory>
#include <vector>

namespace flotilla::sim {

std::vector<std::pair<std::string, double>> SummaryFields(const EvalSummary& s) {
  std::vector<std::pair<std::string, double>> f = {
      {"success_rate", s.success_rate},
      {"usv_collision_rate", s.usv_collision_rate},
      {"obstacle_collision_rate", s.obstacle_collision_rate},
      {"threat_rate", s.threat_rate},
      {"obstacle_critical_rate", s.obstacle_critical_rate},
      {"disconnect_rate", s.disconnect_rate},
      {"mean_return", s.mean_return},
      {"mean_steps", s.mean_steps},
      {"mean_path_length", s.mean_path_length}};
  for (int c = 0; c < kNumRewardComponents; ++c) {
    f.emplace_back(std::string("return_") + kRewardComponentNames[c], s.component_return[c]);
  }
  return f;
}

EvalSummary Evaluate(const ScenarioConfig& cfg, Controller& controller, int episodes, uint64_t seed,
                     const std::function<void(int)>& on_episode) {
  // One env per member of a mix, each seeded (seed, 0): member m's j-th episode here is its
  // j-th episode when evaluated alone.
  std::vector<std::unique_ptr<Env>> envs;
  for (size_t m = 0; m < std::max<size_t>(1, cfg.mix.size()); ++m) {
    envs.push_back(std::make_unique<Env>(cfg.Member(m), seed, 0));
  }
  std::vector<float> obs(static_cast<size_t>(kMaxUsvs) * envs[0]->obs_dim());
  std::vector<float> actions(static_cast<size_t>(kMaxUsvs) * Env::kActionDim);
  std::vector<float> rewards(kMaxUsvs);
  EvalSummary s;
  s.episodes = episodes;
  for (int ep = 0; ep < episodes; ++ep) {
    Env& env = *envs[static_cast<size_t>(ep) % envs.size()];
    const int k = env.num_usvs();
    env.Reset(obs.data());
    controller.Reset();
    StepResult r;
    do {
      controller.Act(env, obs.data(), actions.data());
      r = env.Step(actions.data(), obs.data(), rewards.data());
    } while (!r.done());
    const EpisodeMetrics& m = env.metrics();
    s.success_rate += m.success ? 1 : 0;
    s.usv_collision_rate += m.usv_collisions > 0 ? 1 : 0;
    s.obstacle_collision_rate += m.obstacle_collisions > 0 ? 1 : 0;
    s.threat_rate += m.threat_intrusions > 0 ? 1 : 0;
    s.obstacle_critical_rate += m.obstacle_threat_intrusions + m.obstacle_collisions > 0 ? 1 : 0;
    s.disconnect_rate += m.disconnected_steps > 0 ? 1 : 0;
    s.mean_steps += m.steps;
    double ret = 0, path = 0;
    for (int i = 0; i < k; ++i) {
      ret += m.usv_return[i];
      path += m.path_length[i];
    }
    s.mean_return += ret / k;
    s.mean_path_length += path / k;
    for (int c = 0; c < kNumRewardComponents; ++c)
      s.component_return[c] += m.component_return[c] / k;
    if (on_episode) on_episode(ep + 1);
  }
  if (episodes > 0) {
    for (double* v : {&s.success_rate, &s.usv_collision_rate, &s.obstacle_collision_rate,
                      &s.threat_rate, &s.obstacle_critical_rate, &s.disconnect_rate, &s.mean_return,
                      &s.mean_steps, &s.mean_path_length}) {
      *v /= episodes;
    }
    for (double& v : s.component_return) v /= episodes;
  }
  return s;
}

}  // namespace flotilla::sim
