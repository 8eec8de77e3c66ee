// Helpers shared by the tests: seeded random planes, the real test images, temporary files.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "blendtile/codec.h"
#include "blendtile/plane.h"
#include "blendtile/texture.h"

namespace blendtile {
// How gtest shows a Plane in a failure: its size and first samples.
inline void PrintTo(const Plane& p, std::ostream* os) {
  *os << p.width() << "x" << p.height() << " {";
  for (size_t i = 0; i < std::min<size_t>(p.size(), 6); ++i) *os << (i ? ", " : "") << p.data()[i];
  *os << (p.size() > 6 ? ", …}" : "}");
}
}  // namespace blendtile

namespace blendtile::test {

inline Plane random_plane(int w, int h, uint32_t seed, float lo = 0.0f, float hi = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(lo, hi);
  Plane p(w, h);
  for (float& v : p.samples()) v = dist(rng);
  return p;
}

// The folder of real photographs and textures (scripts/fetch-test-images.sh).
inline std::string testdata_dir() {
  const char* env = std::getenv("BLENDTILE_TESTDATA");
  return env ? env : BLENDTILE_TESTDATA_DEFAULT;
}

// Photographs (astronaut, camera, chelsea, coffee, rocket) and textures (brick, grass, gravel)
// from Debian's python3-skimage data.
inline const std::vector<std::string>& real_images() {
  static const std::vector<std::string> kImages = {"astronaut.png", "camera.png", "chelsea.png",
                                                   "coffee.png",    "rocket.jpg", "brick.png",
                                                   "grass.png",     "gravel.png"};
  return kImages;
}

inline Image load_test_image(const std::string& name) {
  const std::string path = testdata_dir() + "/" + name;
  Result<Bytes> bytes = read_file(path);
  EXPECT_TRUE(bytes.ok()) << path << " is missing: run scripts/fetch-test-images.sh";
  if (!bytes.ok()) return Image();
  Result<Image> image = decode_image(*bytes);
  EXPECT_TRUE(image.ok()) << image.status().ToString();
  return image.ok() ? *image : Image();
}

inline Plane load_test_luma(const std::string& name) {
  Image image = load_test_image(name);
  if (image.empty()) return Plane();
  return *extract_channel(image, Channel::kLuma);
}

inline double max_abs_diff(const Plane& a, const Plane& b) {
  EXPECT_EQ(a.width(), b.width());
  EXPECT_EQ(a.height(), b.height());
  double m = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    m = std::max(m, std::fabs(static_cast<double>(a.data()[i]) - b.data()[i]));
  }
  return m;
}

inline uint32_t crc32(const unsigned char* data, size_t n) {
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < n; ++i) {
    c ^= data[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

// A valid 8x8 PNG whose IHDR claims w × h (with a correct CRC): a decompression bomb.
inline Bytes png_declaring(uint32_t w, uint32_t h) {
  Plane p(8, 8, 0.5f);
  Bytes png = *encode_plane(p, EncodeOptions{});
  auto put_be32 = [](unsigned char* q, uint32_t v) {
    q[0] = v >> 24, q[1] = v >> 16, q[2] = v >> 8, q[3] = v;
  };
  put_be32(&png[16], w);
  put_be32(&png[20], h);
  put_be32(&png[29], crc32(&png[12], 17));
  return png;
}

// A fresh temporary folder, removed when the object goes.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "blendtile-test-XXXXXX").string();
    path_ = mkdtemp(tmpl.data());
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace blendtile::test
