// Faults a buffer's pages in on a thread of its own (madvise's MADV_POPULATE_WRITE), front to
// back, while the caller fills it from the front: the kernel's clearing of fresh pages (at 4096²,
// the 64 MiB plane a decode writes) leaves the caller's thread for a core the decode leaves idle.
// The contents are not touched: a page the caller reaches first, it faults in itself, as it
// would have. Where the kernel has no MADV_POPULATE_WRITE (Linux before 5.14) or no thread is to
// be had, it does nothing. The thread counts against the thread budget (parallel.h).
#pragma once

#include <atomic>
#include <cstddef>
#include <thread>

namespace blendtile {

class PagePopulator {
 public:
  // Buffers under this are left to the caller: a thread costs more than their faults.
  static constexpr size_t kMinBytes = size_t{8} << 20;

  PagePopulator(void* begin, size_t bytes);
  ~PagePopulator();  // stops where it is and joins
  PagePopulator(const PagePopulator&) = delete;
  PagePopulator& operator=(const PagePopulator&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace blendtile
