#include "blendtile/codec.h"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <regex>

#include "test_util.h"

namespace blendtile {
namespace {

// A plane whose samples are all exactly representable with `levels` steps in [0, 1].
Plane quantized_plane(int w, int h, int levels) {
  Plane p(w, h);
  for (int i = 0; i < w * h; ++i)
    p.data()[i] = static_cast<float>((i * 7919) % (levels + 1)) / levels;
  return p;
}

Plane decoded_plane(const Bytes& bytes) {
  Result<Image> img = decode_image(bytes);
  EXPECT_TRUE(img.ok()) << img.status().ToString();
  if (!img.ok()) return Plane();
  EXPECT_EQ(img->channels(), 1);
  Plane p(img->width(), img->height());
  std::copy_n(img->data(), p.size(), p.data());
  return p;
}

struct Case {
  Format format;
  int bits;
  int levels;  // 0: any float
};

TEST(Codec, LosslessFormatsRoundTrip) {
  for (Case c : {Case{Format::kPng, 8, 255},
                 {Format::kPng, 16, 65535},
                 {Format::kTiff, 8, 255},
                 {Format::kTiff, 16, 65535},
                 {Format::kTiff, 32, 0},
                 {Format::kExr, 16, 1024},
                 {Format::kExr, 32, 0}}) {
    const Plane p =
        c.levels ? quantized_plane(37, 21, c.levels) : test::random_plane(37, 21, 5, -2, 3);
    EncodeOptions o;
    o.format = c.format;
    o.bits = c.bits;
    Result<Bytes> bytes = encode_plane(p, o);
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    const Plane back = decoded_plane(*bytes);
    if (c.levels == 0 || c.format == Format::kExr) {
      EXPECT_EQ(back, p) << format_name(c.format) << " " << c.bits;  // floats, and halves of k/1024
    } else {
      // Integer samples: k/levels comes back as k/levels up to the last bit of a float...
      EXPECT_LT(test::max_abs_diff(back, p), 1e-7) << format_name(c.format) << " " << c.bits;
      // ...and encodes to the very same bytes again.
      EXPECT_EQ(*encode_plane(back, o), *bytes) << format_name(c.format) << " " << c.bits;
    }
  }
}

TEST(Codec, OutputsCarryNoTimeOfWriting) {
  // A clock in the file would make the same recipe give other bytes a second later.
  const std::regex timestamp("[0-9]{4}:[0-9]{2}:[0-9]{2} [0-9]{2}:[0-9]{2}:[0-9]{2}");
  for (auto [format, bits] : {std::pair{Format::kPng, 8},
                              {Format::kTiff, 8},
                              {Format::kTiff, 32},
                              {Format::kExr, 16},
                              {Format::kJpeg, 8}}) {
    EncodeOptions o;
    o.format = format;
    o.bits = bits;
    const Bytes bytes = *encode_plane(quantized_plane(16, 16, 255), o);
    const std::string text(bytes.begin(), bytes.end());
    EXPECT_FALSE(std::regex_search(text, timestamp)) << format_name(format);
  }
}

TEST(Codec, RawIsLittleEndianFloat32WithNoHeader) {
  const Plane p = test::random_plane(5, 3, 2, -1, 1);
  EncodeOptions o;
  o.format = Format::kRaw;
  o.bits = 32;
  const Bytes bytes = *encode_plane(p, o);
  ASSERT_EQ(bytes.size(), 5u * 3u * 4u);
  float first;
  std::memcpy(&first, bytes.data(), 4);
  EXPECT_EQ(first, p.at(0, 0));
  const Image back = *decode_raw(bytes, 5, 3, 1);
  EXPECT_TRUE(std::equal(back.data(), back.data() + 15, p.data()));
  EXPECT_EQ(decode_raw(bytes, 4, 4, 1).status().code(), StatusCode::kCorruptData);
}

TEST(Codec, JpegRoundTripsColourWithinItsLoss) {
  Image img(64, 48, 3);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      float* p = img.pixel(x, y);
      p[0] = x / 63.0f, p[1] = y / 47.0f, p[2] = 0.5f;
    }
  }
  EncodeOptions o;
  o.format = Format::kJpeg;
  const Image back = *decode_image(*encode_image(img, o));
  ASSERT_EQ(back.channels(), 3);
  double err = 0;
  for (size_t i = 0; i < 64 * 48 * 3; ++i) err += std::fabs(back.data()[i] - img.data()[i]);
  EXPECT_LT(err / (64 * 48 * 3), 0.01);
}

TEST(Codec, JpegDropsAlpha) {
  Image img(8, 8, 4, 0.5f);
  EncodeOptions o;
  o.format = Format::kJpeg;
  EXPECT_EQ(decode_image(*encode_image(img, o))->channels(), 3);
}

TEST(Codec, RgbaPngKeepsStraightAlpha) {
  Image img(4, 4, 4);
  for (int i = 0; i < 16; ++i) {
    float* p = img.data() + i * 4;
    p[0] = 1.0f, p[1] = 0.0f, p[2] = 0.2f, p[3] = (i % 4) / 3.0f;
  }
  const Image back = *decode_image(*encode_image(img, EncodeOptions{}));
  ASSERT_EQ(back.channels(), 4);
  for (int i = 0; i < 16; ++i) {
    if (img.data()[i * 4 + 3] == 0) continue;
    EXPECT_NEAR(back.data()[i * 4], 1.0f, 1e-6);  // colour not premultiplied by alpha
  }
}

TEST(Codec, CompressionLevelTradesSizeNotPixels) {
  const Plane p = quantized_plane(256, 256, 255);
  EncodeOptions fast, small;
  fast.compression = 0;
  small.compression = 9;
  const Bytes a = *encode_plane(p, fast), b = *encode_plane(p, small);
  EXPECT_GT(a.size(), b.size());
  EXPECT_EQ(decoded_plane(a), decoded_plane(b));
}

TEST(Codec, FileRoundTrip) {
  test::TempDir dir;
  const Plane p = quantized_plane(20, 10, 255);
  EncodeOptions o;
  ASSERT_TRUE(encode_rows_to_file(
                  dir.file("x.png"), 20, 10, 1,
                  [&](int y, float* row) { std::copy_n(p.row(y), 20, row); }, o)
                  .ok());
  const Bytes on_disk = *read_file(dir.file("x.png"));
  EXPECT_EQ(on_disk, *encode_plane(p, o));  // the file and the in-memory encoder agree
  EXPECT_LT(test::max_abs_diff(decoded_plane(on_disk), p), 1e-7);
  EXPECT_EQ(read_file(dir.file("missing.png")).status().code(), StatusCode::kNotFound);
}

TEST(Codec, RejectsGarbageAndTruncatedImages) {
  const Bytes garbage = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'};
  EXPECT_EQ(decode_image(garbage).status().code(), StatusCode::kUnsupported);
  EXPECT_EQ(decode_image(Bytes{}).status().code(), StatusCode::kUnsupported);
  Bytes png = *encode_plane(quantized_plane(64, 64, 255), EncodeOptions{});
  png.resize(png.size() / 2);
  EXPECT_EQ(decode_image(png).status().code(), StatusCode::kCorruptData);
  Bytes header_only(png.begin(), png.begin() + 12);
  EXPECT_FALSE(decode_image(header_only).ok());
}

TEST(Codec, RefusesHugeImagesFromTheHeader) {
  const Bytes bomb = test::png_declaring(60000, 60000);
  const ImageHeader h = *read_header(bomb);
  EXPECT_EQ(h.width, 60000);
  EXPECT_EQ(h.height, 60000);
  Result<Image> img = decode_image(bomb);
  ASSERT_FALSE(img.ok());
  EXPECT_EQ(img.status().code(), StatusCode::kTooLarge);
  DecodeOptions tight;
  tight.max_pixels = 63;
  EXPECT_EQ(decode_image(test::png_declaring(8, 8), tight).status().code(), StatusCode::kTooLarge);
}

// What an image's container declares must fit in its bytes, checked before any decoder would
// allocate for it: a chunk of 1.4 GB in a PNG of 100 bytes, an EXR offset table for 2^30 rows.
TEST(Codec, DeclaredLengthsMustFitTheBytes) {
  Bytes png = *encode_plane(quantized_plane(8, 8, 255), EncodeOptions{});
  const Bytes huge_chunk = {0x57, 0x74, 0x45, 0x58, 'd', 't', 'E', 'X'};
  png.insert(png.end() - 12, huge_chunk.begin(), huge_chunk.end());  // before IEND, no data
  const Bytes exr = test::image_declaring(Format::kExr, 8, 1u << 30);
  test::reset_peak_resident();
  const int64_t before = test::peak_resident_bytes();
  for (const Bytes* hostile : std::initializer_list<const Bytes*>{&png, &exr}) {
    EXPECT_EQ(read_header(*hostile).status().code(), StatusCode::kCorruptData);
    EXPECT_EQ(decode_image(*hostile).status().code(), StatusCode::kCorruptData);
  }
  if (!test::kSanitized) EXPECT_LT(test::peak_resident_bytes() - before, int64_t{32} << 20);
  // The same files with the lengths they should have pass.
  EXPECT_TRUE(decode_image(*encode_plane(quantized_plane(8, 8, 255), EncodeOptions{})).ok());
  EXPECT_TRUE(decode_image(test::image_declaring(Format::kExr, 8, 8)).ok());
}

// Inputs fuzz/decode_fuzzer found, each once a crash, a leak or a 0.5-2 GB allocation; what
// each was is in fuzz/README.md.
TEST(Codec, FuzzFindingsFailCleanly) {
  const std::vector<std::string> findings = {
      "exr-negative-offset",  "exr-huge-window", "png-huge-chunk",      "png-broken-text-chunk",
      "gif-length-error",     "gif-huge-screen", "exr-wide-compressor", "exr-one-long-line",
      "exr-two-data-windows", "exr-chlist-size"};
  // The OpenImageIO module's libraries are not what is measured.
  ASSERT_TRUE(load_codec_module().ok());
  for (const std::string& name : findings) {
    Result<Bytes> bytes = read_file(std::string(BLENDTILE_FUZZ_CORPUS) + "/decode/" + name);
    ASSERT_TRUE(bytes.ok()) << name;
    test::reset_peak_resident();
    const int64_t before = test::peak_resident_bytes();
    EXPECT_FALSE(decode_image(*bytes).ok()) << name;
    if (!test::kSanitized) {
      EXPECT_LT(test::peak_resident_bytes() - before, int64_t{32} << 20) << name;
    }
  }
}

TEST(Codec, ValidatesOptions) {
  EncodeOptions o;
  o.bits = 32;
  EXPECT_EQ(validate(o, 1).field(), "bits");  // png has no 32-bit
  o = {};
  o.compression = 10;
  EXPECT_EQ(validate(o, 1).field(), "compression");
  o = {};
  o.format = Format::kExr;
  o.bits = 8;
  EXPECT_EQ(validate(o, 1).field(), "bits");
  EXPECT_EQ(validate(EncodeOptions{}, 5).field(), "channels");
}

TEST(Codec, FormatsFromNamesAndPaths) {
  EXPECT_EQ(*format_from_path("a/b.PNG"), Format::kPng);
  EXPECT_EQ(*format_from_path("x.tif"), Format::kTiff);
  EXPECT_EQ(*format_from_path("x.tiff"), Format::kTiff);
  EXPECT_EQ(*format_from_path("x.exr"), Format::kExr);
  EXPECT_EQ(*format_from_path("x.jpg"), Format::kJpeg);
  EXPECT_EQ(*format_from_path("x.f32"), Format::kRaw);
  EXPECT_FALSE(format_from_path("x.gif").ok());
  // The library names its own parameter, not a flag of the CLI's (which says "output").
  EXPECT_EQ(format_from_path("x.gif").status().field(), "path");
  EXPECT_FALSE(format_from_path("dir.v2/noext").ok());
  EXPECT_EQ(*format_from_name("jpeg"), Format::kJpeg);
  EXPECT_EQ(content_type(Format::kPng), "image/png");
}

}  // namespace
}  // namespace blendtile
