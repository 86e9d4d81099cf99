// The journal on real files: what is appended comes back in order and validated, a torn or
// damaged tail is cut off (and appends go on after it), and a missing file is empty.
#include "learner/ingest_journal.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <vector>

#include "tests/support/dds_test_support.h"
#include "tests/support/raw_batch.h"

namespace flotilla::learner {
namespace {

using testing::RawBatch;

class IngestJournalTest : public ::testing::Test {
 protected:
  void SetUp() override { path_ = ::testing::TempDir() + "/journal-" + testing::UniqueRun("j"); }
  void TearDown() override { std::remove(path_.c_str()); }

  // Appends batches of 1..n transitions, sequence numbers 0..n-1.
  void AppendBatches(int n) {
    auto j = IngestJournal::Open(path_, spec_);
    ASSERT_TRUE(j.ok()) << j.status().message();
    for (int i = 0; i < n; ++i) {
      RawBatch b(run_, spec_, static_cast<uint32_t>(i + 1), static_cast<uint64_t>(i));
      b.msg.actor_incarnation = 42;
      b.msg.unacked_from = static_cast<uint64_t>(i);
      b.obs[0] = static_cast<float>(i);
      b.Seal();
      ASSERT_TRUE(j.value()->Append(b.msg).ok());
    }
  }
  std::vector<uint64_t> ReadSequences(JournalReplay* out) {
    std::vector<uint64_t> seqs;
    auto r = IngestJournal::Replay(path_, run_, spec_, [&](const flotilla_msg_TransitionBatch& b) {
      EXPECT_EQ(b.actor_incarnation, 42u);
      EXPECT_EQ(b.count, b.sequence_number + 1);
      EXPECT_EQ(b.obs._buffer[0], static_cast<float>(b.sequence_number));
      seqs.push_back(b.sequence_number);
    });
    EXPECT_TRUE(r.ok()) << r.status().message();
    if (r.ok()) *out = r.value();
    return seqs;
  }
  off_t Size() const {
    struct stat st {};
    stat(path_.c_str(), &st);
    return st.st_size;
  }

  const std::string run_ = "journal-test";
  const EnvSpec spec_{2, 5, 2};
  std::string path_;
};

TEST_F(IngestJournalTest, GivesBackEveryBatchInOrder) {
  AppendBatches(5);
  JournalReplay r;
  EXPECT_EQ(ReadSequences(&r), (std::vector<uint64_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(r.batches, 5u);
  EXPECT_EQ(r.transitions, 15u);
  EXPECT_EQ(r.torn_bytes, 0u);
}

TEST_F(IngestJournalTest, CutsATornTailAndAppendsAfterTheLastGoodRecord) {
  AppendBatches(3);
  const off_t whole = Size();
  ASSERT_EQ(truncate(path_.c_str(), whole - 7), 0);  // killed in the middle of a write
  JournalReplay r;
  EXPECT_EQ(ReadSequences(&r), (std::vector<uint64_t>{0, 1}));
  EXPECT_GT(r.torn_bytes, 0u);
  EXPECT_LT(Size(), whole - 7);  // cut back to the end of record 1
  AppendBatches(1);              // sequence 0 again, after record 1
  EXPECT_EQ(ReadSequences(&r), (std::vector<uint64_t>{0, 1, 0}));
  EXPECT_EQ(r.torn_bytes, 0u);
}

TEST_F(IngestJournalTest, StopsAtADamagedRecord) {
  AppendBatches(3);
  {
    std::fstream f(path_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(Size() / 2);
    f.put('\x5a');  // somewhere in record 1 or 2
  }
  JournalReplay r;
  const std::vector<uint64_t> seqs = ReadSequences(&r);
  EXPECT_LT(seqs.size(), 3u);
  EXPECT_GT(r.torn_bytes, 0u);
}

TEST_F(IngestJournalTest, AMissingFileIsEmpty) {
  JournalReplay r;
  EXPECT_TRUE(ReadSequences(&r).empty());
  EXPECT_EQ(r.batches, 0u);
}

TEST_F(IngestJournalTest, AnUnwritableFolderIsAnErrorNamingTheFile) {
  auto j = IngestJournal::Open("/nonexistent-dir/journal.bin", spec_);
  ASSERT_FALSE(j.ok());
  EXPECT_NE(j.status().message().find("/nonexistent-dir/journal.bin"), std::string::npos);
}

}  // namespace
}  // namespace flotilla::learner
