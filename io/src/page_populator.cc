#include "page_populator.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <system_error>

#include "blendtile/parallel.h"

#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23  // Linux 5.14's value, for older headers
#endif

namespace blendtile {
namespace {

// A buffer's whole pages: [first, last).
struct PageRange {
  uintptr_t first, last;
};

}  // namespace

void fault_in_pages(void* data, size_t bytes) {
  if (bytes < kMinFaultInBytes) return;
  static const auto kPage = static_cast<uintptr_t>(sysconf(_SC_PAGESIZE));
  const auto begin = reinterpret_cast<uintptr_t>(data);
  const uintptr_t first = (begin + kPage - 1) & ~(kPage - 1);
  const uintptr_t last = (begin + bytes) & ~(kPage - 1);
  if (last <= first) return;
  // The huge pages the buffer holds whole, advised as such (sample_allocator.h): the buffer's
  // resident memory stays its own.
  constexpr uintptr_t kHugePage = uintptr_t{2} << 20;
  const uintptr_t huge_first = (first + kHugePage - 1) & ~(kHugePage - 1);
  const uintptr_t huge_last = last & ~(kHugePage - 1);
  if (huge_last > huge_first) {
    madvise(reinterpret_cast<void*>(huge_first), huge_last - huge_first, MADV_HUGEPAGE);
  }
  // Failing (no such advice, no memory) leaves the pages to be faulted as they are written.
  madvise(reinterpret_cast<void*>(first), last - first, MADV_POPULATE_WRITE);
}

PagePopulator::PagePopulator(const std::vector<std::span<float>>& buffers) {
  if (thread_count() == 1) return;
  constexpr uintptr_t kPage = 4096;
  std::vector<PageRange> ranges;
  size_t bytes = 0;
  for (const std::span<float>& b : buffers) {
    const auto begin = reinterpret_cast<uintptr_t>(b.data());
    const uintptr_t first = (begin + kPage - 1) & ~(kPage - 1);
    const uintptr_t last = (begin + b.size_bytes()) & ~(kPage - 1);
    if (last > first) ranges.push_back({first, last});
    bytes += b.size_bytes();
  }
  if (bytes < kMinBytes || ranges.empty()) return;
  try {
    thread_ = std::thread([this, ranges] {
      try {
        const ComputeSlot slot;
        // A huge page of each buffer in turn (what a fault of a large block gets at once).
        constexpr uintptr_t kStep = uintptr_t{2} << 20;
        std::vector<uintptr_t> at(ranges.size());
        for (size_t i = 0; i < ranges.size(); ++i) at[i] = ranges[i].first;
        bool more = true;
        while (more && !stop_.load(std::memory_order_relaxed)) {
          more = false;
          for (size_t i = 0; i < ranges.size(); ++i) {
            if (at[i] >= ranges[i].last) continue;
            const uintptr_t next = std::min(ranges[i].last, (at[i] + kStep) & ~(kStep - 1));
            if (madvise(reinterpret_cast<void*>(at[i]), next - at[i], MADV_POPULATE_WRITE) != 0) {
              return;  // no such advice here (or no memory): the caller faults the rest
            }
            at[i] = next;
            more = true;
          }
        }
      } catch (...) {  // out of memory for the thread's own state: the caller faults the pages
      }
    });
  } catch (const std::system_error&) {  // no thread: the caller faults the pages in itself
  }
}

PagePopulator::~PagePopulator() {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

}  // namespace blendtile
