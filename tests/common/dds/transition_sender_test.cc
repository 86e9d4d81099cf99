// The actor's sender against a real ingest on the loopback configuration: held batches stay
// in its queue (nothing written while the learner is silent) and all arrive once released.
#include "common/dds/transition_sender.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "common/dds/transition_ingest.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::dds {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::seconds;

OwnedBatch MakeBatch(const EnvSpec& s, uint32_t count) {
  OwnedBatch b;
  b.count = count;
  b.num_envs = count;
  const size_t k = s.num_agents;
  b.obs.assign(count * k * s.obs_dim, 0.25f);
  b.next_obs.assign(count * k * s.obs_dim, -0.5f);
  b.actions.assign(count * k * s.action_dim, 0.1f);
  b.rewards.assign(count * k, 1.0f);
  b.terminal.assign(count * k, 0);
  b.truncated.assign(count * k, 0);
  b.Seal();
  return b;
}

// A real ingest on the loopback domain, and a sender matched to it.
class TransitionSenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto d = Domain::Open(testing::TestDomain());
    ASSERT_TRUE(d.ok()) << d.status().message();
    domain_ = std::move(d).value();
    auto in =
        TransitionIngest::Start(domain_, run_, spec_, [](const flotilla_msg_TransitionBatch&) {});
    ASSERT_TRUE(in.ok()) << in.status().message();
    ingest_ = std::move(in).value();
  }
  // Null (and a failure recorded) if it cannot be made or does not match within 10 s.
  std::unique_ptr<TransitionSender> Connect(size_t cap, uint64_t incarnation = 0,
                                            bool retain = false) {
    auto s = TransitionSender::Create(domain_, run_, 1, spec_, 100, cap, incarnation, retain);
    EXPECT_TRUE(s.ok()) << s.status().message();
    if (!s.ok()) return nullptr;
    const auto deadline = Clock::now() + seconds(10);
    while (!s.value()->learner_matched() && Clock::now() < deadline) std::this_thread::yield();
    EXPECT_TRUE(s.value()->learner_matched());
    return s.value()->learner_matched() ? std::move(s).value() : nullptr;
  }

  const std::string run_ = testing::UniqueRun("sender");
  const EnvSpec spec_{2, 8, 2};
  Domain domain_;
  std::unique_ptr<TransitionIngest> ingest_;
};

TEST_F(TransitionSenderTest, HeldBatchesStayQueuedAndAllArriveOnceReleased) {
  auto s = Connect(1 << 20);
  ASSERT_TRUE(s);
  TransitionSender& sender = *s;

  sender.Hold(true);
  for (int i = 0; i < 5; ++i) sender.Enqueue(MakeBatch(spec_, 16));
  sender.Pump();
  EXPECT_EQ(sender.counters().transitions_queued, 80u);
  EXPECT_EQ(sender.counters().transitions_sent, 0u);

  sender.Hold(false);
  sender.Pump();
  EXPECT_EQ(sender.counters().transitions_queued, 0u);
  EXPECT_EQ(sender.counters().transitions_sent, 80u);
  EXPECT_TRUE(ingest_->WaitUntil([](const IngestCounters& c) { return c.transitions >= 80; },
                                 std::chrono::seconds(10)));
  EXPECT_EQ(ingest_->counters().transitions, 80u);
  EXPECT_EQ(ingest_->counters().total_rejected(), 0u);
  EXPECT_EQ(ingest_->counters().gaps, 0u);
}

// The actor enqueues from its env loop while its network thread pumps: every batch arrives
// once, in sequence, whatever the interleaving.
TEST_F(TransitionSenderTest, BatchesEnqueuedWhileAnotherThreadPumpsAllArriveInOrder) {
  auto s = Connect(64 << 20, 7, /*retain=*/true);
  ASSERT_TRUE(s);
  TransitionSender& sender = *s;

  constexpr int kBatches = 2000;
  std::atomic<bool> produced{false};
  std::thread producer([&] {
    for (int i = 0; i < kBatches; ++i) {
      sender.Enqueue(MakeBatch(spec_, 4));
      if (i % 500 == 250) sender.Hold(true);  // the learner went silent a while
      if (i % 500 == 400) sender.Hold(false);
    }
    produced = true;
  });
  while (!produced) sender.Pump();
  producer.join();
  EXPECT_TRUE(sender.Drain(Clock::now() + seconds(20)));
  const SenderCounters c = sender.counters();
  EXPECT_EQ(c.transitions_sent, 4u * kBatches);
  EXPECT_EQ(c.transitions_queued, 0u);
  EXPECT_EQ(c.transitions_dropped, 0u);
  EXPECT_TRUE(ingest_->WaitUntil(
      [](const IngestCounters& c) { return c.transitions >= 4u * kBatches; }, seconds(20)));
  EXPECT_EQ(ingest_->counters().transitions, 4u * kBatches);
  EXPECT_EQ(ingest_->counters().gaps, 0u);
  EXPECT_EQ(ingest_->counters().total_rejected(), 0u);
}

}  // namespace
}  // namespace flotilla::dds
