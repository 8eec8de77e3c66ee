// peak_tile_bytes against what make_tiles really holds: the peak resident memory of this process
// over one make_tiles, with every plane-sized block mapped and unmapped by itself.
#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "blendtile/tile_memory.h"
#include "test_util.h"

namespace blendtile {
namespace {

// A field of /proc/self/status in bytes ("VmHWM", "VmRSS").
size_t status_bytes(const std::string& field) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stoull(line.substr(field.size() + 1)) << 10;
  }
  return 0;
}

// The resident memory make_tiles adds at its peak, its result included.
size_t measured_peak(const TileRecipe& r, const Image& texture) {
  std::ofstream("/proc/self/clear_refs") << "5";  // VmHWM := VmRSS
  const size_t before = status_bytes("VmRSS");
  Result<TileSet> set = make_tiles(r, &texture);
  EXPECT_TRUE(set.ok());
  return status_bytes("VmHWM") - before;
}

TEST(PeakTileBytes, BoundsWhatThePipelineHolds) {
  if (test::kSanitized)
    GTEST_SKIP() << "a sanitizer's allocator keeps its own shadow and quarantine";
  // A fixed threshold: blocks of 1 MiB and more are mapped when made and unmapped when freed, so
  // the resident set follows the live planes (not glibc's sliding threshold and its free lists).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  const int n = 2048;
  Image texture(n, n, 3);
  const Plane noise = test::random_plane(n, n * 3, 11);
  std::copy(noise.data(), noise.data() + noise.size(), texture.data());
  // Warm the thread pool and kissfft's twiddles of these sizes.
  {
    TileRecipe warm;
    warm.source = SourceKind::kTexture;
    warm.width = warm.height = n;
    ASSERT_TRUE(make_tiles(warm, &texture).ok());
  }

  struct Case {
    const char* name;
    TileRecipe recipe;
  };
  std::vector<Case> cases;
  TileRecipe base;
  base.source = SourceKind::kTexture;
  base.width = base.height = n;
  cases.push_back({"luma, the texture's size", base});
  TileRecipe crop = base;
  crop.width = crop.height = n / 2;
  crop.variants = 3;
  crop.border = 64;
  cases.push_back({"luma crop, 3 variants", crop});
  TileRecipe band = base;
  band.mode = Mode::kBandpass;
  band.levels = 2;
  cases.push_back({"bandpass, 2 levels", band});
  TileRecipe sinc = base;
  sinc.basis = Basis::kSinc;
  cases.push_back({"sinc", sinc});
  TileRecipe colour = base;
  colour.channel = Channel::kRgb;
  cases.push_back({"rgb", colour});
  TileRecipe histogram = crop;
  histogram.normalize = Normalize::kHistogram;
  histogram.channel = Channel::kRgb;
  cases.push_back({"rgb crop, histogram, 3 variants", histogram});

  for (const Case& c : cases) {
    const double bound = static_cast<double>(peak_tile_bytes(c.recipe, n, n));
    const double got = static_cast<double>(measured_peak(c.recipe, texture));
    std::printf("  %-32s measured %6.1f MB, peak_tile_bytes %6.1f MB\n", c.name, got / 1e6,
                bound / 1e6);
    // Above: the bound holds, up to a few MB of thread scratch. Below: it is not a loose guess.
    EXPECT_LE(got, bound + 4e6) << c.name;
    EXPECT_GE(got, 0.7 * bound) << c.name;
  }
  mallopt(M_MMAP_THRESHOLD, 128 << 10);
}

}  // namespace
}  // namespace blendtile
