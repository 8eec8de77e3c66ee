#include "png_bands.h"

#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#if defined(__SSE2__) && defined(__x86_64__)
#include <immintrin.h>
#endif

#include "blendtile/parallel.h"
#include "hinted_deflate.h"

namespace blendtile {
namespace {

constexpr size_t kChunkBytes = 64 << 10;  // filtered lines deflated together
constexpr size_t kIdatBytes = 256 << 10;  // IDAT chunks of about this size
constexpr int kMaxLevel = 9;
constexpr int kLastProbedLevel = 6;  // levels 7–9 search every chunk

// Each thread's coders, kept: a compressor costs up to a few MB to set up. The probe's level 1
// and one other level at a time, so that a thread holds two compressors whatever the levels
// asked for.
struct Coders {
  int level = 0;
  libdeflate_compressor* compressor_of_level = nullptr;
  libdeflate_compressor* probe_compressor = nullptr;
  libdeflate_decompressor* decompressor = nullptr;
  std::vector<unsigned char> compressed, decoded, probed;
  ~Coders() {
    libdeflate_free_compressor(compressor_of_level);
    libdeflate_free_compressor(probe_compressor);
    libdeflate_free_decompressor(decompressor);
  }
  libdeflate_compressor* compressor(int l) {
    if (compressor_of_level == nullptr || level != l) {
      libdeflate_free_compressor(compressor_of_level);
      compressor_of_level = libdeflate_alloc_compressor(l);
      level = l;
    }
    return compressor_of_level;
  }
};
thread_local Coders coders;

// Whether `stream` (a piece's deflate data with an ending appended) decodes to `piece` exactly,
// reading every byte: then the ending was read as written.
bool decodes_to(std::span<const unsigned char> stream, std::span<const uint8_t> piece) {
  if (coders.decompressor == nullptr) coders.decompressor = libdeflate_alloc_decompressor();
  if (coders.decompressor == nullptr) return false;
  coders.decoded.resize(piece.size() + 1);
  size_t in = 0, out = 0;
  const libdeflate_result r =
      libdeflate_deflate_decompress_ex(coders.decompressor, stream.data(), stream.size(),
                                       coders.decoded.data(), coders.decoded.size(), &in, &out);
  return r == LIBDEFLATE_SUCCESS && in == stream.size() && out == piece.size() &&
         std::equal(piece.begin(), piece.end(), coders.decoded.begin());
}

// The calling thread's probe compressor, made if it has none: false if it cannot be.
bool probe_ready() {
  if (coders.probe_compressor == nullptr) {
    coders.probe_compressor = libdeflate_alloc_compressor(1);
  }
  return coders.probe_compressor != nullptr;
}

// Whether this thread has the coders a chunk at `level` (2–9) takes, made if not: false when
// out of memory, where going on without them would give other bytes.
bool coders_ready(int level) {
  if (coders.compressor(level) == nullptr) return false;
  if (level <= kLastProbedLevel && !probe_ready()) return false;
  if (coders.decompressor == nullptr) coders.decompressor = libdeflate_alloc_decompressor();
  return coders.decompressor != nullptr;
}

Status out_of_memory() {
  return Status::Unavailable("out of memory for the PNG's compressors; try again later");
}

}  // namespace

void put_u32(std::vector<unsigned char>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<unsigned char>(v >> shift));
}

void append_stored_blocks(std::span<const uint8_t> data, bool last,
                          std::vector<unsigned char>& out) {
  size_t at = 0;
  do {
    const size_t n = std::min<size_t>(data.size() - at, 65535);
    const bool final = last && at + n == data.size();
    // BFINAL, BTYPE 00, then up to the byte boundary; LEN and its complement, little-endian.
    out.insert(out.end(),
               {static_cast<unsigned char>(final ? 1 : 0), static_cast<unsigned char>(n & 0xff),
                static_cast<unsigned char>(n >> 8), static_cast<unsigned char>(~n & 0xff),
                static_cast<unsigned char>((~n >> 8) & 0xff)});
    out.insert(out.end(), data.begin() + at, data.begin() + at + n);
    at += n;
  } while (at < data.size());
}

PieceEnding append_deflate_piece(std::span<const uint8_t> piece, int level, bool last,
                                 std::vector<unsigned char>& out) {
  libdeflate_compressor* c = coders.compressor(level);
  std::vector<unsigned char>& s = coders.compressed;
  size_t n = 0;
  if (c != nullptr) {
    s.resize(std::max(s.size(), libdeflate_deflate_compress_bound(c, piece.size()) + 8));
    n = libdeflate_deflate_compress(c, piece.data(), piece.size(), s.data(), s.size() - 8);
  }
  if (n == 0) {
    append_stored_blocks(piece, last, out);
    return PieceEnding::kStored;
  }
  if (last) {
    out.insert(out.end(), s.begin(), s.begin() + n);
    return PieceEnding::kFinal;
  }
  // One block, final: clear BFINAL, its first bit. The empty stored block after it (BFINAL 0,
  // BTYPE 00, the byte boundary, LEN 0, NLEN 0xffff) has its 3 header bits in the last byte's
  // zero padding when that has 3 or more, or in a zero byte of its own. An ending is decoded
  // with a final empty block (fixed code: 0x03 0x00) after it: with the wrong one the stored
  // block's LEN and NLEN do not match, and a stream of several blocks stops early. A last byte
  // with any of its top 3 bits set has under 3 of padding: that ending is tried first.
  s[0] &= 0xfe;
  static constexpr unsigned char kInPadding[] = {0x00, 0x00, 0xff, 0xff, 0x03, 0x00};
  static constexpr unsigned char kOwnByte[] = {0x00, 0x00, 0x00, 0xff, 0xff, 0x03, 0x00};
  using Ending = std::pair<std::span<const unsigned char>, PieceEnding>;
  Ending endings[] = {{kInPadding, PieceEnding::kHeaderInPadding},
                      {kOwnByte, PieceEnding::kHeaderByte}};
  if ((s[n - 1] & 0xe0) != 0) std::swap(endings[0], endings[1]);
  for (const auto& [ending, kind] : endings) {
    std::copy(ending.begin(), ending.end(), s.begin() + n);
    if (decodes_to(std::span(s).first(n + ending.size()), piece)) {
      out.insert(out.end(), s.begin(), s.begin() + n + ending.size() - 2);  // not the probe's block
      return kind;
    }
  }
  append_stored_blocks(piece, false, out);
  return PieceEnding::kStored;
}

bool probe_pays(std::span<const uint8_t> piece) {
  if (coders.probe_compressor == nullptr) return false;
  std::vector<unsigned char>& out = coders.probed;
  out.resize(std::max(out.size(),
                      libdeflate_deflate_compress_bound(coders.probe_compressor, piece.size())));
  const size_t probed = libdeflate_deflate_compress(coders.probe_compressor, piece.data(),
                                                    piece.size(), out.data(), out.size());
  std::vector<unsigned char> literal;
  deflate_literals(piece, true, literal);  // as the probe ends: a final block
  // By a margin: on bytes that do not compress, libdeflate's stored block beats a Huffman code
  // of them by up to 0.4 % (8197 bytes against 8230 of 8 KiB of noise), with no match found.
  return probed != 0 && probed + piece.size() / 128 < literal.size();
}

#if defined(__SSE2__) && defined(__x86_64__)
namespace {

__attribute__((target("avx2"), always_inline)) inline __m256i avx2_load(const uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
// x <= y in each unsigned 8-bit lane.
__attribute__((target("avx2"), always_inline)) inline __m256i avx2_at_most(__m256i x, __m256i y) {
  return _mm256_cmpeq_epi8(_mm256_min_epu8(x, y), x);
}

// paeth_filter's SSE2 steps in AVX2's 32 lanes, from byte i while 32 remain: the next byte.
__attribute__((target("avx2"))) size_t paeth_filter_avx2(const uint8_t* row, const uint8_t* above,
                                                         size_t i, size_t end, size_t pixel,
                                                         uint8_t* out) {
  for (; i + 32 <= end; i += 32) {
    const __m256i a = avx2_load(row + i - pixel), b = avx2_load(above + i);
    const __m256i c = avx2_load(above + i - pixel);
    const __m256i max_bc = _mm256_max_epu8(b, c), max_ac = _mm256_max_epu8(a, c);
    const __m256i pa = _mm256_sub_epi8(max_bc, _mm256_min_epu8(b, c));
    const __m256i pb = _mm256_sub_epi8(max_ac, _mm256_min_epu8(a, c));
    const __m256i same_side =
        _mm256_cmpeq_epi8(_mm256_cmpeq_epi8(max_bc, b), _mm256_cmpeq_epi8(max_ac, a));
    const __m256i pc =
        _mm256_blendv_epi8(_mm256_sub_epi8(_mm256_max_epu8(pa, pb), _mm256_min_epu8(pa, pb)),
                           _mm256_adds_epu8(pa, pb), same_side);
    const __m256i take_a = _mm256_and_si256(avx2_at_most(pa, pb), avx2_at_most(pa, pc));
    const __m256i predicted =
        _mm256_blendv_epi8(_mm256_blendv_epi8(c, b, avx2_at_most(pb, pc)), a, take_a);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i),
                        _mm256_sub_epi8(avx2_load(row + i), predicted));
  }
  return i;
}

// Static initializers may run before the compiler's own, which __builtin_cpu_supports reads.
const bool kHasAvx2 = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
}();

}  // namespace
#endif

void paeth_filter(const uint8_t* row, const uint8_t* above, size_t begin, size_t end, size_t pixel,
                  uint8_t* out) {
  // Left of the row and above the image are 0, where Paeth predicts the byte above (the row's
  // first pixel) or the byte to the left (the top row).
  if (above == nullptr) {
    for (size_t i = begin; i < end; ++i) {
      out[i] = static_cast<uint8_t>(row[i] - (i >= pixel ? row[i - pixel] : 0));
    }
    return;
  }
  size_t i = begin;
  for (; i < end && i < pixel; ++i) out[i] = static_cast<uint8_t>(row[i] - above[i]);
#if defined(__SSE2__) && defined(__x86_64__)
  if (kHasAvx2) i = paeth_filter_avx2(row, above, i, end, pixel, out);
  // Sixteen bytes at a time in 8-bit lanes: pa = |b − c| and pb = |a − c| as unsigned
  // differences, and pc = |(b − c) + (a − c)| their sum where a and b are on the same side of c,
  // else their difference. The sum saturates at 255, which no comparison with pa or pb (at most
  // 255) tells from the true one.
  auto load = [](const uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  auto select = [](__m128i mask, __m128i yes, __m128i no) {
    return _mm_or_si128(_mm_and_si128(mask, yes), _mm_andnot_si128(mask, no));
  };
  auto at_most = [](__m128i x, __m128i y) { return _mm_cmpeq_epi8(_mm_min_epu8(x, y), x); };
  for (; i + 16 <= end; i += 16) {
    const __m128i a = load(row + i - pixel), b = load(above + i), c = load(above + i - pixel);
    const __m128i max_bc = _mm_max_epu8(b, c), max_ac = _mm_max_epu8(a, c);
    const __m128i pa = _mm_sub_epi8(max_bc, _mm_min_epu8(b, c));
    const __m128i pb = _mm_sub_epi8(max_ac, _mm_min_epu8(a, c));
    const __m128i same_side = _mm_cmpeq_epi8(_mm_cmpeq_epi8(max_bc, b), _mm_cmpeq_epi8(max_ac, a));
    const __m128i pc = select(same_side, _mm_adds_epu8(pa, pb),
                              _mm_sub_epi8(_mm_max_epu8(pa, pb), _mm_min_epu8(pa, pb)));
    const __m128i take_a = _mm_and_si128(at_most(pa, pb), at_most(pa, pc));
    const __m128i predicted = select(take_a, a, select(at_most(pb, pc), b, c));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), _mm_sub_epi8(load(row + i), predicted));
  }
#endif
  // The plain path, and the fast one's last bytes: the predictor with its three distances written
  // out, as PNG's specification has it.
  for (; i < end; ++i) {
    const int16_t a = row[i - pixel], b = above[i], c = above[i - pixel];
    const int16_t pa = static_cast<int16_t>(b > c ? b - c : c - b);
    const int16_t pb = static_cast<int16_t>(a > c ? a - c : c - a);
    const int16_t sum = static_cast<int16_t>(a + b - 2 * c);
    const int16_t pc = static_cast<int16_t>(sum > 0 ? sum : -sum);
    const int16_t predicted = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
    out[i] = static_cast<uint8_t>(row[i] - predicted);
  }
}

Status write_png_chunk(const ByteSink& sink, const char* type,
                       std::span<const unsigned char> data) {
  std::vector<unsigned char> head;
  put_u32(head, static_cast<uint32_t>(data.size()));
  head.insert(head.end(), type, type + 4);
  uint32_t crc = libdeflate_crc32(0, type, 4);
  // Not with an empty span: a null buffer makes libdeflate answer 0, whatever the CRC so far.
  if (!data.empty()) crc = libdeflate_crc32(crc, data.data(), data.size());
  std::vector<unsigned char> tail;
  put_u32(tail, crc);
  BLENDTILE_RETURN_IF_ERROR(sink(head));
  if (!data.empty()) BLENDTILE_RETURN_IF_ERROR(sink(data));
  return sink(tail);
}

Status write_png_head(const ByteSink& sink, int width, int height, int bits, int channels,
                      std::span<const uint8_t> palette) {
  static constexpr unsigned char kSignature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  BLENDTILE_RETURN_IF_ERROR(sink(kSignature));
  static constexpr unsigned char kColorTypes[] = {0, 4, 2, 6};  // gray, gray + alpha, RGB, RGBA
  std::vector<unsigned char> ihdr;
  put_u32(ihdr, static_cast<uint32_t>(width));
  put_u32(ihdr, static_cast<uint32_t>(height));
  const unsigned char color_type = palette.empty() ? kColorTypes[channels - 1] : 3;
  ihdr.insert(ihdr.end(), {static_cast<unsigned char>(bits), color_type, 0, 0, 0});
  BLENDTILE_RETURN_IF_ERROR(write_png_chunk(sink, "IHDR", ihdr));
  return palette.empty() ? Status::Ok() : write_png_chunk(sink, "PLTE", palette);
}

Status validate_palette(std::span<const uint8_t> rgb) {
  if (rgb.empty() || rgb.size() % 3 != 0 || rgb.size() > 3 * 256) {
    return Status::InvalidArgument("palette", "must be 1 to 256 RGB colours");
  }
  return Status::Ok();
}

namespace {

// A chunk of filtered lines (a line: the filter type, then the row), deflated in pieces.
struct Chunk {
  std::vector<unsigned char> deflated;
  uint32_t adler = 1;
  size_t bytes = 0;  // filtered bytes
};

// The zlib header: deflate with a 32 KiB window, and the level's class as zlib gives it.
void put_zlib_header(int level, std::vector<unsigned char>& out) {
  const unsigned cmf = 0x78, flevel = level < 2 ? 0 : level < 6 ? 1 : level == 6 ? 2 : 3;
  unsigned flg = flevel << 6;
  flg += 31 - (cmf * 256 + flg) % 31;
  out.push_back(static_cast<unsigned char>(cmf));
  out.push_back(static_cast<unsigned char>(flg));
}

// The zlib stream's chunks, in order, into IDAT chunks of about kIdatBytes: one group's deflated
// chunks at a time, then the stream's end.
class IdatJoiner {
 public:
  IdatJoiner(int level, const ByteSink& sink) : sink_(sink) { put_zlib_header(level, idat_); }

  Status add(const std::vector<Chunk>& chunks) {
    for (const Chunk& chunk : chunks) {
      adler_ = static_cast<uint32_t>(
          adler32_combine(adler_, chunk.adler, static_cast<z_off_t>(chunk.bytes)));
      idat_.insert(idat_.end(), chunk.deflated.begin(), chunk.deflated.end());
      if (idat_.size() >= kIdatBytes) {
        BLENDTILE_RETURN_IF_ERROR(write_png_chunk(sink_, "IDAT", idat_));
        idat_.clear();
      }
    }
    return Status::Ok();
  }

  // The Adler-32 of the filtered bytes, the last IDAT and IEND.
  Status finish() {
    put_u32(idat_, adler_);
    BLENDTILE_RETURN_IF_ERROR(write_png_chunk(sink_, "IDAT", idat_));
    return write_png_chunk(sink_, "IEND", {});
  }

 private:
  const ByteSink& sink_;
  std::vector<unsigned char> idat_;
  uint32_t adler_ = 1;
};

}  // namespace

namespace {
// Rows from a band source, or else from a row stream, or else from a byte row stream.
struct Rows {
  const ConcurrentBandSource* bands = nullptr;
  const ConcurrentRowStream* stream = nullptr;
  const ConcurrentByteRowStream* byte_stream = nullptr;
};
Status encode_bands(int width, int height, int channels, const PngPalette* palette,
                    const Rows& source, const EncodeOptions& e, const ByteSink& sink);
}  // namespace

Status png_encode_bands(int width, int height, int channels, const ConcurrentRowSource& rows,
                        const EncodeOptions& e, const ByteSink& sink) {
  const size_t samples = static_cast<size_t>(width) * channels;
  return png_encode_bands(
      width, height, channels,
      [&](int begin, int end, float* out) {
        for (int y = begin; y < end; ++y) rows(y, out + (y - begin) * samples);
      },
      e, sink);
}

Status png_encode_bands(int width, int height, int channels, const ConcurrentBandSource& bands,
                        const EncodeOptions& e, const ByteSink& sink) {
  return encode_bands(width, height, channels, nullptr, {.bands = &bands}, e, sink);
}

Status png_encode_row_stream(int width, int height, int channels, const ConcurrentRowStream& rows,
                             const EncodeOptions& e, const ByteSink& sink) {
  return encode_bands(width, height, channels, nullptr, {.stream = &rows}, e, sink);
}

Status png_encode_row_stream(int width, int height, int channels,
                             const ConcurrentByteRowStream& rows, const EncodeOptions& e,
                             const ByteSink& sink) {
  if (e.bits != 8) return Status::InvalidArgument("bits", "a byte row stream has 8 bits");
  return encode_bands(width, height, channels, nullptr, {.byte_stream = &rows}, e, sink);
}

Status png_encode_bands(int width, int height, const PngPalette& palette,
                        const ConcurrentBandSource& values, const EncodeOptions& e,
                        const ByteSink& sink) {
  if (e.bits != 8) return Status::InvalidArgument("bits", "an indexed PNG has 8 bits");
  BLENDTILE_RETURN_IF_ERROR(validate_palette(palette.rgb));
  return encode_bands(width, height, 1, &palette, {.bands = &values}, e, sink);
}

namespace {

// What a range of the writer works in. One pool of them per encode lends them to the ranges, so
// that as many are made as ranges run at once: a range's own buffers (its floats alone up to a
// few MiB) would be mapped, faulted in and zeroed for every range, above the server's mmap
// threshold of 256 KiB.
struct Scratch {
  std::vector<float> floats;
  std::vector<uint8_t> filtered;
  std::vector<unsigned char> searched;
};

class ScratchPool {
 public:
  // Calls f(scratch) with a scratch no other range holds meanwhile.
  template <class F>
  void with(const F& f) {
    std::unique_ptr<Scratch> s;
    {
      std::lock_guard lock(mu_);
      if (!free_.empty()) {
        s = std::move(free_.back());
        free_.pop_back();
      }
    }
    if (s == nullptr) s = std::make_unique<Scratch>();
    f(*s);
    std::lock_guard lock(mu_);
    free_.push_back(std::move(s));
  }

 private:
  std::mutex mu_;
  std::vector<std::unique_ptr<Scratch>> free_;
};

// A row stream's ranges of a group of n rows: as many as kStreamRows rows make, and at least two
// a thread (one thread held up leaves the others work) but no more than n / 8 rounded up; cut
// evenly (the last may be shorter). No more: a normal map renders two rows more a range. The
// thread count sets only where ranges start, never a byte (parallel.h).
int stream_grain(int n) {
  const int ranges =
      std::max((n + kStreamRows - 1) / kStreamRows, std::min(2 * thread_count(), (n + 7) / 8));
  return (n + ranges - 1) / ranges;
}

// The lines of a group of n that its probe filters: the first piece (up to kPieceBytes) of its
// middle chunk, or of the one before where the middle one is too short (the last chunk may be a
// line); never the image's first line (`top`) where the chunk has others.
struct ProbeLines {
  int first, count;
};
ProbeLines probe_lines_of(int n, int chunk_lines, size_t line, bool top) {
  const int wanted = static_cast<int>((kPieceBytes + line - 1) / line);
  const int chunks = (n + chunk_lines - 1) / chunk_lines;
  int chunk = chunks / 2;
  auto lines_of = [&](int c) { return std::min(chunk_lines, n - c * chunk_lines); };
  if (chunk > 0 && lines_of(chunk) < wanted) --chunk;
  int first = chunk * chunk_lines;
  if (top && first == 0 && lines_of(chunk) > 1) first = 1;
  return {first, std::min(wanted, chunk * chunk_lines + lines_of(chunk) - first)};
}

// Lines [first, first + count) of a group, filtered into `out`: `raw` holds the row above the
// group, then its rows; `top` when the group's first row is the image's.
void filter_lines(const uint8_t* raw, size_t row_bytes, size_t pixel, int first, int count,
                  bool top, std::vector<uint8_t>& out) {
  const size_t line = 1 + row_bytes;
  out.resize(static_cast<size_t>(count) * line);
  for (int i = 0; i < count; ++i) {
    const int r = first + i;
    uint8_t* to = out.data() + i * line;
    to[0] = 4;  // PNG filter type Paeth
    const uint8_t* row = raw + (r + 1) * row_bytes;
    paeth_filter(row, top && r == 0 ? nullptr : row - row_bytes, 0, row_bytes, pixel, to + 1);
  }
}

// Rows y0 + [begin, end) of `source` stored in `raw`, row y at raw + (y − y0 + 1) × row_bytes:
// as `palette` stores them, or as PNG samples of `bits`.
void render_range(const Rows& source, const PngPalette* palette, size_t samples, int bits, int y0,
                  int begin, int end, uint8_t* raw, size_t row_bytes, ScratchPool& pool) {
  auto row_at = [&](int y) { return raw + (y - y0 + 1) * row_bytes; };
  if (source.byte_stream != nullptr) {
    (*source.byte_stream)(y0 + begin, y0 + end, row_at);
    return;
  }
  const RowPut store = [&](int y, const float* row) {
    if (palette != nullptr) {
      palette->store(row, samples, row_at(y));
    } else {
      store_png_samples(row, samples, bits, row_at(y));
    }
  };
  if (source.stream != nullptr) {
    (*source.stream)(y0 + begin, y0 + end, store);
    return;
  }
  pool.with([&](Scratch& s) {
    s.floats.resize(samples * kBandSourceRows);
    (*source.bands)(y0 + begin, y0 + end, s.floats.data());
    for (int y = begin; y < end; ++y) store(y0 + y, s.floats.data() + (y - begin) * samples);
  });
}

// One writer for both: `palette` null for grey, grey + alpha, RGB or RGBA samples, else indices
// of it, one a pixel.
Status encode_bands(int width, int height, int channels, const PngPalette* palette,
                    const Rows& source, const EncodeOptions& e, const ByteSink& sink) {
  BLENDTILE_RETURN_IF_ERROR(validate(e, channels));
  if (e.format != Format::kPng || e.compression < 1 || e.compression > kMaxLevel) {
    return Status::InvalidArgument("compression", "the band writer takes PNG at levels 1 to 9");
  }
  const size_t samples = static_cast<size_t>(width) * channels;
  const size_t pixel = static_cast<size_t>(channels) * (e.bits / 8);
  const size_t row_bytes = static_cast<size_t>(width) * pixel, line = 1 + row_bytes;
  // Rows rendered together, then filtered and deflated together in chunks of whole lines (at
  // least one), in libdeflate's pieces.
  const int group_rows =
      static_cast<int>(std::clamp<size_t>(kGroupBytes / row_bytes, 1, static_cast<size_t>(height)));
  const int chunk_lines = static_cast<int>(std::max<size_t>(1, kChunkBytes / line));

  BLENDTILE_RETURN_IF_ERROR(
      write_png_head(sink, width, height, e.bits, channels,
                     palette != nullptr ? palette->rgb : std::span<const uint8_t>{}));
  if (e.compression > 1 && !coders_ready(e.compression)) return out_of_memory();

  IdatJoiner joiner(e.compression, sink);
  Status joined;
  // The group's rows after the row above them (the previous group's last; unused at the top).
  std::vector<uint8_t> raw((group_rows + 1) * row_bytes);
  // A group's chunks, and the previous group's, joined while this one renders: the join is one
  // thread's, and its writes to the sink were a tenth of a stochastic normal map's time with the
  // other threads idle.
  std::vector<Chunk> chunk_sets[2];
  ScratchPool pool;
  std::vector<uint8_t> probed_lines;
  int group = 0;
  for (int y0 = 0; y0 < height; y0 += group_rows, ++group) {
    const int n = std::min(group_rows, height - y0);
    const int grain = source.bands == nullptr ? stream_grain(n) : kBandSourceRows;
    const int chunk_count = (n + chunk_lines - 1) / chunk_lines;
    // Whether the group's chunks search too (levels 2–9): at levels 2–6, only when a piece of
    // filtered lines from its middle passes the probe, which the range that completes the
    // piece's chunk runs (probe_at). Not the group's first lines: at the image's top, the first is
    // filtered with no row above (a 4096² stochastic wood shade's first 8 KiB were 19 % smaller at
    // level 1, so the group was searched, for a third of the shade's time; from the second line
    // on, 19 % larger).
    const bool probed = e.compression > 1 && e.compression <= kLastProbedLevel;
    const ProbeLines probe_at = probe_lines_of(n, chunk_lines, line, y0 == 0);
    const int probe_chunk = probe_at.first / chunk_lines;
    std::atomic<int> probe_passed{-1};  // not yet probed
    auto probe = [&] {
      filter_lines(raw.data(), row_bytes, pixel, probe_at.first, probe_at.count, y0 == 0,
                   probed_lines);
      probe_passed =
          probe_pays(std::span(probed_lines).first(std::min(kPieceBytes, probed_lines.size())));
    };
    std::atomic<bool> short_of_memory{false};
    std::vector<Chunk>& chunks = chunk_sets[group % 2];
    chunks.resize(chunk_count);
    auto filter_chunk = [&](int c, std::vector<uint8_t>& filtered) {
      const int first = c * chunk_lines;
      filter_lines(raw.data(), row_bytes, pixel, first, std::min(chunk_lines, n - first), y0 == 0,
                   filtered);
    };
    auto last_chunk = [&](int c) { return y0 + std::min(n, (c + 1) * chunk_lines) == height; };
    // Chunk c's filtered lines searched too, the smaller of the two kept.
    auto search_chunk = [&](int c, Scratch& s) {
      if (!coders_ready(e.compression)) {
        short_of_memory.store(true, std::memory_order_relaxed);
        return;
      }
      const std::vector<uint8_t>& filtered = s.filtered;
      const size_t pieces = (filtered.size() + kPieceBytes - 1) / kPieceBytes;
      s.searched.clear();
      for (size_t p = 0, at = 0; p < pieces; ++p) {
        // Equal pieces, the first ones a byte longer.
        const size_t size = filtered.size() / pieces + (p < filtered.size() % pieces ? 1 : 0);
        append_deflate_piece(std::span(filtered).subspan(at, size), e.compression,
                             last_chunk(c) && p + 1 == pieces, s.searched);
        at += size;
      }
      if (s.searched.size() < chunks[c].deflated.size()) chunks[c].deflated.swap(s.searched);
    };
    const bool search_all = e.compression > kLastProbedLevel;
    auto deflate_chunk = [&](int c) {
      pool.with([&](Scratch& s) {
        filter_chunk(c, s.filtered);
        Chunk& chunk = chunks[c];
        chunk.bytes = s.filtered.size();
        chunk.adler = libdeflate_adler32(1, s.filtered.data(), s.filtered.size());
        chunk.deflated.clear();
        deflate_literals(s.filtered, last_chunk(c), chunk.deflated);
        if (search_all) search_chunk(c, s);
      });
    };
    // The rows each chunk waits for: its own and the row above its first, but the first chunk's
    // (the previous group's last row, or none). The range that stores a chunk's last one
    // deflates it at once, while the rows are in cache, not after every range is done.
    std::vector<std::atomic<int>> waiting(chunk_count);
    for (int c = 0; c < chunk_count; ++c) {
      waiting[c] = std::min(chunk_lines, n - c * chunk_lines) + (c > 0 ? 1 : 0);
    }
    const std::vector<Chunk>& previous = chunk_sets[(group + 1) % 2];
    const int ranges = (n + grain - 1) / grain;
    // Task 0 joins the previous group; task t renders range t − 1.
    parallel_for(ranges + 1, 1, [&](int task, int) {
      if (task == 0) {
        if (group > 0) joined = joiner.add(previous);
        return;
      }
      const int begin = (task - 1) * grain, end = std::min(n, begin + grain);
      render_range(source, palette, samples, e.bits, y0, begin, end, raw.data(), row_bytes, pool);
      // Chunks [begin / chunk_lines, end / chunk_lines]: the last takes row end − 1 as the row
      // above its first when it starts at end.
      for (int c = begin / chunk_lines; c <= std::min(chunk_count - 1, end / chunk_lines); ++c) {
        const int first = c * chunk_lines, stop = std::min(n, first + chunk_lines);
        const int above = c > 0 && first - 1 >= begin && first - 1 < end ? 1 : 0;
        const int given = std::max(0, std::min(end, stop) - std::max(begin, first)) + above;
        if (given == 0 || waiting[c].fetch_sub(given) != given) continue;
        if (probed && c == probe_chunk) {
          // This thread's probe compressor (the caller's was made above).
          if (probe_ready()) {
            probe();
          } else {
            short_of_memory.store(true, std::memory_order_relaxed);
          }
        }
        deflate_chunk(c);
      }
    });
    BLENDTILE_RETURN_IF_ERROR(joined);
    if (short_of_memory.load()) return out_of_memory();
    // At levels 2–6, the chunks searched once the probe passed.
    if (probed && probe_passed.load() == 1) {
      parallel_for(chunk_count, 1, [&](int begin, int end) {
        pool.with([&](Scratch& s) {
          for (int c = begin; c < end; ++c) {
            filter_chunk(c, s.filtered);
            search_chunk(c, s);
          }
        });
      });
    }
    if (short_of_memory.load()) return out_of_memory();
    // The group's last row is the next group's row above.
    std::copy_n(raw.data() + n * row_bytes, row_bytes, raw.data());
  }
  BLENDTILE_RETURN_IF_ERROR(joiner.add(chunk_sets[(group + 1) % 2]));
  return joiner.finish();
}

}  // namespace

}  // namespace blendtile
