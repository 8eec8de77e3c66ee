// Integer hashing for everything that must be random-looking yet reproducible: Perlin gradients,
// variant seeds, crop offsets and map arrangements (docs/design.md §2.7). The values are part of
// the output format: changing them changes every tile. Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <initializer_list>

namespace blendtile {

// The splitmix64 finalizer: a bijection of 64-bit integers with good avalanche.
inline uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A hash of a short sequence of integers; order matters.
inline uint64_t hash_values(std::initializer_list<uint64_t> values) {
  uint64_t h = 0x6a09e667f3bcc908ULL;
  for (uint64_t v : values) h = mix64(h ^ v);
  return h;
}

}  // namespace blendtile
