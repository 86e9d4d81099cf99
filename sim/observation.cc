#include "sim/observation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/fixed_count.h"

namespace flotilla::sim {

int ObservationWriter::Dim(const ScenarioConfig& cfg) {
  const int k = cfg.num_usvs;
  switch (cfg.observation) {
    case ScenarioConfig::Observation::kPaper:
      return 5;
    case ScenarioConfig::Observation::kMpe:
      return 4 + 2 * k + 4 * (k - 1);
    case ScenarioConfig::Observation::kSlots:
      return 7 + 9 * cfg.observed_neighbours + 6 * cfg.observed_obstacles;
    case ScenarioConfig::Observation::kLocal:
      break;
  }
  return 6 + 2 * (k - 1) + 6 * cfg.observed_obstacles + 5 * (k - 1);
}

ObservationWriter::ObservationWriter(const ScenarioConfig& cfg) : cfg_(cfg), dim_(Dim(cfg)) {
  if (cfg.num_obstacles() > kMaxObstacles || cfg.num_usvs > kMaxUsvs) {
    throw std::invalid_argument("ObservationWriter: scenario exceeds kMaxObstacles/kMaxUsvs");
  }
}

void ObservationWriter::Write(const WorldState& world, float* out) {
  WithFixedCount(world.num_usvs(), [&](auto fixed) {
    const int k = Count(fixed, world.num_usvs());
    for (int i = 0; i < k; ++i) {
      float* row = out + static_cast<size_t>(i) * dim_;
      switch (cfg_.observation) {
        case ScenarioConfig::Observation::kLocal:
          WriteLocal(fixed, world, i, row);
          break;
        case ScenarioConfig::Observation::kPaper:
          WritePaper(fixed, world, i, row);
          break;
        case ScenarioConfig::Observation::kMpe:
          WriteMpe(fixed, world, i, row);
          break;
        case ScenarioConfig::Observation::kSlots:
          WriteSlots(fixed, world, i, row);
          break;
      }
    }
  });
}

namespace {

// own_position: WALLS on one axis: 0 farther than range from the walls, rising to 1 at the
// wall at the sign of x, and on past it outside the arena.
float WallNearness(float x, float half_width, float range) {
  const float near = std::max(0.0f, 1.0f - (half_width - std::fabs(x)) / range);
  return x < 0.0f ? -near : near;
}

// Sorts (key, index) pairs by key, ties by index (insertion sort: the entries come in
// index order and equal keys never pass each other). For the 3-8 entities here it beats
// counting ranks without branches, which the compiler vectorised for up to kMaxObstacles
// and spent in remainder code.
void SortByKey(float* key, int* index, int n) {
  for (int a = 1; a < n; ++a) {
    const float k = key[a];
    const int i = index[a];
    int at = a;
    while (at > 0 && key[at - 1] > k) {
      key[at] = key[at - 1];
      index[at] = index[at - 1];
      --at;
    }
    key[at] = k;
    index[at] = i;
  }
}

// The k points other than `skip`, by squared distance to p (ties by index): n = k - 1
// entries of (key, index).
int NearestOthers(const std::vector<Vec2>& points, int k, int skip, Vec2 p, float* key,
                  int* index) {
  int n = 0;
  for (int j = 0; j < k; ++j) {
    if (j == skip) continue;
    key[n] = Norm2(points[j] - p);
    index[n++] = j;
  }
  SortByKey(key, index, n);
  return n;
}

}  // namespace

float* ObservationWriter::WriteObstacleSlots(const WorldState& w, Vec2 p, float* o) const {
  float key[kMaxObstacles];
  int index[kMaxObstacles];
  const int m = cfg_.observed_obstacles;
  if (m == 0) return o;
  const int n = static_cast<int>(w.obstacles.size());
  for (int j = 0; j < n; ++j) {
    key[j] = Distance(w.obstacles[j].pos, p) - w.obstacles[j].radius;
    index[j] = j;
  }
  SortByKey(key, index, n);
  // Sorted by clearance, so past the first obstacle out of range every other one is too.
  const float range = cfg_.obstacle_range > 0 ? cfg_.obstacle_range : INFINITY;
  for (int a = 0; a < m; ++a) {
    if (a < n && key[a] <= range) {
      const Obstacle& ob = w.obstacles[index[a]];
      Vec2 r = ob.pos - p;
      if (cfg_.obstacle_rim) {
        // key[a] is the clearance (centre distance minus radius).
        const float d = key[a] + ob.radius;
        r = key[a] > 0 && d > 0 ? (key[a] / d) * r : Vec2{};
      }
      *o++ = r.x;
      *o++ = r.y;
      *o++ = ob.radius;
      *o++ = ob.vel.x;
      *o++ = ob.vel.y;
      *o++ = 1.0f;
    } else {
      for (int z = 0; z < 6; ++z) *o++ = 0.0f;
    }
  }
  return o;
}

template <class N>
void ObservationWriter::WriteLocal(N fixed, const WorldState& w, int i, float* row) const {
  // Stack workspace: the compiler can keep it apart from the output row (no aliasing).
  float key[kMaxObstacles];
  int index[kMaxObstacles];
  const int k = Count(fixed, w.num_usvs());
  const Vec2 p = w.pos[i];
  const Vec2 v = w.vel[i];
  float* o = row;
  *o++ = p.x;
  *o++ = p.y;
  *o++ = v.x;
  *o++ = v.y;
  const int mine = w.assigned[i];
  const Vec2 t = w.targets[mine] - p;
  *o++ = t.x;
  *o++ = t.y;

  int n = NearestOthers(w.targets, k, mine, p, key, index);
  for (int a = 0; a < n; ++a) {
    const Vec2 r = w.targets[index[a]] - p;
    *o++ = r.x;
    *o++ = r.y;
  }

  o = WriteObstacleSlots(w, p, o);

  n = NearestOthers(w.pos, k, i, p, key, index);
  const float rho2 = cfg_.rho_c * cfg_.rho_c;
  for (int a = 0; a < n; ++a) {
    const int j = index[a];
    const Vec2 r = w.pos[j] - p;
    const Vec2 rv = w.vel[j] - v;
    *o++ = r.x;
    *o++ = r.y;
    *o++ = rv.x;
    *o++ = rv.y;
    *o++ = key[a] <= rho2 ? 1.0f : 0.0f;
  }
}

template <class N>
void ObservationWriter::WritePaper(N fixed, const WorldState& w, int i, float* row) const {
  const float diagonal = 2.0f * std::sqrt(2.0f) * cfg_.arena_half_width;
  const Vec2 p = w.pos[i];
  float d_u = diagonal;
  const int k = Count(fixed, w.num_usvs());
  for (int j = 0; j < k; ++j) {
    if (j != i) d_u = std::min(d_u, Distance(p, w.pos[j]));
  }
  float d_o = diagonal;
  for (const Obstacle& ob : w.obstacles) d_o = std::min(d_o, Distance(p, ob.pos) - ob.radius);
  row[0] = p.x;
  row[1] = p.y;
  row[2] = d_u;
  row[3] = d_o;
  row[4] = Distance(p, w.targets[w.assigned[i]]);
}

template <class N>
void ObservationWriter::WriteMpe(N fixed, const WorldState& w, int i, float* row) const {
  const int k = Count(fixed, w.num_usvs());
  const Vec2 p = w.pos[i];
  float* o = row;
  *o++ = w.vel[i].x;
  *o++ = w.vel[i].y;
  *o++ = p.x;
  *o++ = p.y;
  for (int l = 0; l < k; ++l) {  // K landmarks
    *o++ = w.targets[l].x - p.x;
    *o++ = w.targets[l].y - p.y;
  }
  for (int j = 0; j < k; ++j) {
    if (j == i) continue;
    *o++ = w.pos[j].x - p.x;
    *o++ = w.pos[j].y - p.y;
  }
  for (int j = 0; j < 2 * (k - 1); ++j) *o++ = 0.0f;
}

template <class N>
void ObservationWriter::WriteSlots(N fixed, const WorldState& w, int i, float* row) const {
  float key[kMaxUsvs];
  int index[kMaxUsvs];
  const int k = Count(fixed, w.num_usvs());
  const int m = cfg_.observed_neighbours;
  const Vec2 p = w.pos[i];
  const Vec2 v = w.vel[i];
  float* o = row;
  *o++ = 1.0f;  // a USV (rows padded beyond num_usvs are all zeros)
  if (cfg_.wall_features) {
    *o++ = WallNearness(p.x, cfg_.arena_half_width, cfg_.wall_range);
    *o++ = WallNearness(p.y, cfg_.arena_half_width, cfg_.wall_range);
  } else {
    *o++ = p.x;
    *o++ = p.y;
  }
  *o++ = v.x;
  *o++ = v.y;
  const int mine = w.assigned[i];
  const Vec2 t = w.targets[mine] - p;
  *o++ = t.x;
  *o++ = t.y;

  int n = NearestOthers(w.targets, k, mine, p, key, index);
  for (int a = 0; a < m; ++a) {
    if (a < n) {
      const Vec2 r = w.targets[index[a]] - p;
      *o++ = r.x;
      *o++ = r.y;
      *o++ = 1.0f;
    } else {
      for (int z = 0; z < 3; ++z) *o++ = 0.0f;
    }
  }

  o = WriteObstacleSlots(w, p, o);

  n = NearestOthers(w.pos, k, i, p, key, index);
  const float rho2 = cfg_.rho_c * cfg_.rho_c;
  for (int a = 0; a < m; ++a) {
    if (a < n) {
      const int j = index[a];
      const Vec2 r = w.pos[j] - p;
      const Vec2 rv = w.vel[j] - v;
      *o++ = r.x;
      *o++ = r.y;
      *o++ = rv.x;
      *o++ = rv.y;
      *o++ = key[a] <= rho2 ? 1.0f : 0.0f;
      *o++ = 1.0f;
    } else {
      for (int z = 0; z < 6; ++z) *o++ = 0.0f;
    }
  }
}

}  // namespace flotilla::sim
