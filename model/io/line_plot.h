#pragma once
// Line charts drawn on the CPU into an RGB picture and saved as PNG (stb): the comparison report's plot of
// error against latent size, one line per method, like the paper's figure.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace n3dmm {

struct PlotSeries {
  std::string name;
  std::array<uint8_t, 3> colour{0, 0, 0};
  std::vector<std::pair<double, double>> points;  // (x, y), drawn in order
};

struct LinePlot {
  std::string title, xLabel, yLabel;
  std::vector<PlotSeries> series;
  std::vector<double> xTicks;  // labelled x positions (e.g. the latent sizes); empty: the points' x values
  bool logX = true;            // x on a log2 axis (latent sizes double)
};

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;  // width * height * 3, rows top to bottom

  std::array<uint8_t, 3> at(int x, int y) const {
    const size_t i = 3 * (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x));
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
  }
};

// Where a data point lands in a picture of the given size (the same mapping renderLinePlot uses).
struct PlotFrame {
  int left, top, right, bottom;  // the plot area in pixels
  double xLow, xHigh, yLow, yHigh;
  bool logX;
  std::pair<int, int> pixelOf(double x, double y) const;
};

// Axes with ticks and a light grid, a line and round markers per series, a legend on the right, the title
// and axis labels. Throws std::invalid_argument for sizes below 320 x 240, no points, or non-finite or
// (on a log axis) non-positive values.
PlotFrame plotFrame(const LinePlot& plot, int width, int height);
RgbImage renderLinePlot(const LinePlot& plot, int width, int height);

// Atomic (temporary file, then rename); throws std::runtime_error naming the file.
void savePng(const std::filesystem::path& path, const RgbImage& image);

}  // namespace n3dmm
