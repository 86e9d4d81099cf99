#pragma once

#include <cstdint>
#include <vector>

#include "common/rng.h"
#include "sim/assignment.h"
#include "sim/observation.h"
#include "sim/scenario.h"
#include "sim/square_frame.h"
#include "sim/step_info.h"
#include "sim/world_state.h"

namespace flotilla::sim {

struct StepResult {
  bool terminal = false;   // the episode ended in a terminal state (success, if configured)
  bool truncated = false;  // the episode hit max_steps
  bool done() const { return terminal || truncated; }
};

// One simulated world of K USVs. Data path per step:
// actions -> forces (+ contact) -> integrate (old velocity moves, then damping, force, cap)
// -> obstacles drift/relocate -> assignment + comm graph -> rewards -> metrics -> observations.
// With canonical_frame the actions come in, and the observations go out, in the episode's
// frame (frame()); everything else is in the world's.
// Owns its RNG, seeded from (seed, index); all buffers are sized in the constructor, so
// Reset() and Step() never allocate.
class Env {
 public:
  // cfg must outlive the Env.
  Env(const ScenarioConfig& cfg, uint64_t seed, uint64_t index);

  int num_usvs() const { return cfg_.num_usvs; }
  int obs_dim() const { return obs_.dim(); }
  static constexpr int kActionDim = 2;

  // Starts a new episode: the layout drawn where the scenario gives regions (start, targets,
  // static obstacles) or random targets, then dynamic obstacles and USVs placed afresh.
  // Writes K * obs_dim() floats to obs.
  void Reset(float* obs);
  // Places the world exactly (tests, replays): USV positions (velocities zero) and, when the
  // scenario draws them, target centres. Writes obs like Reset().
  void ResetTo(const std::vector<Vec2>& usv_pos, const std::vector<Vec2>& targets, float* obs);
  // actions: K * 2 values, clipped to [-1, 1]. Writes obs (K * obs_dim) and rewards (K).
  StepResult Step(const float* actions, float* obs, float* rewards);

  const ScenarioConfig& config() const { return cfg_; }
  const WorldState& state() const { return world_; }
  const StepInfo& last_info() const { return info_; }
  // The frame observations and actions are in this episode: the identity, or with
  // canonical_frame the one facing from the start to the targets' centroid. A controller
  // that reads the world maps its actions into it (ToFrame).
  const SquareFrame& frame() const { return frame_; }
  // The current episode so far (complete once Step() reported done).
  const EpisodeMetrics& metrics() const { return metrics_; }

 private:
  void PlaceTargets();
  // Static obstacle centres of this episode (obstacle_region).
  void PlaceStaticObstacles();
  void PlaceUsvs();
  // Places dynamic obstacles clear of targets and of the USVs (or the start area at reset).
  void PlaceDynamicObstacles(bool avoid_usvs);
  // N is a FixedCount (sim/fixed_count.h): K as a compile-time constant or read at run time.
  template <class N>
  StepResult StepFixed(N fixed, const float* actions, float* obs, float* rewards);
  template <class N>
  void ApplyForces(N fixed, const float* actions);
  void MoveObstacles();
  // fresh (a reset): take the shortest matching; else keep the current one unless the
  // shortest is more than reassign_margin shorter.
  template <class N>
  void UpdateAssignmentAndGraph(N fixed, bool fresh);
  // frame_ for this episode's start and targets (the identity without canonical_frame).
  void ChooseFrame();
  // Writes the observations of the world as seen in frame_.
  void Observe(float* obs);

  const ScenarioConfig& cfg_;
  Rng rng_;
  WorldState world_;
  ObservationWriter obs_;
  std::vector<Vec2> force_;
  std::vector<float> cost_;
  std::vector<int> matching_;  // reassign_margin: the shortest matching, before the margin
  std::vector<float> base_;    // action_base: APF: APF's actions this step, K * 2
  StepInfo info_;
  EpisodeMetrics metrics_;
  SquareFrame frame_;
  WorldState framed_;  // canonical_frame: the world mapped into frame_, for the observer
};

}  // namespace flotilla::sim
