// Faults buffers' pages in on a thread of their own (madvise's MADV_POPULATE_WRITE), front to
// back, while the caller fills them from the front: the kernel's clearing of fresh pages (at
// 4096², the 64 MiB plane a decode writes) leaves the caller's thread for a core the decode
// leaves idle.
//
// Rules:
// - The contents are not touched: a page the caller reaches first, it faults in itself, as it
//   would have.
// - One thread for all the buffers, a step of each in turn (a decode writes a row of each).
// - Nothing is done with a thread budget of one (parallel.h), for buffers under kMinBytes in
//   all, where the kernel has no MADV_POPULATE_WRITE (Linux before 5.14), or without a thread to
//   be had. The thread counts against the budget.
// - The destructor stops where the thread is and joins it; the buffers must outlive it.
#pragma once

#include <atomic>
#include <cstddef>
#include <span>
#include <thread>
#include <vector>

namespace blendtile {

// Faults the whole pages of [data, data + bytes) in at once, on the calling thread, for a buffer
// about to be written through: one call (MADV_POPULATE_WRITE) where the kernel would take a
// fault a page, some times cheaper on a virtual machine (15 MiB here: 5–18 ms against 32 ms).
// The huge pages the range holds whole are advised as transparent huge pages first
// (MADV_HUGEPAGE, as sample_allocator.h's blocks), so that they come 2 MiB at a time: 16 MiB
// written into fresh pages took 24 ms in small pages, 2 ms in huge ones. The contents are not
// touched; does nothing under kMinFaultInBytes, or where the kernel lacks the advice.
void fault_in_pages(void* data, size_t bytes);
inline constexpr size_t kMinFaultInBytes = size_t{256} << 10;

class PagePopulator {
 public:
  // Buffers under this in all are left to the caller: a thread costs more than their faults.
  static constexpr size_t kMinBytes = size_t{8} << 20;

  explicit PagePopulator(const std::vector<std::span<float>>& buffers);
  ~PagePopulator();
  PagePopulator(const PagePopulator&) = delete;
  PagePopulator& operator=(const PagePopulator&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace blendtile
