#include "sim/env_spec.h"

#include "sim/env.h"
#include "sim/observation.h"

namespace flotilla::sim {

EnvSpec MakeEnvSpec(const ScenarioConfig& cfg) {
  return {cfg.agent_rows(), ObservationWriter::Dim(cfg), Env::kActionDim};
}

EntityLayout MakeEntityLayout(const ScenarioConfig& cfg) {
  EntityLayout layout;
  if (cfg.observation != ScenarioConfig::Observation::kSlots) return layout;
  // The SLOTS row (sim/observation.h): 7 own features, then M targets of 3, O obstacles of 6
  // and M USVs of 6 floats, each ending in its mask.
  const uint32_t m = static_cast<uint32_t>(cfg.observed_neighbours);
  const uint32_t o = static_cast<uint32_t>(cfg.observed_obstacles);
  layout.self_dim = 7;
  layout.groups.push_back({7, m, 3});
  if (o > 0) layout.groups.push_back({7 + 3 * m, o, 6});
  layout.groups.push_back({7 + 3 * m + 6 * o, m, 6});
  return layout;
}

}  // namespace flotilla::sim
