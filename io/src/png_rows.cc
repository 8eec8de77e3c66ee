#include "png_rows.h"

#include <zlib.h>

#include <algorithm>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "blendtile/parallel.h"
#include "joined_worker.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace blendtile {
namespace {

// libpng's sizes, which decide when it wants the next chunk and so which CRCs it checks: IDAT
// data goes to zlib 8 KiB at a time (PNG_IDAT_READ_SIZE), and the stream past the last row is
// inflated 1 KiB at a time (PNG_INFLATE_BUF_SIZE).
constexpr size_t kPieceBytes = 8192;
constexpr size_t kCheckBytes = 1024;
// A chunk longer than this is refused by libpng's reader (PNG_USER_CHUNK_MALLOC_MAX) unless it
// is an IDAT within the image's own bound (png_check_chunk_length).
constexpr uint64_t kChunkLimit = 8000000;

uint32_t be32(const unsigned char* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | p[3];
}

bool is_letter(unsigned char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

// The longest IDAT libpng reads for this image: its rows plus zlib's worst overhead.
uint64_t idat_limit(const PngRowLayout& l) {
  const uint64_t row_factor = uint64_t(l.width) * l.channels * (l.bits / 8) + 1;
  uint64_t limit = 0x7fffffff;
  if (uint64_t(l.height) <= 0xffffffffu / row_factor) limit = l.height * row_factor;
  limit += 6 + 5 * (limit / std::min<uint64_t>(row_factor, 32566) + 1);
  return std::max(kChunkLimit, std::min<uint64_t>(limit, 0x7fffffff));
}

// The IDAT chunks as libpng's sequential reader takes them: 8 KiB pieces, and a chunk's CRC
// checked when its data is used up and more is wanted, or when the stream is finished.
class IdatStream {
 public:
  IdatStream(std::span<const unsigned char> bytes, size_t idat_at, uint64_t limit)
      : bytes_(bytes), at_(idat_at), length_(be32(&bytes[idat_at - 8])), limit_(limit) {}

  // Gives `z` the next piece (it has none left); false with error() set.
  bool refill(z_stream& z) {
    while (fed_ == length_) {
      if (!check_crc()) return false;
      const size_t header = at_ + length_ + 4;
      if (bytes_.size() - header < 8) return fail("the file is truncated");
      const uint32_t length = be32(&bytes_[header]);
      const unsigned char* type = &bytes_[header + 4];
      if (length > 0x7fffffffu) return fail("PNG unsigned integer out of range");
      if (!std::all_of(type, type + 4, is_letter)) return fail("invalid chunk type");
      if (std::memcmp(type, "IDAT", 4) != 0) return fail("Not enough image data");
      if (length > limit_) return fail("IDAT: chunk data is too large");
      if (bytes_.size() - header - 8 < uint64_t{length} + 4) return fail("the file is truncated");
      at_ = header + 8;
      length_ = length;
      fed_ = 0;
    }
    const size_t n = std::min<size_t>(kPieceBytes, length_ - fed_);
    z.next_in = const_cast<unsigned char*>(&bytes_[at_ + fed_]);
    z.avail_in = static_cast<uInt>(n);
    fed_ += n;
    return true;
  }

  // The end of the stream: the current chunk's CRC, whatever of its data zlib left.
  bool finish() { return check_crc(); }

  bool fail(const char* message) {
    error_ = message;
    return false;
  }
  const std::string& error() const { return error_; }

 private:
  bool check_crc() {
    const unsigned char* typed = &bytes_[at_ - 4];
    const uLong crc = crc32(0, typed, static_cast<uInt>(length_ + 4));
    return crc == be32(typed + 4 + length_) || fail("IDAT: CRC error");
  }

  std::span<const unsigned char> bytes_;
  size_t at_;       // the current chunk's data
  size_t length_;   // its length
  size_t fed_ = 0;  // its bytes given to zlib
  uint64_t limit_;  // the longest IDAT allowed
  std::string error_;
};

// A ring block: `rows` whole inflated rows (filter type first), then, if the stream failed
// there, why.
struct Block {
  std::vector<unsigned char> data;
  int first_row = 0;
  int rows = 0;
  std::string error;
};

class Inflater {
 public:
  Inflater(std::span<const unsigned char> bytes, size_t idat_at, const PngRowLayout& l)
      : stream_(bytes, idat_at, idat_limit(l)) {
    started_ = inflateInit2(&z_, 0) == Z_OK;  // 0: the window the stream's header gives
    // The checksum is always summed (zlib's default): a stream that ends exactly at a crop's
    // last row reaches its Adler-32 there, and libpng refuses that row when it is wrong.
  }
  ~Inflater() {
    if (started_) inflateEnd(&z_);
  }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;
  bool started() const { return started_; }

  // Inflates `rows` rows of `stride` bytes into `block`; `last` for the image's last row, after
  // which libpng reads the stream to its end.
  void fill(Block& block, int first_row, int rows, size_t stride, bool last) {
    block.first_row = first_row;
    block.rows = 0;
    block.error.clear();
    bool ok = true;
    for (int r = 0; ok && r < rows; ++r) {
      ok = inflate_row(block.data.data() + r * stride, stride);
      block.rows += ok;
    }
    if (ok && last && !finish()) {
      ok = false;
      --block.rows;  // libpng fails inside the last row's read, so that row is not handed over
    }
    if (!ok) block.error = stream_.error();
  }

 private:
  // One row per call, as png_read_row asks zlib for it: where zlib looks ahead past a row's end,
  // and so which row a damage fails, and which chunks are read, follow from that.
  bool inflate_row(unsigned char* out, size_t stride) {
    z_.next_out = out;
    size_t left = stride;
    while (left > 0) {
      if (z_.avail_in == 0 && !stream_.refill(z_)) return false;
      z_.avail_out = static_cast<uInt>(left);
      const int ret = inflate(&z_, Z_NO_FLUSH);
      left = z_.avail_out;
      if (ret == Z_STREAM_END) {
        ended_ = true;
        return left == 0 || stream_.fail("Not enough image data");
      }
      if (ret != Z_OK) return stream_.fail(z_message());
    }
    return true;
  }

  // After the last row libpng inflates on until the stream ends, taking its zlib errors as
  // warnings but not its chunks' (png_read_finish_IDAT).
  bool finish() {
    if (!ended_) {
      unsigned char scratch[kCheckBytes];
      size_t extra = 0;
      do {
        if (z_.avail_in == 0 && !stream_.refill(z_)) return false;
        z_.next_out = scratch;
        z_.avail_out = kCheckBytes;
        const int ret = inflate(&z_, Z_NO_FLUSH);
        extra += kCheckBytes - z_.avail_out;
        if (ret != Z_OK) break;  // the end, or a damage libpng only warns of
      } while (extra > 0);
    }
    return stream_.finish();
  }

  const char* z_message() {
    message_ = std::string("IDAT: ") + (z_.msg != nullptr ? z_.msg : "zlib error");
    return message_.c_str();
  }

  IdatStream stream_;
  z_stream z_{};
  bool started_ = false;
  bool ended_ = false;
  std::string message_;
};

// One row's samples in the window's columns as floats, as png_codec.cc's load_png_samples
// gives them (16 bits: big-endian here, host order there; the same values).
void convert_row(const unsigned char* row, const PngRowLayout& l, const RowWindow& w, float* out) {
  const size_t first = static_cast<size_t>(w.x0) * l.channels;
  const size_t n = static_cast<size_t>(w.x1 - w.x0) * l.channels;
  if (l.bits == 8) {
    const unsigned char* s = row + first;
    for (size_t i = 0; i < n; ++i) out[i] = s[i] * (1.0f / 255.0f);
    return;
  }
  const unsigned char* s = row + 2 * first;
  for (size_t i = 0; i < n; ++i) {
    out[i] = static_cast<uint16_t>(s[2 * i] << 8 | s[2 * i + 1]) * (1.0f / 65535.0f);
  }
}

// Unfilters blocks in order and hands the window's rows over; keeps the row above.
class RowSink {
 public:
  RowSink(const PngRowLayout& l, const RowWindow& w, const RowRequest& request)
      : layout_(l),
        window_(w),
        request_(request),
        row_bytes_(static_cast<size_t>(l.width) * l.channels * (l.bits / 8)),
        pixel_bytes_(l.channels * (l.bits / 8)),
        above_(row_bytes_, 0),
        floats_(static_cast<size_t>(w.x1 - w.x0) * l.channels) {}

  // False with error() set when a row has a bad filter type or the block ends in a failure.
  bool take(Block& block) {
    const size_t stride = row_bytes_ + 1;
    const unsigned char* previous = above_.data();
    for (int r = 0; r < block.rows; ++r) {
      unsigned char* row = block.data.data() + r * stride;
      if (!unfilter_row(row[0], row + 1, previous, row_bytes_, pixel_bytes_)) {
        error_ = "bad adaptive filter value";
        return false;
      }
      const int y = block.first_row + r;
      if (y >= window_.y0) {
        convert_row(row + 1, layout_, window_, floats_.data());
        request_.row(y, floats_.data());
      }
      previous = row + 1;
    }
    if (block.rows > 0) std::memcpy(above_.data(), previous, row_bytes_);
    error_ = block.error;
    return error_.empty();
  }
  const std::string& error() const { return error_; }

 private:
  const PngRowLayout& layout_;
  const RowWindow& window_;
  const RowRequest& request_;
  size_t row_bytes_;
  int pixel_bytes_;
  std::vector<unsigned char> above_;
  std::vector<float> floats_;
  std::string error_;
};

// The blocks' hand-over between the inflating thread and the caller.
struct Ring {
  std::mutex mutex;
  std::condition_variable changed;
  int filled = 0;    // blocks inflated
  int released = 0;  // blocks the caller is done with
  bool abandoned = false;
};

#if defined(__SSE2__)
// Paeth for 3 or 4 bytes a pixel, a pixel at a time in 16-bit lanes, branch-free. libpng takes
// a unless pb < pa or pc < pa, and then c if pc < pb, else b; the sums with the row's byte are
// made before the choice, so the chain from one pixel to the next is as short as it can be.
template <int kPixelBytes>
void unfilter_paeth_sse2(unsigned char* row, const unsigned char* previous, size_t row_bytes) {
  const __m128i zero = _mm_setzero_si128();
  // Four bytes are read where four are there (a fourth lane the stores leave out), fewer only
  // at the row's end: a narrower load through memory would wait on its stores every pixel.
  auto load = [&](const unsigned char* p, size_t x) {
    uint32_t v = 0;
    if (x + 4 <= row_bytes) {
      std::memcpy(&v, p + x, 4);
    } else {
      std::memcpy(&v, p + x, kPixelBytes);
    }
    return _mm_unpacklo_epi8(_mm_cvtsi32_si128(static_cast<int>(v)), zero);
  };
  auto abs16 = [&](__m128i x) { return _mm_max_epi16(x, _mm_sub_epi16(zero, x)); };
  auto select = [](__m128i mask, __m128i yes, __m128i no) {
    return _mm_or_si128(_mm_and_si128(mask, yes), _mm_andnot_si128(mask, no));
  };
  const __m128i low_byte = _mm_set1_epi16(0xff);
  __m128i a = zero, c = zero;
  for (size_t x = 0; x < row_bytes; x += kPixelBytes) {
    const __m128i b = load(previous, x), d = load(row, x);
    const __m128i b_minus_c = _mm_sub_epi16(b, c), a_minus_c = _mm_sub_epi16(a, c);
    const __m128i pa = abs16(b_minus_c), pb = abs16(a_minus_c);
    const __m128i pc = abs16(_mm_add_epi16(b_minus_c, a_minus_c));
    const __m128i with_a = _mm_and_si128(_mm_add_epi16(a, d), low_byte);
    const __m128i with_b = _mm_and_si128(_mm_add_epi16(b, d), low_byte);
    const __m128i with_c = _mm_and_si128(_mm_add_epi16(c, d), low_byte);
    const __m128i not_a = _mm_or_si128(_mm_cmpgt_epi16(pa, pb), _mm_cmpgt_epi16(pa, pc));
    const __m128i b_or_c = select(_mm_cmpgt_epi16(pb, pc), with_c, with_b);
    a = select(not_a, b_or_c, with_a);
    c = b;
    const uint32_t out = static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_packus_epi16(a, a)));
    std::memcpy(row + x, &out, kPixelBytes);
  }
}
#endif

void unfilter_paeth(unsigned char* row, const unsigned char* previous, size_t row_bytes,
                    int pixel_bytes) {
  for (size_t i = 0; i < row_bytes; ++i) {
    const int b = previous[i];
    int a = 0, c = 0;
    if (i >= static_cast<size_t>(pixel_bytes)) {
      a = row[i - pixel_bytes];
      c = previous[i - pixel_bytes];
    }
    const int p = b - c, q = a - c;
    const int pa = p < 0 ? -p : p, pb = q < 0 ? -q : q, pc = p + q < 0 ? -(p + q) : p + q;
    int predictor = a, least = pa;
    if (pb < least) least = pb, predictor = b;
    if (pc < least) predictor = c;
    row[i] = static_cast<unsigned char>(row[i] + predictor);
  }
}

}  // namespace

bool unfilter_row(int filter, unsigned char* row, const unsigned char* previous, size_t row_bytes,
                  int pixel_bytes) {
  const size_t bpp = static_cast<size_t>(pixel_bytes);
  switch (filter) {
    case 0:
      return true;
    case 1:
      for (size_t i = bpp; i < row_bytes; ++i)
        row[i] = static_cast<unsigned char>(row[i] + row[i - bpp]);
      return true;
    case 2:
      for (size_t i = 0; i < row_bytes; ++i)
        row[i] = static_cast<unsigned char>(row[i] + previous[i]);
      return true;
    case 3:
      for (size_t i = 0; i < std::min(bpp, row_bytes); ++i) {
        row[i] = static_cast<unsigned char>(row[i] + previous[i] / 2);
      }
      for (size_t i = bpp; i < row_bytes; ++i) {
        row[i] = static_cast<unsigned char>(row[i] + (previous[i] + row[i - bpp]) / 2);
      }
      return true;
    case 4:
#if defined(__SSE2__)
      if (pixel_bytes == 3) {
        unfilter_paeth_sse2<3>(row, previous, row_bytes);
        return true;
      }
      if (pixel_bytes == 4) {
        unfilter_paeth_sse2<4>(row, previous, row_bytes);
        return true;
      }
#endif
      unfilter_paeth(row, previous, row_bytes, pixel_bytes);
      return true;
    default:
      return false;
  }
}

Status png_read_plain_rows(std::span<const unsigned char> bytes, size_t idat_at,
                           const PngRowLayout& layout, const RowWindow& window,
                           const RowRequest& request, const PngRowOptions& options) {
  if (window.y1 <= 0) return Status::Ok();
  if (idat_at < 8 || idat_at > bytes.size() || std::memcmp(&bytes[idat_at - 4], "IDAT", 4) != 0 ||
      bytes.size() - idat_at < uint64_t{be32(&bytes[idat_at - 8])} + 4) {
    return Status::Internal("the png reader lost its place before the image data");
  }
  Inflater inflater(bytes, idat_at, layout);
  if (!inflater.started()) return Status::Internal("zlib could not start");
  const size_t stride = static_cast<size_t>(layout.width) * layout.channels * (layout.bits / 8) + 1;
  const int rows_per_block =
      static_cast<int>(std::clamp<size_t>(options.block_bytes / stride, 1, window.y1));
  const int block_count = (window.y1 + rows_per_block - 1) / rows_per_block;
  const int ring_size = std::clamp(options.blocks, 1, block_count);
  std::vector<Block> blocks(options.threaded ? ring_size : 1);
  for (Block& b : blocks) b.data.resize(rows_per_block * stride);
  auto fill = [&](int index, Block& block) {
    const int first = index * rows_per_block;
    const int rows = std::min(rows_per_block, window.y1 - first);
    inflater.fill(block, first, rows, stride, first + rows == layout.height);
  };

  RowSink sink(layout, window, request);
  bool ok = true;
  bool threaded = options.threaded && block_count > 1;
  if (threaded) {
    Ring ring;
    std::thread inflating;
    try {
      inflating = std::thread([&] {
        // Counted against the thread budget, as every computing thread is (parallel.h).
        const ComputeSlot slot;
        for (int i = 0; i < block_count; ++i) {
          {
            std::unique_lock lock(ring.mutex);
            ring.changed.wait(lock,
                              [&] { return i - ring.released < ring_size || ring.abandoned; });
            if (ring.abandoned) return;
          }
          Block& block = blocks[i % ring_size];
          fill(i, block);
          {
            std::lock_guard lock(ring.mutex);
            ring.filled = i + 1;
          }
          ring.changed.notify_all();
          if (!block.error.empty()) return;
        }
      });
    } catch (const std::system_error&) {  // no thread to be had: the caller inflates too
      threaded = false;
    }
    const JoinedWorker joined(ring, inflating);  // however this scope is left
    for (int i = 0; threaded && ok && i < block_count; ++i) {
      {
        std::unique_lock lock(ring.mutex);
        ring.changed.wait(lock, [&] { return ring.filled > i; });
      }
      ok = sink.take(blocks[i % ring_size]);
      {
        std::lock_guard lock(ring.mutex);
        ring.released = i + 1;
        if (!ok) ring.abandoned = true;
      }
      ring.changed.notify_all();
    }
  }
  for (int i = 0; !threaded && ok && i < block_count; ++i) {
    fill(i, blocks[0]);
    ok = sink.take(blocks[0]);
  }
  if (!ok) {
    return Status::CorruptData("the png image is damaged or truncated: " + sink.error());
  }
  return Status::Ok();
}

}  // namespace blendtile
