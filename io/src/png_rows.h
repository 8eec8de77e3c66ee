// PNG rows without libpng's row reader, for the common case: not interlaced, 8 or 16 bits, gray,
// gray + alpha, RGB or RGBA, no tRNS. The IDAT stream is inflated on a second thread into a
// bounded ring of row blocks while the caller unfilters (SSE2 Paeth for 3 and 4 bytes a pixel)
// and converts; the floats are png_decode_rows' own, and damaged files are answered as libpng
// answers them (its chunk, CRC, zlib and filter checks, in its order). Thread-safe.
#pragma once

#include <cstddef>
#include <span>

#include "blendtile/status.h"
#include "codec_internal.h"

namespace blendtile {

struct PngRowLayout {
  int width = 0, height = 0;
  int channels = 1;  // 1 … 4
  int bits = 8;      // 8 or 16
};

struct PngRowOptions {
  size_t block_bytes = 256 << 10;  // inflated bytes a ring block holds, at least one row
  int blocks = 4;                  // ring blocks
  bool threaded = true;            // inflate on a second thread
};

// Hands rows [window.y0, window.y1) to request.row, reading no row past them. `idat_at` is the
// offset of the first IDAT chunk's data in `bytes`, whose chunks before it libpng has read and
// whose chunks all fit in it (check_container). Fails with kCorruptData as libpng would, after
// handing over the rows libpng would have handed over.
Status png_read_plain_rows(std::span<const unsigned char> bytes, size_t idat_at,
                           const PngRowLayout& layout, const RowWindow& window,
                           const RowRequest& request, const PngRowOptions& options = {});

// Undoes one row's filter in place, as libpng does: `row` holds `row_bytes` bytes after its
// filter type, `previous` the row above unfiltered (zeros above the first). False for a filter
// type over 4.
bool unfilter_row(int filter, unsigned char* row, const unsigned char* previous, size_t row_bytes,
                  int pixel_bytes);

}  // namespace blendtile
