#pragma once
// Writing test PNGs of any bit depth and colour type (the engine only reads them).
#include <doctest/doctest.h>
#include <png.h>

#include <cstdio>
#include <string>
#include <vector>

namespace mimic::test {

// Writes a PNG of `bit_depth` (8 or 16) and `color_type`; `samples` holds w*h*channels values.
inline void write_png(const std::string& path, int w, int h, int bit_depth, int color_type,
               const std::vector<int>& samples, bool interlaced = false) {
  const int channels = color_type == PNG_COLOR_TYPE_RGB ? 3 : color_type == PNG_COLOR_TYPE_GRAY_ALPHA ? 2 : 1;
  const int bytes = bit_depth / 8;
  std::vector<png_byte> data(static_cast<size_t>(w) * h * channels * bytes);
  for (size_t i = 0; i < samples.size(); ++i) {
    if (bytes == 2) data[2 * i] = static_cast<png_byte>(samples[i] >> 8);  // PNG is big-endian
    data[bytes * i + bytes - 1] = static_cast<png_byte>(samples[i] & 0xff);
  }
  std::vector<png_bytep> rows(h);
  for (int v = 0; v < h; ++v) rows[v] = data.data() + static_cast<size_t>(v) * w * channels * bytes;

  FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  REQUIRE(info);
  if (setjmp(png_jmpbuf(png))) FAIL("libpng could not write " << path);
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, bit_depth, color_type, interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

}  // namespace mimic::test
