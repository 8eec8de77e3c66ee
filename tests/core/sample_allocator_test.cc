#include "blendtile/sample_allocator.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "blendtile/plane.h"
#include "huge_pages.h"

namespace blendtile {
namespace {

using test::transparent_huge_pages_offered;
using test::vm_flags_at;

constexpr uintptr_t kHugePage = uintptr_t{2} << 20;

TEST(SampleAllocator, WholeImageBlocksAreHugePageAlignedAndAdvised) {
  Plane plane(2048, 1024, 0.5f);  // 8 MiB
  const auto address = reinterpret_cast<uintptr_t>(plane.data());
  EXPECT_EQ(address % kHugePage, 0u);
  if (transparent_huge_pages_offered()) {
    // "hg": the mapping was advised MADV_HUGEPAGE.
    EXPECT_NE(vm_flags_at(plane.data()).find(" hg"), std::string::npos)
        << vm_flags_at(plane.data());
  }
  for (float v : plane.samples()) ASSERT_EQ(v, 0.5f);
}

// Only the huge pages the samples fill whole are advised: the last part of a 5 MiB block stays in
// small pages, so its resident memory is its samples', not a whole last huge page.
TEST(SampleAllocator, APartlyFilledLastHugePageIsNotAdvised) {
  if (!transparent_huge_pages_offered()) GTEST_SKIP() << "no transparent huge pages here";
  Samples<float> block(size_t{5} << 18, 1.0f);  // 5 MiB
  const char* start = reinterpret_cast<const char*>(block.data());
  EXPECT_NE(vm_flags_at(start).find(" hg"), std::string::npos);
  EXPECT_NE(vm_flags_at(start + (size_t{4} << 20) - 1).find(" hg"), std::string::npos);
  EXPECT_EQ(vm_flags_at(start + (size_t{9} << 19)).find(" hg"), std::string::npos)
      << vm_flags_at(start + (size_t{9} << 19));
}

TEST(SampleAllocator, SmallBlocksAreOrdinary) {
  Samples<float> small(100, 2.0f);
  for (float v : small) EXPECT_EQ(v, 2.0f);
  Samples<float> empty;
  EXPECT_TRUE(empty.empty());
}

TEST(SampleAllocator, UninitializedPlanesHaveTheirShapeAndTakeWrites) {
  Plane p = Plane::uninitialized(3000, 700);
  EXPECT_EQ(p.width(), 3000);
  EXPECT_EQ(p.height(), 700);
  ASSERT_EQ(p.size(), size_t{3000} * 700);
  for (size_t i = 0; i < p.size(); ++i) p.data()[i] = static_cast<float>(i % 7);
  EXPECT_EQ(p.at(5, 2), static_cast<float>((2 * 3000 + 5) % 7));
  Image image = Image::uninitialized(5, 4, 3);
  EXPECT_EQ(image.channels(), 3);
  image.pixel(4, 3)[2] = 1.0f;
  EXPECT_EQ(image.row(3)[14], 1.0f);
}

TEST(SampleAllocator, CopiesAndMovesKeepTheSamples) {
  Plane a(1024, 1024);  // a huge-page block
  a.at(1023, 1023) = 3.0f;
  Plane b = a;
  EXPECT_EQ(b, a);
  Plane c = std::move(b);
  EXPECT_EQ(c.at(1023, 1023), 3.0f);
  a = Plane(4, 4, 1.0f);  // the large block is freed, a small one taken
  EXPECT_EQ(a.at(3, 3), 1.0f);
}

}  // namespace
}  // namespace blendtile
