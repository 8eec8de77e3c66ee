// libpng's path against OpenImageIO's (DecodeOptions/EncodeOptions::png_via_openimageio): PNGs
// of every colour type, depth, palette, transparency and interlacing, written here with libpng,
// must decode to the same floats both ways; both encoders must store the same samples; and the
// vector quantizer must store what the plain one does.
#include "png_codec.h"

#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "blendtile/codec.h"
#include "io/png_test_images.h"
#include "test_util.h"

namespace blendtile {
namespace {

using test::PngKind;
using test::write_png;

void expect_same_decode(const Bytes& bytes, const std::string& what) {
  Result<Image> native = decode_image(bytes);
  DecodeOptions via;
  via.png_via_openimageio = true;
  Result<Image> oiio = decode_image(bytes, via);
  ASSERT_TRUE(native.ok()) << what << ": " << native.status().ToString();
  ASSERT_TRUE(oiio.ok()) << what << ": " << oiio.status().ToString();
  ASSERT_EQ(native->width(), oiio->width()) << what;
  ASSERT_EQ(native->height(), oiio->height()) << what;
  ASSERT_EQ(native->channels(), oiio->channels()) << what;
  const size_t n = static_cast<size_t>(native->width()) * native->height() * native->channels();
  size_t differing = 0;
  for (size_t i = 0; i < n; ++i) differing += native->data()[i] != oiio->data()[i];
  EXPECT_EQ(differing, 0u) << what << ": of " << n << " samples";
  Result<ImageHeader> header = read_header(bytes);
  ASSERT_TRUE(header.ok()) << what;
  EXPECT_EQ(header->channels, native->channels()) << what;
  EXPECT_EQ(header->format, "png") << what;
}

TEST(PngCodec, EveryKindDecodesAsOpenImageIODoes) {
  std::vector<std::pair<PngKind, std::string>> kinds;
  for (int depth : {1, 2, 4, 8, 16}) {
    kinds.push_back({{PNG_COLOR_TYPE_GRAY, depth}, "gray" + std::to_string(depth)});
    kinds.push_back({{PNG_COLOR_TYPE_GRAY, depth, true}, "gray+tRNS" + std::to_string(depth)});
    if (depth <= 8) {
      kinds.push_back({{PNG_COLOR_TYPE_PALETTE, depth}, "palette" + std::to_string(depth)});
      kinds.push_back(
          {{PNG_COLOR_TYPE_PALETTE, depth, true}, "palette+tRNS" + std::to_string(depth)});
    }
    if (depth >= 8) {
      for (int type : {PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA}) {
        kinds.push_back(
            {{type, depth}, "type" + std::to_string(type) + "/" + std::to_string(depth)});
      }
      kinds.push_back({{PNG_COLOR_TYPE_RGB, depth, true}, "rgb+tRNS" + std::to_string(depth)});
      kinds.push_back(
          {{PNG_COLOR_TYPE_RGB_ALPHA, depth, false, true}, "rgba adam7 " + std::to_string(depth)});
    }
  }
  kinds.push_back({{PNG_COLOR_TYPE_PALETTE, 4, true, true}, "palette4+tRNS adam7"});
  uint32_t seed = 1;
  for (const auto& [kind, name] : kinds) {
    // Odd sizes, so rows end inside a byte and Adam7 passes are uneven.
    expect_same_decode(write_png(kind, 37, 23, seed++), name);
  }
}

TEST(PngCodec, RealImagesDecodeAsOpenImageIODoes) {
  for (const char* name : {"astronaut.png", "camera.png", "brick.png", "gravel.png"}) {
    Result<Bytes> bytes = read_file(test::testdata_dir() + "/" + name);
    ASSERT_TRUE(bytes.ok()) << name;
    expect_same_decode(*bytes, name);
  }
}

TEST(PngCodec, BothEncodersStoreTheSameSamples) {
  for (int channels = 1; channels <= 4; ++channels) {
    for (int bits : {8, 16}) {
      const int w = 61, h = 17;
      std::mt19937 rng(channels * 100 + bits);
      // Out-of-range values too: both writers must clamp.
      std::uniform_real_distribution<float> dist(-0.1f, 1.1f);
      Image image(w, h, channels);
      for (size_t i = 0; i < static_cast<size_t>(w) * h * channels; ++i) {
        image.data()[i] = dist(rng);
      }
      EncodeOptions native;
      native.bits = bits;
      EncodeOptions via = native;
      via.png_via_openimageio = true;
      Result<Bytes> a = encode_image(image, native), b = encode_image(image, via);
      ASSERT_TRUE(a.ok() && b.ok()) << channels << " " << bits;
      Result<Image> da = decode_image(*a), db = decode_image(*b);
      ASSERT_TRUE(da.ok() && db.ok());
      ASSERT_EQ(da->channels(), channels);
      EXPECT_EQ(std::memcmp(da->data(), db->data(), sizeof(float) * w * h * channels), 0)
          << channels << " channels, " << bits << " bits";
    }
  }
}

// The quantizer's vector path against the plain one: every 997th float bit pattern (all signs,
// NaNs, infinities, subnormals), each rounding boundary of both depths and its neighbours, at a
// length that leaves a tail for the plain path.
TEST(PngCodec, VectorQuantizerStoresThePlainPathsBytes) {
  std::vector<float> samples = {0.0f,
                                -0.0f,
                                1.0f,
                                std::numeric_limits<float>::infinity(),
                                -std::numeric_limits<float>::infinity(),
                                std::numeric_limits<float>::quiet_NaN(),
                                std::numeric_limits<float>::denorm_min()};
  for (uint64_t bits = 0; bits <= 0xffffffffu; bits += 997) {
    const uint32_t b = static_cast<uint32_t>(bits);
    float f;
    std::memcpy(&f, &b, 4);
    samples.push_back(f);
  }
  for (float levels : {255.0f, 65535.0f}) {
    for (int k = 0; k <= static_cast<int>(levels); ++k) {
      const float edge = (k + 0.5f) / levels;
      samples.insert(samples.end(), {std::nextafter(edge, 0.0f), edge, std::nextafter(edge, 2.0f)});
    }
  }
  samples.push_back(0.25f);  // an odd count
  ASSERT_NE(samples.size() % 8, 0u);
  for (int bits : {8, 16}) {
    std::vector<uint8_t> fast(samples.size() * 2, 0), plain(samples.size() * 2, 0);
    store_png_samples(samples.data(), samples.size(), bits, fast.data());
    store_png_samples_plain(samples.data(), samples.size(), bits, plain.data());
    size_t first_difference = 0;
    while (first_difference < fast.size() && fast[first_difference] == plain[first_difference]) {
      ++first_difference;
    }
    EXPECT_EQ(first_difference, fast.size()) << bits << " bits";
  }
}

TEST(PngCodec, TruncatedAndDamagedFilesFailCleanly) {
  const Bytes good = write_png({PNG_COLOR_TYPE_RGB, 8}, 64, 64, 7);
  for (size_t cut : {size_t{8}, size_t{30}, good.size() / 2, good.size() - 13}) {
    const Bytes truncated(good.begin(), good.begin() + cut);
    Result<Image> r = decode_image(truncated);
    EXPECT_FALSE(r.ok()) << "cut at " << cut;
  }
  Bytes damaged = good;
  damaged[damaged.size() / 2] ^= 0xff;  // inside IDAT: the chunk's CRC no longer matches
  EXPECT_EQ(decode_image(damaged).status().code(), StatusCode::kCorruptData);
}

// A header declaring 16,000,000 × 1 RGBA16: libpng would size a 128 MB row buffer for it.
TEST(PngCodec, AWideHeaderIsRefusedBeforeLibpngSizesItsRows) {
  auto chunk = [](Bytes& out, const char* type, const Bytes& data) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back((data.size() >> shift) & 0xff);
    Bytes typed(type, type + 4);
    typed.insert(typed.end(), data.begin(), data.end());
    out.insert(out.end(), typed.begin(), typed.end());
    const uLong crc = crc32(0, typed.data(), static_cast<uInt>(typed.size()));
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back((crc >> shift) & 0xff);
  };
  Bytes png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  chunk(png, "IHDR", {0x00, 0xf4, 0x24, 0x00, 0, 0, 0, 1, 16, 6, 0, 0, 0});
  chunk(png, "IDAT", {0x78, 0x01, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01});
  chunk(png, "IEND", {});
  test::reset_peak_resident();
  const int64_t before = test::peak_resident_bytes();
  Result<Image> r = decode_image(png);
  EXPECT_EQ(r.status().code(), StatusCode::kTooLarge) << r.status().ToString();
  Result<ImageHeader> h = read_header(png);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  EXPECT_EQ(h->width, 16000000);
  EXPECT_EQ(h->channels, 4);
  EXPECT_EQ(h->bits, 16);
  if (!test::kSanitized) {
    EXPECT_LT(test::peak_resident_bytes() - before, int64_t{32} << 20);
  }
}

// collect_streamed against append_to, the plain sink: the same bytes for writes of every size
// around its pieces', and the writer's error back.
TEST(PngCodec, CollectStreamedKeepsWhatAppendToKeeps) {
  std::mt19937 rng(5);
  std::vector<Bytes> writes;
  for (size_t size : {0, 1, 7, 65535, 65536, 65537, 1, 300000, 131072, 3}) {
    Bytes w(size);
    for (auto& b : w) b = static_cast<unsigned char>(rng());
    writes.push_back(w);
  }
  auto write_all = [&](const ByteSink& sink) {
    for (const Bytes& w : writes) BLENDTILE_RETURN_IF_ERROR(sink(w));
    return Status::Ok();
  };
  Bytes plain;
  ASSERT_TRUE(write_all(append_to(plain)).ok());
  Result<Bytes> collected = collect_streamed(write_all);
  ASSERT_TRUE(collected.ok());
  EXPECT_EQ(*collected, plain);
  EXPECT_EQ(collected->capacity(), plain.size());
  Result<Bytes> nothing = collect_streamed([](const ByteSink&) { return Status::Ok(); });
  ASSERT_TRUE(nothing.ok());
  EXPECT_TRUE(nothing->empty());
  Result<Bytes> failed = collect_streamed([&](const ByteSink& sink) {
    BLENDTILE_RETURN_IF_ERROR(write_all(sink));
    return Status::NoSpace("full");
  });
  EXPECT_EQ(failed.status().code(), StatusCode::kNoSpace);
}

}  // namespace
}  // namespace blendtile
