// Helpers shared by the tests: seeded random planes, the real test images, temporary files.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <span>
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

// A valid 8x8 image in `format` (PNG, TIFF, JPEG or EXR) whose header is patched to claim w × h:
// a decompression bomb of each kind an upload may be. Fails the test if the format's size field
// is not where it is expected.
inline Bytes image_declaring(Format format, uint32_t w, uint32_t h) {
  if (format == Format::kPng) return png_declaring(w, h);
  EncodeOptions options;
  options.format = format;
  options.bits = format == Format::kExr ? 16 : 8;
  Bytes b = *encode_plane(Plane(8, 8, 0.5f), options);
  auto put_le = [&](size_t at, uint32_t v, int n) {
    for (int i = 0; i < n; ++i) b[at + i] = static_cast<unsigned char>(v >> (8 * i));
  };
  auto get_le = [&](size_t at, int n) {
    uint32_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = v << 8 | b[at + i];
    return v;
  };
  bool patched = false;
  if (format == Format::kTiff) {  // little-endian TIFF: IFD0's ImageWidth (256), ImageLength (257)
    EXPECT_TRUE(b[0] == 'I' && b[1] == 'I');
    const size_t ifd = get_le(4, 4);
    for (uint32_t e = 0, n = get_le(ifd, 2); e < n; ++e) {
      const size_t entry = ifd + 2 + 12 * e;
      const uint32_t tag = get_le(entry, 2), type = get_le(entry + 2, 2);
      if (tag != 256 && tag != 257) continue;
      put_le(entry + 8, tag == 256 ? w : h, type == 3 ? 2 : 4);  // SHORT or LONG
      patched = true;
    }
  } else if (format == Format::kJpeg) {  // the frame header: FF C0..C2, length, precision, h, w
    for (size_t i = 2; i + 9 < b.size(); ++i) {
      if (b[i] != 0xff || b[i + 1] < 0xc0 || b[i + 1] > 0xc2) continue;
      b[i + 5] = h >> 8, b[i + 6] = h & 0xff, b[i + 7] = w >> 8, b[i + 8] = w & 0xff;
      patched = true;
      break;
    }
  } else if (format == Format::kExr) {  // box2i dataWindow and displayWindow: xMin yMin xMax yMax
    for (const std::string name : {"dataWindow", "displayWindow"}) {
      const std::string key = name + std::string(1, '\0') + "box2i" + std::string(1, '\0');
      auto at = std::search(b.begin(), b.end(), key.begin(), key.end());
      if (at == b.end()) continue;
      const size_t box = static_cast<size_t>(at - b.begin()) + key.size() + 4;
      put_le(box + 8, w - 1, 4);
      put_le(box + 12, h - 1, 4);
      patched = true;
    }
  }
  EXPECT_TRUE(patched) << "no size field found in the " << format_name(format) << " header";
  return b;
}

// Whether this build runs under a sanitizer. ASan's shadow memory and quarantine (freed memory
// kept back) inflate resident memory, and it replaces malloc, so memory bounds are checked in the
// plain build only.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

// How much longer a timing bound may be in this build: ThreadSanitizer runs threads and their
// switches some 5-15 times slower, and a server's first request beside many blocked threads can
// take seconds; a starved request still waits a whole read timeout (10 s), past 3 x 2 s.
#if defined(__SANITIZE_THREAD__)
inline constexpr double kTimeScale = 3.0;
#else
inline constexpr double kTimeScale = 1.0;
#endif

// Peak resident memory of a process (VmHWM), in bytes; 0 if it cannot be read.
inline int64_t peak_resident_bytes(pid_t pid = getpid()) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stoll(line.substr(6)) * 1024;
  }
  return 0;
}

// Resets this process's peak resident memory to what it holds now (Linux: clear_refs 5).
inline void reset_peak_resident() { std::ofstream("/proc/self/clear_refs") << "5"; }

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

// sup |F_a − F_b| of the two samples' distribution functions (Kolmogorov–Smirnov).
inline double ks_distance(std::span<const float> sample_a, std::span<const float> sample_b) {
  std::vector<float> a(sample_a.begin(), sample_a.end()), b(sample_b.begin(), sample_b.end());
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  size_t i = 0, j = 0;
  double worst = 0;
  while (i < a.size() && j < b.size()) {
    const float v = std::min(a[i], b[j]);
    while (i < a.size() && a[i] == v) ++i;
    while (j < b.size() && b[j] == v) ++j;
    worst = std::max(
        worst, std::fabs(static_cast<double>(i) / a.size() - static_cast<double>(j) / b.size()));
  }
  return worst;
}

}  // namespace blendtile::test
