#include "sim/trajectory.h"

namespace flotilla::sim {

void Trajectory::Add(const Env& env) {
  frames.push_back(env.state());
  const int step = static_cast<int>(frames.size()) - 1;
  if (step > 0) {
    if (env.last_info().usv_collisions > 0) usv_collision_steps.push_back(step);
    if (env.last_info().obstacle_collisions > 0) obstacle_collision_steps.push_back(step);
  }
  success = env.metrics().success;
}

Trajectory RecordEpisode(const ScenarioConfig& cfg, Controller& controller, uint64_t seed) {
  Env env(cfg, seed, 0);
  std::vector<float> obs(static_cast<size_t>(cfg.num_usvs) * env.obs_dim());
  std::vector<float> actions(static_cast<size_t>(cfg.num_usvs) * Env::kActionDim);
  std::vector<float> rewards(cfg.num_usvs);
  Trajectory t;
  env.Reset(obs.data());
  controller.Reset();
  t.Add(env);
  StepResult r;
  do {
    controller.Act(env, obs.data(), actions.data());
    r = env.Step(actions.data(), obs.data(), rewards.data());
    t.Add(env);
  } while (!r.done());
  return t;
}

}  // namespace flotilla::sim
