#pragma once
// Rectangles of a render target in pixels, with OpenGL's origin at the bottom-left corner.
#include <vector>

namespace n3dmm {

struct Viewport {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;

  float aspect() const { return height > 0 ? static_cast<float>(width) / static_cast<float>(height) : 1.0f; }
};

// Splits a width x height target into count tiles, columns per row, filled row by row from the top-left.
// Tile sizes differ by at most one pixel; full rows span the whole width and a shorter last row is
// centred. Returns an empty list for count <= 0 or columns <= 0.
std::vector<Viewport> tileViewports(int width, int height, int count, int columns);

// The column count for count tiles in a width x height target that lets each tile hold the largest
// square: the default layout of side-by-side renders.
int bestColumnCount(int width, int height, int count);

}  // namespace n3dmm
