#include "runtime/core/camera_image.h"

#include <algorithm>
#include <cstddef>

namespace firefleet::core {

Image TakeImage(const Forest& forest, Vec2i p, int h, int w) {
  Image image;
  TakeImageInto(forest, p, h, w, image);
  return image;
}

void TakeImageInto(const Forest& forest, Vec2i p, int h, int w, Image& image) {
  image.h = h;
  image.w = w;
  // Pixel (r, c) shows cell (row0 + r, col0 + c); inside the forest the rows are contiguous.
  const int row0 = forest.height() - p.y - h / 2;
  const int col0 = p.x - w / 2 - 1;
  if (row0 >= 0 && row0 + h <= forest.height() && col0 >= 0 && col0 + w <= forest.width()) {
    const Tree* cells = forest.cells().data();
    for (int r = 0; r < h; ++r) {
      std::copy_n(cells + static_cast<std::ptrdiff_t>(row0 + r) * forest.width() + col0, w,
                  image.pixels.data() + r * w);
    }
    return;
  }
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const Vec2i q{p.x + c - w / 2, p.y + h / 2 - r};
      const Cell cell = AgentFrameToCell(forest.height(), q);
      image.pixels[r * w + c] = forest.At(cell.row, cell.col);
    }
  }
}

}  // namespace firefleet::core
