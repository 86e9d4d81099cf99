#include "common/policy_structure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace flotilla {
namespace {

// 5 own features, then 3 entities of 3 and 2 of 4 floats: obs_dim 22.
PolicyShape SetShape() {
  PolicyShape s{{4, 22, 2}, {16}, /*shared=*/true, /*attention=*/8, {}};
  s.entities.self_dim = 5;
  s.entities.groups = {{5, 3, 3}, {14, 2, 4}};
  return s;
}

std::vector<DenseLayer> Filled(std::vector<DenseLayer> layers) {
  for (DenseLayer& d : layers) {
    d.weight.assign(static_cast<size_t>(d.rows) * d.cols, 0.1f);
    d.bias.assign(d.rows, 0.0f);
  }
  return layers;
}

TEST(PolicyStructureTest, AnMlpIsItsDenseLayersAndASetNetworkItsProgramThenItsHead) {
  const std::vector<DenseLayer> mlp = LayerShapes({{2, 9, 2}, {16, 8}});
  ASSERT_EQ(mlp.size(), 3u);
  EXPECT_EQ(mlp[0].cols, 9u);
  EXPECT_EQ(mlp[2].rows, 2u);
  EXPECT_FALSE(IsSetNetwork(mlp));

  const std::vector<DenseLayer> set = LayerShapes(SetShape());
  ASSERT_EQ(set.size(), 1u + 2 * 2 + 2);
  EXPECT_TRUE(IsSetNetwork(set));
  EXPECT_EQ(set[1].kind, DenseLayer::kEntities);
  EXPECT_EQ(set[1].offset, 5u);
  EXPECT_EQ(set[1].count, 3u);
  EXPECT_EQ(set[2].kind, DenseLayer::kQuery);
  EXPECT_EQ(set[5].kind, DenseLayer::kDense);
  EXPECT_EQ(set[5].cols, 8u * 3);  // own embedding and two pools
  EXPECT_EQ(LayerProblem(Filled(set), 22, 2), "");
  EXPECT_EQ(LayerProblem(Filled(mlp), 9, 2), "");
}

TEST(PolicyStructureTest, NamesWhatIsWrongWithAMalformedSetNetwork) {
  const std::vector<DenseLayer> good = Filled(LayerShapes(SetShape()));
  auto problem = [&](auto&& damage, uint32_t obs_dim = 22) {
    std::vector<DenseLayer> l = good;
    damage(l);
    return LayerProblem(l, obs_dim, 2);
  };
  EXPECT_NE(problem([](auto&) {}, 21).find("past the observation"), std::string::npos);
  EXPECT_NE(problem([](auto& l) { l[3].count = 3; }).find("layer 3: entities past"),
            std::string::npos);
  EXPECT_NE(problem([](auto& l) { std::swap(l[1], l[2]); }).find("layer 1"), std::string::npos);
  EXPECT_NE(problem([](auto& l) { l[2].kind = DenseLayer::kDense; }).find("query"),
            std::string::npos);
  EXPECT_NE(problem([](auto& l) { l[5].kind = DenseLayer::kQuery; }).find("among the dense"),
            std::string::npos);
  EXPECT_NE(problem([](auto& l) { l[0].kind = 9; }).find("unknown kind"), std::string::npos);
  EXPECT_NE(problem([](auto& l) { l[4].weight.pop_back(); }).find("layer 4"), std::string::npos);
  EXPECT_NE(problem([](auto& l) { l[1].bias[0] = NAN; }).find("non-finite"), std::string::npos);
  EXPECT_NE(problem([](auto& l) { l.resize(5); }).find("no dense layers"), std::string::npos);
}

}  // namespace
}  // namespace flotilla
