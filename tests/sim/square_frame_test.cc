// canonical_frame: the square's symmetries, and a layout and its mirror image observed,
// stepped and acted on alike.
#include "sim/square_frame.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "common/rng.h"
#include "sim/apf_controller.h"
#include "sim/env.h"
#include "sim/scenario.h"

namespace flotilla::sim {
namespace {

TEST(SquareFrameTest, FacingTurnsEveryDirectionUpAndRightAndMapsBackExactly) {
  Rng rng(3, 0);
  std::set<std::tuple<bool, float, float>> seen;
  for (int n = 0; n < 2000; ++n) {
    const Vec2 d{rng.Uniform(-1, 1), rng.Uniform(-1, 1)};
    const SquareFrame f = SquareFrame::Facing(d);
    const Vec2 up = f.ToFrame(d);
    EXPECT_GE(up.x, 0.0f);
    EXPECT_LE(up.x, up.y);
    const Vec2 v{rng.Uniform(-1, 1), rng.Uniform(-1, 1)};
    const Vec2 back = f.ToWorld(f.ToFrame(v));
    EXPECT_EQ(back.x, v.x);
    EXPECT_EQ(back.y, v.y);
    seen.insert({f.swap, f.sx, f.sy});
  }
  EXPECT_EQ(seen.size(), 8u) << "every symmetry of the square is some direction's frame";
  const SquareFrame zero = SquareFrame::Facing({0.0f, 0.0f});
  EXPECT_FALSE(zero.swap);
  EXPECT_EQ(zero.sx, 1.0f);
  EXPECT_EQ(zero.sy, 1.0f);
}

// Start top-right, targets along the bottom edge; and its image under (x, y) -> (y, -x) (a
// quarter turn clockwise): start bottom-right, targets along the left edge.
std::string Layout(bool turned, bool canonical) {
  auto point = [&](float x, float y) {
    const float px = turned ? y : x, py = turned ? -x : y;
    return "{ x: " + std::to_string(px) + " y: " + std::to_string(py) + " }";
  };
  std::string s =
      "num_usvs: 4\n"
      "observation: SLOTS\n"
      "observed_neighbours: 3\n"
      "observed_obstacles: 2\n"
      "start_jitter: 0.2\n";
  s += "start " + point(0.55f, 0.55f) + "\n";
  for (float x : {-0.7f, -0.2f, 0.25f, 0.7f}) s += "targets " + point(x, -0.72f) + "\n";
  s += "static_obstacles { center " + point(-0.3f, 0.1f) + " }\n";
  s += "static_obstacles { center " + point(0.35f, -0.2f) + " }\n";
  if (canonical) s += "canonical_frame: true\n";
  return s;
}

ScenarioConfig Load(const std::string& text) {
  Result<ScenarioConfig> r = ScenarioFromText(text, "s.textproto");
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.value();
}

std::vector<Vec2> Turned(const std::vector<Vec2>& p) {
  std::vector<Vec2> out;
  for (Vec2 v : p) out.push_back({v.y, -v.x});
  return out;
}

TEST(SquareFrameTest, ALayoutAndItsTurnedImageAreObservedSteppedAndRewardedAlike) {
  for (bool canonical : {true, false}) {
    const ScenarioConfig a_cfg = Load(Layout(false, canonical));
    const ScenarioConfig b_cfg = Load(Layout(true, canonical));
    Env a(a_cfg, 1, 0), b(b_cfg, 1, 0);
    const int dim = a.obs_dim();
    std::vector<float> oa(4 * dim), ob(4 * dim), ra(4), rb(4);
    a.Reset(oa.data());
    const std::vector<Vec2> start = a.state().pos;
    a.ResetTo(start, {}, oa.data());
    b.ResetTo(Turned(start), {}, ob.data());
    if (!canonical) {
      EXPECT_NE(oa, ob) << "without the frame the two layouts look different";
      continue;
    }
    EXPECT_EQ(oa, ob);
    Rng rng(7, 0);
    std::vector<float> actions(8);
    for (int s = 0; s < 30; ++s) {
      for (float& x : actions) x = rng.Uniform(-1, 1);
      const StepResult sa = a.Step(actions.data(), oa.data(), ra.data());
      const StepResult sb = b.Step(actions.data(), ob.data(), rb.data());
      ASSERT_EQ(oa, ob) << "step " << s;
      ASSERT_EQ(ra, rb) << "step " << s;
      ASSERT_EQ(sa.done(), sb.done());
    }
    // The worlds themselves stay each other's image.
    const std::vector<Vec2> turned = Turned(a.state().pos);
    for (size_t i = 0; i < turned.size(); ++i) {
      EXPECT_EQ(turned[i].x, b.state().pos[i].x);
      EXPECT_EQ(turned[i].y, b.state().pos[i].y);
    }
  }
}

TEST(SquareFrameTest, ApfActsInTheWorldWhateverTheFrame) {
  // APF reads the world: with and without the frame it drives the same episode.
  const ScenarioConfig framed = Load(Layout(true, true)), plain = Load(Layout(true, false));
  Env a(framed, 2, 0), b(plain, 2, 0);
  std::vector<float> oa(4 * a.obs_dim()), ob(4 * b.obs_dim()), r(4), act(8);
  a.Reset(oa.data());
  b.Reset(ob.data());
  ApfController apf_a, apf_b;
  for (int s = 0; s < 50; ++s) {
    apf_a.Act(a, oa.data(), act.data());
    a.Step(act.data(), oa.data(), r.data());
    apf_b.Act(b, ob.data(), act.data());
    b.Step(act.data(), ob.data(), r.data());
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a.state().pos[i].x, b.state().pos[i].x);
    EXPECT_EQ(a.state().pos[i].y, b.state().pos[i].y);
  }
}

TEST(SquareFrameTest, TheFrameNeedsTheSlotsObservationAndAMixPassesItOn) {
  Result<ScenarioConfig> local = ScenarioFromText(
      "num_usvs: 2\nstart { x: 0 y: -0.6 }\ntargets { x: -0.4 y: 0.6 }\n"
      "targets { x: 0.4 y: 0.6 }\ncanonical_frame: true\n",
      "s.textproto");
  ASSERT_FALSE(local.ok());
  EXPECT_NE(local.status().message().find("canonical_frame: maps the SLOTS observation"),
            std::string::npos)
      << local.status().message();

  const std::string layouts = std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/layouts/";
  Result<ScenarioConfig> mix = ScenarioFromText(
      "observation: SLOTS\ncanonical_frame: true\nmix_scenario_files: \"" + layouts +
          "side_4usv.textproto\"\nmix_scenario_files: \"" + layouts + "corner_4usv.textproto\"\n",
      "m.textproto");
  ASSERT_TRUE(mix.ok()) << mix.status().message();
  ASSERT_EQ(mix.value().mix.size(), 2u);
  for (const ScenarioConfig& m : mix.value().mix) EXPECT_TRUE(m.canonical_frame) << m.name;
}

}  // namespace
}  // namespace flotilla::sim
