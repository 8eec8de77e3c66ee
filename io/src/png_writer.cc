#include "png_writer.h"

#include <zlib.h>

#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "blendtile/parallel.h"
#include "joined_worker.h"
#include "png_bands.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace blendtile {
namespace {

// libpng's PNG_FILTER_* bits and PNG_FILTER_VALUE_* types.
constexpr unsigned kNone = 0x08, kSub = 0x10, kUp = 0x20, kAvg = 0x40, kPaeth = 0x80;
constexpr unsigned kAllFilters = kNone | kSub | kUp | kAvg | kPaeth;
constexpr size_t kChunkData = 8192;  // libpng's PNG_ZBUF_SIZE: every IDAT but the last is this long

// The "minimum sum of absolute differences" heuristic's cost of one filtered byte.
inline unsigned cost(uint8_t v) { return v < 128 ? v : 256 - v; }

// Filters row (type 1–4) into out. Paeth is the map writers' (png_bands.h); Sub, Up and Avg
// take the plain formula for the first pixel, whose left neighbour is 0, and for tails, SSE2
// over 16 bytes at a time elsewhere: every byte depends on the unfiltered row alone.
void apply_filter(int type, const uint8_t* row, const uint8_t* above, size_t n, size_t bpp,
                  uint8_t* out) {
  if (type == 4) return paeth_filter(row, above, 0, n, bpp, out);
  auto plain = [&](size_t i) {
    const int left = i < bpp ? 0 : row[i - bpp];
    const int up = above[i];
    const int predicted = type == 1 ? left : type == 2 ? up : (left + up) / 2;
    out[i] = static_cast<uint8_t>(row[i] - predicted);
  };
  size_t i = 0;
  for (; i < std::min(n, bpp); ++i) plain(i);
#if defined(__SSE2__)
  auto load = [](const uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  auto store = [](uint8_t* p, __m128i v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); };
  const __m128i one = _mm_set1_epi8(1);
  for (; i + 16 <= n; i += 16) {
    const __m128i x = load(row + i);
    __m128i predicted;
    if (type == 1) {
      predicted = load(row + i - bpp);
    } else if (type == 2) {
      predicted = load(above + i);
    } else {  // the floor of the mean: _mm_avg_epu8 rounds up, where the sum is odd
      const __m128i left = load(row + i - bpp), up = load(above + i);
      predicted = _mm_sub_epi8(_mm_avg_epu8(left, up), _mm_and_si128(_mm_xor_si128(left, up), one));
    }
    store(out + i, _mm_sub_epi8(x, predicted));
  }
#endif
  for (; i < n; ++i) plain(i);
}

// The heuristic's cost of n filtered bytes: min(v, 256 − v) is the byte's |signed value|.
size_t cost_of(const uint8_t* bytes, size_t n) {
  size_t sum = 0, i = 0;
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  __m128i total = zero;
  for (; i + 16 <= n; i += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(bytes + i));
    total = _mm_add_epi64(total, _mm_sad_epu8(_mm_min_epu8(v, _mm_sub_epi8(zero, v)), zero));
  }
  sum = static_cast<size_t>(_mm_cvtsi128_si64(total)) +
        static_cast<size_t>(_mm_cvtsi128_si64(_mm_unpackhi_epi64(total, total)));
#endif
  for (; i < n; ++i) sum += cost(bytes[i]);
  return sum;
}

// libpng's optimize_cmf: the zlib header of a small image's first IDAT names the least window
// that holds the image.
void optimize_cmf(unsigned char* data, size_t image_size) {
  if (image_size > 16384) return;
  unsigned cmf = data[0];
  if ((cmf & 0x0f) != 8 || (cmf & 0xf0) > 0x70) return;
  unsigned cinfo = cmf >> 4;
  size_t half_window = size_t{1} << (cinfo + 7);
  if (image_size > half_window) return;
  do {
    half_window >>= 1;
    --cinfo;
  } while (cinfo > 0 && image_size <= half_window);
  cmf = (cmf & 0x0f) | (cinfo << 4);
  data[0] = static_cast<unsigned char>(cmf);
  unsigned flags = data[1] & 0xe0;
  flags += 0x1f - ((cmf << 8) + flags) % 0x1f;
  data[1] = static_cast<unsigned char>(flags);
}

// The IDAT half of libpng's writer (png_deflate_claim, png_compress_IDAT): the same zlib stream
// settings, the same deflate calls, one per row, into the same 8 KiB buffer, cut into the same
// chunks, appended to `chunks`.
class IdatDeflater {
 public:
  IdatDeflater(const EncodeOptions& o, size_t image_size) : image_size_(image_size) {
    int window_bits = 15;
    if (image_size <= 16384) {
      unsigned half_window = 1U << (window_bits - 1);
      while (image_size + 262 <= half_window) {
        half_window >>= 1;
        --window_bits;
      }
    }
    const int strategy = o.compression <= 6 ? Z_RLE : Z_FILTERED;  // as png_codec.cc sets it
    started_ = deflateInit2(&z_, o.compression, Z_DEFLATED, window_bits, 8, strategy) == Z_OK;
    z_.next_out = buffer_;
    z_.avail_out = kChunkData;
  }
  ~IdatDeflater() {
    if (started_) deflateEnd(&z_);
  }
  IdatDeflater(const IdatDeflater&) = delete;
  IdatDeflater& operator=(const IdatDeflater&) = delete;

  bool started() const { return started_; }
  const std::string& error() const { return error_; }

  // One row's filtered bytes (Z_NO_FLUSH), or the end of the stream (no bytes, Z_FINISH).
  bool add(const unsigned char* bytes, size_t size, bool finish, Bytes& chunks) {
    z_.next_in = const_cast<unsigned char*>(bytes);
    z_.avail_in = static_cast<uInt>(size);
    const int flush = finish ? Z_FINISH : Z_NO_FLUSH;
    while (true) {
      const int ret = deflate(&z_, flush);
      if (z_.avail_out == 0) {
        emit(kChunkData, chunks);
        z_.next_out = buffer_;
        z_.avail_out = kChunkData;
        if (ret == Z_OK && finish) continue;
      }
      if (ret == Z_OK) {
        if (z_.avail_in == 0 && !finish) return true;
        if (finish) return fail("zlib returned before the end of the stream");
        continue;
      }
      if (ret == Z_STREAM_END && finish) {
        const size_t size_left = kChunkData - z_.avail_out;
        if (size_left > 0) emit(size_left, chunks);
        return true;
      }
      return fail(z_.msg != nullptr ? z_.msg : "zlib failed");
    }
  }

 private:
  void emit(size_t size, Bytes& chunks) {
    if (first_) optimize_cmf(buffer_, image_size_);
    first_ = false;
    // On the deflating thread, into `chunks`: the caller's thread hands them to the sink.
    // (append_to's sink cannot fail.)
    (void)write_png_chunk(append_to(chunks), "IDAT", {buffer_, size});
  }
  bool fail(const char* why) {
    error_ = why;
    return false;
  }

  z_stream z_{};
  bool started_ = false;
  bool first_ = true;
  size_t image_size_;
  std::string error_;
  unsigned char buffer_[kChunkData];
};

// Filtered rows, as many as fit a block, and how many of them are in use.
struct Block {
  std::vector<unsigned char> data;
  int rows = 0;
};

struct Ring {
  std::mutex mutex;
  std::condition_variable changed;
  int filled = 0;    // blocks the caller has filtered
  int deflated = 0;  // blocks the deflating thread is done with
  bool abandoned = false;
  bool failed = false;  // the deflater's error, in its error(), or error
  std::string error;
  Bytes pending;  // chunks made, not yet given to the sink
};

}  // namespace

unsigned libpng_default_filters(int width, int height) {
  unsigned filters = kAllFilters;
  if (height == 1) filters &= ~(kUp | kAvg | kPaeth);
  if (width == 1) filters &= ~(kSub | kAvg | kPaeth);
  return filters == 0 ? kNone : filters;
}

void libpng_filter_row(const uint8_t* row, const uint8_t* above, size_t n, int bpp,
                       unsigned filters, uint8_t* trial, uint8_t* out) {
  // libpng stops summing a candidate once it is worse than the best so far, and takes a later
  // filter only when it is strictly better: the first of the least full sums, as here.
  out[0] = 0;
  std::memcpy(out + 1, row, n);
  if (filters == kNone) return;
  size_t best = SIZE_MAX - 256;
  if ((filters & kNone) != 0) best = cost_of(row, n);
  for (int type = 1; type <= 4; ++type) {
    if ((filters & (kSub << (type - 1))) == 0) continue;
    apply_filter(type, row, above, n, static_cast<size_t>(bpp), trial);
    const size_t sum = cost_of(trial, n);
    if (sum < best || filters == (kSub << (type - 1))) {
      best = sum;
      out[0] = static_cast<uint8_t>(type);
      std::memcpy(out + 1, trial, n);
    }
  }
}

Status png_encode_pipelined(int width, int height, int channels, const RowSource& rows,
                            const EncodeOptions& o, const ByteSink& sink,
                            const PngWriterOptions& writer) {
  // What libpng refuses, it refuses in its own words: those go the plain way.
  if (width <= 0 || height <= 0 || width > 1000000 || height > 1000000 || channels < 1 ||
      channels > 4 || (o.bits != 8 && o.bits != 16)) {
    return png_encode(width, height, channels, rows, o, sink);
  }
  const size_t samples = static_cast<size_t>(width) * channels;
  const size_t row_bytes = samples * (o.bits / 8);
  const size_t stride = row_bytes + 1;
  const int bpp = channels * (o.bits / 8);
  const size_t image_size =
      row_bytes < 32768 && height < 32768 ? stride * height : size_t{0xffffffff};
  const unsigned filters = libpng_default_filters(width, height);

  IdatDeflater deflater(o, image_size);
  if (!deflater.started()) return Status::Internal("zlib could not start");

  BLENDTILE_RETURN_IF_ERROR(write_png_head(sink, width, height, o.bits, channels));

  const int rows_per_block =
      static_cast<int>(std::clamp<size_t>(writer.block_bytes / stride, 1, height));
  const int block_count = (height + rows_per_block - 1) / rows_per_block;
  const int ring_size = std::clamp(writer.blocks, 1, block_count);
  bool threaded = writer.threaded && thread_count() != 1 && block_count > 1 &&
                  stride * height >= writer.min_threaded_bytes;
  std::vector<Block> blocks(threaded ? ring_size : 1);
  for (Block& b : blocks) b.data.resize(static_cast<size_t>(rows_per_block) * stride);

  std::vector<float> floats(samples);
  std::vector<uint8_t> current(row_bytes), above(row_bytes, 0), trial(row_bytes);
  int next_row = 0;
  auto filter_block = [&](Block& block) {
    block.rows = std::min(rows_per_block, height - next_row);
    for (int r = 0; r < block.rows; ++r, ++next_row) {
      rows(next_row, floats.data());
      store_png_samples(floats.data(), samples, o.bits, current.data());
      libpng_filter_row(current.data(), above.data(), row_bytes, bpp, filters, trial.data(),
                        block.data.data() + static_cast<size_t>(r) * stride);
      std::swap(current, above);
    }
  };
  auto deflate_block = [&](const Block& block, bool last, Bytes& chunks) {
    for (int r = 0; r < block.rows; ++r) {
      if (!deflater.add(block.data.data() + static_cast<size_t>(r) * stride, stride, false,
                        chunks)) {
        return false;
      }
    }
    return !last || deflater.add(nullptr, 0, true, chunks);
  };

  Ring ring;
  Status sink_status;
  // Hands what the deflater has made to the sink, from the calling thread.
  auto drain = [&] {
    Bytes ready;
    {
      std::lock_guard lock(ring.mutex);
      ready.swap(ring.pending);
    }
    if (sink_status.ok() && !ready.empty()) sink_status = sink(ready);
    return sink_status.ok();
  };

  // The deflating thread's work: each block as the caller hands it over.
  auto deflate_blocks = [&] {
    const ComputeSlot slot;  // counted against the thread budget (parallel.h)
    Bytes chunks;
    for (int i = 0; i < block_count; ++i) {
      {
        std::unique_lock lock(ring.mutex);
        ring.changed.wait(lock, [&] { return ring.filled > i || ring.abandoned; });
        if (ring.abandoned) return;
      }
      const bool ok = deflate_block(blocks[i % ring_size], i + 1 == block_count, chunks);
      {
        std::lock_guard lock(ring.mutex);
        ring.deflated = i + 1;
        ring.failed = !ok;
        ring.pending.insert(ring.pending.end(), chunks.begin(), chunks.end());
      }
      chunks.clear();
      ring.changed.notify_all();
      if (!ok) return;
    }
  };

  if (threaded) {
    std::thread deflating;
    try {
      deflating = std::thread([&] {
        try {
          deflate_blocks();
        } catch (...) {  // out of memory for a chunk: the write fails, the process goes on
          {
            std::lock_guard lock(ring.mutex);
            ring.failed = true;
            ring.error = "out of memory";
          }
          ring.changed.notify_all();
        }
      });
    } catch (const std::system_error&) {  // no thread to be had: the caller deflates too
      threaded = false;
    }
    const JoinedWorker joined(ring, deflating);  // however this scope is left
    bool stopped = false;
    for (int i = 0; threaded && !stopped && i < block_count; ++i) {
      {
        std::unique_lock lock(ring.mutex);
        ring.changed.wait(lock, [&] { return i - ring.deflated < ring_size || ring.failed; });
        stopped = ring.failed;
      }
      if (stopped) break;
      filter_block(blocks[i % ring_size]);
      {
        std::lock_guard lock(ring.mutex);
        ring.filled = i + 1;
      }
      ring.changed.notify_all();
      if (!drain()) {
        stopped = true;
        std::lock_guard lock(ring.mutex);
        ring.abandoned = true;
      }
    }
    if (threaded && !stopped) {
      std::unique_lock lock(ring.mutex);
      ring.changed.wait(lock, [&] { return ring.deflated == block_count || ring.failed; });
    }
  }
  if (!threaded) {
    for (int i = 0; i < block_count && sink_status.ok() && !ring.failed; ++i) {
      filter_block(blocks[0]);
      Bytes chunks;
      ring.failed = !deflate_block(blocks[0], i + 1 == block_count, chunks);
      {
        std::lock_guard lock(ring.mutex);
        ring.pending.insert(ring.pending.end(), chunks.begin(), chunks.end());
      }
      drain();
    }
  }
  drain();
  if (!sink_status.ok()) return sink_status;
  if (ring.failed) {
    const std::string& why = ring.error.empty() ? deflater.error() : ring.error;
    return Status::IoError("cannot write the png image: " + why);
  }
  return write_png_chunk(sink, "IEND", {});
}

}  // namespace blendtile
