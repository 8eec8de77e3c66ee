// How a float sample in [0, 1] is stored in 8 or 16 bits: the nearest step; below 0 (and NaN) is
// 0, above 1 the largest. The rule of the PNG writers' samples, and of rows made straight in
// bytes (ShadeRows::rows_u8), so that both give the same bytes. Thread-safe.
#pragma once

#include <cstdint>

namespace blendtile {

inline uint8_t quantize_u8(float x) {
  return x > 0.0f ? (x < 1.0f ? static_cast<uint8_t>(x * 255.0f + 0.5f) : 255) : 0;
}
inline uint16_t quantize_u16(float x) {
  return x > 0.0f ? (x < 1.0f ? static_cast<uint16_t>(x * 65535.0f + 0.5f) : 65535) : 0;
}

}  // namespace blendtile
