#include "png_codec.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "blendtile/parallel.h"
#include "codec_internal.h"
#include "page_populator.h"
#include "png_rows.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace blendtile {
namespace {

// libpng reports errors by longjmp. Every function below that calls into libpng sets the jump
// point itself and keeps only trivially destructible locals, so a jump skips no destructor;
// buffers are made by the callers, outside.

struct ReadState {
  const unsigned char* data;
  size_t size;
  size_t pos;
  char error[160];
};

struct WriteState {
  const ByteSink* sink;
  Status* status;  // the sink's failure, kept for the caller
  char error[160];
};

void record_error(char* out, const char* message) {
  std::strncpy(out, message != nullptr ? message : "unknown error", 159);
  out[159] = '\0';
}

void on_read_error(png_structp png, png_const_charp message) {
  record_error(static_cast<ReadState*>(png_get_error_ptr(png))->error, message);
  png_longjmp(png, 1);
}
void on_write_error(png_structp png, png_const_charp message) {
  record_error(static_cast<WriteState*>(png_get_error_ptr(png))->error, message);
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

void read_bytes(png_structp png, png_bytep out, size_t n) {
  auto* s = static_cast<ReadState*>(png_get_io_ptr(png));
  if (n > s->size - s->pos) png_error(png, "the file is truncated");
  std::memcpy(out, s->data + s->pos, n);
  s->pos += n;
}

void write_bytes(png_structp png, png_bytep data, size_t n) {
  auto* s = static_cast<WriteState*>(png_get_io_ptr(png));
  bool ok = true;
  {
    Status status = (*s->sink)(std::span<const unsigned char>(data, n));
    if (!status.ok()) {
      *s->status = std::move(status);
      ok = false;
    }
  }  // no destructible object is alive past here
  if (!ok) png_error(png, "the output could not be written");
}
void flush_bytes(png_structp) {}

struct Reader {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ReadState state{};
  Reader(std::span<const unsigned char> bytes) {
    state.data = bytes.data();
    state.size = bytes.size();
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, on_read_error, on_warning);
    if (png != nullptr) info = png_create_info_struct(png);
  }
  ~Reader() { png_destroy_read_struct(&png, &info, nullptr); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
};

// Reads the header and sets the transforms that give OpenImageIO's samples. Allocates nothing
// from the header's size: libpng sizes its row buffers in start_rows, after the size checks.
bool read_info(Reader& r) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_set_read_fn(r.png, &r.state, read_bytes);
  // The container check has bounded every chunk; these bound what libpng itself allocates.
  png_set_user_limits(r.png, 1 << 24, 1 << 24);
  png_read_info(r.png, r.info);
  png_set_expand(r.png);  // palette → RGB, gray < 8 bits → 8, tRNS → alpha
  if (png_get_bit_depth(r.png, r.info) == 16) png_set_swap(r.png);  // host order
  png_set_interlace_handling(r.png);
  return true;
}

bool start_rows(Reader& r) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_read_update_info(r.png, r.info);
  return true;
}

bool read_rows(Reader& r, png_bytepp rows) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_read_image(r.png, rows);
  return true;
}

// Reads rows 0 … y1 − 1 one at a time into `row`, handing each to `consume`. Not for interlaced
// images, whose rows come in several passes.
bool read_rows_each(Reader& r, int y1, png_bytep row, void (*consume)(void*, int, png_bytep),
                    void* context) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  for (int y = 0; y < y1; ++y) {
    png_read_row(r.png, row, nullptr);
    consume(context, y, row);
  }
  return true;
}

// Whether png_rows.h reads the rows: samples stored as they are decoded, rows in order.
bool plain_rows(const Reader& r) {
  const int type = png_get_color_type(r.png, r.info);
  const int bits = png_get_bit_depth(r.png, r.info);
  return png_get_interlace_type(r.png, r.info) == PNG_INTERLACE_NONE && (bits == 8 || bits == 16) &&
         (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA ||
          type == PNG_COLOR_TYPE_RGB || type == PNG_COLOR_TYPE_RGB_ALPHA) &&
         png_get_valid(r.png, r.info, PNG_INFO_tRNS) == 0;
}

Status read_failure(const Reader& r) {
  return Status::CorruptData(std::string("the png image could not be read: ") + r.state.error);
}

// The header as decoded, from IHDR and tRNS (read_info's transforms applied).
Result<ImageHeader> header_of(const Reader& r) {
  const int type = png_get_color_type(r.png, r.info);
  const bool trns = png_get_valid(r.png, r.info, PNG_INFO_tRNS) != 0;
  int channels = type == PNG_COLOR_TYPE_GRAY         ? 1
                 : type == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                 : type == PNG_COLOR_TYPE_RGB_ALPHA  ? 4
                                                     : 3;  // RGB, palette
  if (trns && (channels == 1 || channels == 3)) ++channels;
  const int bits = png_get_bit_depth(r.png, r.info) == 16 ? 16 : 8;
  return ImageHeader{static_cast<int>(png_get_image_width(r.png, r.info)),
                     static_cast<int>(png_get_image_height(r.png, r.info)), channels, bits, "png"};
}

struct Writer {
  png_structp png = nullptr;
  png_infop info = nullptr;
  WriteState state{};
  Writer(const ByteSink& sink, Status& status) {
    state.sink = &sink;
    state.status = &status;
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, on_write_error, on_warning);
    if (png != nullptr) info = png_create_info_struct(png);
  }
  ~Writer() { png_destroy_write_struct(&png, &info); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
};

constexpr int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                               PNG_COLOR_TYPE_RGB_ALPHA};

// `row` holds one row's samples, quantized, big-endian for 16 bits; `fill` fills it for row y.
bool write_all(Writer& w, int width, int height, int channels, const EncodeOptions& o,
               png_bytep row, void (*fill)(void*, int, png_bytep), void* context) {
  if (setjmp(png_jmpbuf(w.png))) return false;
  png_set_write_fn(w.png, &w.state, write_bytes, flush_bytes);
  png_set_IHDR(w.png, w.info, width, height, o.bits, kColorTypes[channels - 1], PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(w.png, o.compression);
  // On filtered rows of photographs and noise, run-length matches alone compress as well as a
  // full LZ77 search, five times faster (a 1024² tile at level 6: 345 KB in 19 ms against 351 KB
  // in 95 ms); levels 7–9 keep the full search, for images with longer repeats.
  png_set_compression_strategy(w.png, o.compression <= 6 ? Z_RLE : Z_FILTERED);
  png_write_info(w.png, w.info);
  for (int y = 0; y < height; ++y) {
    fill(context, y, row);
    png_write_row(w.png, row);
  }
  png_write_end(w.png, nullptr);
  return true;
}

struct FillContext {
  const RowSource* rows;
  std::vector<float>* floats;
  int samples;
  int bits;
};

void fill_row(void* context, int y, png_bytep out) {
  auto* c = static_cast<FillContext*>(context);
  (*c->rows)(y, c->floats->data());
  store_png_samples(c->floats->data(), static_cast<size_t>(c->samples), c->bits, out);
}

// Scales samples[0, n) of `bits` 8 or 16 (host order) to [0, 1] as png_decode does.
void load_png_samples(const png_byte* samples, size_t n, int bits, float* out) {
  // Multiplying by the reciprocal, as OpenImageIO's conversion does, gives its floats exactly.
  if (bits == 8) {
    for (size_t i = 0; i < n; ++i) out[i] = samples[i] * (1.0f / 255.0f);
  } else {
    const auto* s16 = reinterpret_cast<const uint16_t*>(samples);
    for (size_t i = 0; i < n; ++i) out[i] = s16[i] * (1.0f / 65535.0f);
  }
}

struct RowContext {
  const RowRequest* request;
  RowWindow window;
  int channels;
  int bits;
  std::vector<float>* floats;
};

void convert_row(void* context, int y, png_bytep row) {
  auto* c = static_cast<RowContext*>(context);
  if (y < c->window.y0) return;
  const size_t first = static_cast<size_t>(c->window.x0) * c->channels;
  load_png_samples(row + first * (c->bits / 8), c->floats->size(), c->bits, c->floats->data());
  c->request->row(y, c->floats->data());
}

}  // namespace

void store_png_samples(const float* samples, size_t n, int bits, uint8_t* out) {
  size_t i = 0;
#if defined(__SSE2__)
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), half = _mm_set1_ps(0.5f);
  const __m128 scale = _mm_set1_ps(bits == 8 ? 255.0f : 65535.0f);
  // _mm_max_ps(x, 0) is x > 0 ? x : 0, so NaN becomes 0 as in quantize_u8 and quantize_u16
  // (png_codec.h); then min(·, 1), scale, + 0.5 and truncate, as they do.
  auto quantized = [&](const float* at) {
    const __m128 clamped = _mm_min_ps(_mm_max_ps(_mm_loadu_ps(at), zero), one);
    return _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(clamped, scale), half));
  };
  if (bits == 8) {
    for (; i + 8 <= n; i += 8) {
      const __m128i words = _mm_packs_epi32(quantized(samples + i), quantized(samples + i + 4));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + i), _mm_packus_epi16(words, words));
    }
  } else {
    // 0 … 65535 through a signed pack: shifted down by 32768 and back.
    const __m128i bias32 = _mm_set1_epi32(32768);
    const __m128i bias16 = _mm_set1_epi16(static_cast<int16_t>(0x8000));
    for (; i + 8 <= n; i += 8) {
      const __m128i low = _mm_sub_epi32(quantized(samples + i), bias32);
      const __m128i high = _mm_sub_epi32(quantized(samples + i + 4), bias32);
      const __m128i words = _mm_xor_si128(_mm_packs_epi32(low, high), bias16);
      const __m128i big_endian = _mm_or_si128(_mm_slli_epi16(words, 8), _mm_srli_epi16(words, 8));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * i), big_endian);
    }
  }
#endif
  store_png_samples_plain(samples + i, n - i, bits, out + (bits == 8 ? i : 2 * i));
}

Result<ImageHeader> png_read_header(std::span<const unsigned char> bytes) {
  Reader r(bytes);
  if (r.info == nullptr) return Status::Internal("libpng could not start");
  if (!read_info(r)) return read_failure(r);
  return header_of(r);
}

Result<Image> png_decode(std::span<const unsigned char> bytes, const DecodeOptions& options) {
  Reader r(bytes);
  if (r.info == nullptr) return Status::Internal("libpng could not start");
  if (!read_info(r)) return read_failure(r);
  BLENDTILE_ASSIGN_OR_RETURN(ImageHeader h, header_of(r));
  BLENDTILE_RETURN_IF_ERROR(check_decode_size(h.width, h.height, options));
  if (!start_rows(r)) return read_failure(r);
  const size_t row_bytes = png_get_rowbytes(r.png, r.info);
  if (png_get_channels(r.png, r.info) != h.channels ||
      row_bytes != static_cast<size_t>(h.width) * h.channels * (h.bits / 8)) {
    return Status::CorruptData("the png image's rows are not what its header declares");
  }
  std::vector<png_byte> samples(row_bytes * h.height);
  std::vector<png_bytep> rows(h.height);
  for (int y = 0; y < h.height; ++y) rows[y] = samples.data() + y * row_bytes;
  if (!read_rows(r, rows.data())) {
    return Status::CorruptData(std::string("the png image is damaged or truncated: ") +
                               r.state.error);
  }
  const int channels = std::min(h.channels, 4);
  Image image = Image::uninitialized(h.width, h.height, channels);  // loaded whole below
  load_png_samples(samples.data(), static_cast<size_t>(h.width) * h.height * channels, h.bits,
                   image.data());
  return image;
}

Status png_decode_rows(std::span<const unsigned char> bytes, const DecodeOptions& options,
                       const RowRequest& request) {
  Reader r(bytes);
  if (r.info == nullptr) return Status::Internal("libpng could not start");
  if (!read_info(r)) return read_failure(r);
  BLENDTILE_ASSIGN_OR_RETURN(ImageHeader h, header_of(r));
  BLENDTILE_RETURN_IF_ERROR(check_decode_size(h.width, h.height, options));
  BLENDTILE_ASSIGN_OR_RETURN(RowWindow window, request.start(h.width, h.height, h.channels));
  if (plain_rows(r)) {
    // libpng has read every chunk before the first IDAT's data; png_rows.h reads on from there.
    // A second thread inflates unless the thread budget is one (set_thread_count).
    PngRowOptions rows;
    rows.threaded = thread_count() != 1;
    return png_read_plain_rows(bytes, r.state.pos, {h.width, h.height, h.channels, h.bits}, window,
                               request, rows);
  }
  if (!start_rows(r)) return read_failure(r);
  const size_t row_bytes = png_get_rowbytes(r.png, r.info);
  if (png_get_channels(r.png, r.info) != h.channels ||
      row_bytes != static_cast<size_t>(h.width) * h.channels * (h.bits / 8)) {
    return Status::CorruptData("the png image's rows are not what its header declares");
  }
  std::vector<float> floats(static_cast<size_t>(window.x1 - window.x0) * h.channels);
  RowContext context{&request, window, h.channels, h.bits, &floats};
  // Rows past the window are never needed: the decode stops there. An interlaced image's rows
  // come in passes over the whole image, so it is read whole first.
  bool ok = true;
  if (png_get_interlace_type(r.png, r.info) == PNG_INTERLACE_NONE) {
    std::vector<png_byte> row(row_bytes);
    ok = read_rows_each(r, window.y1, row.data(), convert_row, &context);
  } else {
    std::vector<png_byte> samples(row_bytes * h.height);
    std::vector<png_bytep> rows(h.height);
    for (int y = 0; y < h.height; ++y) rows[y] = samples.data() + y * row_bytes;
    ok = read_rows(r, rows.data());
    for (int y = 0; ok && y < window.y1; ++y) convert_row(&context, y, rows[y]);
  }
  if (!ok) {
    return Status::CorruptData(std::string("the png image is damaged or truncated: ") +
                               r.state.error);
  }
  return Status::Ok();
}

Status png_encode(int width, int height, int channels, const RowSource& rows,
                  const EncodeOptions& o, const ByteSink& sink) {
  Status sink_status;
  Writer w(sink, sink_status);
  if (w.info == nullptr) return Status::Internal("libpng could not start");
  const int samples = width * channels;
  std::vector<float> floats(samples);
  std::vector<png_byte> row(static_cast<size_t>(samples) * (o.bits / 8));
  FillContext context{&rows, &floats, samples, o.bits};
  if (!write_all(w, width, height, channels, o, row.data(), fill_row, &context)) {
    if (!sink_status.ok()) return sink_status;
    return Status::IoError(std::string("cannot write the png image: ") + w.state.error);
  }
  return Status::Ok();
}

ByteSink append_to(Bytes& out) {
  return [&out](std::span<const unsigned char> b) {
    if (!b.empty()) out.insert(out.end(), b.begin(), b.end());
    return Status::Ok();
  };
}

Result<Bytes> collect_streamed(const std::function<Status(const ByteSink&)>& write) {
  // Pieces from 64 KiB, each twice the last up to 4 MiB: a small image takes one piece of the
  // heap, a large one a few, faulted in at once (fault_in_pages) as the buffer they join into.
  constexpr size_t kFirstPieceBytes = 64 << 10, kLastPieceBytes = 4 << 20;
  std::vector<Bytes> pieces;
  size_t total = 0;
  BLENDTILE_RETURN_IF_ERROR(write([&](std::span<const unsigned char> b) {
    total += b.size();
    while (!b.empty()) {
      if (pieces.empty() || pieces.back().size() == pieces.back().capacity()) {
        const size_t size = pieces.empty()
                                ? kFirstPieceBytes
                                : std::min(kLastPieceBytes, 2 * pieces.back().capacity());
        Bytes& piece = pieces.emplace_back();
        piece.reserve(size);
        fault_in_pages(piece.data(), piece.capacity());
      }
      Bytes& piece = pieces.back();
      const size_t n = std::min(b.size(), piece.capacity() - piece.size());
      piece.insert(piece.end(), b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
      b = b.subspan(n);
    }
    return Status::Ok();
  }));
  Bytes out;
  out.reserve(total);
  fault_in_pages(out.data(), out.capacity());
  for (const Bytes& piece : pieces) out.insert(out.end(), piece.begin(), piece.end());
  return out;
}

Status write_streamed(const std::string& path,
                      const std::function<Status(const ByteSink&)>& write) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "wb"), std::fclose);
  if (!f) return Status::IoError("cannot write the image: cannot create '" + path + "'");
  BLENDTILE_RETURN_IF_ERROR(write([&](std::span<const unsigned char> b) {
    if (b.empty()) return Status::Ok();
    if (std::fwrite(b.data(), 1, b.size(), f.get()) != b.size()) {
      return Status::IoError("cannot write '" + path + "'");
    }
    return Status::Ok();
  }));
  if (std::fclose(f.release()) != 0) return Status::IoError("cannot write '" + path + "'");
  return Status::Ok();
}
}  // namespace blendtile
