#pragma once
// core: the vocabulary every room shares: value types, errors, strategy parameters.
// This header: 8-bit images, as a detector reads them.
#include <cstdint>
#include <vector>

namespace mimic {

// An 8-bit grey image: row-major, pixels[v * width + u], (u, v) = (column, row).
struct GreyImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;
  uint8_t at(int u, int v) const { return pixels[static_cast<size_t>(v) * width + u]; }
};

// A box in pixels, half-open: u0 <= u < u1, v0 <= v < v1. Empty when u1 <= u0.
struct PixelBox {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  bool empty() const { return u1 <= u0 || v1 <= v0; }
};

}  // namespace mimic
