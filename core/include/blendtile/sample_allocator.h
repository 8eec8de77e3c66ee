// SampleAllocator: the allocator of Plane's and Image's samples, and Samples<T>, a vector with it.
//
// Rules:
// - Value-initialization is default-initialization: `Samples<float>(n)` leaves its floats
//   unwritten. Plane::uninitialized and Image::uninitialized use that, for buffers whose every
//   element is written before it is read; every other constructor fills.
// - A block of kHugeBlockBytes or more is aligned to 2 MiB and advised as transparent huge pages
//   (madvise MADV_HUGEPAGE; where the kernel has none, nothing changes), so it is faulted in
//   2 MiB at a time, not 4 KiB: a 4096² plane is 64 MiB, and its 16,384 page faults and their
//   zeroing were a third of a 4096² tile's time (docs/design.md §2.12). Smaller blocks come from
//   operator new as before.
// - Allocation failure throws std::bad_alloc, as std::allocator's does.
#pragma once

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace blendtile {
namespace detail {

inline constexpr size_t kHugeBlockBytes = size_t{4} << 20;

void* allocate_samples(size_t bytes);
void free_samples(void* block, size_t bytes) noexcept;

}  // namespace detail

template <class T>
class SampleAllocator {
 public:
  using value_type = T;

  SampleAllocator() = default;
  template <class U>
  SampleAllocator(const SampleAllocator<U>&) noexcept {}

  T* allocate(size_t n) {
    if (n > static_cast<size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(detail::allocate_samples(n * sizeof(T)));
  }
  void deallocate(T* p, size_t n) noexcept { detail::free_samples(p, n * sizeof(T)); }

  // `construct(p)` without arguments default-initializes: no zero-fill of new samples.
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <class U>
  bool operator==(const SampleAllocator<U>&) const noexcept {
    return true;
  }
};

template <class T>
using Samples = std::vector<T, SampleAllocator<T>>;

}  // namespace blendtile
