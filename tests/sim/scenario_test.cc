#include "sim/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "idl/scenario.pb.h"
#include "sim/vec_env.h"
#include "tests/sim/test_worlds.h"

namespace flotilla::sim {
namespace {

const char kValid[] =
    "num_usvs: 2\n"
    "start { y: -0.6 }\n"
    "targets { x: -0.35 y: 0.5 }\n"
    "targets { x: 0.35 y: 0.5 }\n";

std::string ErrorOf(const std::string& text) {
  Result<ScenarioConfig> r = ScenarioFromText(text, "s.textproto");
  EXPECT_FALSE(r.ok()) << "expected an error for:\n" << text;
  return r.ok() ? "" : r.status().message();
}

TEST(ScenarioTest, EveryDeployConfigLoads) {
  for (const char* name :
       {"paper_2usv.textproto", "paper_3usv.textproto", "paper_3usv_open.textproto",
        "paper_4usv_open.textproto", "paper_4usv.textproto", "paper_3usv_small_obstacles.textproto",
        "paper_4usv_small_obstacles.textproto", "mpe_simple_spread.textproto"}) {
    const ScenarioConfig c = testing::LoadDeployConfig(name);
    EXPECT_FALSE(c.name.empty()) << name;
  }
}

TEST(ScenarioTest, DefaultsAreThePapersValues) {
  Result<ScenarioConfig> r = ScenarioFromText(kValid, "s.textproto");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const ScenarioConfig& c = r.value();
  EXPECT_FLOAT_EQ(c.rho_c, 0.9f);
  EXPECT_FLOAT_EQ(c.sigma, 0.1f);
  EXPECT_FLOAT_EQ(c.usv_size, 0.04f);
  EXPECT_FLOAT_EQ(c.target_size, 0.2f);
  EXPECT_FLOAT_EQ(c.obstacle_size, 0.25f);
  EXPECT_FLOAT_EQ(c.arena_half_width, 1.0f);
}

// DefaultScenario() is what a file means that sets nothing: a file that sets only K, start
// and targets loads to the same values in every other field. Both come from scenario.proto
// (FromProto); the field counts make a new field fail here until it is added to both.
TEST(ScenarioTest, DefaultScenarioIsAFileThatSetsNothingElse) {
  // 48 with base_file, which the file reader merges away (common/textproto.h).
  EXPECT_EQ(proto::Scenario::descriptor()->field_count(), 48)
      << "a new scenario field: read it in FromProto (sim/scenario.cc) and compare it here";
  EXPECT_EQ(proto::Reward::descriptor()->field_count(), 8);
  Result<ScenarioConfig> r = ScenarioFromText(kValid, "s.textproto");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const ScenarioConfig& f = r.value();
  const ScenarioConfig d = DefaultScenario();
  EXPECT_TRUE(d.name.empty());
  EXPECT_EQ(d.kind, f.kind);
  EXPECT_EQ(d.num_usvs, f.num_usvs);
  EXPECT_EQ(d.arena_half_width, f.arena_half_width);
  EXPECT_EQ(d.start.x, 0.0f);
  EXPECT_EQ(d.start.y, 0.0f);
  EXPECT_EQ(d.start_jitter, f.start_jitter);
  EXPECT_EQ(d.usv_size, f.usv_size);
  EXPECT_EQ(d.usv_mass, f.usv_mass);
  EXPECT_EQ(d.damping, f.damping);
  EXPECT_EQ(d.max_speed, f.max_speed);
  EXPECT_EQ(d.force_scale, f.force_scale);
  EXPECT_EQ(d.dt, f.dt);
  EXPECT_EQ(d.contact_force, f.contact_force);
  EXPECT_EQ(d.contact_margin, f.contact_margin);
  EXPECT_TRUE(d.targets.empty());
  EXPECT_EQ(d.target_size, f.target_size);
  EXPECT_EQ(d.random_targets, f.random_targets);
  EXPECT_EQ(d.static_obstacles.size(), f.static_obstacles.size());
  EXPECT_EQ(d.obstacles_on_path, f.obstacles_on_path);
  EXPECT_EQ(d.canonical_frame, f.canonical_frame);
  EXPECT_EQ(d.reassign_margin, f.reassign_margin);
  EXPECT_EQ(d.min_obstacle_radius, f.min_obstacle_radius);
  EXPECT_EQ(d.wall_features, f.wall_features);
  EXPECT_EQ(d.wall_range, f.wall_range);
  EXPECT_EQ(d.obstacle_rim, f.obstacle_rim);
  EXPECT_EQ(d.residual_apf, f.residual_apf);
  EXPECT_EQ(d.residual_scale, f.residual_scale);
  EXPECT_EQ(d.obstacle_range, f.obstacle_range);
  EXPECT_EQ(d.obstacle_shield, f.obstacle_shield);
  EXPECT_EQ(d.start_region.set, f.start_region.set);
  EXPECT_EQ(d.target_region.set, f.target_region.set);
  EXPECT_EQ(d.obstacle_region.set, f.obstacle_region.set);
  EXPECT_EQ(d.target_spacing, f.target_spacing);
  EXPECT_EQ(d.target_spacing, 2.0f * d.target_size);
  EXPECT_EQ(d.num_dynamic_obstacles, f.num_dynamic_obstacles);
  EXPECT_EQ(d.obstacle_size, f.obstacle_size);
  EXPECT_EQ(d.relocate_every, f.relocate_every);
  EXPECT_EQ(d.drift_speed, f.drift_speed);
  EXPECT_EQ(d.rho_c, f.rho_c);
  EXPECT_EQ(d.sigma, f.sigma);
  EXPECT_EQ(d.reward.leave_penalty, f.reward.leave_penalty);
  EXPECT_EQ(d.reward.collision_penalty, f.reward.collision_penalty);
  EXPECT_EQ(d.reward.threat_penalty, f.reward.threat_penalty);
  EXPECT_EQ(d.reward.k_dis, f.reward.k_dis);
  EXPECT_EQ(d.reward.distance_floor, f.reward.distance_floor);
  EXPECT_EQ(d.reward.shared, f.reward.shared);
  EXPECT_EQ(d.reward.local_ratio, f.reward.local_ratio);
  EXPECT_EQ(d.reward.obstacle_threat_in_target, f.reward.obstacle_threat_in_target);
  EXPECT_EQ(d.observation, f.observation);
  EXPECT_EQ(d.observed_obstacles, f.observed_obstacles);
  EXPECT_EQ(d.observed_neighbours, f.observed_neighbours);
  EXPECT_EQ(d.observed_neighbours, 3);
  EXPECT_EQ(d.agent_slots, f.agent_slots);
  EXPECT_EQ(d.max_steps, f.max_steps);
  EXPECT_EQ(d.end_on_success, f.end_on_success);
  EXPECT_TRUE(d.mix.empty());
  EXPECT_TRUE(f.mix.empty());
}

TEST(ScenarioTest, UnknownFieldNamesFileLineAndField) {
  const std::string e = ErrorOf(std::string(kValid) + "max_stepz: 10\n");
  EXPECT_NE(e.find("s.textproto:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("max_stepz"), std::string::npos) << e;
}

TEST(ScenarioTest, SyntaxErrorNamesTheLine) {
  const std::string e = ErrorOf("num_usvs: 2\ntargets { x: 1\n");
  EXPECT_NE(e.find("s.textproto:3:"), std::string::npos) << e;
}

TEST(ScenarioTest, BadValueNamesTheFieldAndItsLine) {
  const std::string e = ErrorOf(std::string(kValid) + "usv_size: -0.1\n");
  EXPECT_EQ(e, "s.textproto:5: usv_size: must be a finite number > 0 (got -0.1)");
  const std::string nested = ErrorOf(std::string(kValid) + "reward {\n  k_dis: -1\n}\n");
  EXPECT_EQ(nested, "s.textproto:6: reward.k_dis: must be a finite number >= 0 (got -1)");
}

TEST(ScenarioTest, RejectsZeroUsvs) {
  const std::string e = ErrorOf("num_usvs: 0\n");
  EXPECT_EQ(e, "s.textproto:1: num_usvs: must be between 1 and 16 (got 0)");
}

TEST(ScenarioTest, RejectsATargetCountThatDiffersFromK) {
  const std::string e = ErrorOf("num_usvs: 3\ntargets { x: 0.5 }\n");
  EXPECT_NE(e.find("s.textproto:2: targets: needs exactly num_usvs (3) target areas, got 1"),
            std::string::npos)
      << e;
}

TEST(ScenarioTest, RejectsATargetOutsideTheArena) {
  const std::string e = ErrorOf(
      "num_usvs: 2\nstart { y: -0.6 }\ntargets { x: 0.9 y: 0.5 }\ntargets { x: 0 y: 0.5 }\n");
  EXPECT_EQ(e,
            "s.textproto:3: targets[0]: target area (radius target_size) does not fit inside "
            "the arena");
}

TEST(ScenarioTest, RejectsOverlappingTargets) {
  const std::string e = ErrorOf(
      "num_usvs: 2\nstart { y: -0.6 }\ntargets { x: 0 y: 0.5 }\ntargets { x: 0.3 y: 0.5 }\n");
  EXPECT_NE(e.find("s.textproto:4: targets[1]: overlaps targets[0]"), std::string::npos) << e;
}

TEST(ScenarioTest, RejectsMoreObstaclesThanFit) {
  const std::string e = ErrorOf(std::string(kValid) + "num_dynamic_obstacles: 20\n");
  EXPECT_NE(e.find("s.textproto:5: num_dynamic_obstacles: more obstacles than fit"),
            std::string::npos)
      << e;
}

TEST(ScenarioTest, RejectsAStaticObstacleOnATarget) {
  const std::string e =
      ErrorOf(std::string(kValid) + "static_obstacles { center { x: 0.35 y: 0.4 } }\n");
  EXPECT_NE(e.find("s.textproto:5: static_obstacles[0]: overlaps targets[1]"), std::string::npos)
      << e;
}

TEST(ScenarioTest, ObstacleSlotsMayOutnumberTheObstaclesButNotTheLimit) {
  // A scenario without obstacles observed like one with two (a curriculum's first stage).
  Result<ScenarioConfig> r =
      ScenarioFromText(std::string(kValid) + "observed_obstacles: 2\n", "s.textproto");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r.value().observed_obstacles, 2);
  EXPECT_NE(ErrorOf(std::string(kValid) + "observed_obstacles: 65\n").find("observed_obstacles"),
            std::string::npos);
}

TEST(ScenarioTest, MissingFileIsAnErrorNotACrash) {
  Result<ScenarioConfig> r = LoadScenario("/no/such/scenario.textproto");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("cannot open file"), std::string::npos);
}

// Every scenario file shipped (deploy/configs/ and its scenario folders) loads and steps:
// a malformed or unplaceable layout fails here, not in a user's run.
TEST(ScenarioTest, EveryShippedScenarioLoadsAndSteps) {
  int found = 0;
  for (const char* sub : {"", "/fleet", "/fleet_size", "/layouts", "/any_fleet"}) {
    const std::string dir = std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs" + sub;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (entry.path().extension() != ".textproto" || name.rfind("experiment_", 0) == 0) {
        continue;
      }
      ++found;
      Result<ScenarioConfig> cfg = LoadScenario(entry.path().string());
      ASSERT_TRUE(cfg.ok()) << cfg.status().message();
      VecEnv env(cfg.value(), 2, 1, 1);
      env.Reset();
      std::vector<float> actions(2 * env.num_agents() * env.action_dim(), 0.3f);
      for (int step = 0; step < 3; ++step) env.Step(actions.data());
      const size_t n = 2 * static_cast<size_t>(env.num_agents()) * env.obs_dim();
      for (size_t i = 0; i < n; ++i) ASSERT_TRUE(std::isfinite(env.obs()[i])) << name;
    }
  }
  EXPECT_GE(found, 30);
}

// A mix file in deploy/configs/fleet_size, so that its members resolve as shipped.
Result<ScenarioConfig> Mix(const std::string& text) {
  return ScenarioFromText(text, std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/fleet_size/m");
}

// A mix of two paper_2usv members with the given mix settings.
Result<ScenarioConfig> MixOfTwoPaper2Usv(const std::string& settings) {
  return Mix(settings +
             "mix_scenario_files: \"../paper_2usv.textproto\"\n"
             "mix_scenario_files: \"../paper_2usv.textproto\"\n");
}

TEST(ScenarioTest, AMixPadsItsMembersToTheLargestFleetAndObservesThemAlike) {
  const ScenarioConfig mix = testing::LoadDeployConfig("fleet_size/mixed_2_4usv.textproto");
  ASSERT_EQ(mix.mix.size(), 6u);
  EXPECT_EQ(mix.name, "mixed_2_4usv");
  EXPECT_EQ(mix.agent_rows(), 4);
  const int usvs[] = {2, 3, 4, 3, 4, 4};
  for (int m = 0; m < 6; ++m) {
    EXPECT_EQ(mix.Member(m).num_usvs, usvs[m]);
    EXPECT_EQ(mix.Member(m).agent_rows(), 4);
    EXPECT_EQ(mix.Member(m).observation, ScenarioConfig::Observation::kSlots);
    EXPECT_EQ(mix.Member(m).observed_obstacles, 3);
  }
  EXPECT_EQ(mix.Member(5).name, "paper_4usv_dense");
  EXPECT_EQ(&mix.Member(7), &mix.mix[1]);  // env 7 runs member 7 mod 6
}

TEST(ScenarioTest, AMixRefusesWorldFieldsMismatchedObservationsAndTooFewSlots) {
  const std::string members =
      "mix_scenario_files: \"../paper_2usv.textproto\"\n"
      "mix_scenario_files: \"../paper_4usv.textproto\"\n";
  Result<ScenarioConfig> world = Mix(members + "num_usvs: 3\n");
  ASSERT_FALSE(world.ok());
  EXPECT_NE(world.status().message().find("num_usvs: a mix takes its world from its members"),
            std::string::npos)
      << world.status().message();
  // LOCAL observations differ in size with K, and padding needs SLOTS.
  Result<ScenarioConfig> local = Mix(members);
  ASSERT_FALSE(local.ok());
  EXPECT_NE(local.status().message().find("need SLOTS"), std::string::npos)
      << local.status().message();
  Result<ScenarioConfig> few = Mix(members + "observation: SLOTS\nagent_slots: 3\n");
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.status().message().find("agent_slots: is below the 4 USVs"), std::string::npos)
      << few.status().message();
  Result<ScenarioConfig> missing = Mix("mix_scenario_files: \"nowhere.textproto\"\n");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("mix_scenario_files[0]"), std::string::npos)
      << missing.status().message();
  Result<ScenarioConfig> device = Mix("mix_scenario_files: \"/dev/zero\"\n");
  ASSERT_FALSE(device.ok());
  EXPECT_NE(device.status().message().find("/dev/zero is not a scenario file"), std::string::npos)
      << device.status().message();
  EXPECT_TRUE(Mix(members + "observation: SLOTS\nobserved_obstacles: 3\n").ok());
}

// A training mix weighs the reward its own way: each reward field it sets replaces the
// members', the fields it leaves out stay the members' own.
TEST(ScenarioTest, AMixsRewardFieldsReplaceTheMembersFieldByField) {
  const std::string members =
      "observation: SLOTS\nobserved_obstacles: 3\n"
      "mix_scenario_files: \"../paper_2usv.textproto\"\n"
      "mix_scenario_files: \"../paper_4usv.textproto\"\n";
  Result<ScenarioConfig> plain = Mix(members);
  Result<ScenarioConfig> weighed = Mix(members + "reward { leave_penalty: 1 }\n");
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  ASSERT_TRUE(weighed.ok()) << weighed.status().message();
  for (int m = 0; m < 2; ++m) {
    const RewardConfig& a = plain.value().Member(m).reward;
    const RewardConfig& b = weighed.value().Member(m).reward;
    EXPECT_EQ(a.leave_penalty, 5.0f);
    EXPECT_EQ(b.leave_penalty, 1.0f);
    EXPECT_EQ(b.collision_penalty, a.collision_penalty);
    EXPECT_EQ(b.collision_penalty, 10.0f);  // the members' files set it
    EXPECT_EQ(b.threat_penalty, a.threat_penalty);
    EXPECT_EQ(b.k_dis, a.k_dis);
  }
  EXPECT_FALSE(Mix(members + "reward { leave_penalty: -1 }\n").ok());
  Result<ScenarioConfig> holding = Mix(members + "reward { obstacle_threat_in_target: false }\n");
  ASSERT_TRUE(holding.ok()) << holding.status().message();
  for (int m = 0; m < 2; ++m) {
    EXPECT_FALSE(holding.value().Member(m).reward.obstacle_threat_in_target);
    EXPECT_TRUE(plain.value().Member(m).reward.obstacle_threat_in_target);
  }
  EXPECT_NE(ErrorOf("kind: MPE_SIMPLE_SPREAD\nnum_usvs: 2\n"
                    "reward { obstacle_threat_in_target: false }\n")
                .find("reward.obstacle_threat_in_target: the MPE world has no obstacles"),
            std::string::npos);
}

TEST(ScenarioTest, AMixPassesItsReassignMarginOnAndANegativeOneIsNamed) {
  Result<ScenarioConfig> mix = MixOfTwoPaper2Usv("reassign_margin: 0.5\n");
  ASSERT_TRUE(mix.ok()) << mix.status().message();
  for (int m = 0; m < 2; ++m) EXPECT_EQ(mix.value().Member(m).reassign_margin, 0.5f);
  EXPECT_EQ(ErrorOf(std::string(kValid) + "reassign_margin: -0.1\n"),
            "s.textproto:5: reassign_margin: must be a finite number >= 0 (got -0.1)");
}

TEST(ScenarioTest, AMixPassesItsWallFeaturesOnAndTheyNeedTheSlotsObservation) {
  Result<ScenarioConfig> mix =
      MixOfTwoPaper2Usv("observation: SLOTS\nown_position: WALLS\nwall_range: 0.2\n");
  ASSERT_TRUE(mix.ok()) << mix.status().message();
  for (int m = 0; m < 2; ++m) {
    EXPECT_TRUE(mix.value().Member(m).wall_features);
    EXPECT_EQ(mix.value().Member(m).wall_range, 0.2f);
  }
  EXPECT_NE(ErrorOf(std::string(kValid) + "own_position: WALLS\n")
                .find("own_position: WALLS replaces features of the SLOTS observation"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kValid) + "observation: SLOTS\nwall_range: 0\n")
                .find("wall_range: must be a finite number > 0"),
            std::string::npos);
}

TEST(ScenarioTest, AMixPassesItsObstacleOffsetOn) {
  Result<ScenarioConfig> mix = MixOfTwoPaper2Usv("obstacle_offset: RIM\n");
  ASSERT_TRUE(mix.ok()) << mix.status().message();
  for (int m = 0; m < 2; ++m) EXPECT_TRUE(mix.value().Member(m).obstacle_rim);
  EXPECT_NE(ErrorOf(std::string(kValid) + "obstacle_offset: EDGE\n").find("obstacle_offset"),
            std::string::npos);
}

TEST(ScenarioTest, AMixPassesItsActionBaseAndObstacleRangeOnAndBadSettingsAreNamed) {
  Result<ScenarioConfig> mix = MixOfTwoPaper2Usv("action_base: APF\nresidual_scale: 0.5\n");
  ASSERT_TRUE(mix.ok()) << mix.status().message();
  for (int m = 0; m < 2; ++m) {
    EXPECT_TRUE(mix.value().Member(m).residual_apf);
    EXPECT_FLOAT_EQ(mix.value().Member(m).residual_scale, 0.5f);
  }
  EXPECT_NE(ErrorOf(std::string(kValid) + "action_base: APF\nresidual_scale: 0\n")
                .find("residual_scale: must be a finite number > 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kValid) + "action_base: PID\n").find("action_base"),
            std::string::npos);
  Result<ScenarioConfig> ranged = MixOfTwoPaper2Usv("obstacle_range: 0.4\n");
  ASSERT_TRUE(ranged.ok()) << ranged.status().message();
  EXPECT_FLOAT_EQ(ranged.value().Member(0).obstacle_range, 0.4f);
  EXPECT_NE(ErrorOf(std::string(kValid) + "obstacle_range: -1\n")
                .find("obstacle_range: must be a finite number >= 0"),
            std::string::npos);
  // The PAPER observation has no obstacle slots to empty.
  EXPECT_NE(ErrorOf(std::string(kValid) + "observation: PAPER\nobstacle_range: 0.4\n")
                .find("obstacle_range: empties obstacle slots"),
            std::string::npos);
}

TEST(ScenarioTest, AMixPassesItsObstacleShieldOnAndTheMpeWorldRefusesIt) {
  Result<ScenarioConfig> mix = MixOfTwoPaper2Usv("obstacle_shield: true\n");
  ASSERT_TRUE(mix.ok()) << mix.status().message();
  for (int m = 0; m < 2; ++m) EXPECT_TRUE(mix.value().Member(m).obstacle_shield);
  EXPECT_FALSE(ScenarioFromText(kValid, "s").value().obstacle_shield);
  EXPECT_NE(ErrorOf("kind: MPE_SIMPLE_SPREAD\nnum_usvs: 2\nobstacle_shield: true\n")
                .find("obstacle_shield: APF's caps are for the USV world only"),
            std::string::npos);
}

TEST(ScenarioTest, PaddingNeedsTheSlotsObservationAndAtLeastTheFleet) {
  EXPECT_NE(ErrorOf(std::string(kValid) + "agent_slots: 4\n").find("needs observation: SLOTS"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kValid) + "observation: SLOTS\nagent_slots: 1\n")
                .find("agent_slots: must be 0 or between num_usvs (2) and 16"),
            std::string::npos);
  Result<ScenarioConfig> padded =
      ScenarioFromText(std::string(kValid) + "observation: SLOTS\nagent_slots: 4\n", "s");
  ASSERT_TRUE(padded.ok()) << padded.status().message();
  EXPECT_EQ(padded.value().agent_rows(), 4);
}

}  // namespace
}  // namespace flotilla::sim
