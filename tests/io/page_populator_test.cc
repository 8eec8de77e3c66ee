// page_populator.h: it faults pages in without touching what the caller writes meanwhile, and a
// buffer left alone becomes resident.
#include "page_populator.h"

#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <span>
#include <thread>
#include <vector>

#include "blendtile/parallel.h"
#include "huge_pages.h"

namespace blendtile {
namespace {

constexpr size_t kBytes = size_t{32} << 20;

struct Mapping {
  void* p = mmap(nullptr, kBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ~Mapping() { munmap(p, kBytes); }
};

size_t resident_pages(void* p, size_t bytes) {
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  std::vector<unsigned char> in((bytes + page - 1) / page);
  if (mincore(p, bytes, in.data()) != 0) return 0;
  size_t n = 0;
  for (unsigned char c : in) n += c & 1;
  return n;
}

TEST(PagePopulator, LeavesWhatTheCallerWritesMeanwhile) {
  Mapping m;
  ASSERT_NE(m.p, MAP_FAILED);
  auto* words = static_cast<uint32_t*>(m.p);
  const size_t n = kBytes / sizeof(uint32_t);
  {
    const PagePopulator populator({std::span<float>(static_cast<float*>(m.p), kBytes / 4)});
    for (size_t i = 0; i < n; ++i) words[i] = static_cast<uint32_t>(i * 2654435761u);
  }
  for (size_t i = 0; i < n; ++i) {
    ASSERT_EQ(words[i], static_cast<uint32_t>(i * 2654435761u)) << i;
  }
}

bool kernel_populates() {
  Mapping probe;
  return probe.p != MAP_FAILED && madvise(probe.p, 4096, 23 /* MADV_POPULATE_WRITE */) == 0;
}

TEST(PagePopulator, MakesUntouchedBuffersResident) {
  if (!kernel_populates()) GTEST_SKIP() << "the kernel has no MADV_POPULATE_WRITE";
  Mapping a, b;
  ASSERT_NE(a.p, MAP_FAILED);
  ASSERT_NE(b.p, MAP_FAILED);
  const size_t pages = kBytes / static_cast<size_t>(sysconf(_SC_PAGESIZE));
  EXPECT_LT(resident_pages(a.p, kBytes) + resident_pages(b.p, kBytes), pages);
  const PagePopulator populator({std::span<float>(static_cast<float*>(a.p), kBytes / 4),
                                 std::span<float>(static_cast<float*>(b.p), kBytes / 4)});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  auto both = [&] { return resident_pages(a.p, kBytes) + resident_pages(b.p, kBytes); };
  while (both() < 2 * pages && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(both(), 2 * pages);
  // And the pages read as zero, as fresh pages do.
  for (const void* p : {a.p, b.p}) {
    const auto* bytes = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < kBytes; i += 4096) ASSERT_EQ(bytes[i], 0) << i;
  }
}

TEST(PagePopulator, DoesNothingWithABudgetOfOneThread) {
  if (!kernel_populates()) GTEST_SKIP() << "the kernel has no MADV_POPULATE_WRITE";
  Mapping m;
  ASSERT_NE(m.p, MAP_FAILED);
  set_thread_count(1);
  {
    const PagePopulator populator({std::span<float>(static_cast<float*>(m.p), kBytes / 4)});
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  set_thread_count(0);
  EXPECT_EQ(resident_pages(m.p, kBytes), 0u);
}

TEST(PagePopulator, LeavesSmallBuffersAlone) {
  Mapping m;
  ASSERT_NE(m.p, MAP_FAILED);
  {
    const PagePopulator populator(
        {std::span<float>(static_cast<float*>(m.p), (PagePopulator::kMinBytes - 4096) / 4)});
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(resident_pages(m.p, kBytes), 0u);
}

// fault_in_pages: the whole pages of a range become resident at once, with what was written
// kept; a range under kMinFaultInBytes is left alone.
TEST(FaultInPages, MakesARangesWholePagesResidentKeepingItsBytes) {
  if (!kernel_populates()) GTEST_SKIP() << "the kernel has no MADV_POPULATE_WRITE";
  Mapping m;
  ASSERT_NE(m.p, MAP_FAILED);
  auto* bytes = static_cast<unsigned char*>(m.p);
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  bytes[5 * page + 7] = 42;  // written before: kept
  // From the middle of page 3 to the middle of page 200: pages 4–199 whole.
  fault_in_pages(bytes + 3 * page + page / 2, 197 * page);
  EXPECT_EQ(resident_pages(bytes + 4 * page, 196 * page), 196u);
  EXPECT_EQ(bytes[5 * page + 7], 42);
  EXPECT_EQ(bytes[6 * page], 0);
  Mapping small;
  ASSERT_NE(small.p, MAP_FAILED);
  fault_in_pages(small.p, kMinFaultInBytes - 1);
  EXPECT_EQ(resident_pages(small.p, kBytes), 0u);
}

// fault_in_pages advises the huge pages a range holds whole as such (so that a large output is
// faulted in 2 MiB at a time), and no page outside them: the range's resident memory stays its
// own.
TEST(FaultInPages, AdvisesTheHugePagesARangeHoldsWhole) {
  if (!test::transparent_huge_pages_offered()) GTEST_SKIP() << "no transparent huge pages here";
  Mapping m;
  ASSERT_NE(m.p, MAP_FAILED);
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  auto* aligned = reinterpret_cast<unsigned char*>((reinterpret_cast<uintptr_t>(m.p) + kHuge - 1) &
                                                   ~(kHuge - 1));
  // From 1 MiB to 5.5 MiB past a huge page's start: [2 MiB, 4 MiB) is whole.
  fault_in_pages(aligned + (size_t{1} << 20), size_t{9} << 19);
  auto advised = [](const void* at) {
    return test::vm_flags_at(at).find(" hg") != std::string::npos;
  };
  EXPECT_TRUE(advised(aligned + kHuge));
  EXPECT_TRUE(advised(aligned + 2 * kHuge - 1));
  EXPECT_FALSE(advised(aligned + kHuge - 1));
  EXPECT_FALSE(advised(aligned + 2 * kHuge));
}

}  // namespace
}  // namespace blendtile
