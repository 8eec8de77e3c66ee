// PNGs of every colour type, depth, palette, transparency and interlacing, written with libpng
// as a plain writer, for the tests of the PNG decoders.
#pragma once

#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <random>
#include <vector>

#include "blendtile/codec.h"

namespace blendtile::test {

struct PngKind {
  int color_type;
  int bit_depth;
  bool trns = false;
  bool interlaced = false;
};

inline int samples_per_pixel(int color_type) {
  switch (color_type) {
    case PNG_COLOR_TYPE_GRAY_ALPHA:
      return 2;
    case PNG_COLOR_TYPE_RGB:
      return 3;
    case PNG_COLOR_TYPE_RGB_ALPHA:
      return 4;
    default:
      return 1;  // gray, palette
  }
}

inline void append_png(png_structp png, png_bytep data, size_t n) {
  auto* out = static_cast<Bytes*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

// A w × h PNG of random samples (valid palette indices), written with libpng as a plain writer.
inline Bytes write_png(const PngKind& k, int w, int h, uint32_t seed) {
  Bytes out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    ADD_FAILURE() << "libpng failed writing the test image";
    png_destroy_write_struct(&png, &info);
    return {};
  }
  png_set_write_fn(png, &out, append_png, nullptr);
  png_set_IHDR(png, info, w, h, k.bit_depth, k.color_type,
               k.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  std::mt19937 rng(seed);
  const int colors = 1 << std::min(k.bit_depth, 8);
  std::vector<png_color> palette(colors);
  std::vector<png_byte> alphas(colors);
  for (int i = 0; i < colors; ++i) {
    palette[i] = {static_cast<png_byte>(rng()), static_cast<png_byte>(rng()),
                  static_cast<png_byte>(rng())};
    alphas[i] = static_cast<png_byte>(rng());
  }
  if (k.color_type == PNG_COLOR_TYPE_PALETTE) png_set_PLTE(png, info, palette.data(), colors);
  if (k.trns) {
    png_color_16 key{};
    key.gray = key.red = static_cast<png_uint_16>(1);
    key.green = key.blue = 0;
    if (k.color_type == PNG_COLOR_TYPE_PALETTE) {
      png_set_tRNS(png, info, alphas.data(), colors, nullptr);
    } else {
      png_set_tRNS(png, info, nullptr, 0, &key);
    }
  }
  png_write_info(png, info);
  const size_t row_bytes =
      (static_cast<size_t>(w) * samples_per_pixel(k.color_type) * k.bit_depth + 7) / 8;
  std::vector<png_byte> image(row_bytes * h);
  // Small values often, so a tRNS key of 1 (or 0x0100 in 16 bits) is hit.
  for (png_byte& b : image) b = rng() % 4 == 0 ? static_cast<png_byte>(rng() % 2) : rng();
  std::vector<png_bytep> rows(h);
  for (int y = 0; y < h; ++y) rows[y] = image.data() + y * row_bytes;
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace blendtile::test
