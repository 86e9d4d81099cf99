#pragma once

#include <cmath>

#include "sim/vec2.h"

namespace flotilla::sim {

// One of the 8 symmetries of the square arena centred at the origin: x and y swapped or not,
// then each negated or not. They map the arena, its walls and distances onto themselves, so
// the world seen in such a frame is a world of the same scenario family (canonical_frame).
struct SquareFrame {
  bool swap = false;
  float sx = 1.0f, sy = 1.0f;

  Vec2 ToFrame(Vec2 v) const {
    const Vec2 u = swap ? Vec2{v.y, v.x} : v;
    return {sx * u.x, sy * u.y};
  }
  Vec2 ToWorld(Vec2 f) const {
    const Vec2 u{sx * f.x, sy * f.y};
    return swap ? Vec2{u.y, u.x} : u;
  }

  // The frame in which d points up and to the right, more up than right:
  // 0 <= ToFrame(d).x <= ToFrame(d).y. A zero d gets the identity.
  static SquareFrame Facing(Vec2 d) {
    SquareFrame f;
    f.swap = std::fabs(d.x) > std::fabs(d.y);
    const Vec2 u = f.swap ? Vec2{d.y, d.x} : d;
    f.sx = u.x < 0.0f ? -1.0f : 1.0f;
    f.sy = u.y < 0.0f ? -1.0f : 1.0f;
    return f;
  }
};

}  // namespace flotilla::sim
