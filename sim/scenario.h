#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "sim/vec2.h"

namespace flotilla::sim {

inline constexpr int kMaxUsvs = 16;
inline constexpr int kMaxObstacles = 64;

// Reward weights of eq. (6)-(11); all magnitudes, applied with the signs of the paper.
struct RewardConfig {
  float leave_penalty;                    // per step outside arena or cut off from the fleet
  float collision_penalty;                // per step and collision (USV or obstacle)
  float threat_penalty;                   // eq. (9) weight, full at contact
  float k_dis;                            // eq. (10) numerator
  float distance_floor;                   // m, eq. (10) lower bound on d
  bool shared;                            // team reward (sum) instead of individual
  float local_ratio;                      // MPE only
  bool obstacle_threat_in_target = true;  // false: no obstacle threat inside one's own target
};

struct Circle {
  Vec2 center;
  float radius = 0.0f;
};

// An axis-aligned box of the arena, m (empty: not set).
struct Region {
  Vec2 min, max;
  bool set = false;
  float width() const { return max.x - min.x; }
  float height() const { return max.y - min.y; }
};

// A validated scenario. idl/scenario.proto documents every field with its unit and holds
// every default: LoadScenario() and DefaultScenario() fill all members from it (scenario.cc,
// FromProto), so the members below start zeroed, not with numbers of their own.
struct ScenarioConfig {
  enum class Kind { kUsvNavigation, kMpeSimpleSpread };
  enum class Observation { kLocal, kPaper, kMpe, kSlots };

  std::string name;
  Kind kind = Kind::kUsvNavigation;
  int num_usvs = 0;
  float arena_half_width = 0;
  Vec2 start;
  float start_jitter = 0;
  float usv_size = 0;
  float usv_mass = 0;
  float damping = 0;
  float max_speed = 0;
  float force_scale = 0;
  float dt = 0;
  float contact_force = 0;
  float contact_margin = 0;
  std::vector<Vec2> targets;
  float target_size = 0;
  bool random_targets = false;
  std::vector<Circle> static_obstacles;
  // Per-episode layouts (scenario.proto): drawn when set, else the fixed points above.
  Region start_region, target_region, obstacle_region;
  bool obstacles_on_path = false;  // drawn obstacles lie between the start and a target
  float min_obstacle_radius = 0;   // > 0: drawn radii in [this, the obstacle's radius]
  float target_spacing = 0;        // resolved: >= 2 * target_size
  int num_dynamic_obstacles = 0;
  float obstacle_size = 0;
  int relocate_every = 0;
  float drift_speed = 0;
  float rho_c = 0;
  float sigma = 0;
  RewardConfig reward{};
  Observation observation = Observation::kLocal;
  int observed_obstacles = 0;   // resolved: LOCAL and SLOTS obstacle slots
  int observed_neighbours = 0;  // SLOTS: other-USV and other-target slots
  int agent_slots = 0;          // agent rows per transition beyond num_usvs; 0 = none
  int max_steps = 0;
  bool end_on_success = false;
  bool canonical_frame = false;  // SLOTS: observe and act in the episode's frame (SquareFrame)
  float reassign_margin = 0;     // m: keep the matching unless another is this much shorter
  bool wall_features = false;    // SLOTS features 1-2: nearness to the walls, not the position
  float wall_range = 0;          // m: where wall_features start to rise from 0
  bool obstacle_rim = false;     // obstacle slots: offset to the nearest rim point, not the centre
  bool residual_apf = false;     // actions correct APF's: APF + residual_scale * action
  float residual_scale = 1;
  float obstacle_range = 0;  // m from the rim: farther obstacles leave their slot empty; 0 = all
  bool obstacle_shield = false;  // actions pass through APF's obstacle caps before they act
  std::string text;  // the parsed file in canonical text format (checkpoints compare it)
  // A mixed fleet (mix_scenario_files): the members, each resolved with the mix's observation
  // settings and padded to the largest K. The fields above are then member 0's (name and
  // text the mix's), so code that takes one world sees a valid scenario.
  std::vector<ScenarioConfig> mix;

  // The world of env (or evaluation episode) e: its member of a mix, else this.
  const ScenarioConfig& Member(uint64_t e) const {
    return mix.empty() ? *this : mix[e % mix.size()];
  }
  // Agent rows of every transition: num_usvs, or more when padded (agent_slots).
  int agent_rows() const { return agent_slots > num_usvs ? agent_slots : num_usvs; }
  int num_obstacles() const {
    return static_cast<int>(static_obstacles.size()) + num_dynamic_obstacles;
  }
  // Whether two target areas can overlap (then success needs a matching, not a count).
  bool targets_may_overlap() const { return kind == Kind::kMpeSimpleSpread; }
};

// The observation's name in scenario files (LOCAL, PAPER, MPE, SLOTS).
const char* ObservationName(ScenarioConfig::Observation observation);

// What a scenario file that sets nothing means: scenario.proto's defaults (two USVs at the
// origin, no targets). Not a valid scenario by itself; code that builds worlds by hand (the
// tests, tools) starts from it and sets what it needs.
ScenarioConfig DefaultScenario();

// Reads a `.textproto` scenario. Errors are one line, `file:line: field: what is wrong`.
Result<ScenarioConfig> LoadScenario(const std::string& path);

// The same from text already in memory; `source` names it in errors.
Result<ScenarioConfig> ScenarioFromText(const std::string& text, const std::string& source);

}  // namespace flotilla::sim
