#include "model/io/line_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace n3dmm {
namespace {

LinePlot twoLines() {
  LinePlot plot;
  plot.title = "Test error by latent size";
  plot.xLabel = "latent size";
  plot.yLabel = "error (mm)";
  plot.xTicks = {8, 16, 32};
  plot.series.push_back({"spiral", {0, 114, 178}, {{8, 0.5}, {16, 0.3}, {32, 0.2}}});
  plot.series.push_back({"cheb", {213, 94, 0}, {{8, 0.9}, {16, 0.6}, {32, 0.45}}});
  return plot;
}

int countColour(const RgbImage& image, std::array<uint8_t, 3> colour, int x0, int y0, int x1, int y1) {
  int count = 0;
  for (int y = std::max(0, y0); y < std::min(image.height, y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(image.width, x1); ++x) count += image.at(x, y) == colour;
  }
  return count;
}

TEST(LinePlot, MarkersSitWhereTheFrameMapsTheDataAndLinesJoinThem) {
  const LinePlot plot = twoLines();
  const RgbImage image = renderLinePlot(plot, 800, 500);
  ASSERT_EQ(image.pixels.size(), 800u * 500u * 3u);
  const PlotFrame frame = plotFrame(plot, 800, 500);
  for (const PlotSeries& series : plot.series) {
    for (const auto& [x, y] : series.points) {
      const auto [px, py] = frame.pixelOf(x, y);
      EXPECT_EQ(image.at(px, py), series.colour) << series.name << " at " << x;
      EXPECT_GE(countColour(image, series.colour, px - 4, py - 4, px + 5, py + 5), 60) << series.name << " marker";
    }
    // Half way between the first two points (in axis units) the line passes.
    const auto [ax, ay] = frame.pixelOf(series.points[0].first, series.points[0].second);
    const auto [bx, by] = frame.pixelOf(series.points[1].first, series.points[1].second);
    EXPECT_GT(countColour(image, series.colour, (ax + bx) / 2 - 2, (ay + by) / 2 - 2, (ax + bx) / 2 + 3, (ay + by) / 2 + 3), 0);
  }
  // Lower error is higher up; the x axis doubles per tick on a log scale: equal spacing.
  EXPECT_LT(frame.pixelOf(16, 0.9).second, frame.pixelOf(16, 0.2).second);
  const int first = frame.pixelOf(16, 0).first - frame.pixelOf(8, 0).first;
  const int second = frame.pixelOf(32, 0).first - frame.pixelOf(16, 0).first;
  EXPECT_NEAR(first, second, 1);
  EXPECT_LE(frame.yLow, 0.0);
  EXPECT_GE(frame.yHigh, 0.9);
  // Paper in the corners, ink in the title band (text), and both legend colours right of the plot area.
  EXPECT_EQ(image.at(0, 0), (std::array<uint8_t, 3>{255, 255, 255}));
  EXPECT_EQ(image.at(799, 499), (std::array<uint8_t, 3>{255, 255, 255}));
  EXPECT_GT(countColour(image, {30, 30, 30}, 0, 0, 800, 50), 100);
  // Every glyph is drawn whole however long the text: eight 8s are eight times one 8's ink.
  auto titleInk = [&](const std::string& title) {
    LinePlot titled = plot;
    titled.title = title;
    titled.yLabel.clear();
    return countColour(renderLinePlot(titled, 800, 500), {30, 30, 30}, 0, 0, 800, 30);
  };
  const int one = titleInk("8");
  EXPECT_GT(one, 20);
  EXPECT_EQ(titleInk("88888888"), 8 * one);
  for (const PlotSeries& series : plot.series) {
    EXPECT_GT(countColour(image, series.colour, frame.right + 1, 0, 800, 500), 30) << series.name << " legend";
  }
}

TEST(LinePlot, RefusesWhatItCannotDraw) {
  LinePlot plot = twoLines();
  EXPECT_THROW(renderLinePlot(plot, 100, 100), std::invalid_argument);
  plot.series[0].points[0].first = 0;  // log axis
  EXPECT_THROW(renderLinePlot(plot, 800, 500), std::invalid_argument);
  plot = twoLines();
  plot.series[1].points[2].second = std::nan("");
  EXPECT_THROW(renderLinePlot(plot, 800, 500), std::invalid_argument);
  plot.series.clear();
  EXPECT_THROW(renderLinePlot(plot, 800, 500), std::invalid_argument);
}

TEST(LinePlot, SavesAPngOfThePicturesSize) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("n3dmm-plot-" + std::to_string(::getpid()) + ".png");
  savePng(path, renderLinePlot(twoLines(), 640, 400));
  std::ifstream file(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  ASSERT_GT(bytes.size(), 33u);
  EXPECT_EQ(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 8),
            (std::vector<uint8_t>{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}));
  const auto bigEndian = [&](size_t at) {
    return (uint32_t{bytes[at]} << 24) | (uint32_t{bytes[at + 1]} << 16) | (uint32_t{bytes[at + 2]} << 8) | bytes[at + 3];
  };
  EXPECT_EQ(bigEndian(16), 640u);  // IHDR width
  EXPECT_EQ(bigEndian(20), 400u);  // IHDR height
  EXPECT_EQ(bytes[25], 2);         // colour type RGB
  RgbImage broken{10, 10, std::vector<uint8_t>(5)};
  EXPECT_THROW(savePng(path, broken), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace n3dmm
