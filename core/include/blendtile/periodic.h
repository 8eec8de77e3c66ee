// Periodic indexing: the one boundary rule of blendtile. Every index into a tile is taken modulo
// its size, so the tile is one period of an infinite plane and tiles with no seam by construction.
// Clamping or mirroring at an edge would be a bug. Pure functions; thread-safe.
#pragma once

#include <cstdint>

namespace blendtile {

// i mod n in [0, n), for any i (negative too). n > 0.
inline int periodic_index(int64_t i, int n) {
  int64_t r = i % n;
  return static_cast<int>(r < 0 ? r + n : r);
}

// floor(i / n) for n > 0: the index of the period that holds i.
inline int64_t period_of(int64_t i, int n) {
  int64_t q = i / n;
  return (i % n < 0) ? q - 1 : q;
}

}  // namespace blendtile
