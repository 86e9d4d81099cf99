#include "learner/learner_group.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/checksum.h"
#include "common/experiment.h"
#include "common/rng.h"
#include "learner/compute_threads.h"
#include "learner/maddpg_trainer.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "learner/shared_maddpg_trainer.h"
#include "learner/training_loop.h"
#include "learner/vote_carrier.h"

namespace flotilla::learner {
namespace {

using std::chrono::milliseconds;

// A pipe that carries fixed-size values between the test (rank 0) and its forked peer.
class Channel {
 public:
  Channel() { EXPECT_EQ(pipe(fd_), 0); }
  ~Channel() {
    close(fd_[0]);
    close(fd_[1]);
  }
  template <class T>
  void Send(const T& v) {
    EXPECT_EQ(write(fd_[1], &v, sizeof v), static_cast<ssize_t>(sizeof v));
  }
  // False when nothing arrives within the deadline (the peer died or hung).
  template <class T>
  bool Receive(T* v, milliseconds deadline = milliseconds(20000)) {
    pollfd p{fd_[0], POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(deadline.count())) != 1) return false;
    return read(fd_[0], v, sizeof *v) == static_cast<ssize_t>(sizeof *v);
  }

 private:
  int fd_[2] = {-1, -1};
};

// Runs `peer` as rank 1 in a forked process (its exit code is its result) and `self` as
// rank 0 here, the store's port passed from rank 0 to rank 1 through `port`. Returns the
// peer's exit code. Forked before rank 0 starts any thread, so the child is single-threaded.
int WithPeer(Channel& port, const std::function<int(LearnerGroup&)>& peer,
             const std::function<void(LearnerGroup&)>& self, milliseconds timeout) {
  // As flotilla-learner does: a write to a peer that exited fails with EPIPE instead.
  ::signal(SIGPIPE, SIG_IGN);
  const pid_t pid = fork();
  if (pid == 0) {
    uint16_t p = 0;
    if (!port.Receive(&p)) _exit(90);
    GroupSettings s;
    s.rank = 1;
    s.world_size = 2;
    s.store_port = p;
    s.timeout = timeout;
    auto group = LearnerGroup::Join(s);
    if (!group.ok()) _exit(91);
    _exit(peer(*group.value()));
  }
  GroupSettings s;
  s.world_size = 2;
  s.timeout = timeout;
  auto group = LearnerGroup::Join(s, [&](uint16_t p) { port.Send(p); });
  EXPECT_TRUE(group.ok()) << group.status().message();
  if (group.ok()) self(*group.value());
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, 0), pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::vector<float> RankData(int rank, size_t n) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) {
    v[i] = static_cast<float>(rank + 1) * (static_cast<float>(i % 977) * 1e-3f - 0.4f) +
           static_cast<float>(rank) * 1e-7f * static_cast<float>(i);
  }
  return v;
}

uint64_t Digest(const std::vector<float>& v) {
  Checksum c;
  c.Add(v.data(), v.size() * sizeof(float));
  return c.value();
}

TEST(LearnerGroupTest, AllReduceSumGivesBothRanksTheSameSumToTheBit) {
  const size_t n = 100003;  // not a multiple of any chunk size
  Channel port, result;
  std::vector<float> mine = RankData(0, n);
  const int peer = WithPeer(
      port,
      [&](LearnerGroup& g) {
        std::vector<float> theirs = RankData(1, n);
        if (!g.AllReduceSum(theirs.data(), n).ok()) return 92;
        result.Send(Digest(theirs));
        return 0;
      },
      [&](LearnerGroup& g) {
        EXPECT_EQ(g.rank(), 0);
        EXPECT_EQ(g.world_size(), 2);
        const Status s = g.AllReduceSum(mine.data(), n);
        EXPECT_TRUE(s.ok()) << s.message();
      },
      milliseconds(20000));
  ASSERT_EQ(peer, 0);
  const std::vector<float> a = RankData(0, n), b = RankData(1, n);
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(mine[i], a[i] + b[i]) << "element " << i;
  uint64_t theirs = 0;
  ASSERT_TRUE(result.Receive(&theirs));
  EXPECT_EQ(theirs, Digest(mine));
}

// What ranks that resumed at different updates use to take rank 0's networks.
TEST(LearnerGroupTest, BroadcastHandsRankZerosBytesToEveryRankAndAllGatherEveryRanksValue) {
  Channel port;
  const std::string state("rank 0's state\0and more", 23);
  const int peer = WithPeer(
      port,
      [&](LearnerGroup& g) {
        Result<std::vector<int64_t>> all = g.AllGather(11);
        if (!all.ok() || all.value() != std::vector<int64_t>{5, 11}) return 91;
        std::string bytes = "rank 1's own, longer than rank 0's";
        if (!g.Broadcast(&bytes).ok()) return 92;
        return bytes == state ? 0 : 93;
      },
      [&](LearnerGroup& g) {
        Result<std::vector<int64_t>> all = g.AllGather(5);
        ASSERT_TRUE(all.ok()) << all.status().message();
        EXPECT_EQ(all.value(), (std::vector<int64_t>{5, 11}));
        std::string bytes = state;
        ASSERT_TRUE(g.Broadcast(&bytes).ok());
        EXPECT_EQ(bytes, state);
      },
      milliseconds(20000));
  EXPECT_EQ(peer, 0);
}

TEST(LearnerGroupTest, TheAgreementCheckNamesTheRankThatDiffers) {
  Channel port;
  const int peer = WithPeer(
      port,
      [](LearnerGroup& g) {
        if (!g.CheckAgreement(42, 100).ok()) return 93;
        return g.CheckAgreement(43, 200).ok() ? 94 : 0;
      },
      [](LearnerGroup& g) {
        const Status same = g.CheckAgreement(42, 100);
        EXPECT_TRUE(same.ok()) << same.message();
        const Status differ = g.CheckAgreement(7, 200);
        ASSERT_FALSE(differ.ok());
        EXPECT_NE(differ.message().find("after 200 updates rank 1's networks differ from rank 0's"),
                  std::string::npos)
            << differ.message();
      },
      milliseconds(20000));
  EXPECT_EQ(peer, 0);
}

TEST(LearnerGroupTest, ARankThatStopsFailsTheOtherWithOneLine) {
  Channel port;
  std::vector<float> data(1000, 1.0f);
  const int peer = WithPeer(
      // The peer takes part in one collective (so both have joined), then exits.
      port, [](LearnerGroup& g) { return g.CheckAgreement(1, 0).ok() ? 0 : 97; },
      [&](LearnerGroup& g) {
        ASSERT_TRUE(g.CheckAgreement(1, 0).ok());
        const Status s = g.AllReduceSum(data.data(), data.size());
        ASSERT_FALSE(s.ok());
        EXPECT_NE(s.message().find("rank 0 of 2: a gradient all-reduce failed"), std::string::npos)
            << s.message();
        EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
        // The failure stays, and a later call does not wait for the gone rank again.
        EXPECT_EQ(g.status().message(), s.message());
        EXPECT_EQ(g.AllReduceSum(data.data(), data.size()).message(), s.message());
      },
      milliseconds(3000));
  EXPECT_EQ(peer, 0);
}

TEST(LearnerGroupTest, BadSettingsAndAnAbsentStoreAreNamed) {
  GroupSettings s;
  s.rank = 2;
  s.world_size = 2;
  auto outside = LearnerGroup::Join(s);
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.status().message().find("rank 2 is not in a group of 2"), std::string::npos);

  s.rank = 1;
  s.store_port = 0;
  auto no_port = LearnerGroup::Join(s);
  ASSERT_FALSE(no_port.ok());
  EXPECT_NE(no_port.status().message().find("needs the store's port"), std::string::npos);

  // A port that a store held a moment ago and nobody holds now.
  uint16_t closed = 0;
  {
    GroupSettings alone;
    alone.world_size = 2;
    alone.timeout = milliseconds(200);
    auto group = LearnerGroup::Join(alone, [&](uint16_t p) { closed = p; });
    ASSERT_FALSE(group.ok());  // nobody joined it
    EXPECT_NE(group.status().message().find("the others did not all join"), std::string::npos)
        << group.status().message();
  }
  ASSERT_NE(closed, 0);
  s.store_port = closed;
  s.timeout = milliseconds(1000);
  auto absent = LearnerGroup::Join(s);
  ASSERT_FALSE(absent.ok());
  EXPECT_NE(absent.status().message().find("cannot reach the store at 127.0.0.1:" +
                                           std::to_string(closed)),
            std::string::npos)
      << absent.status().message();
}

// Random transitions of a K-agent fleet, the same for a seed.
void Fill(ReplayTable& t, int agents, int n, uint64_t seed) {
  Rng rng(seed, 0);
  for (int i = 0; i < n; ++i) {
    std::vector<float> o(agents * 4), a(agents * 2), r(agents), next(agents * 4);
    std::vector<uint8_t> d(agents, 0);
    for (int k = 0; k < agents; ++k) {
      o[k * 4] = 1.0f;  // the USV flag of a SLOTS row, which the shared trainer reads
      for (int j = 1; j < 4; ++j) o[k * 4 + j] = rng.Uniform(-1, 1);
      next[k * 4] = 1.0f;
      for (int j = 1; j < 4; ++j) next[k * 4 + j] = rng.Uniform(-1, 1);
      for (int j = 0; j < 2; ++j) a[k * 2 + j] = rng.Uniform(-1, 1);
      r[k] = rng.Uniform(-1, 0);
      d[k] = rng.Uniform() < 0.2f;
    }
    t.Insert({o.data(), a.data(), r.data(), next.data(), d.data(), 1, 0, 0});
  }
}

std::vector<float> Weights(const PolicyParams& p) {
  std::vector<float> all;
  for (const auto& agent : p.agents) {
    for (const DenseLayer& l : agent) {
      all.insert(all.end(), l.weight.begin(), l.weight.end());
      all.insert(all.end(), l.bias.begin(), l.bias.end());
    }
  }
  return all;
}

TrainerSettings Small(bool shared) {
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 32;  // each rank's share
  c.actor_hidden = {16};
  c.critic_hidden = {16, 16};
  c.shared = shared;
  c.threads = 1;
  c.seed = 3;
  return c;
}

// Both ranks sample the same rows (tables and seeds alike), so the group's step is that of
// one learner on those rows: the ranks end bit-identical, and equal to the lone learner.
template <class Trainer>
void TwoRanksStepAsOneLearner(bool shared) {
  const EnvSpec shape{2, 4, 2};
  const int updates = 20;
  auto train = [&](GradientReducer* group) {
    ConfigureComputeThreads(1);  // in each process: the peer is forked before any thread
    ReplayTable table(shape, 300, 5);
    Fill(table, 2, 300, 9);
    auto make = [&]() {
      if constexpr (std::is_same_v<Trainer, SharedMaddpgTrainer>) {
        return std::make_unique<Trainer>(Small(shared), shape, EntityLayout{}, group);
      } else {
        return std::make_unique<Trainer>(Small(shared), shape, group);
      }
    };
    std::unique_ptr<Trainer> made = make();
    Trainer& trainer = *made;
    for (int u = 0; u < updates; ++u) trainer.Update(table, 0);
    return std::make_pair(Weights(trainer.Policy()), trainer.updates());
  };
  Channel port, result;
  std::vector<float> mine;
  const int peer = WithPeer(
      port,
      [&](LearnerGroup& g) {
        const auto [w, n] = train(&g);
        if (!g.status().ok() || n != updates) return 95;
        result.Send(Digest(w));
        return 0;
      },
      [&](LearnerGroup& g) {
        const auto [w, n] = train(&g);
        EXPECT_TRUE(g.status().ok()) << g.status().message();
        EXPECT_EQ(n, updates);
        mine = w;
      },
      milliseconds(20000));
  ASSERT_EQ(peer, 0);
  uint64_t theirs = 0;
  ASSERT_TRUE(result.Receive(&theirs));
  EXPECT_EQ(theirs, Digest(mine)) << "the ranks' actors differ";
  const std::vector<float> alone = train(nullptr).first;
  ASSERT_EQ(alone.size(), mine.size());
  for (size_t i = 0; i < mine.size(); ++i) ASSERT_NEAR(mine[i], alone[i], 1e-6) << i;
}

TEST(LearnerGroupTest, TwoRanksOfMaddpgStepAsOneLearnerOnTheirRows) {
  TwoRanksStepAsOneLearner<MaddpgTrainer>(false);
}

TEST(LearnerGroupTest, TwoRanksOfTheSharedTrainerStepAsOneLearnerOnTheirRows) {
  TwoRanksStepAsOneLearner<SharedMaddpgTrainer>(true);
}

// The group's all-reduce calls, counted.
class CountingReducer : public ForwardingReducer {
 public:
  using ForwardingReducer::ForwardingReducer;
  Status AllReduceSum(float* data, size_t n) override {
    ++calls_;
    return inner()->AllReduceSum(data, n);
  }
  int64_t calls() const { return calls_; }

 private:
  int64_t calls_ = 0;
};

// One rank's training loop over a limiter that allows `batches` batches: 12 Steps, then a
// stop asked (if `ask_stop`) and Steps until the loop stops. `carry`: the votes travel in
// the trainer's all-reduces (VoteCarrier), as in the learner; else a call of their own.
struct LoopRun {
  int64_t updates_at_stop_ask = -1;
  int64_t updates = -1;
  bool stopped = false;
  int64_t calls = 0;  // all-reduce calls of the group
};

LoopRun RunLoop(LearnerGroup& g, int64_t batches, bool ask_stop, bool carry, int64_t stop_at = 0) {
  const EnvSpec shape{2, 4, 2};
  ConfigureComputeThreads(1);
  ReplayTable table(shape, 300, 5);
  Fill(table, 2, 300, 9);
  const TrainerSettings c = Small(false);
  CountingReducer counted(&g);
  VoteCarrier votes(&counted);
  MaddpgTrainer trainer(c, shape, carry ? static_cast<GradientReducer*>(&votes) : &counted);
  RateLimiter limiter({1.0, c.batch_size, static_cast<double>(c.batch_size)}, c.batch_size);
  limiter.Inserted(batches * c.batch_size);
  TrainingLoop::Parts parts{&table,   &limiter,
                            &trainer, [](const PolicyParams&, uint64_t) { return Status::Ok(); },
                            &counted, 2};
  if (carry) parts.votes = &votes;
  parts.stop_at = stop_at;
  TrainingLoop loop(std::move(parts), 1000, 0);
  LoopRun run;
  for (int i = 0; i < 12 && !loop.stopped(); ++i) {
    if (!loop.Step(milliseconds(10)).ok()) return run;
  }
  run.updates_at_stop_ask = loop.updates();
  if (ask_stop) loop.RequestStop();
  for (int i = 0; i < 3 && !loop.stopped(); ++i) {
    if (!loop.Step(milliseconds(10)).ok()) return run;
  }
  run.updates = loop.updates();
  run.stopped = loop.stopped() && g.status().ok();
  run.calls = counted.calls();
  return run;
}

// Rank 1's limiter allows 5 batches, rank 0's 100: rank 0 must not update alone, and a stop
// asked of rank 0 stops both at the same update, whether the votes travel alone or carried.
TEST(LearnerGroupTest, TheRanksLoopsUpdateInLockstepAndStopAtOneUpdate) {
  for (const bool carry : {false, true}) {
    SCOPED_TRACE(carry ? "votes carried" : "votes alone");
    Channel port, result;
    const int peer = WithPeer(
        port,
        [&](LearnerGroup& g) {
          const LoopRun run = RunLoop(g, 5, false, carry);
          result.Send(run.updates);
          return run.stopped ? 0 : 96;
        },
        [&](LearnerGroup& g) {
          const LoopRun run = RunLoop(g, 100, true, carry);
          EXPECT_EQ(run.updates_at_stop_ask, 5);
          EXPECT_EQ(run.updates, 5);
          EXPECT_TRUE(run.stopped) << g.status().message();
        },
        milliseconds(20000));
    EXPECT_EQ(peer, 0);
    int64_t theirs = 0;
    ASSERT_TRUE(result.Receive(&theirs));
    EXPECT_EQ(theirs, 5);
  }
}

// While every rank can sample, each update's vote on the next rides in its two gradient
// all-reduces (critics, actors): one call before the first update, none of its own after.
// A stop asked then takes effect after one more update, on both ranks; the run's last update
// (stop_at) is agreed during it, so the group stops exactly there.
TEST(LearnerGroupTest, CarriedVotesSaveTheVoteCallAndStillStopBothRanksAtOneUpdate) {
  for (const int64_t stop_at : {int64_t{0}, int64_t{7}}) {
    SCOPED_TRACE("stop_at " + std::to_string(stop_at));
    const int64_t expected = stop_at > 0 ? stop_at : 13;
    Channel port, result;
    const int peer = WithPeer(
        port,
        [&](LearnerGroup& g) {
          const LoopRun run = RunLoop(g, 100, false, true, stop_at);
          result.Send(run.updates);
          result.Send(run.calls);
          return run.stopped ? 0 : 96;
        },
        [&](LearnerGroup& g) {
          const LoopRun run = RunLoop(g, 100, true, true, stop_at);
          EXPECT_EQ(run.updates_at_stop_ask, stop_at > 0 ? stop_at : 12);
          EXPECT_EQ(run.updates, expected);
          EXPECT_TRUE(run.stopped) << g.status().message();
          EXPECT_EQ(run.calls, 1 + 2 * expected);
        },
        milliseconds(20000));
    EXPECT_EQ(peer, 0);
    int64_t updates = 0, calls = 0;
    ASSERT_TRUE(result.Receive(&updates));
    ASSERT_TRUE(result.Receive(&calls));
    EXPECT_EQ(updates, expected);
    EXPECT_EQ(calls, 1 + 2 * expected);
  }
}

}  // namespace
}  // namespace flotilla::learner
