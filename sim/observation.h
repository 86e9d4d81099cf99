#pragma once

#include "sim/scenario.h"
#include "sim/world_state.h"

namespace flotilla::sim {

// Writes every USV's observation row (K rows of dim() floats) from the world state.
// Layouts (the one place they are defined; relative = other minus own, in metres / m/s):
//
// LOCAL (default), for USV i:
//   [0,2)  own position x, y            [2,4) own velocity vx, vy
//   [4,6)  matched target, relative x, y
//   then K-1 other targets, relative x, y each, nearest first
//   then M obstacle slots (M = observed_obstacles), nearest surface first, 6 each:
//          relative x, y, radius, vx, vy, mask (1 = slot filled; empty slots are all 0);
//          obstacle_offset: RIM, x, y to the nearest rim point (0 on or inside the rim)
//   then K-1 other USVs, nearest first, 5 each:
//          relative x, y, relative vx, vy, mask (1 = within communication distance rho_c)
//   dim = 6 + 2(K-1) + 6M + 5(K-1)
// PAPER: [x, y, d_U, d_O, d_T]: own position, distance to the nearest other USV, to the
//   nearest obstacle surface, to the matched target centre (a missing entity reads as the
//   arena's diagonal). dim = 5
// MPE (simple_spread_v3): own velocity, own position, every landmark relative, every other
//   agent relative (index order), 2 zeros of communication per other agent.
//   dim = 4 + 2K + 4(K-1)
// SLOTS, for USV i, with M = observed_neighbours and O = observed_obstacles:
//   [0]    1 (the row is a USV: rows padded beyond num_usvs, see agent_slots, are all 0)
//   [1,3)  own position x, y (own_position: WALLS, how near the walls instead)
//   [3,5)  own velocity vx, vy
//   [5,7)  matched target, relative x, y
//   then M other targets, nearest first: relative x, y, mask (1 = slot filled)
//   then O obstacle slots as in LOCAL
//   then M other USVs, nearest first: relative x, y, relative vx, vy,
//          link (1 = within rho_c), mask (1 = slot filled)
//   dim = 7 + 9M + 6O, the same for every K
class ObservationWriter {
 public:
  explicit ObservationWriter(const ScenarioConfig& cfg);

  int dim() const { return dim_; }
  static int Dim(const ScenarioConfig& cfg);
  // out holds K * dim() floats.
  void Write(const WorldState& world, float* out);

 private:
  // N is a FixedCount (sim/fixed_count.h): K as a compile-time constant or read at run time.
  template <class N>
  void WriteLocal(N fixed, const WorldState& w, int i, float* row) const;
  template <class N>
  void WritePaper(N fixed, const WorldState& w, int i, float* row) const;
  template <class N>
  void WriteMpe(N fixed, const WorldState& w, int i, float* row) const;
  template <class N>
  void WriteSlots(N fixed, const WorldState& w, int i, float* row) const;
  // The obstacle slots of LOCAL and SLOTS for a USV at p; returns the end of what it wrote.
  float* WriteObstacleSlots(const WorldState& w, Vec2 p, float* o) const;

  const ScenarioConfig& cfg_;
  const int dim_;
};

}  // namespace flotilla::sim
