// The actor's side of LearnerStatus against a real writer on the loopback configuration:
// a learner heard once and then silent for stale_after is reported as such (what makes an
// actor hold its batches during a cut link); one never heard is not.
#include "common/dds/learner_status.h"

#include <gtest/gtest.h>

#include <cstring>
#include <thread>

#include "tests/support/dds_test_support.h"

namespace flotilla::dds {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::seconds;

class LearnerStatusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto d = Domain::Open(testing::TestDomain());
    ASSERT_TRUE(d.ok()) << d.status().message();
    domain_ = std::make_unique<Domain>(std::move(d).value());
    auto r = LearnerStatusReader::Open(*domain_, run_, kStale);
    ASSERT_TRUE(r.ok()) << r.status().message();
    reader_ = std::move(r).value();
    auto w = LearnerStatusWriter::Create(*domain_, run_);
    ASSERT_TRUE(w.ok()) << w.status().message();
    writer_ = std::move(w).value();
  }
  // Publishes slow_down = true until the reader has taken a sample.
  void PublishUntilHeard() {
    flotilla_msg_LearnerStatus st;
    std::memset(&st, 0, sizeof(st));
    st.run = const_cast<char*>(run_.c_str());
    st.host = const_cast<char*>("test");
    st.slow_down = true;
    const auto deadline = Clock::now() + seconds(10);
    while (Clock::now() < deadline) {
      EXPECT_TRUE(writer_->Publish(st).ok());
      if (reader_->SlowDown(Clock::now())) return;
      std::this_thread::yield();
    }
    ADD_FAILURE() << "no LearnerStatus sample arrived within 10 s";
  }

  static constexpr Clock::duration kStale = seconds(3);
  const std::string run_ = testing::UniqueRun("learner-status");
  std::unique_ptr<Domain> domain_;
  std::unique_ptr<LearnerStatusReader> reader_;
  std::unique_ptr<LearnerStatusWriter> writer_;
};

TEST_F(LearnerStatusTest, NoLearnerHeardIsNotSilenceAndAsksNothing) {
  const auto now = Clock::now();
  EXPECT_FALSE(reader_->SlowDown(now));
  EXPECT_FALSE(reader_->WentSilent(now + std::chrono::hours(1)));
}

TEST_F(LearnerStatusTest, AHeardLearnerGoesSilentAfterStaleAfterAndItsRequestLapses) {
  PublishUntilHeard();
  // Samples still in flight can only make the newest arrival later, never earlier.
  const auto heard = reader_->heard_at();
  EXPECT_FALSE(reader_->WentSilent(heard));
  EXPECT_FALSE(reader_->WentSilent(heard + kStale - std::chrono::milliseconds(1)));
  EXPECT_TRUE(reader_->SlowDown(heard));
  EXPECT_TRUE(reader_->WentSilent(heard + kStale + seconds(1)));
  EXPECT_FALSE(reader_->SlowDown(heard + kStale + seconds(1)));
}

}  // namespace
}  // namespace flotilla::dds
