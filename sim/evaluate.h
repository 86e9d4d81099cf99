#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "sim/controller.h"
#include "sim/scenario.h"
#include "sim/step_info.h"

namespace flotilla::sim {

// Episode metrics averaged over an evaluation. Rates are the share of episodes in which the
// event happened at least once, in [0, 1].
struct EvalSummary {
  int episodes = 0;
  double success_rate = 0;
  double usv_collision_rate = 0;
  double obstacle_collision_rate = 0;
  double threat_rate = 0;
  // Episodes in which a USV entered an obstacle's critical area (within obstacle radius +
  // usv_size + sigma of its centre, contact included): the paper's Figure 5 event.
  double obstacle_critical_rate = 0;
  double disconnect_rate = 0;
  double mean_return = 0;       // per USV, undiscounted
  double mean_steps = 0;        // episode length
  double mean_path_length = 0;  // m, per USV
  // mean_return split into the reward's components (leave, collision, threat, distance;
  // sim/step_info.h), per USV: where a controller's return comes from and goes.
  std::array<double, kNumRewardComponents> component_return{};
};

// The summary's figures under the names `flotilla eval --json` and the Python module's
// evaluate() give them, in that order (the episode count aside).
std::vector<std::pair<std::string, double>> SummaryFields(const EvalSummary& s);

// Runs `episodes` episodes of one env seeded (seed, 0) under `controller` (for a mix, one
// such env per member, episode e on member e mod n). The episodes depend only on the
// scenario and seed, so controllers are compared on the same ones.
// on_episode(done), when given, is called after every finished episode (for progress).
EvalSummary Evaluate(const ScenarioConfig& cfg, Controller& controller, int episodes, uint64_t seed,
                     const std::function<void(int)>& on_episode = {});

}  // namespace flotilla::sim
