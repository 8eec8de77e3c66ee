// PNG written as libpng 1.6 writes it (png_codec.h's png_encode, the plain path), byte for byte,
// with the rows' filtering and their deflating on two threads: the caller makes each row
// (RowSource, quantize, libpng's filter choice), a second thread feeds the filtered rows to zlib
// exactly as libpng does and packs its output into IDAT chunks. The two halves of the work take
// about as long each, so a large image is encoded in a little over half the time.
//
// Rules:
// - The bytes are png_encode's for the same rows and options; png_writer_test holds them to it
//   over every layout, bit depth and zlib level, threaded and not.
// - The RowSource is called on the calling thread only, in row order; the sink too.
// - The deflating thread counts against the thread budget (parallel.h); with a budget of one, for
//   a small image, or without a thread to be had, the caller deflates too.
// - Never throws but what the RowSource or the sink throw; the deflating thread is joined first,
//   and what fails on it (out of memory) is an error returned, not a crash.
// - Thread-safe: calls share nothing.
#pragma once

#include <cstddef>
#include <cstdint>

#include "blendtile/codec.h"
#include "blendtile/status.h"
#include "png_codec.h"

namespace blendtile {

// libpng's choice of filter for one row (pngwutil.c, png_write_find_filter): of the filters
// allowed, the first whose filtered bytes have the least sum of |signed byte|. `row` and `above`
// (zeros for the first row) are `n` bytes of samples, `bpp` bytes a pixel; `filters` is a set of
// PNG_FILTER_* bits as libpng's do_filter. Writes the filter type and the n filtered bytes to out.
// `scratch` holds n bytes, for the candidates.
void libpng_filter_row(const uint8_t* row, const uint8_t* above, size_t n, int bpp,
                       unsigned filters, uint8_t* scratch, uint8_t* out);

// The filters libpng 1.6 tries by default for an image of 8 or 16 bits (all five but where a side
// is 1).
unsigned libpng_default_filters(int width, int height);

struct PngWriterOptions {
  bool threaded = true;  // deflate on a second thread (with a budget over one, 2 blocks or more)
  // Images of fewer filtered bytes stay on one thread: a thread costs more than it saves there.
  size_t min_threaded_bytes = size_t{1} << 20;
  size_t block_bytes = size_t{1} << 16;  // filtered rows handed over at once (at least one row)
  int blocks = 4;                        // blocks in flight between the threads
};

// As png_encode(width, height, channels, rows, options, sink), the same bytes.
Status png_encode_pipelined(int width, int height, int channels, const RowSource& rows,
                            const EncodeOptions& options, const ByteSink& sink,
                            const PngWriterOptions& writer = {});

}  // namespace blendtile
