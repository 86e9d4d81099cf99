// The training loop in process, on a real ReplayTable filled directly: no DDS, no actors.
#include "learner/training_loop.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/experiment.h"
#include "common/rng.h"
#include "learner/maddpg_trainer.h"

namespace flotilla::learner {
namespace {

using std::chrono::milliseconds;

const EnvSpec kSpec{2, 5, 2};

void Fill(ReplayTable& t, RateLimiter& limiter, int rows) {
  Rng rng(4, 0);
  std::vector<float> o(rows * 10), a(rows * 4), r(rows * 2);
  std::vector<uint8_t> d(rows * 2, 0);
  for (float& x : o) x = rng.Uniform(-1, 1);
  for (float& x : a) x = rng.Uniform(-1, 1);
  for (float& x : r) x = rng.Uniform(-1, 0);
  t.Insert({o.data(), a.data(), r.data(), o.data(), d.data(), rows, 0, 1});
  limiter.Inserted(rows);
}

struct Fixture {
  Fixture()
      : table(kSpec, 1000, 1),
        limiter({/*samples_per_insert=*/4, /*min_size_to_sample=*/100, /*error_buffer=*/400},
                /*batch=*/32),
        trainer(Small(), kSpec) {}
  static TrainerSettings Small() {
    TrainerSettings t = DefaultExperiment().learner.trainer;
    t.batch_size = 32;
    t.actor_hidden = {8};
    t.critic_hidden = {8};
    return t;
  }
  ReplayTable table;
  RateLimiter limiter;
  MaddpgTrainer trainer;
  std::vector<uint64_t> published;
};

TEST(TrainingLoopTest, TrainsOnlyWhatTheLimiterAllowsAndPublishesEveryNUpdates) {
  Fixture f;
  TrainingLoop loop({&f.table, &f.limiter, &f.trainer,
                     [&f](const PolicyParams& p, uint64_t version) {
                       EXPECT_EQ(p.agents.size(), 2u);
                       f.published.push_back(version);
                       return Status::Ok();
                     }},
                    /*publish_every=*/3, /*version=*/0);
  Result<bool> none = loop.Step(milliseconds(0));
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none.value()) << "no update before min_size_to_sample";
  Fill(f.table, f.limiter, 100);
  // 100 items * 4 samples per insert + 400 slack = 800 sampled items = 25 batches of 32.
  int updates = 0;
  while (true) {
    Result<bool> r = loop.Step(milliseconds(0));
    ASSERT_TRUE(r.ok());
    if (!r.value()) break;
    ++updates;
  }
  EXPECT_EQ(updates, 12);
  EXPECT_EQ(loop.updates(), 12);
  EXPECT_EQ(f.published, (std::vector<uint64_t>{3, 6, 9, 12}));
  EXPECT_EQ(loop.version(), 12u);
  EXPECT_TRUE(std::isfinite(loop.last_stats().critic_loss));
}

TEST(TrainingLoopTest, AFailedPublishIsTheStepsError) {
  Fixture f;
  TrainingLoop loop({&f.table, &f.limiter, &f.trainer,
                     [](const PolicyParams&, uint64_t) { return Status::Transport("gone"); }},
                    /*publish_every=*/1, /*version=*/0);
  Fill(f.table, f.limiter, 100);
  Result<bool> r = loop.Step(milliseconds(0));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "gone");
  EXPECT_EQ(f.trainer.updates(), 1);
}

TEST(TrainingLoopTest, LagStatsCountRowsFromANewerVersionAsNoLag) {
  const UpdateStats s = LagStats({5, 3, 7, 6}, /*current=*/6);
  EXPECT_DOUBLE_EQ(s.lag_mean, (1 + 3 + 0 + 0) / 4.0);
  EXPECT_EQ(s.lag_max, 3u);
  EXPECT_EQ(LagStats({}, 6).lag_mean, 0.0);
}

}  // namespace
}  // namespace flotilla::learner
