#pragma once

#include <cmath>

namespace flotilla::sim {

// A 2-D point or vector in the arena's frame (metres, or metres per second).
struct Vec2 {
  float x = 0.0f;
  float y = 0.0f;
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(float s, Vec2 a) { return {s * a.x, s * a.y}; }
inline Vec2& operator+=(Vec2& a, Vec2 b) {
  a.x += b.x;
  a.y += b.y;
  return a;
}
inline float Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline float Norm2(Vec2 a) { return a.x * a.x + a.y * a.y; }
inline float Norm(Vec2 a) { return std::sqrt(Norm2(a)); }
inline float Distance(Vec2 a, Vec2 b) { return Norm(a - b); }

}  // namespace flotilla::sim
