#include "blendtile/sample_allocator.h"

#include <sys/mman.h>

#include <cstdlib>

namespace blendtile::detail {
namespace {

constexpr size_t kHugePage = size_t{2} << 20;

size_t huge_block_size(size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }

}  // namespace

void* allocate_samples(size_t bytes) {
  if (bytes < kHugeBlockBytes) return ::operator new(bytes);
  const size_t size = huge_block_size(bytes);
  void* block = std::aligned_alloc(kHugePage, size);
  if (block == nullptr) throw std::bad_alloc();
  // Advice only: without transparent huge pages the block is an ordinary one.
  madvise(block, size, MADV_HUGEPAGE);
  return block;
}

void free_samples(void* block, size_t bytes) noexcept {
  if (bytes < kHugeBlockBytes) {
    ::operator delete(block);
    return;
  }
  std::free(block);
}

}  // namespace blendtile::detail
