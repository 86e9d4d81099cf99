#include "common/dds/weights_codec.h"
#include "policy/random_policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace flotilla::dds {
namespace {

const PolicyShape kShape{{2, 5, 2}, {8, 8}};

struct Message {
  explicit Message(const PolicyParams& p, const std::string& r = "r", uint64_t version = 3)
      : params(p), run(r) {
    FillPolicyMessage(params, run, version, &agents, &layers, &msg);
  }
  // msg points into both (found by ASan: it pointed into temporaries).
  PolicyParams params;
  std::string run;
  std::vector<flotilla_msg_AgentPolicy> agents;
  std::vector<std::vector<flotilla_msg_Layer>> layers;
  flotilla_msg_PolicyWeights msg;
};

TEST(PolicyCodecTest, AValidPolicyRoundTrips) {
  const PolicyParams p = policy::RandomPolicy(kShape, 4);
  Message m(p);
  ASSERT_TRUE(ValidatePolicy(m.msg, "r", kShape).ok())
      << ValidatePolicy(m.msg, "r", kShape).message();
  const PolicyParams back = ParamsFromMessage(m.msg);
  ASSERT_EQ(back.agents.size(), 2u);
  EXPECT_EQ(back.agents[1][2].weight, p.agents[1][2].weight);
  EXPECT_EQ(back.agents[0][0].bias, p.agents[0][0].bias);
}

TEST(PolicyCodecTest, RejectsWrongShapesNonFiniteValuesAndBadChecksums) {
  PolicyParams p = policy::RandomPolicy(kShape, 4);
  EXPECT_NE(ValidatePolicy(Message(p).msg, "other", kShape).message().find("run"),
            std::string::npos);
  PolicyShape wider = kShape;
  wider.hidden = {8, 9};
  EXPECT_NE(ValidatePolicy(Message(p).msg, "r", wider).message().find("layer 1"),
            std::string::npos);
  p.agents[1][0].weight[3] = INFINITY;
  EXPECT_NE(ValidatePolicy(Message(p).msg, "r", kShape).message().find("non-finite"),
            std::string::npos);
  Message m(policy::RandomPolicy(kShape, 4));
  m.msg.checksum ^= 1;
  EXPECT_EQ(ValidatePolicy(m.msg, "r", kShape).message(), "bad checksum");
}

}  // namespace
}  // namespace flotilla::dds
