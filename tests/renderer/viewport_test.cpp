#include "renderer/viewport.h"

#include <gtest/gtest.h>

namespace n3dmm {
namespace {

// Layout maths needs no context; the suite lives with the renderer's tests.
TEST(ViewportGLTest, TilesFillRowsFromTheTopAndCentreTheLastRow) {
  const std::vector<Viewport> tiles = tileViewports(300, 200, 5, 3);
  ASSERT_EQ(tiles.size(), 5u);
  // GL origin is bottom-left: the first row sits at y = 100.
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(tiles[i].x, 100 * i);
    EXPECT_EQ(tiles[i].y, 100);
    EXPECT_EQ(tiles[i].width, 100);
    EXPECT_EQ(tiles[i].height, 100);
  }
  EXPECT_EQ(tiles[3].x, 50);
  EXPECT_EQ(tiles[4].x, 150);
  EXPECT_EQ(tiles[3].y, 0);
}

TEST(ViewportGLTest, UnevenSizesDifferByAtMostOnePixel) {
  const std::vector<Viewport> tiles = tileViewports(1001, 7, 3, 3);
  ASSERT_EQ(tiles.size(), 3u);
  EXPECT_EQ(tiles[0].x, 0);
  EXPECT_EQ(tiles[2].x + tiles[2].width, 1001);
  for (size_t i = 0; i + 1 < tiles.size(); ++i) EXPECT_EQ(tiles[i].x + tiles[i].width, tiles[i + 1].x);
  for (const Viewport& tile : tiles) {
    EXPECT_GE(tile.width, 333);
    EXPECT_LE(tile.width, 334);
    EXPECT_EQ(tile.height, 7);
  }
  EXPECT_TRUE(tileViewports(100, 100, 0, 2).empty());
  EXPECT_TRUE(tileViewports(100, 100, 3, 0).empty());
  EXPECT_EQ(tileViewports(100, 100, 2, 5).size(), 2u);
}

TEST(ViewportGLTest, BestColumnCountMakesTheLargestTiles) {
  EXPECT_EQ(bestColumnCount(1600, 600, 3), 3);
  EXPECT_EQ(bestColumnCount(600, 1600, 3), 1);
  EXPECT_EQ(bestColumnCount(1000, 1000, 4), 2);
  EXPECT_EQ(bestColumnCount(1600, 600, 8), 4);
  EXPECT_EQ(bestColumnCount(100, 100, 1), 1);
}

}  // namespace
}  // namespace n3dmm
