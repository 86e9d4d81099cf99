// The soak's books from real files: actor logs as flotilla train keeps them and a checkpoint
// manifest with the ingest ledger.
#include "tools/chaos/soak_account.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "tests/support/dds_test_support.h"

namespace flotilla::tools {
namespace {

class SoakAccountTest : public ::testing::Test {
 protected:
  void SetUp() override { mkdir((dir_.path() + "/checkpoint").c_str(), 0755); }
  void Log(int actor, const std::string& lines) {
    std::ofstream(dir_.path() + "/actor-" + std::to_string(actor) + ".log", std::ios::app) << lines;
  }
  static std::string StatusLine(int actor, uint64_t life, uint64_t sent, uint64_t acked,
                                uint64_t queued, bool stopping) {
    return "{\"actor_id\":" + std::to_string(actor) +
           ",\"actor_incarnation\":" + std::to_string(life) +
           ",\"transitions_sent\":" + std::to_string(sent) +
           ",\"transitions_acked\":" + std::to_string(acked) +
           ",\"transitions_queued\":" + std::to_string(queued) +
           ",\"transitions_dropped\":0,\"stopping\":" + (stopping ? "true" : "false") + "}\n";
  }
  void Metrics(const std::string& rows) {
    std::ofstream(dir_.path() + "/metrics.csv") << "wall_s,incarnation,rejected,duplicates\n"
                                                << rows;
  }
  void Ledger(const std::string& lives) {
    std::ofstream(dir_.path() + "/checkpoint/manifest.textproto") << "format: 1\nupdates: 10\n"
                                                                  << lives;
  }
  testing::TempDir dir_;
};

TEST_F(SoakAccountTest, BalancesWhenTheLearnerHoldsEveryAcknowledgedTransition) {
  Log(1, "actor 1: not a status line\n" + StatusLine(1, 7, 100, 80, 0, false) +
             StatusLine(1, 7, 200, 150, 10, false));  // then killed
  Log(1, StatusLine(1, 8, 50, 50, 4, true));
  Metrics("1.0,11,0,0\n2.0,11,0,3\n3.0,22,0,5\n");  // two learner lives
  Ledger(
      "ingest { actor_id: 1 incarnation: 7 transitions: 180 gaps: 2 }\n"
      "ingest { actor_id: 1 incarnation: 8 transitions: 50 }\n");
  auto a = AccountSoak(dir_.path());
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_TRUE(a.value().problems.empty());
  ASSERT_EQ(a.value().lives.size(), 2u);
  EXPECT_EQ(a.value().killed_lives, 1);
  EXPECT_EQ(a.value().acked, 200u);
  EXPECT_EQ(a.value().in_learner, 230u);
  EXPECT_EQ(a.value().unacked_at_kills, 60u);  // 200 - 150 + 10 at its last status
  EXPECT_EQ(a.value().unacked_at_end, 4u);
  EXPECT_EQ(a.value().learner_lives, 2);
  EXPECT_EQ(a.value().duplicates, 8u);
  EXPECT_EQ(a.value().rejected, 0u);
}

TEST_F(SoakAccountTest, NamesALifeWhoseAcknowledgedTransitionsTheLearnerLost) {
  Log(2, StatusLine(2, 5, 100, 90, 0, true));
  Metrics("1.0,11,0,0\n");
  Ledger("ingest { actor_id: 2 incarnation: 5 transitions: 60 gaps: 3 }\n");
  auto a = AccountSoak(dir_.path());
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a.value().problems.size(), 2u);
  EXPECT_NE(a.value().problems[0].find("90 transitions acknowledged, the learner holds 60"),
            std::string::npos);
  EXPECT_NE(a.value().problems[1].find("never killed"), std::string::npos);
}

TEST_F(SoakAccountTest, ARejectedBatchIsAProblem) {
  Log(2, StatusLine(2, 5, 100, 90, 0, true));
  Metrics("1.0,11,2,0\n");
  Ledger("ingest { actor_id: 2 incarnation: 5 transitions: 100 }\n");
  auto a = AccountSoak(dir_.path());
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a.value().problems.size(), 1u);
  EXPECT_NE(a.value().problems[0].find("rejected 2 batches"), std::string::npos);
}

// A learner group: actor 1's shard in rank-1/, actor 2's in the run folder (rank 0).
TEST_F(SoakAccountTest, AGroupsBooksAddEveryRanksShard) {
  Log(1, StatusLine(1, 7, 100, 100, 0, true));
  Log(2, StatusLine(2, 9, 80, 70, 0, false));  // killed
  Metrics("1.0,11,0,1\n");
  Ledger("ingest { actor_id: 2 incarnation: 9 transitions: 75 }\n");
  const std::string rank1 = dir_.path() + "/rank-1";
  mkdir(rank1.c_str(), 0755);
  mkdir((rank1 + "/checkpoint").c_str(), 0755);
  std::ofstream(rank1 + "/metrics.csv") << "wall_s,incarnation,rejected,duplicates\n"
                                        << "1.0,31,0,2\n2.0,32,0,4\n";
  std::ofstream(rank1 + "/checkpoint/manifest.textproto")
      << "format: 1\nupdates: 10\ningest { actor_id: 1 incarnation: 7 transitions: 100 }\n";
  auto a = AccountSoak(dir_.path());
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_TRUE(a.value().problems.empty());
  EXPECT_EQ(a.value().acked, 170u);
  EXPECT_EQ(a.value().in_learner, 175u);
  EXPECT_EQ(a.value().learner_lives, 3);
  EXPECT_EQ(a.value().duplicates, 7u);  // 1 + 2 + 4, one count per life
  // Rank 1's shard short of what it acknowledged is named.
  std::ofstream(rank1 + "/checkpoint/manifest.textproto")
      << "format: 1\nupdates: 10\ningest { actor_id: 1 incarnation: 7 transitions: 90 }\n";
  auto b = AccountSoak(dir_.path());
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(b.value().problems.size(), 1u);
  EXPECT_NE(b.value().problems[0].find("100 transitions acknowledged, the learner holds 90"),
            std::string::npos);
}

TEST_F(SoakAccountTest, AFolderWithoutActorLogsIsAnError) {
  Ledger("");
  auto a = AccountSoak(dir_.path());
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("no actor-*.log"), std::string::npos);
}

}  // namespace
}  // namespace flotilla::tools
