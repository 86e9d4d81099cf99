#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/dds/weights_client.h"
#include "policy/random_policy.h"

namespace flotilla::dds {
namespace {

const PolicyShape kShape{{2, 5, 2}, {8}};

// A PolicyWeights sample pointing at `params` (which must outlive it).
struct Sample {
  Sample(const PolicyParams& p, const std::string& r, uint64_t version) : params(p), run(r) {
    FillPolicyMessage(params, run, version, &agents, &layers, &msg);
  }
  PolicyParams params;
  std::string run;  // msg.run points into it
  std::vector<flotilla_msg_AgentPolicy> agents;
  std::vector<std::vector<flotilla_msg_Layer>> layers;
  flotilla_msg_PolicyWeights msg;
};

TEST(WeightsInboxTest, HandsOverTheNewestValidVersionOnce) {
  WeightsInbox inbox("r", kShape);
  EXPECT_EQ(inbox.Take(), nullptr);
  ASSERT_TRUE(inbox.Offer(Sample(policy::RandomPolicy(kShape, 1), "r", 10).msg).ok());
  ASSERT_TRUE(inbox.Offer(Sample(policy::RandomPolicy(kShape, 2), "r", 20).msg).ok());
  ASSERT_TRUE(inbox.Offer(Sample(policy::RandomPolicy(kShape, 3), "r", 15).msg).ok());  // older
  std::shared_ptr<const ReceivedPolicy> got = inbox.Take();
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(got->version, 20u);
  EXPECT_EQ(got->params.agents[0][0].weight, policy::RandomPolicy(kShape, 2).agents[0][0].weight);
  EXPECT_EQ(inbox.Take(), nullptr);
  EXPECT_EQ(inbox.rejected(), 0u);
}

TEST(WeightsInboxTest, ANewLearnerIncarnationIsTakenEvenWithALowerVersion) {
  // A learner resumed from a checkpoint publishes versions from the checkpoint's count,
  // below those its killed predecessor reached; within one incarnation older ones are not.
  WeightsInbox inbox("r", kShape);
  Sample first(policy::RandomPolicy(kShape, 1), "r", 900);
  first.msg.incarnation = 7;
  ASSERT_TRUE(inbox.Offer(first.msg).ok());
  ASSERT_EQ(inbox.Take()->incarnation, 7u);
  Sample resumed(policy::RandomPolicy(kShape, 2), "r", 600);
  resumed.msg.incarnation = 8;
  ASSERT_TRUE(inbox.Offer(resumed.msg).ok());
  std::shared_ptr<const ReceivedPolicy> got = inbox.Take();
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(got->version, 600u);
  EXPECT_EQ(got->incarnation, 8u);
  Sample older(policy::RandomPolicy(kShape, 3), "r", 590);
  older.msg.incarnation = 8;
  ASSERT_TRUE(inbox.Offer(older.msg).ok());
  EXPECT_EQ(inbox.Take(), nullptr);
}

TEST(WeightsInboxTest, RejectsOtherRunsShapesAndNonFiniteWeightsAndKeepsNothingPending) {
  WeightsInbox inbox("r", kShape);
  EXPECT_FALSE(inbox.Offer(Sample(policy::RandomPolicy(kShape, 1), "other", 1).msg).ok());
  EXPECT_FALSE(inbox.Offer(Sample(policy::RandomPolicy({{3, 5, 2}, {8}}, 1), "r", 2).msg).ok());
  PolicyParams nan = policy::RandomPolicy(kShape, 1);
  nan.agents[1][0].weight[3] = std::nanf("");
  const Status s = inbox.Offer(Sample(nan, "r", 3).msg);
  EXPECT_NE(s.message().find("non-finite"), std::string::npos) << s.message();
  EXPECT_EQ(s.kind(), ErrorKind::kBadInput);
  EXPECT_EQ(inbox.rejected(), 3u);
  EXPECT_EQ(inbox.Take(), nullptr);
  EXPECT_FALSE(inbox.WaitForPending(std::chrono::milliseconds(0)));
}

}  // namespace
}  // namespace flotilla::dds
