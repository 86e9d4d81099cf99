// Replays traces recorded from the real MPE2 simple_spread_v3 (tests/data/README in
// ../shared/golden explains MPE's rules) and matches our float32 simulator to 1e-4.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sim/env.h"
#include "tests/sim/test_worlds.h"

namespace flotilla::sim {
namespace {

using google::protobuf::ListValue;
using google::protobuf::Struct;
using google::protobuf::Value;

constexpr float kTolerance = 1e-4f;

std::string GoldenPath() {
  const char* env = std::getenv("FLOTILLA_MPE_GOLDEN");
  return env != nullptr ? env
                        : std::string(FLOTILLA_SOURCE_DIR) + "/tests/data/mpe2_simple_spread.json";
}

const Value& Field(const Struct& s, const std::string& key) {
  auto it = s.fields().find(key);
  if (it == s.fields().end()) throw std::runtime_error("golden trace lacks '" + key + "'");
  return it->second;
}

std::vector<Vec2> Points(const Value& v) {
  std::vector<Vec2> out;
  for (const Value& p : v.list_value().values()) {
    out.push_back({static_cast<float>(p.list_value().values(0).number_value()),
                   static_cast<float>(p.list_value().values(1).number_value())});
  }
  return out;
}

void ExpectPoints(const Value& want, const std::vector<Vec2>& got, const std::string& what) {
  const std::vector<Vec2> w = Points(want);
  ASSERT_EQ(w.size(), got.size()) << what;
  for (size_t i = 0; i < w.size(); ++i) {
    EXPECT_NEAR(got[i].x, w[i].x, kTolerance) << what << " agent " << i;
    EXPECT_NEAR(got[i].y, w[i].y, kTolerance) << what << " agent " << i;
  }
}

void ExpectObs(const Value& want, const std::vector<float>& got, int dim, const std::string& what) {
  const ListValue& rows = want.list_value();
  ASSERT_EQ(rows.values_size() * dim, static_cast<int>(got.size())) << what;
  for (int i = 0; i < rows.values_size(); ++i) {
    const ListValue& row = rows.values(i).list_value();
    ASSERT_EQ(row.values_size(), dim) << what;
    for (int d = 0; d < dim; ++d) {
      EXPECT_NEAR(got[i * dim + d], row.values(d).number_value(), kTolerance)
          << what << " agent " << i << " entry " << d;
    }
  }
}

TEST(MpeGoldenTest, EveryTraceMatchesPositionsVelocitiesObservationsAndRewards) {
  std::ifstream in(GoldenPath());
  ASSERT_TRUE(in) << "cannot open " << GoldenPath();
  std::stringstream text;
  text << in.rdbuf();
  Struct root;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(text.str(), &root).ok());
  const ListValue& traces = Field(root, "traces").list_value();
  ASSERT_GT(traces.values_size(), 0);
  int steps_checked = 0;
  int steps_in_file = 0;
  for (const Value& tv : traces.values()) {
    const Struct& t = tv.struct_value();
    const std::string name =
        "seed " + std::to_string(static_cast<int>(Field(t, "seed").number_value())) + " n " +
        std::to_string(static_cast<int>(Field(t, "n_agents").number_value()));
    ScenarioConfig cfg = testing::LoadDeployConfig("mpe_simple_spread.textproto");
    cfg.num_usvs = static_cast<int>(Field(t, "n_agents").number_value());
    // The world constants of the trace must be the ones our scenario file encodes.
    ASSERT_FLOAT_EQ(cfg.dt, Field(t, "dt").number_value());
    ASSERT_FLOAT_EQ(cfg.damping, Field(t, "damping").number_value());
    ASSERT_FLOAT_EQ(cfg.contact_force, Field(t, "contact_force").number_value());
    ASSERT_FLOAT_EQ(cfg.contact_margin, Field(t, "contact_margin").number_value());
    ASSERT_FLOAT_EQ(cfg.usv_size, Field(t, "agent_size").number_value());
    ASSERT_FLOAT_EQ(cfg.force_scale, Field(t, "action_sensitivity").number_value());
    ASSERT_FLOAT_EQ(cfg.reward.local_ratio, Field(t, "local_ratio").number_value());

    Env env(cfg, 1, 0);
    const int k = cfg.num_usvs;
    const int dim = env.obs_dim();
    std::vector<float> obs(k * dim), rewards(k), actions(2 * k);
    env.ResetTo(Points(Field(t, "initial_agent_pos")), Points(Field(t, "landmarks")), obs.data());
    ExpectObs(Field(t, "initial_obs"), obs, dim, name + " initial obs");

    const ListValue& steps = Field(t, "steps").list_value();
    steps_in_file += steps.values_size();
    for (int s = 0; s < steps.values_size(); ++s) {
      const Struct& step = steps.values(s).struct_value();
      const ListValue& acts = Field(step, "actions").list_value();
      for (int i = 0; i < k; ++i) {
        const ListValue& a = acts.values(i).list_value();
        // MPE: u = (a[2] - a[1], a[4] - a[3]); force = sensitivity * u.
        actions[2 * i] =
            static_cast<float>(a.values(2).number_value() - a.values(1).number_value());
        actions[2 * i + 1] =
            static_cast<float>(a.values(4).number_value() - a.values(3).number_value());
      }
      env.Step(actions.data(), obs.data(), rewards.data());
      const std::string where = name + " step " + std::to_string(s);
      ExpectPoints(Field(step, "agent_pos"), env.state().pos, where + " pos");
      ExpectPoints(Field(step, "agent_vel"), env.state().vel, where + " vel");
      ExpectObs(Field(step, "obs"), obs, dim, where + " obs");
      const ListValue& want_r = Field(step, "rewards").list_value();
      for (int i = 0; i < k; ++i) {
        EXPECT_NEAR(rewards[i], want_r.values(i).number_value(), kTolerance) << where << " reward";
      }
      ++steps_checked;
      if (::testing::Test::HasFailure()) return;  // one clear first failure, not thousands
    }
  }
  EXPECT_GT(steps_checked, 0);
  EXPECT_EQ(steps_checked, steps_in_file);
}

}  // namespace
}  // namespace flotilla::sim
