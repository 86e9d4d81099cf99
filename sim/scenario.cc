#include "sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "common/textproto.h"
#include "idl/scenario.pb.h"
#include "sim/observation.h"

namespace flotilla::sim {
namespace {

constexpr float kPi = 3.14159265358979f;
// Random placement must leave most of the arena free, or rejection sampling may stall.
constexpr float kMaxFillFraction = 0.5f;

Vec2 ToVec(const proto::Point& p) { return {p.x(), p.y()}; }

bool Inside(Vec2 c, float radius, float half_width) {
  return std::fabs(c.x) + radius <= half_width && std::fabs(c.y) + radius <= half_width;
}

Region ToRegion(const proto::Region& r) { return {ToVec(r.min()), ToVec(r.max()), true}; }

// A per-episode region whose points, grown by `margin`, must lie in the arena.
void CheckRegion(const Region& r, const std::string& field, float margin, float half_width,
                 FieldChecker& check) {
  check.Require(r.min.x <= r.max.x && r.min.y <= r.max.y, field,
                "min must not exceed max in x or y");
  check.Require(Inside(r.min, margin, half_width) && Inside(r.max, margin, half_width), field,
                "must lie inside the arena with " + FieldChecker::Str(margin) +
                    " m to spare (what is placed at its points has that radius)");
}

// Distance from c to the nearest point of the box r.
float DistanceToRegion(Vec2 c, const Region& r) {
  const Vec2 nearest{std::clamp(c.x, r.min.x, r.max.x), std::clamp(c.y, r.min.y, r.max.y)};
  return Distance(c, nearest);
}

// The file's values, the .proto's defaults for the fields it leaves out, and what follows
// from them (target_spacing, observed_obstacles -1, the start of a start_region): no checks.
// This is the one place a field is read, so the defaults live in idl/scenario.proto only.
ScenarioConfig FromProto(const proto::Scenario& p) {
  ScenarioConfig c;
  c.name = p.name();
  google::protobuf::TextFormat::PrintToString(p, &c.text);
  c.kind = p.kind() == proto::Scenario::MPE_SIMPLE_SPREAD ? ScenarioConfig::Kind::kMpeSimpleSpread
                                                          : ScenarioConfig::Kind::kUsvNavigation;
  c.num_usvs = static_cast<int>(std::min<uint32_t>(p.num_usvs(), kMaxUsvs + 1));
  c.arena_half_width = p.arena_half_width();
  c.start = ToVec(p.start());
  c.start_jitter = p.start_jitter();
  if (p.has_start_region()) {
    c.start_region = ToRegion(p.start_region());
    c.start = 0.5f * (c.start_region.min + c.start_region.max);
  }
  c.usv_size = p.usv_size();
  c.usv_mass = p.usv_mass();
  c.damping = p.damping();
  c.max_speed = p.max_speed();
  c.force_scale = p.force_scale();
  c.dt = p.dt();
  c.contact_force = p.contact_force();
  c.contact_margin = p.contact_margin();
  for (const proto::Point& t : p.targets()) c.targets.push_back(ToVec(t));
  c.target_size = p.target_size();
  c.random_targets = p.random_targets() || c.kind == ScenarioConfig::Kind::kMpeSimpleSpread ||
                     p.has_target_region();
  if (p.has_target_region()) c.target_region = ToRegion(p.target_region());
  c.target_spacing = p.has_target_spacing() ? p.target_spacing() : 2.0f * c.target_size;
  c.obstacle_size = p.obstacle_size();
  if (p.has_obstacle_region()) c.obstacle_region = ToRegion(p.obstacle_region());
  c.obstacles_on_path = p.obstacles_on_path();
  c.min_obstacle_radius = p.min_obstacle_radius();
  c.canonical_frame = p.canonical_frame();
  c.reassign_margin = p.reassign_margin();
  c.wall_features = p.own_position() == proto::Scenario::WALLS;
  c.wall_range = p.wall_range();
  c.obstacle_rim = p.obstacle_offset() == proto::Scenario::RIM;
  c.residual_apf = p.action_base() == proto::Scenario::APF;
  c.residual_scale = p.residual_scale();
  c.obstacle_range = p.obstacle_range();
  c.obstacle_shield = p.obstacle_shield();
  for (const proto::StaticObstacle& o : p.static_obstacles()) {
    const float radius = o.has_radius() ? o.radius() : c.obstacle_size;
    // Drawn centres are placed every episode (Env::PlaceStaticObstacles).
    c.static_obstacles.push_back({c.obstacle_region.set ? Vec2{} : ToVec(o.center()), radius});
  }
  c.num_dynamic_obstacles =
      static_cast<int>(std::min<uint32_t>(p.num_dynamic_obstacles(), kMaxObstacles + 1));
  c.relocate_every = static_cast<int>(p.relocate_every());
  c.drift_speed = p.drift_speed();
  c.rho_c = p.rho_c();
  c.sigma = p.sigma();
  const proto::Reward& r = p.reward();
  c.reward = {r.leave_penalty(), r.collision_penalty(),        r.threat_penalty(),
              r.k_dis(),         r.distance_floor(),           r.shared(),
              r.local_ratio(),   r.obstacle_threat_in_target()};
  switch (p.observation()) {
    case proto::Scenario::LOCAL:
      c.observation = ScenarioConfig::Observation::kLocal;
      break;
    case proto::Scenario::PAPER:
      c.observation = ScenarioConfig::Observation::kPaper;
      break;
    case proto::Scenario::MPE:
      c.observation = ScenarioConfig::Observation::kMpe;
      break;
    case proto::Scenario::SLOTS:
      c.observation = ScenarioConfig::Observation::kSlots;
      break;
  }
  c.observed_obstacles =
      p.observed_obstacles() < 0 ? std::min(4, c.num_obstacles()) : p.observed_obstacles();
  c.observed_neighbours = static_cast<int>(p.observed_neighbours());
  c.agent_slots = static_cast<int>(std::min<uint32_t>(p.agent_slots(), kMaxUsvs + 1));
  c.max_steps = static_cast<int>(p.max_steps());
  c.end_on_success = p.end_on_success();
  return c;
}

Result<ScenarioConfig> Validate(const proto::Scenario& p, const TextProtoFile& where) {
  FieldChecker check(where);
  ScenarioConfig c = FromProto(p);
  check.Require(p.num_usvs() >= 1 && p.num_usvs() <= static_cast<uint32_t>(kMaxUsvs), "num_usvs",
                "must be between 1 and " + std::to_string(kMaxUsvs) + " (got " +
                    std::to_string(p.num_usvs()) + ")");
  check.Positive(p.arena_half_width(), "arena_half_width");
  check.NonNegative(p.start_jitter(), "start_jitter");
  check.Positive(p.usv_size(), "usv_size");
  if (c.start_region.set) {
    check.Require(!p.has_start(), "start",
                  "start_region draws the start every episode; remove start");
    CheckRegion(c.start_region, "start_region", c.start_jitter + c.usv_size, c.arena_half_width,
                check);
  }
  check.Positive(p.usv_mass(), "usv_mass");
  check.Require(std::isfinite(p.damping()) && p.damping() >= 0.0f && p.damping() < 1.0f, "damping",
                "must be in [0, 1) (got " + FieldChecker::Str(p.damping()) + ")");
  check.NonNegative(p.max_speed(), "max_speed");
  check.Positive(p.force_scale(), "force_scale");
  check.Positive(p.dt(), "dt");
  check.NonNegative(p.contact_force(), "contact_force");
  check.Positive(p.contact_margin(), "contact_margin");

  check.Positive(p.target_size(), "target_size");
  check.Require(c.target_spacing >= 2.0f * c.target_size && std::isfinite(c.target_spacing),
                "target_spacing",
                "must be at least 2 * target_size (target areas must not overlap)");
  if (c.target_region.set) {
    check.Require(p.targets_size() == 0 && !p.random_targets(), "target_region",
                  "draws the targets every episode; remove targets and random_targets");
    check.Require(c.kind == ScenarioConfig::Kind::kUsvNavigation, "target_region",
                  "needs kind: USV_NAVIGATION");
    CheckRegion(c.target_region, "target_region", c.target_size, c.arena_half_width, check);
    // Spaced points of a box: a grid of (w/s + 1)(h/s + 1); half of it keeps rejection
    // sampling quick.
    const float s = c.target_spacing;
    const float room = (c.target_region.width() / s + 1.0f) * (c.target_region.height() / s + 1.0f);
    check.Require(static_cast<float>(p.num_usvs()) <= 0.5f * room, "target_region",
                  "too small for num_usvs targets target_spacing apart; grow it or shrink "
                  "target_spacing");
  }
  if (c.kind == ScenarioConfig::Kind::kMpeSimpleSpread) {
    check.Require(p.targets_size() == 0, "targets",
                  "MPE_SIMPLE_SPREAD draws its landmarks every episode; remove the targets");
    check.Require(p.static_obstacles_size() == 0 && p.num_dynamic_obstacles() == 0,
                  "static_obstacles", "MPE_SIMPLE_SPREAD has no obstacles; remove them");
  } else if (!c.random_targets) {
    check.Require(p.targets_size() == static_cast<int>(p.num_usvs()), "targets",
                  "needs exactly num_usvs (" + std::to_string(p.num_usvs()) +
                      ") target areas, got " + std::to_string(p.targets_size()) +
                      " (or set random_targets: true)");
  } else {
    check.Require(p.targets_size() == 0, "targets",
                  "random_targets is set, so fixed targets would be ignored; remove one of them");
  }
  for (size_t i = 0; i < c.targets.size() && check.ok(); ++i) {
    const Vec2 t = c.targets[i];
    const std::string field = "targets[" + std::to_string(i) + "]";
    check.Require(Inside(t, c.target_size, c.arena_half_width), field,
                  "target area (radius target_size) does not fit inside the arena");
    for (size_t j = 0; j < i; ++j) {
      check.Require(Distance(t, c.targets[j]) >= 2.0f * c.target_size, field,
                    "overlaps targets[" + std::to_string(j) +
                        "]; centres must be at least 2*target_size apart");
    }
  }

  check.Positive(p.obstacle_size(), "obstacle_size");
  if (c.obstacle_region.set) {
    check.Require(p.static_obstacles_size() > 0, "obstacle_region",
                  "places the static obstacles; give their radii in static_obstacles");
    CheckRegion(c.obstacle_region, "obstacle_region", 0.0f, c.arena_half_width, check);
  }
  check.Require(!c.obstacles_on_path || c.obstacle_region.set, "obstacles_on_path",
                "draws obstacles per episode: it needs obstacle_region");
  if (p.has_min_obstacle_radius()) {
    check.Positive(p.min_obstacle_radius(), "min_obstacle_radius");
    check.Require(c.obstacle_region.set, "min_obstacle_radius",
                  "draws radii per episode: it needs obstacle_region");
    for (size_t i = 0; i < c.static_obstacles.size(); ++i) {
      check.Require(c.min_obstacle_radius <= c.static_obstacles[i].radius, "min_obstacle_radius",
                    "must not exceed static_obstacles[" + std::to_string(i) +
                        "]'s radius, the top of its range");
    }
  }
  check.Require(!c.canonical_frame || c.observation == ScenarioConfig::Observation::kSlots,
                "canonical_frame", "maps the SLOTS observation: set observation: SLOTS");
  check.Require(!c.wall_features || c.observation == ScenarioConfig::Observation::kSlots,
                "own_position",
                "WALLS replaces features of the SLOTS observation: set observation: SLOTS");
  check.Positive(c.wall_range, "wall_range");
  check.Require(!c.residual_apf || c.kind == ScenarioConfig::Kind::kUsvNavigation, "action_base",
                "APF plans for the USV world only: set kind: USV_NAVIGATION or action_base: NONE");
  check.Positive(c.residual_scale, "residual_scale");
  check.Require(!c.obstacle_shield || c.kind == ScenarioConfig::Kind::kUsvNavigation,
                "obstacle_shield",
                "APF's caps are for the USV world only: set kind: USV_NAVIGATION or remove "
                "obstacle_shield");
  check.NonNegative(c.obstacle_range, "obstacle_range");
  check.Require(!(c.obstacle_range > 0) || c.observation == ScenarioConfig::Observation::kLocal ||
                    c.observation == ScenarioConfig::Observation::kSlots,
                "obstacle_range",
                "empties obstacle slots of the LOCAL and SLOTS observations only: set observation: "
                "LOCAL or SLOTS, or remove obstacle_range");
  for (int i = 0; i < p.static_obstacles_size() && check.ok(); ++i) {
    const std::string field = "static_obstacles[" + std::to_string(i) + "]";
    const Circle& circle = c.static_obstacles[i];
    check.Positive(circle.radius, field + ".radius");
    if (c.obstacle_region.set) {
      check.Require(!p.static_obstacles(i).has_center(), field,
                    "obstacle_region draws the centres every episode; remove its center");
      continue;
    }
    check.Require(Inside(circle.center, 0.0f, c.arena_half_width), field,
                  "centre lies outside the arena");
    for (size_t t = 0; t < c.targets.size(); ++t) {
      check.Require(Distance(circle.center, c.targets[t]) >= circle.radius + c.target_size, field,
                    "overlaps targets[" + std::to_string(t) + "]; a target must be reachable");
    }
    const float to_start = c.start_region.set ? DistanceToRegion(circle.center, c.start_region)
                                              : Distance(circle.center, c.start);
    check.Require(to_start >= circle.radius + c.start_jitter + c.usv_size, field,
                  "overlaps the start area (start or start_region, +- start_jitter)");
  }
  check.Require(
      static_cast<uint64_t>(p.num_dynamic_obstacles()) + p.static_obstacles_size() <=
          static_cast<uint64_t>(kMaxObstacles),
      c.num_dynamic_obstacles > 0 ? "num_dynamic_obstacles" : "static_obstacles",
      "at most " + std::to_string(kMaxObstacles) + " obstacles in all (got " +
          std::to_string(uint64_t{p.num_dynamic_obstacles()} + p.static_obstacles_size()) + ")");
  check.NonNegative(p.drift_speed(), "drift_speed");

  check.Require(Inside(c.start, c.start_jitter + c.usv_size, c.arena_half_width), "start",
                "the start area (start +- start_jitter) must lie inside the arena");
  const float usv_disc = kPi * c.usv_size * c.usv_size;
  check.Require(
      c.start_jitter > 0.0f || c.num_usvs == 1 || c.kind == ScenarioConfig::Kind::kMpeSimpleSpread,
      "start_jitter",
      "must be > 0 when num_usvs > 1, or the USVs start on top of "
      "each other");
  check.Require(c.kind == ScenarioConfig::Kind::kMpeSimpleSpread ||
                    c.num_usvs * usv_disc <= kMaxFillFraction * kPi *
                                                     (c.start_jitter + c.usv_size) *
                                                     (c.start_jitter + c.usv_size) +
                                                 1e-9f ||
                    c.num_usvs == 1,
                "start_jitter", "is too small to place num_usvs USVs apart; increase it");

  // Everything placed at random must fit into the free part of the arena.
  const float arena_area = 4.0f * c.arena_half_width * c.arena_half_width;
  float fixed_area = 0.0f;
  for (const Circle& o : c.static_obstacles) fixed_area += kPi * o.radius * o.radius;
  if (!c.random_targets) fixed_area += c.targets.size() * kPi * c.target_size * c.target_size;
  float random_area = c.num_dynamic_obstacles * kPi * c.obstacle_size * c.obstacle_size;
  if (c.random_targets && c.kind == ScenarioConfig::Kind::kUsvNavigation) {
    random_area += c.num_usvs * kPi * c.target_size * c.target_size;
  }
  if (c.random_targets && c.kind == ScenarioConfig::Kind::kUsvNavigation) {
    check.Require(fixed_area + random_area <= kMaxFillFraction * arena_area, "target_size",
                  "num_usvs random target areas of this size do not fit in the arena beside "
                  "the obstacles; shrink target_size or grow arena_half_width");
  }
  check.Require(fixed_area + random_area <= kMaxFillFraction * arena_area,
                c.num_dynamic_obstacles > 0 ? "num_dynamic_obstacles" : "static_obstacles",
                "more obstacles than fit: obstacles and targets would cover more than half "
                "the arena");

  check.Positive(p.rho_c(), "rho_c");
  check.NonNegative(p.sigma(), "sigma");
  check.NonNegative(p.reassign_margin(), "reassign_margin");

  const proto::Reward& r = p.reward();
  check.NonNegative(r.leave_penalty(), "reward.leave_penalty");
  check.NonNegative(r.collision_penalty(), "reward.collision_penalty");
  check.NonNegative(r.threat_penalty(), "reward.threat_penalty");
  check.NonNegative(r.k_dis(), "reward.k_dis");
  check.Positive(r.distance_floor(), "reward.distance_floor");
  check.Require(
      std::isfinite(r.local_ratio()) && r.local_ratio() >= 0.0f && r.local_ratio() <= 1.0f,
      "reward.local_ratio", "must be in [0, 1]");
  check.Require(r.obstacle_threat_in_target() || c.kind == ScenarioConfig::Kind::kUsvNavigation,
                "reward.obstacle_threat_in_target",
                "the MPE world has no obstacles: set kind: USV_NAVIGATION or remove it");

  check.Require(c.observation != ScenarioConfig::Observation::kMpe ||
                    c.kind == ScenarioConfig::Kind::kMpeSimpleSpread,
                "observation", "MPE observations need kind: MPE_SIMPLE_SPREAD");
  // More slots than obstacles is allowed (they stay empty): it keeps the observation of a
  // scenario without obstacles the same size as one with them, for curricula.
  check.Require(p.observed_obstacles() >= -1 && p.observed_obstacles() <= kMaxObstacles,
                "observed_obstacles",
                "must be -1 (automatic) or between 0 and " + std::to_string(kMaxObstacles));
  check.Require(p.observed_neighbours() >= 1 && p.observed_neighbours() < kMaxUsvs,
                "observed_neighbours", "must be between 1 and " + std::to_string(kMaxUsvs - 1));
  check.Require(p.agent_slots() == 0 || (c.agent_slots >= c.num_usvs && c.agent_slots <= kMaxUsvs),
                "agent_slots",
                "must be 0 or between num_usvs (" + std::to_string(c.num_usvs) + ") and " +
                    std::to_string(kMaxUsvs));
  check.Require(
      c.agent_rows() == c.num_usvs || c.observation == ScenarioConfig::Observation::kSlots,
      "agent_slots", "padding needs observation: SLOTS (its first feature marks the real USVs)");

  check.Require(p.max_steps() >= 1 && p.max_steps() <= 1000000, "max_steps",
                "must be between 1 and 1000000");

  if (!check.ok()) return Status::BadInput(check.error());
  return c;
}

}  // namespace

ScenarioConfig DefaultScenario() { return FromProto(proto::Scenario::default_instance()); }

const char* ObservationName(ScenarioConfig::Observation observation) {
  switch (observation) {
    case ScenarioConfig::Observation::kLocal:
      return "LOCAL";
    case ScenarioConfig::Observation::kPaper:
      return "PAPER";
    case ScenarioConfig::Observation::kMpe:
      return "MPE";
    case ScenarioConfig::Observation::kSlots:
      return "SLOTS";
  }
  return "LOCAL";
}

namespace {

// A mix_scenario_files file: loads each member with the mix's observation settings, pads all
// to one row count and checks that they agree on the observation size.
Result<ScenarioConfig> ValidateMix(const proto::Scenario& p, const TextProtoFile& where,
                                   const std::string& source) {
  FieldChecker check(where);
  std::vector<const google::protobuf::FieldDescriptor*> set;
  p.GetReflection()->ListFields(p, &set);
  for (const google::protobuf::FieldDescriptor* f : set) {
    const int n = f->number();
    check.Require(n == proto::Scenario::kNameFieldNumber ||
                      n == proto::Scenario::kObservationFieldNumber ||
                      n == proto::Scenario::kObservedNeighboursFieldNumber ||
                      n == proto::Scenario::kObservedObstaclesFieldNumber ||
                      n == proto::Scenario::kAgentSlotsFieldNumber ||
                      n == proto::Scenario::kRewardFieldNumber ||
                      n == proto::Scenario::kCanonicalFrameFieldNumber ||
                      n == proto::Scenario::kReassignMarginFieldNumber ||
                      n == proto::Scenario::kOwnPositionFieldNumber ||
                      n == proto::Scenario::kWallRangeFieldNumber ||
                      n == proto::Scenario::kObstacleOffsetFieldNumber ||
                      n == proto::Scenario::kActionBaseFieldNumber ||
                      n == proto::Scenario::kResidualScaleFieldNumber ||
                      n == proto::Scenario::kObstacleRangeFieldNumber ||
                      n == proto::Scenario::kObstacleShieldFieldNumber ||
                      n == proto::Scenario::kMixScenarioFilesFieldNumber,
                  f->name(),
                  "a mix takes its world from its members: it may set only name, observation, "
                  "observed_neighbours, observed_obstacles, agent_slots, canonical_frame, "
                  "reassign_margin, own_position, wall_range, obstacle_offset, action_base, "
                  "residual_scale, obstacle_range, obstacle_shield and reward");
  }
  if (!check.ok()) return Status::BadInput(check.error());
  // What every member takes from the mix: each field the mix sets but its own (name, agent_slots,
  // the member list), by MergeFrom, so a setting replaces the member's and the reward's fields
  // replace the member's one by one.
  proto::Scenario passed_on = p;
  passed_on.clear_name();
  passed_on.clear_agent_slots();
  passed_on.clear_mix_scenario_files();
  const size_t slash = source.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : source.substr(0, slash + 1);
  std::vector<ScenarioConfig> members;
  int rows = static_cast<int>(p.agent_slots());
  for (int i = 0; i < p.mix_scenario_files_size(); ++i) {
    const std::string& file = p.mix_scenario_files(i);
    const std::string path = file.empty() || file[0] == '/' ? file : dir + file;
    const std::string field = "mix_scenario_files[" + std::to_string(i) + "]";
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      // Not only missing files: a device or a pipe would block the read.
      return Status::BadInput(where.Error(field, path + " is not a scenario file"));
    }
    proto::Scenario m;
    TextProtoFile member_file;
    if (Status s = member_file.ParseFile(path, &m); !s.ok()) {
      return Status::BadInput(where.Error(field, s.message()));
    }
    if (m.mix_scenario_files_size() > 0) {
      return Status::BadInput(where.Error(field, path + " is a mix itself; list its members"));
    }
    m.MergeFrom(passed_on);
    m.clear_agent_slots();
    Result<ScenarioConfig> c = Validate(m, member_file);
    if (!c.ok()) return c.status();
    rows = std::max(rows, c.value().num_usvs);
    members.push_back(std::move(c).value());
  }
  for (size_t i = 0; i < members.size(); ++i) {
    ScenarioConfig& m = members[i];
    const std::string field = "mix_scenario_files[" + std::to_string(i) + "]";
    if (static_cast<int>(p.agent_slots()) != 0 && m.num_usvs > static_cast<int>(p.agent_slots())) {
      return Status::BadInput(where.Error(
          "agent_slots", "is below the " + std::to_string(m.num_usvs) + " USVs of " + field));
    }
    m.agent_slots = rows;
    if (m.agent_rows() != m.num_usvs && m.observation != ScenarioConfig::Observation::kSlots) {
      return Status::BadInput(where.Error(
          "observation", "members of different K need SLOTS (its first feature marks the USVs)"));
    }
    const int dim = ObservationWriter::Dim(m), first = ObservationWriter::Dim(members[0]);
    if (dim != first) {
      return Status::BadInput(where.Error(
          field, m.name + " observes " + std::to_string(dim) + " values, " + members[0].name + " " +
                     std::to_string(first) +
                     ": set observation SLOTS and observed_obstacles here, for all members"));
    }
  }
  ScenarioConfig c = members[0];
  c.name = p.name().empty() ? "mix" : p.name();
  google::protobuf::TextFormat::PrintToString(p, &c.text);
  for (const ScenarioConfig& m : members) c.text += "# member " + m.name + "\n" + m.text;
  c.mix = std::move(members);
  return c;
}

Result<ScenarioConfig> ValidateAny(const proto::Scenario& p, const TextProtoFile& where,
                                   const std::string& source) {
  if (p.mix_scenario_files_size() > 0) return ValidateMix(p, where, source);
  return Validate(p, where);
}

}  // namespace

Result<ScenarioConfig> LoadScenario(const std::string& path) {
  proto::Scenario p;
  TextProtoFile file;
  if (Status s = file.ParseFile(path, &p); !s.ok()) return s;
  return ValidateAny(p, file, path);
}

Result<ScenarioConfig> ScenarioFromText(const std::string& text, const std::string& source) {
  proto::Scenario p;
  TextProtoFile file;
  if (Status s = file.ParseText(text, source, &p); !s.ok()) return s;
  return ValidateAny(p, file, source);
}

}  // namespace flotilla::sim
