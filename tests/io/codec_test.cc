#include "blendtile/codec.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <thread>
#include <vector>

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

// The parts of each container where a time of writing would be, read as the formats define
// them (a text search would miss PNG's binary tIME chunk).

// PNG: every chunk's type, and the keywords of its text chunks.
std::vector<std::string> png_chunks(const Bytes& b, std::vector<std::string>& keywords) {
  std::vector<std::string> types;
  for (size_t at = 8; at + 12 <= b.size();) {
    const uint32_t length =
        uint32_t{b[at]} << 24 | uint32_t{b[at + 1]} << 16 | uint32_t{b[at + 2]} << 8 | b[at + 3];
    const std::string type(b.begin() + at + 4, b.begin() + at + 8);
    types.push_back(type);
    if (type == "tEXt" || type == "zTXt" || type == "iTXt") {
      const char* text = reinterpret_cast<const char*>(&b[at + 8]);
      keywords.emplace_back(text, strnlen(text, length));
    }
    at += 12 + size_t{length};
  }
  return types;
}

// TIFF (and a JPEG's Exif block, which is TIFF): the tags of the first directory, and the ASCII
// value of each.
std::map<int, std::string> tiff_tags(std::span<const unsigned char> t) {
  std::map<int, std::string> tags;
  if (t.size() < 8) return tags;
  const bool little = t[0] == 'I';
  auto u16 = [&](size_t at) { return little ? t[at] | t[at + 1] << 8 : t[at] << 8 | t[at + 1]; };
  auto u32 = [&](size_t at) {
    return little ? uint32_t(u16(at)) | uint32_t(u16(at + 2)) << 16
                  : uint32_t(u16(at)) << 16 | uint32_t(u16(at + 2));
  };
  const size_t ifd = u32(4);
  if (ifd + 2 > t.size()) return tags;
  for (int i = 0, n = u16(ifd); i < n && ifd + 2 + 12 * (i + 1) <= t.size(); ++i) {
    const size_t e = ifd + 2 + 12 * i;
    const int tag = u16(e), type = u16(e + 2);
    const uint32_t count = u32(e + 4);
    std::string value;
    if (type == 2) {  // ASCII: in the entry when it fits in 4 bytes, else at the offset
      const size_t at = count <= 4 ? e + 8 : u32(e + 8);
      if (at + count <= t.size()) value.assign(t.begin() + at, t.begin() + at + count);
      value = value.substr(0, value.find('\0'));
    }
    tags[tag] = value;
  }
  return tags;
}

// A JPEG's Exif block (APP1 "Exif\0\0" then TIFF), or nothing.
std::span<const unsigned char> jpeg_exif(const Bytes& b) {
  for (size_t at = 2; at + 4 <= b.size() && b[at] == 0xff;) {
    const int marker = b[at + 1];
    const size_t length = size_t{b[at + 2]} << 8 | b[at + 3];
    if (marker == 0xda) break;  // start of scan: no more metadata
    if (marker == 0xe1 && length >= 8 && std::memcmp(&b[at + 4], "Exif\0\0", 6) == 0) {
      return std::span(b).subspan(at + 10, length - 8);
    }
    at += 2 + length;
  }
  return {};
}

// OpenEXR: the header's attributes, name to value bytes.
std::map<std::string, std::string> exr_attributes(const Bytes& b) {
  std::map<std::string, std::string> attributes;
  size_t at = 8;  // magic number and version
  while (at < b.size() && b[at] != 0) {
    const std::string name(reinterpret_cast<const char*>(&b[at]));
    at += name.size() + 1;
    const std::string type(reinterpret_cast<const char*>(&b[at]));
    at += type.size() + 1;
    if (at + 4 > b.size()) break;
    uint32_t size;
    std::memcpy(&size, &b[at], 4);
    at += 4;
    if (at + size > b.size()) break;
    attributes[name].assign(b.begin() + at, b.begin() + at + size);
    at += size;
  }
  return attributes;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(Codec, OutputsCarryNoTimeOfWriting) {
  // A clock in the file would make the same recipe give other bytes a second later.
  const Plane plane = quantized_plane(16, 16, 255);
  for (bool via_openimageio : {false, true}) {
    EncodeOptions o;
    o.png_via_openimageio = via_openimageio;
    std::vector<std::string> keywords;
    const std::vector<std::string> chunks = png_chunks(*encode_plane(plane, o), keywords);
    ASSERT_TRUE(contains(chunks, "IHDR") && contains(chunks, "IEND")) << "not read as PNG";
    EXPECT_FALSE(contains(chunks, "tIME")) << "openimageio " << via_openimageio;
    EXPECT_FALSE(contains(keywords, "Creation Time")) << "openimageio " << via_openimageio;
  }
  for (int bits : {8, 32}) {
    EncodeOptions o;
    o.format = Format::kTiff;
    o.bits = bits;
    const std::map<int, std::string> tags = tiff_tags(*encode_plane(plane, o));
    ASSERT_TRUE(tags.count(256)) << "no ImageWidth: not read as TIFF";
    // DateTime (306) absent, or present with no time in it.
    if (tags.count(306)) EXPECT_EQ(tags.at(306), "") << "bits " << bits;
  }
  {
    EncodeOptions o;
    o.format = Format::kJpeg;
    const std::map<int, std::string> tags = tiff_tags(jpeg_exif(*encode_plane(plane, o)));
    if (tags.count(306)) EXPECT_EQ(tags.at(306), "");
  }
  for (int bits : {16, 32}) {
    EncodeOptions o;
    o.format = Format::kExr;
    o.bits = bits;
    const std::map<std::string, std::string> a = exr_attributes(*encode_plane(plane, o));
    ASSERT_TRUE(a.count("dataWindow") && a.count("channels")) << "not read as OpenEXR";
    // capDate ("YYYY:MM:DD hh:mm:ss") absent, or present and empty.
    if (a.count("capDate")) EXPECT_EQ(a.at("capDate"), "") << "bits " << bits;
    EXPECT_FALSE(a.count("DateTime")) << "bits " << bits;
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

TEST(Codec, MappedFilesHoldWhatReadFileReads) {
  test::TempDir dir;
  Bytes data(3 * 4096 + 17);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<unsigned char>(i * 7 + 3);
  ASSERT_TRUE(write_file(dir.file("a.bin"), data).ok());
  ASSERT_TRUE(write_file(dir.file("empty.bin"), Bytes{}).ok());
  Result<FileBytes> mapped = map_file(dir.file("a.bin"));
  ASSERT_TRUE(mapped.ok());
  const std::span<const unsigned char> got = mapped->bytes();
  EXPECT_TRUE(std::equal(got.begin(), got.end(), data.begin(), data.end()));
  // Moved, the bytes go along; the moved-from holds none.
  FileBytes moved = std::move(*mapped);
  EXPECT_EQ(moved.bytes().size(), data.size());
  EXPECT_EQ(moved.bytes()[100], data[100]);
  EXPECT_TRUE(mapped->bytes().empty());
  Result<FileBytes> empty = map_file(dir.file("empty.bin"));
  ASSERT_TRUE(empty.ok());
  moved = std::move(*empty);  // the mapping before is released
  EXPECT_TRUE(moved.bytes().empty());
  EXPECT_EQ(map_file(dir.file("missing.bin")).status().code(), StatusCode::kNotFound);
  // A regular file of no size, as /proc's are: read to its end.
  Result<FileBytes> proc = map_file("/proc/self/status");
  ASSERT_TRUE(proc.ok());
  const std::string text(proc->bytes().begin(), proc->bytes().end());
  EXPECT_NE(text.find("VmRSS"), std::string::npos);
  // Not a regular file: a FIFO, written by another thread, read to its end through the one
  // descriptor (opened twice, its writer would be left without a reader).
  const std::string fifo = dir.file("fifo");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    const int fd = open(fifo.c_str(), O_WRONLY);
    if (fd < 0) return;
    for (size_t at = 0; at < data.size();) {
      const ssize_t n = write(fd, data.data() + at, data.size() - at);
      if (n <= 0) break;
      at += static_cast<size_t>(n);
    }
    close(fd);
  });
  Result<FileBytes> piped = map_file(fifo);
  writer.join();
  ASSERT_TRUE(piped.ok());
  EXPECT_TRUE(std::equal(piped->bytes().begin(), piped->bytes().end(), data.begin(), data.end()));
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
