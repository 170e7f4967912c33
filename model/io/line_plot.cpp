#include "model/io/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <stdexcept>

#include "model/io/png_file.h"

#include <stb_easy_font.h>

namespace n3dmm {
namespace {

using Colour = std::array<uint8_t, 3>;
constexpr Colour kInk{30, 30, 30}, kGrid{225, 225, 225}, kAxis{90, 90, 90}, kPaper{255, 255, 255};
constexpr int kTextScale = 2;  // stb's font is 7 px tall: twice that reads well at 1x DPI

class Canvas {
 public:
  Canvas(int width, int height) : image_{width, height, std::vector<uint8_t>(3 * static_cast<size_t>(width) * height)} {
    fill(0, 0, width, height, kPaper);
  }

  void fill(int x0, int y0, int x1, int y1, Colour colour) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0);
    x1 = std::min(x1, image_.width), y1 = std::min(y1, image_.height);
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) set(x, y, colour);
    }
  }

  void disc(double cx, double cy, double radius, Colour colour) {
    const int r = static_cast<int>(std::ceil(radius));
    for (int y = static_cast<int>(cy) - r; y <= static_cast<int>(cy) + r; ++y) {
      for (int x = static_cast<int>(cx) - r; x <= static_cast<int>(cx) + r; ++x) {
        const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
        if (dx * dx + dy * dy <= radius * radius && x >= 0 && y >= 0 && x < image_.width && y < image_.height) {
          set(x, y, colour);
        }
      }
    }
  }

  // A thick segment as discs stamped along it: round joins between consecutive segments for free.
  void line(double x0, double y0, double x1, double y1, double width, Colour colour) {
    const double length = std::hypot(x1 - x0, y1 - y0);
    const int steps = std::max(1, static_cast<int>(length * 2));
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      disc(x0 + t * (x1 - x0), y0 + t * (y1 - y0), width / 2, colour);
    }
  }

  static int textWidth(const std::string& text) {
    return kTextScale * stb_easy_font_width(const_cast<char*>(text.c_str()));
  }
  static int textHeight() { return kTextScale * 7; }

  // stb_easy_font emits axis-aligned quads (four vertices of 16 bytes each): filled as rectangles.
  void text(int x, int y, const std::string& text, Colour colour) {
    std::vector<char> buffer(text.size() * 1024 + 64);  // stb's "about 270 bytes per character" is an average
    unsigned char rgba[4] = {colour[0], colour[1], colour[2], 255};
    const int quads = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), rgba, buffer.data(),
                                          static_cast<int>(buffer.size()));
    for (int q = 0; q < quads; ++q) {
      float corner[4][4];
      std::memcpy(corner, buffer.data() + static_cast<size_t>(q) * 64, sizeof(corner));
      const auto scaled = [&](float value) { return static_cast<int>(std::lround(value * kTextScale)); };
      fill(x + scaled(corner[0][0]), y + scaled(corner[0][1]), x + scaled(corner[2][0]), y + scaled(corner[2][1]),
           colour);
    }
  }

  RgbImage take() { return std::move(image_); }

 private:
  void set(int x, int y, Colour colour) {
    uint8_t* p = image_.pixels.data() + 3 * (static_cast<size_t>(y) * static_cast<size_t>(image_.width) + x);
    p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
  }
  RgbImage image_;
};

// Round steps (1, 2 or 5 times a power of ten) giving about `count` ticks over [low, high].
double tickStep(double low, double high, int count) {
  const double raw = (high - low) / std::max(1, count);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double multiple : {1.0, 2.0, 5.0}) {
    if (multiple * power >= raw) return multiple * power;
  }
  return 10 * power;
}

std::string tickLabel(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

std::string xTickLabel(double value) {
  char text[64];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

}  // namespace

std::pair<int, int> PlotFrame::pixelOf(double x, double y) const {
  const auto axis = [&](double v) { return logX ? std::log2(v) : v; };
  const double u = (axis(x) - axis(xLow)) / (axis(xHigh) - axis(xLow));
  const double w = (y - yLow) / (yHigh - yLow);
  return {left + static_cast<int>(std::lround(u * (right - left))),
          bottom - static_cast<int>(std::lround(w * (bottom - top)))};
}

PlotFrame plotFrame(const LinePlot& plot, int width, int height) {
  if (width < 320 || height < 240) {
    throw std::invalid_argument("line plot: expected at least 320 x 240 pixels, got " + std::to_string(width) +
                                " x " + std::to_string(height));
  }
  double xLow = INFINITY, xHigh = -INFINITY, yLow = INFINITY, yHigh = -INFINITY;
  for (const PlotSeries& series : plot.series) {
    for (const auto& [x, y] : series.points) {
      if (!std::isfinite(x) || !std::isfinite(y) || (plot.logX && x <= 0)) {
        throw std::invalid_argument("line plot: series '" + series.name + "' has a point the axes cannot show (" +
                                    std::to_string(x) + ", " + std::to_string(y) + ")");
      }
      xLow = std::min(xLow, x), xHigh = std::max(xHigh, x);
      yLow = std::min(yLow, y), yHigh = std::max(yHigh, y);
    }
  }
  if (!std::isfinite(xLow)) throw std::invalid_argument("line plot: no points to draw");
  for (double tick : plot.xTicks) xLow = std::min(xLow, tick), xHigh = std::max(xHigh, tick);
  if (xHigh == xLow) xLow = plot.logX ? xLow / 2 : xLow - 1, xHigh = plot.logX ? xHigh * 2 : xHigh + 1;
  // The y range starts at 0 (errors are compared by ratio) and ends at a tick above the largest value.
  yLow = std::min(0.0, yLow);
  if (yHigh <= yLow) yHigh = yLow + 1;
  const double step = tickStep(yLow, yHigh * 1.05, 6);
  yHigh = std::ceil(yHigh * 1.05 / step) * step;

  int legendWidth = 0;
  for (const PlotSeries& series : plot.series) legendWidth = std::max(legendWidth, Canvas::textWidth(series.name));
  PlotFrame frame{};
  frame.left = 90;
  frame.top = 60;
  frame.right = width - std::max(40, legendWidth + 70);
  frame.bottom = height - 70;
  if (frame.right - frame.left < 100) frame.right = std::min(width - 20, frame.left + 100);
  frame.xLow = xLow, frame.xHigh = xHigh, frame.yLow = yLow, frame.yHigh = yHigh;
  frame.logX = plot.logX;
  // Half a step of air at both ends of x so that the first and last markers sit inside the frame.
  const double pad = plot.logX ? std::pow(2.0, 0.25) : (xHigh - xLow) * 0.05;
  frame.xLow = plot.logX ? xLow / pad : xLow - pad;
  frame.xHigh = plot.logX ? xHigh * pad : xHigh + pad;
  return frame;
}

RgbImage renderLinePlot(const LinePlot& plot, int width, int height) {
  const PlotFrame frame = plotFrame(plot, width, height);
  Canvas canvas(width, height);
  const double step = tickStep(frame.yLow, frame.yHigh, 6);
  const int tickCount = static_cast<int>(std::lround((frame.yHigh - frame.yLow) / step));
  for (int i = 0; i <= tickCount; ++i) {
    const double value = frame.yLow + i * step;
    const int y = frame.pixelOf(frame.xLow, value).second;
    canvas.fill(frame.left, y, frame.right, y + 1, kGrid);
    const std::string label = tickLabel(value, step);
    canvas.text(frame.left - 10 - Canvas::textWidth(label), y - Canvas::textHeight() / 2, label, kInk);
  }
  std::vector<double> xTicks = plot.xTicks;
  if (xTicks.empty()) {
    for (const PlotSeries& series : plot.series) {
      for (const auto& point : series.points) xTicks.push_back(point.first);
    }
    std::sort(xTicks.begin(), xTicks.end());
    xTicks.erase(std::unique(xTicks.begin(), xTicks.end()), xTicks.end());
  }
  for (double tick : xTicks) {
    const int x = frame.pixelOf(tick, frame.yLow).first;
    canvas.fill(x, frame.top, x + 1, frame.bottom, kGrid);
    const std::string label = xTickLabel(tick);
    canvas.text(x - Canvas::textWidth(label) / 2, frame.bottom + 10, label, kInk);
  }
  canvas.fill(frame.left, frame.bottom, frame.right + 1, frame.bottom + 2, kAxis);
  canvas.fill(frame.left - 1, frame.top, frame.left + 1, frame.bottom + 2, kAxis);

  for (const PlotSeries& series : plot.series) {
    for (size_t i = 0; i + 1 < series.points.size(); ++i) {
      const auto [x0, y0] = frame.pixelOf(series.points[i].first, series.points[i].second);
      const auto [x1, y1] = frame.pixelOf(series.points[i + 1].first, series.points[i + 1].second);
      canvas.line(x0, y0, x1, y1, 3.0, series.colour);
    }
    for (const auto& [x, y] : series.points) {
      const auto [px, py] = frame.pixelOf(x, y);
      canvas.disc(px + 0.5, py + 0.5, 5.5, series.colour);
    }
  }

  int legendY = frame.top + 10;
  for (const PlotSeries& series : plot.series) {
    const int x = frame.right + 20;
    canvas.line(x, legendY + Canvas::textHeight() / 2, x + 24, legendY + Canvas::textHeight() / 2, 3.0, series.colour);
    canvas.disc(x + 12.5, legendY + Canvas::textHeight() / 2 + 0.5, 5.5, series.colour);
    canvas.text(x + 34, legendY, series.name, kInk);
    legendY += Canvas::textHeight() + 14;
  }
  canvas.text((frame.left + frame.right - Canvas::textWidth(plot.title)) / 2, 8, plot.title, kInk);
  canvas.text((frame.left + frame.right - Canvas::textWidth(plot.xLabel)) / 2, frame.bottom + 40, plot.xLabel, kInk);
  canvas.text(10, frame.top - 24, plot.yLabel, kInk);
  return canvas.take();
}

void savePng(const std::filesystem::path& path, const RgbImage& image) {
  if (image.pixels.size() != 3 * static_cast<size_t>(std::max(image.width, 0)) * static_cast<size_t>(std::max(image.height, 0))) {
    throw std::runtime_error(path.string() + ": cannot write PNG: the picture's size is inconsistent");
  }
  writePng(path, image.width, image.height, 3, image.pixels.data());
}

}  // namespace n3dmm
