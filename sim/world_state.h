#pragma once

#include <vector>

#include "sim/comm_graph.h"
#include "sim/vec2.h"

namespace flotilla::sim {

struct Obstacle {
  Vec2 pos;             // m
  float radius = 0.0f;  // m
  Vec2 vel;             // m/s (drift of a dynamic obstacle; zero for static ones)
  bool dynamic = false;
};

// Everything an observer may know about one world at one instant. Env owns and updates it;
// rewards, observations, controllers and the renderer only read it.
struct WorldState {
  std::vector<Vec2> pos;            // per USV, m
  std::vector<Vec2> vel;            // per USV, m/s
  std::vector<Vec2> targets;        // target area centres, m
  std::vector<Obstacle> obstacles;  // static first, then dynamic
  std::vector<int> assigned;        // per USV: its matched target (min total distance)
  CommGraph graph;                  // communication links at this instant
  int step = 0;                     // steps taken in this episode
  Vec2 start;                       // this episode's start point (drawn with start_region)

  int num_usvs() const { return static_cast<int>(pos.size()); }
};

}  // namespace flotilla::sim
