// png_rows.h against libpng's own row reader: for every filter, depth, channel count, odd widths,
// crops, IDATs split every way, and damaged streams, both must hand over the same rows of the
// same floats and both fail or both succeed.
#include "png_rows.h"

#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "blendtile/codec.h"
#include "codec_internal.h"

namespace blendtile {
namespace {

constexpr int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                               PNG_COLOR_TYPE_RGB_ALPHA};

void append(png_structp png, png_bytep data, size_t n) {
  auto* out = static_cast<Bytes*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void on_error(png_structp png, png_const_charp) { png_longjmp(png, 1); }
void on_warning(png_structp, png_const_charp) {}

// Smooth gradients with noise, so every filter has something to predict.
std::vector<png_byte> samples_of(const PngRowLayout& l, uint32_t seed) {
  std::mt19937 rng(seed);
  const size_t row_bytes = static_cast<size_t>(l.width) * l.channels * (l.bits / 8);
  std::vector<png_byte> s(row_bytes * l.height);
  for (int y = 0; y < l.height; ++y) {
    for (size_t i = 0; i < row_bytes; ++i) {
      s[y * row_bytes + i] = static_cast<png_byte>(3 * y + i + rng() % 9);
    }
  }
  return s;
}

bool write_all(png_structp png, png_infop info, const PngRowLayout& l, int filters,
               std::vector<png_bytep>* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_IHDR(png, info, l.width, l.height, l.bits, kColorTypes[l.channels - 1],
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, filters);
  png_set_compression_buffer_size(png, 300);  // several IDATs in all but the smallest
  png_write_info(png, info);
  png_write_image(png, rows->data());
  png_write_end(png, nullptr);
  return true;
}

// A PNG of samples_of(l, seed) with only `filters` (PNG_FILTER_NONE … PNG_ALL_FILTERS) allowed.
Bytes write_png(const PngRowLayout& l, int filters, uint32_t seed) {
  std::vector<png_byte> samples = samples_of(l, seed);
  const size_t row_bytes = samples.size() / l.height;
  std::vector<png_bytep> rows(l.height);
  for (int y = 0; y < l.height; ++y) rows[y] = samples.data() + y * row_bytes;
  Bytes out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, on_error, on_warning);
  png_infop info = png_create_info_struct(png);
  png_set_write_fn(png, &out, append, nullptr);
  const bool ok = write_all(png, info, l, filters, &rows);
  png_destroy_write_struct(&png, &info);
  EXPECT_TRUE(ok);
  return out;
}

uint32_t be32(const unsigned char* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | p[3];
}

void put_chunk(Bytes& out, const char* type, const unsigned char* data, size_t n) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back((n >> shift) & 0xff);
  const size_t typed = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + n);
  const uLong crc = crc32(0, &out[typed], static_cast<uInt>(n + 4));
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back((crc >> shift) & 0xff);
}

// The file's IDAT data joined, and the file with its IDATs replaced by `stream` in chunks of
// `chunk` bytes (valid CRCs).
Bytes idat_stream(const Bytes& png) {
  Bytes stream;
  for (size_t at = 8; at + 12 <= png.size(); at += 12 + be32(&png[at])) {
    if (std::memcmp(&png[at + 4], "IDAT", 4) == 0) {
      stream.insert(stream.end(), &png[at + 8], &png[at + 8] + be32(&png[at]));
    }
  }
  return stream;
}
Bytes with_stream(const Bytes& png, const Bytes& stream, size_t chunk) {
  Bytes out(png.begin(), png.begin() + 8);
  bool written = false;
  for (size_t at = 8; at + 12 <= png.size(); at += 12 + be32(&png[at])) {
    const size_t n = be32(&png[at]);
    if (std::memcmp(&png[at + 4], "IDAT", 4) != 0) {
      out.insert(out.end(), &png[at], &png[at] + 12 + n);
    } else if (!written) {
      for (size_t i = 0; i < stream.size(); i += chunk) {
        put_chunk(out, "IDAT", stream.data() + i, std::min(chunk, stream.size() - i));
      }
      written = true;
    }
  }
  return out;
}

size_t first_idat_data(const Bytes& png) {
  for (size_t at = 8; at + 12 <= png.size(); at += 12 + be32(&png[at])) {
    if (std::memcmp(&png[at + 4], "IDAT", 4) == 0) return at + 8;
  }
  return 0;
}

struct Rows {
  bool ok = true;
  std::vector<int> ys;
  std::vector<float> floats;
};

struct ReadState {
  const Bytes* bytes;
  size_t pos = 0;
};
void read_bytes(png_structp png, png_bytep out, size_t n) {
  auto* s = static_cast<ReadState*>(png_get_io_ptr(png));
  if (n > s->bytes->size() - s->pos) png_error(png, "truncated");
  std::memcpy(out, s->bytes->data() + s->pos, n);
  s->pos += n;
}

// The plain reader: png_read_row for rows 0 … y1 − 1, samples in host order, scaled by the
// stored range; rows handed over once read, as png_codec.cc's libpng path does.
bool read_with_libpng(png_structp png, png_infop info, const RowWindow& w,
                      std::vector<png_byte>* row, Rows* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  const int bits = png_get_bit_depth(png, info);
  if (bits == 16) png_set_swap(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  row->resize(png_get_rowbytes(png, info));
  for (int y = 0; y < w.y1; ++y) {
    png_read_row(png, row->data(), nullptr);
    if (y < w.y0) continue;
    out->ys.push_back(y);
    for (int i = w.x0 * channels; i < w.x1 * channels; ++i) {
      if (bits == 8) {
        out->floats.push_back((*row)[i] * (1.0f / 255.0f));
      } else {
        uint16_t v;
        std::memcpy(&v, row->data() + 2 * i, 2);
        out->floats.push_back(v * (1.0f / 65535.0f));
      }
    }
  }
  return true;
}

Rows libpng_rows(const Bytes& bytes, const RowWindow& w) {
  Rows out;
  ReadState state{&bytes};
  std::vector<png_byte> row;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, on_error, on_warning);
  png_infop info = png_create_info_struct(png);
  png_set_read_fn(png, &state, read_bytes);
  out.ok = read_with_libpng(png, info, w, &row, &out);
  png_destroy_read_struct(&png, &info, nullptr);
  return out;
}

RowRequest collecting(const RowWindow& w, int channels, Rows& out) {
  RowRequest request;
  request.start = [w](int, int, int) -> Result<RowWindow> { return w; };
  request.row = [&out, w, channels](int y, const float* s) {
    out.ys.push_back(y);
    out.floats.insert(out.floats.end(), s, s + (w.x1 - w.x0) * channels);
  };
  return request;
}

Rows plain_rows(const Bytes& bytes, const PngRowLayout& l, const RowWindow& w,
                const PngRowOptions& o) {
  Rows out;
  const Status s =
      png_read_plain_rows(bytes, first_idat_data(bytes), l, w, collecting(w, l.channels, out), o);
  out.ok = s.ok();
  if (!s.ok()) EXPECT_EQ(s.code(), StatusCode::kCorruptData) << s.ToString();
  return out;
}

// The ring's ways: the default, a row a block through two blocks on a second thread, and a row
// a block on the caller's thread alone.
const PngRowOptions kWays[] = {{}, {1, 2, true}, {1, 1, false}};

// `valid`: a file libpng must read, so that a case both readers fail cannot pass as equal.
void expect_as_libpng(const Bytes& bytes, const PngRowLayout& l, const RowWindow& w,
                      const std::string& what, bool valid = false) {
  const Rows expected = libpng_rows(bytes, w);
  if (valid) ASSERT_TRUE(expected.ok) << what << ": libpng cannot read the test's file";
  for (const PngRowOptions& o : kWays) {
    const Rows got = plain_rows(bytes, l, w, o);
    const std::string way =
        what + ", block " + std::to_string(o.block_bytes) + (o.threaded ? " threaded" : " serial");
    EXPECT_EQ(got.ok, expected.ok) << way;
    if (got.ys != expected.ys) {
      ADD_FAILURE() << way << ": " << got.ys.size() << " rows (ok " << got.ok << ") against "
                    << expected.ys.size() << " (ok " << expected.ok << ")";
      continue;
    }
    EXPECT_EQ(got.ys, expected.ys) << way;
    EXPECT_TRUE(got.floats == expected.floats) << way;
  }
}

std::string name_of(const PngRowLayout& l) {
  return std::to_string(l.width) + "x" + std::to_string(l.height) + " " +
         std::to_string(l.channels) + "ch " + std::to_string(l.bits) + "-bit";
}

TEST(PngRows, EveryFilterDepthAndChannelCountGivesLibpngsFloats) {
  const int filters[] = {PNG_FILTER_NONE, PNG_FILTER_SUB,   PNG_FILTER_UP,
                         PNG_FILTER_AVG,  PNG_FILTER_PAETH, PNG_ALL_FILTERS};
  uint32_t seed = 1;
  for (int bits : {8, 16}) {
    for (int channels = 1; channels <= 4; ++channels) {
      for (int width : {1, 3, 17, 64}) {
        const PngRowLayout l{width, 11, channels, bits};
        for (int f : filters) {
          const Bytes png = write_png(l, f, seed++);
          const RowWindow whole{0, width, 0, l.height};
          expect_as_libpng(png, l, whole, name_of(l) + " filters " + std::to_string(f), true);
        }
      }
    }
  }
}

TEST(PngRows, WindowsGiveLibpngsRowsAndColumns) {
  const PngRowLayout l{37, 29, 3, 8};
  const Bytes png = write_png(l, PNG_ALL_FILTERS, 5);
  for (const RowWindow& w : {RowWindow{0, 37, 0, 1}, RowWindow{5, 20, 7, 19},
                             RowWindow{36, 37, 28, 29}, RowWindow{0, 37, 10, 29}}) {
    expect_as_libpng(png, l, w,
                     "window " + std::to_string(w.x0) + "," + std::to_string(w.y0) + "–" +
                         std::to_string(w.x1) + "," + std::to_string(w.y1),
                     true);
  }
  const PngRowLayout wide{17, 9, 4, 16};
  expect_as_libpng(write_png(wide, PNG_ALL_FILTERS, 6), wide, {3, 11, 2, 6}, "16-bit window", true);
}

TEST(PngRows, IdatsOfAnySizeGiveTheSameRows) {
  const PngRowLayout l{23, 19, 4, 8};
  const Bytes png = write_png(l, PNG_ALL_FILTERS, 9);
  const Bytes stream = idat_stream(png);
  ASSERT_GT(stream.size(), 300u);
  for (size_t chunk : {size_t{1}, size_t{2}, size_t{7}, size_t{8192}, stream.size()}) {
    const Bytes split = with_stream(png, stream, chunk);
    expect_as_libpng(split, l, {0, l.width, 0, l.height}, "IDATs of " + std::to_string(chunk),
                     true);
    expect_as_libpng(split, l, {0, l.width, 4, 9}, "crop, IDATs of " + std::to_string(chunk), true);
  }
  // Empty IDATs between the others are skipped by both.
  Bytes with_empty(png.begin(), png.begin() + first_idat_data(png) - 8);
  for (size_t i = 0; i < stream.size(); i += 100) {
    put_chunk(with_empty, "IDAT", nullptr, 0);
    put_chunk(with_empty, "IDAT", stream.data() + i, std::min<size_t>(100, stream.size() - i));
  }
  put_chunk(with_empty, "IEND", nullptr, 0);
  expect_as_libpng(with_empty, l, {0, l.width, 0, l.height}, "empty IDATs", true);
}

// The rows filtered with NONE, deflated again with `edit` applied to the filtered bytes.
Bytes refiltered(const Bytes& png, const PngRowLayout& l, const std::function<void(Bytes&)>& edit) {
  const size_t stride = static_cast<size_t>(l.width) * l.channels * (l.bits / 8) + 1;
  Bytes raw(stride * l.height);
  uLongf n = raw.size();
  const Bytes stream = idat_stream(png);
  EXPECT_EQ(uncompress(raw.data(), &n, stream.data(), stream.size()), Z_OK);
  edit(raw);
  Bytes deflated(compressBound(raw.size()));
  uLongf m = deflated.size();
  EXPECT_EQ(compress2(deflated.data(), &m, raw.data(), raw.size(), 6), Z_OK);
  deflated.resize(m);
  return with_stream(png, deflated, 1000);
}

TEST(PngRows, DamagedStreamsAreAnsweredAsLibpngAnswersThem) {
  const PngRowLayout l{31, 40, 3, 8};
  const Bytes png = write_png(l, PNG_ALL_FILTERS, 11);
  const RowWindow whole{0, l.width, 0, l.height}, top{0, l.width, 0, 12};
  const size_t stride = l.width * 3 + 1;
  const Bytes bad_filter = refiltered(png, l, [&](Bytes& raw) { raw[20 * stride] = 5; });
  expect_as_libpng(bad_filter, l, whole, "bad filter type");
  expect_as_libpng(bad_filter, l, top, "bad filter type below the window");
  EXPECT_FALSE(libpng_rows(bad_filter, whole).ok);  // the test can fail
  const Bytes longer = refiltered(png, l, [&](Bytes& raw) { raw.resize(raw.size() + 999, 0); });
  expect_as_libpng(longer, l, whole, "too much image data");
  const Bytes shorter = refiltered(png, l, [&](Bytes& raw) { raw.resize(raw.size() - 50); });
  expect_as_libpng(shorter, l, whole, "a short stream");
  expect_as_libpng(shorter, l, top, "a short stream below the window");
  {
    // A stream of exactly the window's rows whose Adler-32 is wrong: it ends at the window's
    // last row, where libpng meets the checksum and refuses the row.
    Bytes raw(stride * l.height);
    uLongf n = raw.size();
    const Bytes full = idat_stream(png);
    ASSERT_EQ(uncompress(raw.data(), &n, full.data(), full.size()), Z_OK);
    raw.resize(stride * top.y1);
    Bytes deflated(compressBound(raw.size()));
    uLongf m = deflated.size();
    ASSERT_EQ(compress2(deflated.data(), &m, raw.data(), raw.size(), 6), Z_OK);
    deflated.resize(m);
    deflated.back() ^= 1;
    const Bytes bad_check = with_stream(png, deflated, 1000);
    expect_as_libpng(bad_check, l, top, "a wrong Adler-32 at the window's last row");
    EXPECT_FALSE(libpng_rows(bad_check, top).ok);  // the test can fail
  }

  const Bytes stream = idat_stream(png);
  for (size_t cut :
       {size_t{1}, size_t{2}, stream.size() / 3, stream.size() - 4, stream.size() - 1}) {
    const Bytes truncated(stream.begin(), stream.begin() + cut);
    expect_as_libpng(with_stream(png, truncated, 64), l, whole, "cut at " + std::to_string(cut));
  }
  // Every byte of the stream flipped in turn, the CRCs made right (zlib finds the damage) or
  // left wrong (the chunk's CRC does), in chunks of 64 so some CRCs lie beyond a window's rows.
  std::mt19937 rng(3);
  for (size_t i = 0; i < stream.size(); ++i) {
    Bytes flipped = stream;
    flipped[i] ^= static_cast<unsigned char>(1 + rng() % 255);
    const Bytes fixed = with_stream(png, flipped, 64);
    expect_as_libpng(fixed, l, whole, "flipped at " + std::to_string(i));
    expect_as_libpng(fixed, l, top, "flipped at " + std::to_string(i) + ", top rows");
    Bytes wrong_crc = with_stream(png, stream, 64);
    const size_t at = first_idat_data(wrong_crc) + (i / 64) * (64 + 12) + i % 64;
    wrong_crc[at] = flipped[i];
    expect_as_libpng(wrong_crc, l, whole, "bad CRC at " + std::to_string(i));
    expect_as_libpng(wrong_crc, l, top, "bad CRC at " + std::to_string(i) + ", top rows");
    if (HasFailure()) break;
  }
}

TEST(PngRows, DecodeRowsTakesThisPathAndGivesTheSameFloats) {
  const PngRowLayout l{50, 33, 3, 16};
  const Bytes png = write_png(l, PNG_ALL_FILTERS, 13);
  const RowWindow crop{5, 45, 3, 30};
  Rows got;
  ASSERT_TRUE(decode_rows(png, DecodeOptions{}, collecting(crop, 3, got)).ok());
  const Rows expected = libpng_rows(png, crop);
  EXPECT_EQ(got.ys, expected.ys);
  EXPECT_TRUE(got.floats == expected.floats);
}

TEST(PngRows, PaethGivesLibpngsBytesForEveryNeighbourhood) {
  // Every (a, b, c) neighbourhood through the vector path, against the plain formula.
  for (int pixel_bytes : {3, 4}) {
    std::mt19937 rng(pixel_bytes);
    const size_t row_bytes = 4096 * pixel_bytes;
    for (int round = 0; round < 64; ++round) {
      std::vector<unsigned char> above(row_bytes), row(row_bytes), expected(row_bytes);
      for (size_t i = 0; i < row_bytes; ++i) {
        above[i] = rng() % 4 == 0 ? static_cast<unsigned char>(rng() % 3 * 127) : rng();
        row[i] = rng();
      }
      for (size_t i = 0; i < row_bytes; ++i) {
        const int a = i >= static_cast<size_t>(pixel_bytes) ? expected[i - pixel_bytes] : 0;
        const int b = above[i];
        const int c = i >= static_cast<size_t>(pixel_bytes) ? above[i - pixel_bytes] : 0;
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        const int predictor = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
        expected[i] = static_cast<unsigned char>(row[i] + predictor);
      }
      ASSERT_TRUE(unfilter_row(4, row.data(), above.data(), row_bytes, pixel_bytes));
      ASSERT_TRUE(row == expected) << pixel_bytes << " bytes a pixel, round " << round;
    }
  }
}

}  // namespace
}  // namespace blendtile
