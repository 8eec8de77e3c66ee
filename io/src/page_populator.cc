#include "page_populator.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <system_error>

#include "blendtile/parallel.h"

#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23  // Linux 5.14's value, for older headers
#endif

namespace blendtile {

PagePopulator::PagePopulator(void* begin, size_t bytes) {
  if (bytes < kMinBytes) return;
  // Whole pages only, in steps of a huge page (what a fault of a large block gets at once).
  constexpr uintptr_t kPage = 4096, kStep = uintptr_t{2} << 20;
  const uintptr_t first = (reinterpret_cast<uintptr_t>(begin) + kPage - 1) & ~(kPage - 1);
  const uintptr_t last = (reinterpret_cast<uintptr_t>(begin) + bytes) & ~(kPage - 1);
  if (last <= first) return;
  try {
    thread_ = std::thread([this, first, last] {
      const ComputeSlot slot;
      for (uintptr_t at = first; at < last && !stop_.load(std::memory_order_relaxed);) {
        const uintptr_t next = std::min(last, (at + kStep) & ~(kStep - 1));
        if (madvise(reinterpret_cast<void*>(at), next - at, MADV_POPULATE_WRITE) != 0) return;
        at = next;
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
