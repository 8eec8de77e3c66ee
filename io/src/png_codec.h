// PNG through libpng directly: the codec front's own path for PNG, so PNG work never loads the
// OpenImageIO module (oiio_backend.h). Decodes as OpenImageIO's PNG reader does: palettes and
// transparency expanded, gray under 8 bits widened to 8, samples scaled by the stored range, no
// gamma applied, alpha straight; a test holds the two readers to the same floats. Follows
// codec.h's rules (never throws; limits checked on the header). Thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "blendtile/codec.h"
#include "blendtile/quantize.h"
#include "blendtile/status.h"
#include "codec_internal.h"

namespace blendtile {

// Where encoded bytes go, in order. A failing sink ends the encode with its status.
using ByteSink = std::function<Status(std::span<const unsigned char>)>;

// A sink appending to `out`, which must outlive it.
ByteSink append_to(Bytes& out);
// What `write` sends to its sink, in one buffer of exactly its size: kept in pieces until `write`
// is done, then joined, so that no growing buffer is copied and paged in again each time it
// doubles; the large pieces and the buffer are faulted in a call each (fault_in_pages). The
// error `write` returns, if any.
Result<Bytes> collect_streamed(const std::function<Status(const ByteSink&)>& write);
// Creates (or truncates) `path` and streams into it what `write` sends to its sink.
Status write_streamed(const std::string& path, const std::function<Status(const ByteSink&)>& write);

// Writes samples[0, n) as PNG stores them: `bits` 8, one byte each, or 16, two bytes each,
// big-endian (quantize.h). The plain path, one sample at a time.
inline void store_png_samples_plain(const float* samples, size_t n, int bits, uint8_t* out) {
  if (bits == 8) {
    for (size_t i = 0; i < n; ++i) out[i] = quantize_u8(samples[i]);
    return;
  }
  for (size_t i = 0; i < n; ++i) {
    const uint16_t v = quantize_u16(samples[i]);
    out[2 * i] = static_cast<uint8_t>(v >> 8);
    out[2 * i + 1] = static_cast<uint8_t>(v & 0xff);
  }
}

// The same, eight samples at a time where SSE2 is there (every x86-64): the compiler does not
// vectorize the plain loop's clamps. The same operations in the same order, so the same bytes
// (png_codec_test compares the two over every kind of float).
void store_png_samples(const float* samples, size_t n, int bits, uint8_t* out);

Result<ImageHeader> png_read_header(std::span<const unsigned char> bytes);
Result<Image> png_decode(std::span<const unsigned char> bytes, const DecodeOptions& options);
// The same floats, row by row into `request` (codec_internal.h); rows below its window are not
// read at all.
Status png_decode_rows(std::span<const unsigned char> bytes, const DecodeOptions& options,
                       const RowRequest& request);

// Encodes rows (codec.h's RowSource) as a PNG of options.bits 8 or 16 at zlib level
// options.compression, with libpng's adaptive filters; levels 1–6 match runs only (Z_RLE).
Status png_encode(int width, int height, int channels, const RowSource& rows,
                  const EncodeOptions& options, const ByteSink& sink);

}  // namespace blendtile
