// png_writer.h against libpng's own writer (png_encode, the plain path): for every channel count,
// bit depth and zlib level, sides of 1 and odd widths, images too small for a full zlib window,
// content every filter wins on, and the hand-over between the threads cut every way, both must
// write the same bytes. And a failing sink or a throwing row source ends the write cleanly.
#include "png_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "blendtile/codec.h"

namespace blendtile {
namespace {

struct Case {
  int width, height, channels, bits, compression;
};

std::string name_of(const Case& c) {
  return std::to_string(c.width) + "x" + std::to_string(c.height) + "x" +
         std::to_string(c.channels) + " bits " + std::to_string(c.bits) + " level " +
         std::to_string(c.compression);
}

// Rows mixing what each filter predicts best: flat runs (none, sub), vertical stripes (up),
// gradients (avg, paeth) and noise, changing with the row so that the choice changes too.
RowSource rows_of(const Case& c, uint32_t seed) {
  return [c, seed](int y, float* row) {
    std::mt19937 rng(seed + static_cast<uint32_t>(y));
    std::uniform_real_distribution<float> noise(0.0f, 1.0f);
    const int kind = (y / 3 + static_cast<int>(seed)) % 5;
    for (int x = 0; x < c.width; ++x) {
      for (int k = 0; k < c.channels; ++k) {
        float v = 0.0f;
        switch (kind) {
          case 0:
            v = 0.25f * k;
            break;
          case 1:
            v = (x % 7) / 6.0f;
            break;
          case 2:
            v = (x + y + 3 * k) / static_cast<float>(c.width + c.height + 12);
            break;
          case 3:
            v = 0.5f + 0.4f * std::sin(0.05f * x + 0.3f * y + k);
            break;
          default:
            v = noise(rng);
            break;
        }
        // Now and then out of range or NaN, as the quantizer must take them.
        if ((x * 31 + y * 17 + k) % 97 == 0) v = (x % 2 == 0) ? -0.5f : 1.5f;
        if ((x * 13 + y * 7 + k) % 211 == 0) v = NAN;
        row[static_cast<size_t>(x) * c.channels + k] = v;
      }
    }
  };
}

Bytes plain(const Case& c, const RowSource& rows) {
  EncodeOptions o;
  o.bits = c.bits;
  o.compression = c.compression;
  Bytes out;
  const Status s = png_encode(c.width, c.height, c.channels, rows, o, append_to(out));
  EXPECT_TRUE(s.ok()) << s.ToString();
  return out;
}

Bytes pipelined(const Case& c, const RowSource& rows, const PngWriterOptions& w) {
  EncodeOptions o;
  o.bits = c.bits;
  o.compression = c.compression;
  Bytes out;
  const Status s = png_encode_pipelined(c.width, c.height, c.channels, rows, o, append_to(out), w);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return out;
}

TEST(PngWriter, WritesLibpngsBytesForEveryLayoutAndLevel) {
  const int sides[][2] = {{1, 1}, {1, 9}, {9, 1}, {2, 2}, {17, 5}, {64, 64}, {301, 41}};
  int checked = 0;
  for (const auto& side : sides) {
    for (int channels = 1; channels <= 4; ++channels) {
      for (int bits : {8, 16}) {
        for (int level : {0, 1, 6, 7, 9}) {
          const Case c{side[0], side[1], channels, bits, level};
          const RowSource rows = rows_of(c, static_cast<uint32_t>(checked));
          const Bytes want = plain(c, rows);
          ASSERT_GT(want.size(), 8u);
          // Serial, and threaded with blocks of one row and of a few, one or several in flight.
          ASSERT_EQ(pipelined(c, rows, {.threaded = false}), want) << name_of(c);
          ASSERT_EQ(
              pipelined(c, rows,
                        {.threaded = true, .min_threaded_bytes = 0, .block_bytes = 1, .blocks = 1}),
              want)
              << name_of(c);
          ASSERT_EQ(
              pipelined(
                  c, rows,
                  {.threaded = true, .min_threaded_bytes = 0, .block_bytes = 700, .blocks = 3}),
              want)
              << name_of(c);
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 7 * 4 * 2 * 5);
}

// Each filter alone, against the PNG specification's formulas written out here.
TEST(PngWriter, EachFilterIsTheSpecificationsFormula) {
  std::mt19937 rng(5);
  for (int bpp : {1, 2, 3, 4, 6, 8}) {
    const size_t n = static_cast<size_t>(bpp) * 37;
    std::vector<uint8_t> row(n), above(n), scratch(n), out(n + 1);
    for (auto& v : row) v = static_cast<uint8_t>(rng());
    for (auto& v : above) v = static_cast<uint8_t>(rng());
    for (int type = 1; type <= 4; ++type) {
      libpng_filter_row(row.data(), above.data(), n, bpp, 0x10u << (type - 1), scratch.data(),
                        out.data());
      ASSERT_EQ(out[0], type);
      for (size_t i = 0; i < n; ++i) {
        const int a = i >= static_cast<size_t>(bpp) ? row[i - bpp] : 0;
        const int b = above[i];
        const int c = i >= static_cast<size_t>(bpp) ? above[i - bpp] : 0;
        int predicted = 0;
        if (type == 1) predicted = a;
        if (type == 2) predicted = b;
        if (type == 3) predicted = (a + b) / 2;
        if (type == 4) {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          predicted = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
        }
        ASSERT_EQ(out[i + 1], static_cast<uint8_t>(row[i] - predicted))
            << "type " << type << " bpp " << bpp << " byte " << i;
      }
    }
  }
}

TEST(PngWriter, WritesLibpngsBytesForALargeImageWithTheDefaults) {
  // Many IDAT chunks, zlib blocks across the threads' hand-overs, the full window.
  for (int level : {0, 6, 9}) {
    const Case c{2048, 600, 1, 8, level};  // over min_threaded_bytes: threaded by default
    const RowSource rows = rows_of(c, 7);
    EXPECT_EQ(pipelined(c, rows, {}), plain(c, rows)) << name_of(c);
  }
  const Case rgb16{777, 200, 3, 16, 6};
  EXPECT_EQ(pipelined(rgb16, rows_of(rgb16, 3), {}), plain(rgb16, rows_of(rgb16, 3)));
}

TEST(PngWriter, CallsTheRowSourceOnTheCallingThreadInOrder) {
  const Case c{100, 50, 2, 8, 6};
  const RowSource inner = rows_of(c, 1);
  const std::thread::id caller = std::this_thread::get_id();
  int expected = 0;
  bool in_order = true, on_caller = true;
  const RowSource rows = [&](int y, float* row) {
    in_order = in_order && y == expected++;
    on_caller = on_caller && std::this_thread::get_id() == caller;
    inner(y, row);
  };
  EXPECT_EQ(pipelined(c, rows, {.min_threaded_bytes = 0, .block_bytes = 200, .blocks = 2}),
            plain(c, inner));
  EXPECT_TRUE(in_order);
  EXPECT_TRUE(on_caller);
  EXPECT_EQ(expected, c.height);
}

TEST(PngWriter, AFailingSinkEndsTheWriteWithItsStatus) {
  const Case c{512, 400, 1, 8, 6};
  EncodeOptions o;
  for (bool threaded : {false, true}) {
    int calls = 0;
    const ByteSink failing = [&](std::span<const unsigned char>) {
      return ++calls == 3 ? Status::IoError("disk full") : Status::Ok();
    };
    const Status s =
        png_encode_pipelined(c.width, c.height, c.channels, rows_of(c, 2), o, failing,
                             {.threaded = threaded, .min_threaded_bytes = 0, .block_bytes = 2000});
    EXPECT_EQ(s.code(), StatusCode::kIoError) << threaded;
    EXPECT_NE(s.ToString().find("disk full"), std::string::npos) << s.ToString();
    EXPECT_EQ(calls, 3) << "nothing is written after the sink fails";
  }
}

TEST(PngWriter, ARowSourceThatThrowsLeavesNoThreadBehind) {
  const Case c{256, 300, 1, 8, 6};
  const RowSource inner = rows_of(c, 4);
  const RowSource throwing = [&](int y, float* row) {
    if (y == 150) throw std::runtime_error("row 150");
    inner(y, row);
  };
  Bytes out;
  EXPECT_THROW(png_encode_pipelined(c.width, c.height, c.channels, throwing, EncodeOptions{},
                                    append_to(out), {.min_threaded_bytes = 0, .block_bytes = 1000}),
               std::runtime_error);
}

}  // namespace
}  // namespace blendtile
