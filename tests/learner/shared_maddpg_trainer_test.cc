#include "learner/shared_maddpg_trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/experiment.h"
#include "common/rng.h"
#include "learner/maddpg_trainer.h"
#include "learner/replay_table.h"

namespace flotilla::learner {
namespace {

constexpr int kRows = 4, kObs = 6, kAct = 2;
const EnvSpec kSpec{kRows, kObs, kAct};
// Rows as SLOTS writes them (feature 0 flags a USV; the layout's groups matter only to a
// set-based actor, which these tests do not use).
const EntityLayout kSlots{1, {{1, 1, kObs - 1}}};

TrainerSettings Settings() {
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 32;
  c.shared = true;
  c.actor_hidden = {16, 16};
  c.critic_hidden = {16, 12};
  c.seed = 7;
  return c;
}

// Observation rows as SLOTS writes them: feature 0 is 1 for the first `usvs` rows; padded
// rows get `pad` everywhere else (0 in a real batch; garbage shows what they may not move).
void FillRows(Rng& rng, int usvs, float pad, float* obs) {
  for (int r = 0; r < kRows; ++r) {
    for (int f = 0; f < kObs; ++f) {
      const bool usv = r < usvs;
      obs[r * kObs + f] = f == 0 ? (usv ? 1.0f : 0.0f) : (usv ? rng.Uniform(-1, 1) : pad);
    }
  }
}

// n transitions of fleets of 2-4 USVs padded to kRows; `pad` fills every padded value. A
// USV's reward is random, or with `learnable` a function of its own observation and action.
void Fill(ReplayTable& table, int n, float pad, bool learnable = false) {
  Rng data(11, 0), junk(12, 0);
  for (int t = 0; t < n; ++t) {
    const int usvs = 2 + t % 3;
    std::vector<float> o(kRows * kObs), next(kRows * kObs), a(kRows * kAct), r(kRows);
    std::vector<uint8_t> term(kRows, 0);
    FillRows(data, usvs, pad, o.data());
    FillRows(data, usvs, pad, next.data());
    for (int i = 0; i < kRows; ++i) {
      const bool usv = i < usvs;
      for (int j = 0; j < kAct; ++j) {
        a[i * kAct + j] = usv ? data.Uniform(-1, 1) : pad * junk.Uniform(-1, 1);
      }
      const float own = 0.5f * a[i * kAct] + 0.5f * o[i * kObs + 1];
      r[i] = usv ? (learnable ? own : data.Uniform(-1, 1)) : 100.0f * pad;
      term[i] = usv ? (t % 7 == 0) : (pad != 0.0f);
    }
    table.Insert({o.data(), a.data(), r.data(), next.data(), term.data(), 1, 0, 0});
  }
}

// Two tables of the same n transitions (sampled by the same seed), so that two trainers
// updated in lockstep, one on each, see the same batches.
struct TwinTables {
  TwinTables(int n, uint64_t seed) : a(kSpec, 1000, seed), b(kSpec, 1000, seed) {
    Fill(a, n, 0.0f);
    Fill(b, n, 0.0f);
  }
  ReplayTable a, b;
};

// Sum of |a_i - b_i|: how far one layer's weights moved from another's.
double L1Distance(const std::vector<float>& a, const std::vector<float>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d += std::fabs(a[i] - b[i]);
  return d;
}

TEST(SharedMaddpgTrainerTest, TheCriticIgnoresTheOthersOrderAndThePaddedRows) {
  SharedMaddpgTrainer trainer(Settings(), kSpec, kSlots);
  Rng rng(3, 0);
  std::vector<float> obs(kRows * kObs), act(kRows * kAct);
  FillRows(rng, 3, 0.0f, obs.data());
  for (float& a : act) a = rng.Uniform(-1, 1);
  const std::vector<float> q = trainer.Q(obs, act, 1, kRows);
  ASSERT_EQ(q.size(), static_cast<size_t>(kRows));
  EXPECT_EQ(q[3], 0.0f);  // padded
  // Swap USVs 1 and 2: their Q values swap, USV 0's stays.
  std::vector<float> obs2 = obs, act2 = act;
  std::swap_ranges(obs2.begin() + kObs, obs2.begin() + 2 * kObs, obs2.begin() + 2 * kObs);
  std::swap_ranges(act2.begin() + kAct, act2.begin() + 2 * kAct, act2.begin() + 2 * kAct);
  const std::vector<float> q2 = trainer.Q(obs2, act2, 1, kRows);
  EXPECT_NEAR(q2[0], q[0], 1e-6);
  EXPECT_NEAR(q2[1], q[2], 1e-6);
  EXPECT_NEAR(q2[2], q[1], 1e-6);
  // Whatever the padded row's action is, and without the padded row at all.
  act2 = act;
  act2[3 * kAct] = 0.9f;
  EXPECT_NEAR(trainer.Q(obs, act2, 1, kRows)[0], q[0], 1e-6);
  const std::vector<float> obs3(obs.begin(), obs.begin() + 3 * kObs);
  const std::vector<float> act3(act.begin(), act.begin() + 3 * kAct);
  const std::vector<float> q3 = trainer.Q(obs3, act3, 1, 3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(q3[i], q[i], 1e-6) << i;
  // The other agents matter (so the mean is not a constant).
  act2 = act;
  act2[kAct] = -act2[kAct];
  EXPECT_GT(std::fabs(trainer.Q(obs, act2, 1, kRows)[0] - q[0]), 1e-6);
}

// LOCAL and PAPER rows start with the USV's x position, which is no padding flag: without a
// SLOTS layout every row is a USV, wherever it stands.
TEST(SharedMaddpgTrainerTest, WithoutASlotsLayoutEveryRowIsAUsv) {
  SharedMaddpgTrainer trainer(Settings(), kSpec);
  Rng rng(5, 0);
  std::vector<float> obs(kRows * kObs), act(kRows * kAct);
  for (float& o : obs) o = rng.Uniform(-1, 1);
  for (int r = 0; r < kRows; ++r) obs[r * kObs] = -0.3f;  // x = -0.3: left of centre
  for (float& a : act) a = rng.Uniform(-1, 1);
  const std::vector<float> q = trainer.Q(obs, act, 1, kRows);
  for (int r = 0; r < kRows; ++r) EXPECT_NE(q[r], 0.0f) << "row " << r;
  // With the layout the same rows read as padding (feature 0 is 0.5 or less).
  SharedMaddpgTrainer slots(Settings(), kSpec, kSlots);
  EXPECT_EQ(slots.Q(obs, act, 1, kRows)[0], 0.0f);
}

TEST(SharedMaddpgTrainerTest, WhatPaddedRowsHoldChangesNoUpdate) {
  ReplayTable clean(kSpec, 1000, 5), garbage(kSpec, 1000, 5);
  Fill(clean, 300, 0.0f);
  Fill(garbage, 300, 3.0f);
  SharedMaddpgTrainer a(Settings(), kSpec, kSlots), b(Settings(), kSpec, kSlots);
  for (int u = 0; u < 5; ++u) {
    const UpdateStats sa = a.Update(clean, 1);
    const UpdateStats sb = b.Update(garbage, 1);
    EXPECT_TRUE(std::isfinite(sa.critic_loss) && std::isfinite(sa.actor_loss));
    EXPECT_NEAR(sa.critic_loss, sb.critic_loss, 1e-6);
    EXPECT_NEAR(sa.actor_loss, sb.actor_loss, 1e-6);
  }
  EXPECT_EQ(a.updates(), 5);
  const PolicyParams pa = a.Policy(), pb = b.Policy();
  ASSERT_EQ(pa.agents.size(), 1u);
  const std::vector<float>& wa = pa.agents[0][0].weight;
  const std::vector<float>& wb = pb.agents[0][0].weight;
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_NEAR(wa[i], wb[i], 1e-6) << i;
  // And the updates did move the actor.
  const PolicyParams fresh = SharedMaddpgTrainer(Settings(), kSpec, kSlots).Policy();
  EXPECT_GT(L1Distance(wa, fresh.agents[0][0].weight), 1e-3);
}

TEST(SharedMaddpgTrainerTest, TwoWorkersMakeTheUpdateOfOne) {
  TwinTables tables(300, 5);
  ReplayTable &t1 = tables.a, &t2 = tables.b;
  TrainerSettings two = Settings();
  two.threads = 2;
  SharedMaddpgTrainer a(Settings(), kSpec, kSlots), b(two, kSpec, kSlots);
  for (int u = 0; u < 4; ++u) {
    const UpdateStats sa = a.Update(t1, 1), sb = b.Update(t2, 1);
    EXPECT_NEAR(sa.critic_loss, sb.critic_loss, 1e-5);
    EXPECT_NEAR(sa.actor_loss, sb.actor_loss, 1e-5);
  }
  const std::vector<float> wa = a.Policy().agents[0][1].weight;
  const std::vector<float> wb = b.Policy().agents[0][1].weight;
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_NEAR(wa[i], wb[i], 1e-5) << i;
}

TEST(SharedMaddpgTrainerTest, TheCriticFitsAFixedBatch) {
  ReplayTable table(kSpec, 1000, 5);
  Fill(table, 200, 0.0f, /*learnable=*/true);
  TrainerSettings s = Settings();
  s.gamma = 0.0;  // Q regresses onto the reward itself
  SharedMaddpgTrainer trainer(s, kSpec, kSlots);
  double first = 0, last = 0;
  for (int u = 0; u < 400; ++u) {
    const double loss = trainer.Update(table, 1).critic_loss;
    if (u < 20) first += loss / 20;
    if (u >= 380) last += loss / 20;
  }
  EXPECT_LT(last, 0.1 * first) << first << " -> " << last;
}

TEST(SharedMaddpgTrainerTest, ACheckpointRestoresItAndAPerAgentOneIsRefused) {
  ReplayTable table(kSpec, 1000, 5);
  Fill(table, 100, 0.0f);
  SharedMaddpgTrainer trainer(Settings(), kSpec, kSlots);
  for (int u = 0; u < 3; ++u) trainer.Update(table, 1);
  const std::string path = ::testing::TempDir() + "/shared_trainer.pt";
  ASSERT_TRUE(trainer.Save(path, nullptr).ok());
  SharedMaddpgTrainer restored(Settings(), kSpec, kSlots);
  ASSERT_TRUE(restored.Load(path, false).ok());
  EXPECT_EQ(restored.updates(), 3);
  Rng rng(1, 0);
  std::vector<float> obs(2 * kRows * kObs);
  for (float& o : obs) o = rng.Uniform(-1, 1);
  EXPECT_EQ(restored.Act(obs, 2, kRows), trainer.Act(obs, 2, kRows));
  // The next update is the same, Adam's state included.
  TwinTables tables(100, 9);
  ReplayTable &t1 = tables.a, &t2 = tables.b;
  EXPECT_EQ(trainer.Update(t1, 1).critic_loss, restored.Update(t2, 1).critic_loss);

  TrainerSettings per_agent = Settings();
  per_agent.shared = false;
  MaddpgTrainer other(per_agent, kSpec);
  const std::string other_path = ::testing::TempDir() + "/per_agent_trainer.pt";
  ASSERT_TRUE(other.Save(other_path, nullptr).ok());
  const Status s = restored.Load(other_path, false);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not a shared-actor trainer checkpoint"), std::string::npos)
      << s.message();
  EXPECT_EQ(restored.updates(), 4);  // left as it was
  std::remove(path.c_str());
  std::remove(other_path.c_str());
}

TEST(SharedMaddpgTrainerTest, WithoutTheCentralisedCriticAnAgentsQIgnoresTheOthers) {
  TrainerSettings s = Settings();
  s.centralised = false;  // independent DDPG with the shared actor
  SharedMaddpgTrainer trainer(s, kSpec, kSlots);
  Rng rng(3, 0);
  std::vector<float> obs(kRows * kObs), act(kRows * kAct);
  FillRows(rng, 4, 0.0f, obs.data());
  for (float& a : act) a = rng.Uniform(-1, 1);
  const std::vector<float> q = trainer.Q(obs, act, 1, kRows);
  std::vector<float> other = act, other_obs = obs;
  other[kAct] = -other[kAct];
  other_obs[kObs + 1] += 0.5f;
  EXPECT_EQ(trainer.Q(other_obs, other, 1, kRows)[0], q[0]);
  other[0] = -other[0];  // its own action does count
  EXPECT_NE(trainer.Q(obs, other, 1, kRows)[0], q[0]);
}

// Independent DDPG trains: its critic's other-agent encoder takes no part (and gets no
// gradient), with one worker and with two.
TEST(SharedMaddpgTrainerTest, WithoutTheCentralisedCriticTheUpdateTrainsTheActor) {
  for (int threads : {1, 2}) {
    TrainerSettings s = Settings();
    s.centralised = false;
    s.threads = threads;
    ReplayTable table(kSpec, 1000, 5);
    Fill(table, 300, 0.0f);
    SharedMaddpgTrainer trainer(s, kSpec, kSlots);
    const std::vector<float> before = trainer.Policy().agents[0][0].weight;
    for (int u = 0; u < 3; ++u) {
      const UpdateStats st = trainer.Update(table, 1);
      EXPECT_TRUE(std::isfinite(st.critic_loss) && std::isfinite(st.actor_loss)) << threads;
    }
    EXPECT_EQ(trainer.updates(), 3) << threads;
    EXPECT_NE(trainer.Policy().agents[0][0].weight, before) << threads;
  }
}

// Actor weights after `updates` updates on the same data.
std::vector<float> ActorAfter(const TrainerSettings& s, int updates) {
  ReplayTable table(kSpec, 1000, 5);
  Fill(table, 300, 0.0f);
  SharedMaddpgTrainer trainer(s, kSpec, kSlots);
  for (int u = 0; u < updates; ++u) {
    const UpdateStats st = trainer.Update(table, 1);
    EXPECT_TRUE(std::isfinite(st.critic_loss) && std::isfinite(st.actor_loss));
  }
  return trainer.Policy().agents[0][0].weight;
}

TEST(SharedMaddpgTrainerTest, TheTd3OptionsDelayTheActorAndChangeTheCriticTarget) {
  TrainerSettings td3 = Settings();
  td3.twin_critics = true;
  td3.target_noise = 0.2f;
  td3.target_noise_clip = 0.5f;
  td3.policy_delay = 2;
  // The actor moves on updates 0, 2, 4, ...: after 2 updates it is where it was after 1.
  EXPECT_EQ(ActorAfter(td3, 2), ActorAfter(td3, 1));
  EXPECT_NE(ActorAfter(td3, 3), ActorAfter(td3, 2));
  // Seeded: the same settings train the same networks.
  EXPECT_EQ(ActorAfter(td3, 5), ActorAfter(td3, 5));
  // Each option changes what the critic learns, so the actor's later steps differ.
  TrainerSettings plain = Settings();
  plain.policy_delay = 2;
  TrainerSettings twin = plain, noisy = plain;
  twin.twin_critics = true;
  noisy.target_noise = 0.2f;
  noisy.target_noise_clip = 0.5f;
  const std::vector<float> base = ActorAfter(plain, 5);
  EXPECT_NE(ActorAfter(twin, 5), base);
  EXPECT_NE(ActorAfter(noisy, 5), base);
}

// The pre-tanh penalty pulls every action towards 0.
TEST(SharedMaddpgTrainerTest, ThePreactivationPenaltyPullsTheActionsTowardsZero) {
  TrainerSettings plain = Settings();
  plain.actor_lr = 0.01;
  TrainerSettings penalised = plain;
  penalised.preactivation_l2 = 10;
  EXPECT_NE(ActorAfter(penalised, 3), ActorAfter(plain, 3));
  auto mean_abs_action = [](const TrainerSettings& s) {
    ReplayTable table(kSpec, 1000, 5);
    Fill(table, 300, 0.0f);
    SharedMaddpgTrainer trainer(s, kSpec, kSlots);
    for (int u = 0; u < 40; ++u) trainer.Update(table, 1);
    Rng rng(3, 0);
    std::vector<float> obs(16 * kRows * kObs);
    for (int i = 0; i < 16; ++i) FillRows(rng, kRows, 0.0f, obs.data() + i * kRows * kObs);
    double sum = 0;
    const std::vector<float> a = trainer.Act(obs, 16, kRows);
    for (float x : a) sum += std::fabs(x);
    return sum / static_cast<double>(a.size());
  };
  EXPECT_LT(mean_abs_action(penalised), 0.5 * mean_abs_action(plain));
}

TEST(SharedMaddpgTrainerTest, ATwinCriticCheckpointRestoresBothAndIsRefusedByASingleOne) {
  ReplayTable table(kSpec, 1000, 5);
  Fill(table, 100, 0.0f);
  TrainerSettings twin = Settings();
  twin.twin_critics = true;
  SharedMaddpgTrainer trainer(twin, kSpec, kSlots);
  for (int u = 0; u < 3; ++u) trainer.Update(table, 1);
  const std::string path = ::testing::TempDir() + "/twin_trainer.pt";
  ASSERT_TRUE(trainer.Save(path, nullptr).ok());
  SharedMaddpgTrainer restored(twin, kSpec, kSlots);
  ASSERT_TRUE(restored.Load(path, false).ok());
  TwinTables tables(100, 9);
  ReplayTable &t1 = tables.a, &t2 = tables.b;
  EXPECT_EQ(trainer.Update(t1, 1).critic_loss, restored.Update(t2, 1).critic_loss);
  SharedMaddpgTrainer single(Settings(), kSpec, kSlots);
  ASSERT_TRUE(single.Save(path, nullptr).ok());
  const Status st = restored.Load(path, false);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("pooled_critic2"), std::string::npos) << st.message();
  std::remove(path.c_str());
}

TEST(SharedMaddpgTrainerTest, TheTargetActorIsExportedAndLagsTheActor) {
  ReplayTable table(kSpec, 1000, 5);
  Fill(table, 300, 0.0f);
  SharedMaddpgTrainer trainer(Settings(), kSpec, kSlots);
  EXPECT_EQ(trainer.TargetPolicy().agents[0][0].weight, trainer.Policy().agents[0][0].weight);
  for (int u = 0; u < 5; ++u) trainer.Update(table, 1);
  const PolicyParams target = trainer.TargetPolicy();
  ASSERT_EQ(target.agents.size(), 1u);
  EXPECT_NE(target.agents[0][0].weight, trainer.Policy().agents[0][0].weight);
}

TEST(SharedMaddpgTrainerTest, TheAverageActorLagsTheTargetActorAndChangesNoUpdate) {
  TwinTables tables(300, 5);
  ReplayTable &t1 = tables.a, &t2 = tables.b;
  TrainerSettings averaged = Settings();
  averaged.average_tau = 0.001;
  SharedMaddpgTrainer plain(Settings(), kSpec, kSlots), trainer(averaged, kSpec, kSlots);
  EXPECT_TRUE(plain.AveragePolicy().agents.empty());
  const std::vector<float> start = trainer.Policy().agents[0][0].weight;
  EXPECT_EQ(trainer.AveragePolicy().agents[0][0].weight, start);
  for (int u = 0; u < 5; ++u) {
    EXPECT_EQ(plain.Update(t1, 1).critic_loss, trainer.Update(t2, 1).critic_loss) << u;
  }
  EXPECT_EQ(plain.Policy().agents[0][0].weight, trainer.Policy().agents[0][0].weight);
  // Each step moves the average a tenth as far as the target towards the actor, so it stays
  // nearer the start than the target does.
  const double to_average = L1Distance(trainer.AveragePolicy().agents[0][0].weight, start);
  EXPECT_GT(to_average, 0.0);
  EXPECT_LT(to_average, L1Distance(trainer.TargetPolicy().agents[0][0].weight, start));
}

TEST(SharedMaddpgTrainerTest, ACheckpointKeepsTheAverageAndOneWithoutItStartsItAtTheActor) {
  ReplayTable table(kSpec, 1000, 5);
  Fill(table, 300, 0.0f);
  TrainerSettings averaged = Settings();
  averaged.average_tau = 0.001;
  SharedMaddpgTrainer trainer(averaged, kSpec, kSlots);
  for (int u = 0; u < 5; ++u) trainer.Update(table, 1);
  const std::string path = ::testing::TempDir() + "/average_trainer.pt";
  ASSERT_TRUE(trainer.Save(path, nullptr).ok());
  SharedMaddpgTrainer restored(averaged, kSpec, kSlots);
  ASSERT_TRUE(restored.Load(path, false).ok());
  EXPECT_EQ(restored.AveragePolicy().agents[0][0].weight,
            trainer.AveragePolicy().agents[0][0].weight);
  EXPECT_NE(restored.AveragePolicy().agents[0][0].weight, restored.Policy().agents[0][0].weight);
  // An earlier stage trained without the average: it starts at that run's actor.
  SharedMaddpgTrainer without(Settings(), kSpec, kSlots);
  for (int u = 0; u < 5; ++u) without.Update(table, 1);
  ASSERT_TRUE(without.Save(path, nullptr).ok());
  ASSERT_TRUE(restored.Load(path, true).ok());
  EXPECT_EQ(restored.AveragePolicy().agents[0][0].weight, without.Policy().agents[0][0].weight);
  std::remove(path.c_str());
}

TEST(SharedMaddpgTrainerTest, PaddingAFleetToMoreRowsChangesNoUpdate) {
  // The same 2-USV transitions, once as 2 rows and once padded to 4 (all-zero rows).
  const EnvSpec two{2, kObs, kAct};
  ReplayTable narrow(two, 1000, 5), padded(kSpec, 1000, 5);
  Rng data(11, 0);
  for (int t = 0; t < 300; ++t) {
    std::vector<float> o(kRows * kObs, 0.0f), next(kRows * kObs, 0.0f), a(kRows * kAct, 0.0f),
        r(kRows, 0.0f);
    std::vector<uint8_t> term(kRows, 0);
    FillRows(data, 2, 0.0f, o.data());
    FillRows(data, 2, 0.0f, next.data());
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < kAct; ++j) a[i * kAct + j] = data.Uniform(-1, 1);
      r[i] = data.Uniform(-1, 1);
      term[i] = t % 7 == 0;
    }
    padded.Insert({o.data(), a.data(), r.data(), next.data(), term.data(), 1, 0, 0});
    narrow.Insert({o.data(), a.data(), r.data(), next.data(), term.data(), 1, 0, 0});
  }
  TrainerSettings two_workers = Settings();
  two_workers.threads = 2;
  SharedMaddpgTrainer a(two_workers, two, kSlots), b(two_workers, kSpec, kSlots);
  for (int u = 0; u < 5; ++u) {
    const UpdateStats sa = a.Update(narrow, 1), sb = b.Update(padded, 1);
    EXPECT_NEAR(sa.critic_loss, sb.critic_loss, 1e-5) << u;
    EXPECT_NEAR(sa.actor_loss, sb.actor_loss, 1e-5) << u;
  }
  const std::vector<float> wa = a.Policy().agents[0][0].weight;
  const std::vector<float> wb = b.Policy().agents[0][0].weight;
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_NEAR(wa[i], wb[i], 1e-5) << i;
}

}  // namespace
}  // namespace flotilla::learner
