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
  void* block = std::aligned_alloc(kHugePage, huge_block_size(bytes));
  if (block == nullptr) throw std::bad_alloc();
  // Advice only: without transparent huge pages the block is an ordinary one. Only the huge
  // pages the samples fill whole are advised, so the block's resident memory never exceeds
  // its samples by more than a small page (the memory ceiling counts samples, docs §4.2).
  madvise(block, bytes / kHugePage * kHugePage, MADV_HUGEPAGE);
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
