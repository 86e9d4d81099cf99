#include "sim/episode_image.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "sim/apf_controller.h"
#include "tests/sim/test_worlds.h"

namespace flotilla::sim {
namespace {

TEST(EpisodeImageTest, TheRgbPictureHasTheBackgroundAndTheDrawing) {
  const ScenarioConfig cfg = testing::LoadDeployConfig("paper_2usv.textproto");
  ApfController apf;
  const Trajectory t = RecordEpisode(cfg, apf, 1);
  Result<std::vector<uint8_t>> rgb = EpisodeRgb(cfg, t, "caption", 120);
  ASSERT_TRUE(rgb.ok()) << rgb.status().message();
  ASSERT_EQ(rgb.value().size(), 120u * 120 * 3);
  // The bottom-right corner is outside the arena: the pale blue background, 0.93 0.96 1.0.
  const uint8_t* corner = rgb.value().data() + (120 * 120 - 1) * 3;
  EXPECT_NEAR(corner[0], 237, 1);
  EXPECT_NEAR(corner[1], 245, 1);
  EXPECT_EQ(corner[2], 255);
  size_t other = 0;
  for (size_t p = 0; p < 120 * 120; ++p) {
    const uint8_t* px = rgb.value().data() + p * 3;
    other += px[0] != corner[0] || px[1] != corner[1] || px[2] != corner[2];
  }
  EXPECT_GT(other, 120u * 120 / 20);  // the arena, paths, targets
}

TEST(EpisodeImageTest, WritesAPngAndNamesAFileItCannotWrite) {
  const ScenarioConfig cfg = testing::LoadDeployConfig("paper_2usv.textproto");
  ApfController apf;
  const Trajectory t = RecordEpisode(cfg, apf, 1);
  const std::string path = ::testing::TempDir() + "episode_image_test.png";
  ASSERT_TRUE(WriteEpisodePng(cfg, t, "c", 100, path).ok());
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  std::remove(path.c_str());
  const Status s = WriteEpisodePng(cfg, t, "c", 100, "/nonexistent-dir/x.png");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent-dir/x.png: cannot write PNG"), std::string::npos);
}

TEST(EpisodeImageTest, AnEmptyTrajectoryIsAnError) {
  const ScenarioConfig cfg = testing::LoadDeployConfig("paper_2usv.textproto");
  const Result<std::vector<uint8_t>> rgb = EpisodeRgb(cfg, Trajectory(), "", 100);
  ASSERT_FALSE(rgb.ok());
  EXPECT_NE(rgb.status().message().find("no frame"), std::string::npos);
}

}  // namespace
}  // namespace flotilla::sim
