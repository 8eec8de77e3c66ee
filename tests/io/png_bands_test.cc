// The band writer (io/src/png_bands.h) against plain references: its joined deflate pieces
// inflated by zlib, its PNGs decoded by libpng to the pixels encode_rows gives for the same rows,
// and the same bytes for any thread count; and stochastic maps through encode_map.
#include "png_bands.h"

#include <gtest/gtest.h>
#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <tuple>
#include <vector>

#include "blendtile/map.h"
#include "blendtile/map_encode.h"
#include "blendtile/parallel.h"
#include "blendtile/tile.h"
#include "hinted_deflate.h"

namespace blendtile {
namespace {

using ByteVector = std::vector<unsigned char>;

// Raw-deflate decoding by zlib, the plain reference.
ByteVector inflate_raw(const ByteVector& compressed, size_t expected) {
  ByteVector out(expected + 1);
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, -15), Z_OK);
  z.next_in = const_cast<Bytef*>(compressed.data());
  z.avail_in = static_cast<uInt>(compressed.size());
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END) << (z.msg ? z.msg : "");
  EXPECT_EQ(z.avail_in, 0u) << "bytes after the final block";
  out.resize(z.total_out);
  inflateEnd(&z);
  return out;
}

// Bytes of three kinds: noise (libdeflate may store it), runs, and small values around a slope,
// like filtered rows.
ByteVector piece_bytes(std::mt19937& rng, size_t n, int kind) {
  ByteVector b(n);
  std::uniform_int_distribution<int> byte(0, 255), small(-3, 3), run(1, 40);
  for (size_t i = 0; i < n;) {
    if (kind == 0) {
      b[i++] = static_cast<unsigned char>(byte(rng));
    } else if (kind == 1) {
      const unsigned char v = static_cast<unsigned char>(byte(rng) & 7);
      for (int k = run(rng); k > 0 && i < n; --k) b[i++] = v;
    } else {
      b[i] = static_cast<unsigned char>(i / 64 + small(rng));
      ++i;
    }
  }
  return b;
}

TEST(PngBands, JoinedPiecesInflateToTheirBytes) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<size_t> size(1, kPieceBytes);
  for (const int level : {1, 2, 6, 9}) {
    ByteVector all, stream;
    int endings[4] = {};
    for (int p = 0; p < 160; ++p) {
      // Some tiny pieces: one byte, two, a handful.
      const size_t n = p % 10 == 0 ? 1 + p % 7 : size(rng);
      const ByteVector piece = piece_bytes(rng, n, p % 3);
      all.insert(all.end(), piece.begin(), piece.end());
      const PieceEnding e = append_deflate_piece(piece, level, p == 159, stream);
      ++endings[static_cast<int>(e)];
    }
    EXPECT_EQ(inflate_raw(stream, all.size()), all) << "level " << level;
    EXPECT_EQ(endings[static_cast<int>(PieceEnding::kFinal)], 1);
    // Both endings are exercised, and compressed pieces are the rule.
    EXPECT_GT(endings[static_cast<int>(PieceEnding::kHeaderInPadding)], 10) << level;
    EXPECT_GT(endings[static_cast<int>(PieceEnding::kHeaderByte)], 10) << level;
    EXPECT_LT(endings[static_cast<int>(PieceEnding::kStored)], 16) << level;
  }
}

// probe_pays against its rule computed here: libdeflate's level 1 beats the literals by over
// 1/128 of the piece. Noise does not pay (libdeflate stores it, a little smaller than its
// literals); runs and repeats do.
TEST(PngBands, ProbePaysWhereLevelOneBeatsTheLiteralsByAMargin) {
  std::mt19937 rng(3);
  libdeflate_compressor* level_one = libdeflate_alloc_compressor(1);
  ASSERT_NE(level_one, nullptr);
  EncodeOptions e;
  e.compression = 6;
  // The calling thread's probe coders are made by an encode.
  Bytes png;
  ASSERT_TRUE(png_encode_bands(
                  1, 1, 1, [](int, float* row) { row[0] = 0; }, e, append_to(png))
                  .ok());
  int paid = 0;
  for (int kind = 0; kind < 3; ++kind) {
    for (const size_t n : {size_t{100}, size_t{3000}, kPieceBytes}) {
      const ByteVector piece = piece_bytes(rng, n, kind);
      ByteVector out(libdeflate_deflate_compress_bound(level_one, n));
      const size_t probed =
          libdeflate_deflate_compress(level_one, piece.data(), n, out.data(), out.size());
      HintedDeflater literals;  // without hints: the literals alone
      literals.add(piece, {});
      literals.finish();
      const ByteVector& literal = literals.output();
      const bool expected = probed + n / 128 < literal.size();
      EXPECT_EQ(probe_pays(piece), expected) << "kind " << kind << ", " << n << " bytes";
      if (kind == 0 && n == kPieceBytes) {
        // Smaller at level 1 (stored), but not by the margin: the margin decides.
        EXPECT_LT(probed, literal.size()) << "noise";
        EXPECT_FALSE(expected) << "noise";
      }
      if (kind == 1 && n == kPieceBytes) {
        EXPECT_TRUE(expected) << "runs";
      }
      paid += expected;
    }
  }
  EXPECT_GT(paid, 0);
  libdeflate_free_compressor(level_one);
}

// PNG's Paeth predictor as its specification writes it, the plain reference.
uint8_t paeth_predictor(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<uint8_t>(a);
  return static_cast<uint8_t>(pb <= pc ? b : c);
}

// paeth_filter against the predictor for every (a, b, c): a pixel of 256 bytes holds each a and
// c once, and the next pixel every b. Filtered at once (AVX2's 32 bytes a step where the
// processor has it) and in pieces of 16 (SSE2's steps).
TEST(PngBands, PaethFilterPredictsAsTheSpecificationForEveryTriple) {
  ByteVector row(512), above(512), out(512), pieces(512);
  int wrong = 0;
  for (int a = 0; a < 256; ++a) {
    for (int c = 0; c < 256; ++c) {
      for (int j = 0; j < 256; ++j) {
        row[j] = static_cast<uint8_t>(a);
        above[j] = static_cast<uint8_t>(c);
        above[256 + j] = static_cast<uint8_t>(j);
        row[256 + j] = static_cast<uint8_t>(a * 7 + c * 3 + j);
      }
      paeth_filter(row.data(), above.data(), 256, 512, 256, out.data());
      for (size_t at = 256; at < 512; at += 16) {
        paeth_filter(row.data(), above.data(), at, at + 16, 256, pieces.data());
      }
      for (int b = 0; b < 256; ++b) {
        const uint8_t expected = static_cast<uint8_t>(row[256 + b] - paeth_predictor(a, b, c));
        if ((out[256 + b] != expected || pieces[256 + b] != expected) && ++wrong <= 5) {
          ADD_FAILURE() << "a " << a << ", b " << b << ", c " << c;
        }
      }
    }
  }
  EXPECT_EQ(wrong, 0);
}

// And on rows of every pixel size, from and to any byte: the first pixel (left of it is 0), the
// sixteen-byte steps and their tails, and the image's top row (above it is 0).
TEST(PngBands, PaethFilterOfAnyRangeOfAnyPixel) {
  std::mt19937 rng(21);
  for (const size_t pixel : {1, 2, 3, 4, 6, 8}) {
    ByteVector row(203), above(203);
    for (auto& b : row) b = static_cast<uint8_t>(rng());
    for (auto& b : above) b = static_cast<uint8_t>(rng() % 4 == 0 ? rng() : 100);
    for (const bool top : {false, true}) {
      for (size_t begin = 0; begin < 40; begin += 3) {
        for (size_t end = begin; end <= row.size(); end += 17) {
          ByteVector out(row.size(), 0xee);
          paeth_filter(row.data(), top ? nullptr : above.data(), begin, end, pixel, out.data());
          for (size_t i = 0; i < row.size(); ++i) {
            const int a = i >= pixel ? row[i - pixel] : 0;
            const int b = top ? 0 : above[i];
            const int c = top || i < pixel ? 0 : above[i - pixel];
            const uint8_t expected = i < begin || i >= end
                                         ? 0xee
                                         : static_cast<uint8_t>(row[i] - paeth_predictor(a, b, c));
            ASSERT_EQ(out[i], expected) << "pixel " << pixel << ", [" << begin << ", " << end
                                        << "), byte " << i << (top ? ", top row" : "");
          }
        }
      }
    }
  }
}

TEST(PngBands, HuffmanOnlyChunksJoinWithPieces) {
  std::mt19937 rng(8);
  std::uniform_int_distribution<size_t> size(1, 3 * kPieceBytes);
  ByteVector all, stream;
  for (int c = 0; c < 60; ++c) {
    const ByteVector data = piece_bytes(rng, c % 7 == 0 ? 1 : size(rng), c % 3);
    all.insert(all.end(), data.begin(), data.end());
    if (c % 4 == 3) {
      append_deflate_piece(std::span(data).first(std::min(data.size(), kPieceBytes)), 6,
                           c == 59 && data.size() <= kPieceBytes, stream);
      if (data.size() > kPieceBytes) {
        deflate_literals(std::span(data).subspan(kPieceBytes), c == 59, stream);
      }
    } else {
      deflate_literals(data, c == 59, stream);
    }
  }
  EXPECT_EQ(inflate_raw(stream, all.size()), all);
}

TEST(PngBands, PieceOfSeveralBlocksIsStored) {
  // Far over a piece, libdeflate ends blocks on its own: clearing the first block's final bit
  // would leave the last one final, which the check sees.
  std::mt19937 rng(9);
  ByteVector a = piece_bytes(rng, 400000, 2), b = piece_bytes(rng, 1000, 1);
  ByteVector stream;
  EXPECT_EQ(append_deflate_piece(a, 1, false, stream), PieceEnding::kStored);
  append_deflate_piece(b, 1, true, stream);
  a.insert(a.end(), b.begin(), b.end());
  EXPECT_EQ(inflate_raw(stream, a.size()), a);
}

TEST(PngBands, StoredBlocksInflate) {
  std::mt19937 rng(3);
  for (const size_t n : {size_t{0}, size_t{1}, size_t{65535}, size_t{65536}, size_t{200001}}) {
    const ByteVector data = piece_bytes(rng, n, 0);
    ByteVector stream;
    append_stored_blocks(data, false, stream);
    append_stored_blocks({}, true, stream);
    EXPECT_EQ(inflate_raw(stream, data.size()), data) << n;
  }
}

// Rows of every kind of sample: a ramp, noise, and out of range (below 0, above 1, NaN).
void test_row(int width, int channels, int y, float* row) {
  std::mt19937 rng(static_cast<uint32_t>(y) * 7919u + static_cast<uint32_t>(width));
  std::uniform_real_distribution<float> noise(-0.05f, 1.05f);
  for (int i = 0; i < width * channels; ++i) {
    const int kind = (i + y) % 5;
    row[i] = kind == 0   ? static_cast<float>(i) / (width * channels)
             : kind == 4 ? (i % 97 == 0 ? std::numeric_limits<float>::quiet_NaN() : noise(rng))
                         : noise(rng);
  }
}

Image decoded(const Bytes& png) {
  DecodeOptions o;
  o.max_side = 1 << 20;
  Result<Image> img = decode_image(png, o);
  EXPECT_TRUE(img.ok()) << img.status().ToString();
  return img.ok() ? *img : Image();
}

bool same_pixels(const Image& a, const Image& b) {
  return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * a.width() * a.height() * a.channels()) ==
             0;
}

Bytes bands_png(int w, int h, int channels, const EncodeOptions& e) {
  Bytes out;
  const Status s = png_encode_bands(
      w, h, channels, [&](int y, float* row) { test_row(w, channels, y, row); }, e, append_to(out));
  EXPECT_TRUE(s.ok()) << s.ToString();
  return out;
}

TEST(PngBands, DecodesToThePlainPathsPixelsForAnyThreadCount) {
  struct Case {
    int width, height, channels, bits, compression;
  };
  // Odd sizes; lines longer than a piece (18001 and 140001 bytes); groups of one row (a line
  // over 2 MiB).
  for (const Case c :
       {Case{1, 1, 1, 8, 1}, Case{3, 5, 1, 16, 1}, Case{257, 3, 1, 8, 6}, Case{4099, 67, 1, 8, 1},
        Case{9000, 5, 1, 16, 9}, Case{33, 700, 3, 8, 2}, Case{70000, 17, 1, 16, 1},
        Case{61, 2000, 2, 16, 1}, Case{300000, 3, 4, 16, 1}}) {
    EncodeOptions e;
    e.bits = c.bits, e.compression = c.compression;
    Result<Bytes> plain = encode_rows(
        c.width, c.height, c.channels,
        [&](int y, float* row) { test_row(c.width, c.channels, y, row); }, e);
    ASSERT_TRUE(plain.ok());
    set_thread_count(1);
    const Bytes one = bands_png(c.width, c.height, c.channels, e);
    set_thread_count(2);
    const Bytes two = bands_png(c.width, c.height, c.channels, e);
    set_thread_count(0);
    EXPECT_TRUE(one == two) << c.width << "x" << c.height << ": bytes differ with the threads";
    EXPECT_TRUE(same_pixels(decoded(one), decoded(*plain)))
        << c.width << "x" << c.height << "x" << c.channels << " at " << c.bits << " bits";
  }
}

// A sink that fails ends the encode with its status, and is called no more, wherever it fails:
// the IDAT chunks of one group are joined while the next renders.
TEST(PngBands, AFailingSinkEndsTheEncodeWithItsStatus) {
  const int w = 3000, h = 900;  // 8 MB of RGB rows: 5 groups, some 30 IDAT chunks
  EncodeOptions e;
  e.compression = 1;
  auto encode = [&](const ByteSink& sink) {
    return png_encode_bands(
        w, h, 3, [&](int y, float* row) { test_row(w, 3, y, row); }, e, sink);
  };
  int total = 0;
  ASSERT_TRUE(encode([&](std::span<const unsigned char>) {
                ++total;
                return Status::Ok();
              }).ok());
  ASSERT_GT(total, 60);             // three calls an IDAT chunk
  for (const int level : {1, 9}) {  // literals alone, and every chunk searched in its range
    e.compression = level;
    for (const int threads : {1, 3}) {
      set_thread_count(threads);
      for (const int fail_at : {0, 5, total / 3, total / 2, total - 4, total - 1}) {
        int calls = 0, after = 0;
        const Status status = encode([&](std::span<const unsigned char>) {
          if (calls > fail_at) ++after;
          return calls++ == fail_at ? Status::NoSpace("disk full") : Status::Ok();
        });
        EXPECT_EQ(status.code(), StatusCode::kNoSpace) << "failing at call " << fail_at;
        EXPECT_EQ(after, 0) << "failing at call " << fail_at;
      }
    }
  }
  set_thread_count(0);
}

// Where the probe passes (rows that repeat, so a search finds matches), the bytes are the same
// for any thread count and source kind, over several groups: each chunk deflated by whichever
// range completes it, the probe run by whichever completes its chunk, the search after.
TEST(PngBands, SearchedGroupsGiveTheSameBytesForAnyThreadCount) {
  const int w = 1500, h = 1000, channels = 3;  // rows of 4500 bytes: groups of 466, three
  auto value = [](int x, int y) { return static_cast<float>((x * 7 + (y / 5) * 3) % 37) / 36.0f; };
  auto encode = [&](int kind, int level) {
    EncodeOptions e;
    e.compression = level;
    Bytes png;
    const size_t samples = size_t(w) * channels;
    Status s;
    if (kind == 0) {
      s = png_encode_bands(
          w, h, channels,
          [&](int y, float* row) {
            for (size_t i = 0; i < samples; ++i) row[i] = value(static_cast<int>(i), y);
          },
          e, append_to(png));
    } else {
      s = png_encode_row_stream(
          w, h, channels,
          [&](int begin, int end, const RowBytesAt& at) {
            for (int y = begin; y < end; ++y) {
              uint8_t* out = at(y);
              for (size_t i = 0; i < samples; ++i) out[i] = quantize_u8(value(int(i), y));
            }
          },
          e, append_to(png));
    }
    EXPECT_TRUE(s.ok()) << s.ToString();
    return png;
  };
  set_thread_count(1);
  const size_t literal = encode(0, 1).size();
  for (const int level : {2, 6}) {
    set_thread_count(1);
    const Bytes one = encode(0, level);
    EXPECT_LT(one.size() * 2, literal) << "the probe passed and the chunks were searched";
    for (const int threads : {2, 3, 5}) {
      set_thread_count(threads);
      for (const int kind : {0, 1}) {
        EXPECT_TRUE(encode(kind, level) == one)
            << "level " << level << ", " << threads << " threads, kind " << kind;
      }
    }
  }
  set_thread_count(0);
}

// A source of ranges of rows, a row stream and a byte row stream give the same bytes as one of
// rows, see every row once, and no range is longer than kBandSourceRows, or kStreamRows for a
// stream.
TEST(PngBands, RangesOfRowsAndRowStreamsGiveTheRowSourcesBytes) {
  enum Kind { kRanges, kStream, kByteStream };
  for (const auto& [w, h, channels] : {std::tuple{5, 1, 1}, std::tuple{33, 700, 3},
                                       std::tuple{4099, 67, 3}, std::tuple{70000, 17, 4}}) {
    EncodeOptions e;
    e.compression = 6;
    const Bytes by_rows = bands_png(w, h, channels, e);
    const size_t row_floats = static_cast<size_t>(w) * channels;
    for (const Kind kind : {kRanges, kStream, kByteStream}) {
      for (const int threads : {1, 2}) {
        set_thread_count(threads);
        std::vector<std::atomic<int>> seen(h);
        std::atomic<int> longest = 0;
        auto ranged = [&](int begin, int end) {
          longest = std::max(longest.load(), end - begin);
          for (int y = begin; y < end; ++y) ++seen[y];
        };
        Bytes got;
        Status s;
        if (kind == kStream) {
          s = png_encode_row_stream(
              w, h, channels,
              [&](int begin, int end, const RowPut& put) {
                ranged(begin, end);
                std::vector<float> row(row_floats);
                for (int y = begin; y < end; ++y) {
                  test_row(w, channels, y, row.data());
                  put(y, row.data());
                  std::fill(row.begin(), row.end(), -1.0f);  // the writer took it
                }
              },
              e, append_to(got));
        } else if (kind == kByteStream) {
          s = png_encode_row_stream(
              w, h, channels,
              [&](int begin, int end, const RowBytesAt& at) {
                ranged(begin, end);
                std::vector<float> row(row_floats);
                for (int y = begin; y < end; ++y) {
                  test_row(w, channels, y, row.data());
                  uint8_t* out = at(y);
                  for (size_t i = 0; i < row_floats; ++i) out[i] = quantize_u8(row[i]);
                }
              },
              e, append_to(got));
        } else {
          s = png_encode_bands(
              w, h, channels,
              [&](int begin, int end, float* rows) {
                ranged(begin, end);
                for (int y = begin; y < end; ++y) {
                  test_row(w, channels, y, rows + (y - begin) * row_floats);
                }
              },
              e, append_to(got));
        }
        set_thread_count(0);
        ASSERT_TRUE(s.ok()) << s.ToString();
        const char* name = kind == kRanges ? "ranges" : kind == kStream ? "stream" : "bytes";
        EXPECT_TRUE(got == by_rows) << w << "x" << h << " " << name << " on " << threads;
        EXPECT_LE(longest.load(), kind == kRanges ? kBandSourceRows : kStreamRows) << name;
        for (int y = 0; y < h; ++y) ASSERT_EQ(seen[y].load(), 1) << "row " << y << " " << name;
      }
    }
  }
  // Bytes are 8 bits.
  EncodeOptions sixteen;
  sixteen.bits = 16;
  Bytes none;
  const Status s = png_encode_row_stream(
      4, 4, 1, [](int, int, const RowBytesAt&) {}, sixteen, append_to(none));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field(), "bits");
  EXPECT_TRUE(none.empty());
}

// Rows that repeat (a period of 37 pixels): there libdeflate's matches win, and its pieces,
// joined, make the stream.
TEST(PngBands, SearchedPiecesWinWhereRowsRepeat) {
  const int w = 3001, h = 90;
  auto rows = [](int y, float* row) {
    for (int x = 0; x < w; ++x) row[x] = static_cast<float>((x * 7 + y / 30) % 37) / 36.0f;
  };
  EncodeOptions e;
  e.compression = 1;
  Bytes literal, searched;
  ASSERT_TRUE(png_encode_bands(w, h, 1, rows, e, append_to(literal)).ok());
  e.compression = 6;
  ASSERT_TRUE(png_encode_bands(w, h, 1, rows, e, append_to(searched)).ok());
  EXPECT_LT(searched.size() * 4, literal.size());
  Result<Bytes> plain = encode_rows(w, h, 1, rows, e);
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(same_pixels(decoded(searched), decoded(*plain)));
}

// One group (16 lines of 4001 bytes) whose first piece (8 KiB, of its first three lines) is noise
// and whose other lines repeat: the first piece at level 1 saves nothing, so the group keeps its
// literals, as at level 1, although a search of the rest would have won (at levels 2–6; 7–9
// search every chunk). The same rows with the repeating lines first are searched.
TEST(PngBands, GroupWhoseFirstPieceGainsNothingKeepsItsLiterals) {
  const int w = 4000, h = 16;
  auto rows_with_noise_at = [](int noisy_first) {
    return [noisy_first](int y, float* row) {
      std::mt19937 rng(static_cast<uint32_t>(y));
      std::uniform_real_distribution<float> noise(0.0f, 1.0f);
      const bool noisy = noisy_first ? y < 3 : y >= h - 3;
      for (int x = 0; x < w; ++x) {
        row[x] = noisy ? noise(rng) : static_cast<float>((x * 7) % 37) / 36.0f;
      }
    };
  };
  EncodeOptions e;
  for (const bool noisy_first : {true, false}) {
    const auto rows = rows_with_noise_at(noisy_first);
    Bytes literal, searched;
    e.compression = 1;
    ASSERT_TRUE(png_encode_bands(w, h, 1, rows, e, append_to(literal)).ok());
    e.compression = 6;
    ASSERT_TRUE(png_encode_bands(w, h, 1, rows, e, append_to(searched)).ok());
    if (noisy_first) {
      // The same deflate data; only the zlib header's level differs.
      EXPECT_EQ(searched.size(), literal.size());
      // Levels 7–9 search every chunk.
      Bytes full;
      e.compression = 9;
      ASSERT_TRUE(png_encode_bands(w, h, 1, rows, e, append_to(full)).ok());
      EXPECT_LT(full.size() * 3, literal.size() * 2);
      e.compression = 6;
    } else {
      EXPECT_LT(searched.size() * 3, literal.size() * 2);
    }
    Result<Bytes> plain = encode_rows(w, h, 1, rows, e);
    ASSERT_TRUE(plain.ok());
    EXPECT_TRUE(same_pixels(decoded(searched), decoded(*plain))) << noisy_first;
  }
}

// A group's probe, of its middle chunk, decides for all its chunks, and the next group is probed
// afresh: 4000-byte rows make groups of kGroupBytes / 4000 = 524 rows, of 33 chunks of 16 lines
// (64 KiB / 4001). The first group's middle chunk (16, from row 256) starts with 8 KiB of noise,
// its other rows repeat (which every other chunk would find, probed on its own, the group's first
// lines too); the second group's rows all repeat.
TEST(PngBands, GroupsVerdictHoldsForAllItsChunksAndTheNextGroupIsProbedAfresh) {
  const int w = 4000, group = static_cast<int>(kGroupBytes / w);
  ASSERT_EQ(group, 524);
  const int noisy = 16 * 16;  // the middle chunk's first row
  auto rows = [&](int y, float* row) {
    std::mt19937 rng(static_cast<uint32_t>(y));
    std::uniform_real_distribution<float> noise(0.0f, 1.0f);
    for (int x = 0; x < w; ++x) {
      row[x] = y >= noisy && y < noisy + 3 ? noise(rng) : static_cast<float>((x * 7) % 37) / 36.0f;
    }
  };
  auto size_at = [&](int h, int level) {
    EncodeOptions e;
    e.compression = level;
    Bytes png;
    EXPECT_TRUE(png_encode_bands(w, h, 1, rows, e, append_to(png)).ok());
    return png.size();
  };
  // One group: every chunk keeps its literals.
  EXPECT_EQ(size_at(group, 6), size_at(group, 1));
  EXPECT_LT(size_at(group, 9) * 4, size_at(group, 1));
  // Two: the second's chunks are searched, the first's still not.
  const int h = group + 76;
  const size_t literal = size_at(h, 1), probed = size_at(h, 6), searched = size_at(h, 9);
  // At least half of what the second group's rows cost in literals is saved.
  EXPECT_LT(probed, literal - (literal - size_at(group, 1)) / 2);
  EXPECT_GT(probed, 4 * searched);
}

TEST(PngBands, RefusesWhatItDoesNotWrite) {
  EncodeOptions e;
  e.compression = 0;
  Bytes out;
  auto rows = [](int, float* row) { row[0] = 0.0f; };
  EXPECT_EQ(png_encode_bands(1, 1, 1, rows, e, append_to(out)).field(), "compression");
  e.compression = 1;
  e.bits = 32;
  EXPECT_EQ(png_encode_bands(1, 1, 1, rows, e, append_to(out)).field(), "bits");
  // Indexed: 8 bits, levels 1–9, 1–256 colours of 3 bytes.
  const std::vector<uint8_t> two(6, 0), many(3 * 257, 0), ragged(7, 0);
  auto indexed = [&](std::span<const uint8_t> rgb, int bits, int level) {
    EncodeOptions o;
    o.bits = bits, o.compression = level;
    const PngPalette palette{
        rgb, [](const float*, size_t n, uint8_t* out) { std::fill_n(out, n, uint8_t{0}); }};
    return png_encode_bands(
               1, 1, palette, [](int, int, float* values) { values[0] = 0.0f; }, o, append_to(out))
        .field();
  };
  EXPECT_EQ(indexed(two, 16, 6), "bits");
  EXPECT_EQ(indexed({}, 8, 6), "palette");
  EXPECT_EQ(indexed(many, 8, 6), "palette");
  EXPECT_EQ(indexed(ragged, 8, 6), "palette");
  EXPECT_EQ(indexed(two, 8, 0), "compression");
  out.clear();
  ASSERT_EQ(indexed(two, 8, 6), "");
  ASSERT_GT(out.size(), 25u);
  EXPECT_EQ(out[25], 3) << "colour type";
}

MapOptions stochastic_map(int w, int h, int64_t x, int64_t y) {
  MapOptions m{w, h, x, y, 11};
  m.arrangement = Arrangement::kStochastic;
  return m;
}

TEST(PngBands, StochasticMapsDecodeToThePlainPathsPixels) {
  TileRecipe r;
  r.width = 48, r.height = 40, r.variants = 2, r.border = 6;
  const TileSet set = *make_tiles(r, nullptr);
  for (const int bits : {8, 16}) {
    for (const MapOptions& m : {stochastic_map(1, 1, 0, 0), stochastic_map(333, 97, -1000, 77),
                                stochastic_map(50, 1200, 1 << 30, -5)}) {
      EncodeOptions e;
      e.bits = bits, e.compression = 1;
      const MapRows rows(set.variants, m);
      Result<Bytes> plain = encode_rows(
          m.width, m.height, 1, [&](int y, float* row) { rows.row(y, row); }, e);
      set_thread_count(1);
      Result<Bytes> one = encode_map(set.variants, m, e);
      set_thread_count(2);
      Result<Bytes> two = encode_map(set.variants, m, e);
      set_thread_count(0);
      ASSERT_TRUE(plain.ok() && one.ok() && two.ok());
      EXPECT_TRUE(*one == *two) << "bytes differ with the threads";
      EXPECT_FALSE(*one == *plain) << "the band writer was not used";
      EXPECT_TRUE(same_pixels(decoded(*one), decoded(*plain))) << m.width << "x" << m.height;
      const std::string path = ::testing::TempDir() + "/stochastic_map.png";
      ASSERT_TRUE(encode_map_to_file(path, set.variants, m, e).ok());
      Result<Bytes> file = read_file(path);
      ASSERT_TRUE(file.ok());
      EXPECT_TRUE(*file == *one) << "the file is not encode_map's bytes";
      // A higher level keeps, chunk by chunk, the smaller of its search and level 1's codes.
      EncodeOptions six = e;
      six.compression = 6;
      Result<Bytes> searched = encode_map(set.variants, m, six);
      ASSERT_TRUE(searched.ok());
      EXPECT_LE(searched->size(), one->size());
      EXPECT_TRUE(same_pixels(decoded(*searched), decoded(*plain)));
    }
  }
}

}  // namespace
}  // namespace blendtile
