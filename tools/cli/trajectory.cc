#include "tools/cli/trajectory.h"

#include "sim/env.h"

namespace flotilla::tools {

Trajectory RecordEpisode(const sim::ScenarioConfig& cfg, sim::Controller& controller,
                         uint64_t seed) {
  sim::Env env(cfg, seed, 0);
  std::vector<float> obs(static_cast<size_t>(cfg.num_usvs) * env.obs_dim());
  std::vector<float> actions(static_cast<size_t>(cfg.num_usvs) * sim::Env::kActionDim);
  std::vector<float> rewards(cfg.num_usvs);
  Trajectory t;
  env.Reset(obs.data());
  controller.Reset();
  t.frames.push_back(env.state());
  sim::StepResult r;
  do {
    controller.Act(env, obs.data(), actions.data());
    r = env.Step(actions.data(), obs.data(), rewards.data());
    t.frames.push_back(env.state());
    const int step = static_cast<int>(t.frames.size()) - 1;
    if (env.last_info().usv_collisions > 0) t.usv_collision_steps.push_back(step);
    if (env.last_info().obstacle_collisions > 0) t.obstacle_collision_steps.push_back(step);
  } while (!r.done());
  t.success = env.metrics().success;
  return t;
}

}  // namespace flotilla::tools
