// The ingest against a real DDS writer on the loopback configuration: good batches arrive,
// malformed ones are rejected by reason and counted, and the ingest keeps going.
#include "common/dds/transition_ingest.h"

#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <vector>

#include "common/dds/sequence.h"
#include "common/dds/topics.h"
#include "tests/support/dds_test_support.h"
#include "tests/support/raw_batch.h"

namespace flotilla::dds {
namespace {

using std::chrono::seconds;

using testing::RawBatch;

class TransitionIngestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto d = dds::Domain::Open(testing::TestDomain());
    ASSERT_TRUE(d.ok()) << d.status().message();
    domain_ = std::make_unique<dds::Domain>(std::move(d).value());
    auto in = TransitionIngest::Start(
        *domain_, run_, shape_,
        [this](const flotilla_msg_TransitionBatch& b) { sunk_ += b.count; });
    ASSERT_TRUE(in.ok()) << in.status().message();
    ingest_ = std::move(in).value();
    auto pub = dds::RunPublisher(*domain_, run_);
    auto topic =
        dds::MakeTopic(*domain_, &flotilla_msg_TransitionBatch_desc, dds::kTransitionsTopic);
    ASSERT_TRUE(pub.ok() && topic.ok());
    publisher_ = std::move(pub).value();
    topic_ = std::move(topic).value();
    auto w = dds::MakeWriter(publisher_, topic_, dds::TransitionQos(1000));
    ASSERT_TRUE(w.ok()) << w.status().message();
    writer_ = std::move(w).value();
    // Wait for the reader to match, so nothing written below can miss it.
    dds_publication_matched_status_t st{};
    const auto deadline = std::chrono::steady_clock::now() + seconds(10);
    while (st.current_count == 0 && std::chrono::steady_clock::now() < deadline) {
      dds_get_publication_matched_status(writer_.get(), &st);
      if (st.current_count == 0) std::this_thread::yield();
    }
    ASSERT_GT(st.current_count, 0u);
  }
  void Write(const RawBatch& b) { ASSERT_EQ(dds_write(writer_.get(), &b.msg), DDS_RETCODE_OK); }

  const std::string run_ = testing::UniqueRun("ingest");
  const EnvSpec shape_{3, 18, 2};
  std::unique_ptr<dds::Domain> domain_;
  std::unique_ptr<TransitionIngest> ingest_;
  dds::Entity publisher_, topic_, writer_;
  std::atomic<uint64_t> sunk_{0};
};

TEST_F(TransitionIngestTest, RejectsEachKindOfMalformedBatchAndKeepsAcceptingGoodOnes) {
  Write(RawBatch(run_, shape_, 10, 0));

  RawBatch wrong_shape(run_, shape_, 10, 1);
  wrong_shape.msg.obs_dim = 17;
  Write(wrong_shape);

  RawBatch nan(run_, shape_, 10, 2);
  nan.rewards[3] = std::nanf("");
  nan.Point();
  nan.msg.checksum = PayloadChecksum(nan.msg);  // a correct checksum over a NaN
  Write(nan);

  RawBatch wrong_run("someone-else", shape_, 10, 3);
  Write(wrong_run);

  RawBatch truncated(run_, shape_, 10, 4);
  truncated.next_obs.resize(truncated.next_obs.size() - 5);
  truncated.Point();
  Write(truncated);

  RawBatch corrupt(run_, shape_, 10, 5);
  corrupt.obs[0] = 0.75f;  // changed after the checksum was stamped
  Write(corrupt);

  Write(RawBatch(run_, shape_, 7, 6));

  ASSERT_TRUE(ingest_->WaitUntil(
      [](const IngestCounters& c) { return c.batches == 2 && c.total_rejected() == 5; },
      seconds(10)));
  const IngestCounters c = ingest_->counters();
  EXPECT_EQ(c.transitions, 17u);
  EXPECT_EQ(sunk_.load(), 17u);
  EXPECT_EQ(c.rejected[static_cast<int>(RejectReason::kWrongShape)], 1u);
  EXPECT_EQ(c.rejected[static_cast<int>(RejectReason::kNonFinite)], 1u);
  EXPECT_EQ(c.rejected[static_cast<int>(RejectReason::kWrongRun)], 1u);
  EXPECT_EQ(c.rejected[static_cast<int>(RejectReason::kTruncated)], 1u);
  EXPECT_EQ(c.rejected[static_cast<int>(RejectReason::kBadChecksum)], 1u);
  // Sequence numbers 1..5 were rejected, not lost on the wire: they count as gaps for the
  // actor's stream (the ingest cannot tell), and the next good batch is in order.
  EXPECT_EQ(c.gaps, 5u);
  EXPECT_EQ(c.out_of_order, 0u);
  ASSERT_EQ(ingest_->actors().size(), 1u);
  EXPECT_EQ(ingest_->actors()[0].next_sequence, 7u);
}

TEST_F(TransitionIngestTest, CountsSequenceGaps) {
  Write(RawBatch(run_, shape_, 4, 0));
  Write(RawBatch(run_, shape_, 4, 1));
  Write(RawBatch(run_, shape_, 4, 4));  // 2 and 3 never sent
  ASSERT_TRUE(
      ingest_->WaitUntil([](const IngestCounters& c) { return c.batches == 3; }, seconds(10)));
  EXPECT_EQ(ingest_->counters().gaps, 2u);
}

TEST_F(TransitionIngestTest, DropsABatchWrittenAgainAndTakesOneThatFillsAGap) {
  auto batch = [this](uint64_t seq) {
    RawBatch b(run_, shape_, 3, seq);
    b.msg.actor_incarnation = 77;
    return b;
  };
  Write(batch(0));
  Write(batch(2));  // 1 comes late: written again to this learner after a restart
  Write(batch(2));  // a duplicate
  Write(batch(1));
  ASSERT_TRUE(ingest_->WaitUntil(
      [](const IngestCounters& c) { return c.batches + c.duplicates == 4; }, seconds(10)));
  const IngestCounters c = ingest_->counters();
  EXPECT_EQ(c.batches, 3u);
  EXPECT_EQ(c.duplicates, 1u);
  EXPECT_EQ(sunk_.load(), 9u);  // the duplicate never reached the sink
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.refilled, 1u);
  ASSERT_EQ(ingest_->actors().size(), 1u);
  EXPECT_EQ(ingest_->actors()[0].contiguous(), 3u);
}

TEST_F(TransitionIngestTest, ASinkThatFallsBehindLosesNothingAndKeepsTheOrder) {
  // A second ingest whose sink is held shut: its ring (64 samples) fills and the rest waits
  // in the reader until the sink opens.
  std::mutex mu;
  std::condition_variable cv;
  bool open = false;
  std::vector<uint64_t> order;
  auto held =
      TransitionIngest::Start(*domain_, run_, shape_, [&](const flotilla_msg_TransitionBatch& b) {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait_for(lock, seconds(30), [&] { return open; });
        order.push_back(b.sequence_number);
      });
  ASSERT_TRUE(held.ok()) << held.status().message();
  constexpr uint64_t kBatches = 200;
  for (uint64_t seq = 0; seq < kBatches; ++seq) Write(RawBatch(run_, shape_, 2, seq));
  // The unheld ingest has them all, so they have reached this process.
  ASSERT_TRUE(ingest_->WaitUntil([](const IngestCounters& c) { return c.batches == kBatches; },
                                 seconds(10)));
  {
    std::lock_guard<std::mutex> lock(mu);
    open = true;
  }
  cv.notify_all();
  ASSERT_TRUE(held.value()->WaitUntil([](const IngestCounters& c) { return c.batches == kBatches; },
                                      seconds(10)));
  const IngestCounters c = held.value()->counters();
  EXPECT_EQ(c.transitions, 2 * kBatches);
  EXPECT_EQ(c.gaps, 0u);
  EXPECT_EQ(c.out_of_order, 0u);
  std::lock_guard<std::mutex> lock(mu);
  ASSERT_EQ(order.size(), kBatches);
  for (uint64_t seq = 0; seq < kBatches; ++seq) EXPECT_EQ(order[seq], seq);
}

}  // namespace
}  // namespace flotilla::dds
