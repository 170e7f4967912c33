#include "renderer/viewport.h"

#include <algorithm>

namespace n3dmm {

std::vector<Viewport> tileViewports(int width, int height, int count, int columns) {
  std::vector<Viewport> tiles;
  if (count <= 0 || columns <= 0) return tiles;
  columns = std::min(columns, count);
  const int rows = (count + columns - 1) / columns;
  // Splitting at rounded multiples gives tiles whose sizes differ by at most one pixel and that tile the
  // target exactly.
  auto edge = [](int total, int index, int parts) {
    return static_cast<int>(static_cast<long long>(total) * index / parts);
  };
  tiles.reserve(static_cast<size_t>(count));
  for (int index = 0; index < count; ++index) {
    const int row = index / columns;
    const int column = index % columns;
    const int inRow = std::min(columns, count - row * columns);
    // A shorter last row is shifted right by half of the missing tiles' width.
    const int tileWidth = edge(width, 1, columns);
    const int shift = (columns - inRow) * tileWidth / 2;
    Viewport tile;
    tile.x = edge(width, column, columns) + shift;
    tile.width = edge(width, column + 1, columns) - edge(width, column, columns);
    const int top = edge(height, row, rows);
    const int bottom = edge(height, row + 1, rows);
    tile.height = bottom - top;
    tile.y = height - bottom;
    tiles.push_back(tile);
  }
  return tiles;
}

int bestColumnCount(int width, int height, int count) {
  int best = 1;
  int bestSide = -1;
  for (int columns = 1; columns <= std::max(count, 1); ++columns) {
    const int rows = (count + columns - 1) / columns;
    const int side = std::min(width / columns, height / std::max(rows, 1));
    if (side > bestSide) {
      bestSide = side;
      best = columns;
    }
  }
  return best;
}

}  // namespace n3dmm
