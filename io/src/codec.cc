#include "blendtile/codec.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <utility>

#include "container_check.h"
#include "oiio_backend.h"
#include "png_codec.h"
#include "png_writer.h"

namespace blendtile {
namespace {

static_assert(std::endian::native == std::endian::little,
              "raw float32 output assumes little-endian");

bool starts_with(std::span<const unsigned char> b, std::string_view magic, size_t at = 0) {
  return b.size() >= at + magic.size() &&
         std::memcmp(b.data() + at, magic.data(), magic.size()) == 0;
}

// The format that the first bytes announce, as the file name extension OpenImageIO maps by;
// empty if none. Sniffing keeps the format choice on the bytes, never on a client's file name.
std::string sniff_extension(std::span<const unsigned char> b) {
  if (starts_with(b, "\x89PNG\r\n\x1a\n")) return "png";
  if (starts_with(b, "\xff\xd8\xff")) return "jpg";
  if (starts_with(b, std::string_view("II*\0", 4)) || starts_with(b, std::string_view("MM\0*", 4)))
    return "tif";
  if (starts_with(b, "\x76\x2f\x31\x01")) return "exr";
  // Other formats OpenImageIO reads are refused: their readers allocate from the header before
  // any limit can act (a 23-byte GIF declaring a 20617x18247 screen asked for 1.5 GB at open).
  return "";
}

// The largest image a header may declare where a decoder allocates from the header itself
// (OpenEXR): set_codec_limits, by default DecodeOptions' default.
std::atomic<int64_t> g_header_pixel_limit{DecodeOptions{}.max_pixels};

// The sniffed extension of bytes that passed the container check.
Result<std::string> checked_extension(std::span<const unsigned char> bytes) {
  std::string ext = sniff_extension(bytes);
  if (ext.empty()) {
    return Status::Unsupported("not an image of a supported format (PNG, JPEG, TIFF or OpenEXR)");
  }
  BLENDTILE_RETURN_IF_ERROR(check_container(bytes, ext, g_header_pixel_limit.load()));
  return ext;
}

Status check_bits(const EncodeOptions& o, std::initializer_list<int> allowed) {
  for (int b : allowed) {
    if (o.bits == b) return Status::Ok();
  }
  std::string list;
  for (int b : allowed) list += (list.empty() ? "" : ", ") + std::to_string(b);
  return Status::InvalidArgument("bits", std::string(format_name(o.format)) + " takes bits " +
                                             list + ", got " + std::to_string(o.bits));
}

Bytes raw_bytes(int width, int height, int channels, const RowSource& rows) {
  const size_t row_floats = static_cast<size_t>(width) * channels;
  Bytes bytes(row_floats * height * sizeof(float));
  std::vector<float> row(row_floats);
  for (int y = 0; y < height; ++y) {
    rows(y, row.data());
    std::memcpy(bytes.data() + y * row_floats * sizeof(float), row.data(),
                row_floats * sizeof(float));
  }
  return bytes;
}

// How a person names a format read by extension: "JPEG", "TIFF", "OpenEXR".
std::string display_name(std::string_view ext) {
  if (ext == "exr") return "OpenEXR";
  if (ext == "jpg" || ext == "jpeg") return "JPEG";
  if (ext == "tif" || ext == "tiff") return "TIFF";
  std::string upper(ext);
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return std::toupper(c); });
  return upper;
}

// The module, loaded on first use; its decode limit follows set_codec_limits from then on.
// Without it (a PNG-only build, such as the slim container image) a request for another format
// is a 415 that names the format, not a fault.
std::atomic<bool> g_backend_ready{false};
Result<const OiioBackend*> backend(std::string_view format, std::string field = "") {
  Result<const OiioBackend*> loaded = oiio_backend();
  if (!loaded.ok()) {
    // The loader's own message names paths; it is logged once at start, not answered.
    return Status::Unsupported(Field(field), "this build has no " + std::string(format) +
                                                 " codec: it reads and writes PNG only");
  }
  const OiioBackend* oiio = *loaded;
  static std::once_flag once;
  std::call_once(once, [&] {
    oiio->set_limits(g_header_pixel_limit.load());
    g_backend_ready = true;
  });
  return oiio;
}

bool native_png(const EncodeOptions& o) {
  return o.format == Format::kPng && !o.png_via_openimageio;
}

}  // namespace

Result<Format> format_from_name(std::string_view n) {
  if (n == "png") return Format::kPng;
  if (n == "tiff" || n == "tif") return Format::kTiff;
  if (n == "exr") return Format::kExr;
  if (n == "jpeg" || n == "jpg") return Format::kJpeg;
  if (n == "raw" || n == "f32") return Format::kRaw;
  return Status::InvalidArgument(
      "format", "unknown format '" + std::string(n) + "'; use png, tiff, exr, jpeg or raw");
}

Result<Format> format_from_path(std::string_view path) {
  constexpr std::string_view kKnown = "; use .png .tif .tiff .exr .jpg or .f32";
  const size_t dot = path.rfind('.');
  const size_t slash = path.rfind('/');
  std::string ext;
  if (dot != std::string_view::npos && (slash == std::string_view::npos || dot > slash)) {
    ext = path.substr(dot + 1);
  }
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  Result<Format> f = format_from_name(ext);
  if (ext.empty() || ext == "raw" || !f.ok()) {
    std::string message = "'";
    message.append(path).append("' has no known image extension").append(kKnown);
    return Status::InvalidArgument("path", std::move(message));
  }
  return f;
}

std::string_view format_name(Format f) {
  switch (f) {
    case Format::kPng:
      return "png";
    case Format::kTiff:
      return "tiff";
    case Format::kExr:
      return "exr";
    case Format::kJpeg:
      return "jpeg";
    case Format::kRaw:
      return "raw";
  }
  return "";
}

std::string_view content_type(Format f) {
  switch (f) {
    case Format::kPng:
      return "image/png";
    case Format::kTiff:
      return "image/tiff";
    case Format::kExr:
      return "image/x-exr";
    case Format::kJpeg:
      return "image/jpeg";
    case Format::kRaw:
      return "application/octet-stream";
  }
  return "";
}

Result<ImageHeader> read_header(std::span<const unsigned char> bytes) {
  BLENDTILE_ASSIGN_OR_RETURN(std::string ext, checked_extension(bytes));
  if (ext == "png") return png_read_header(bytes);
  BLENDTILE_ASSIGN_OR_RETURN(const OiioBackend* oiio, backend(display_name(ext)));
  return oiio->read_header(bytes, ext);
}

Result<Image> decode_image(std::span<const unsigned char> bytes, const DecodeOptions& options) {
  BLENDTILE_ASSIGN_OR_RETURN(std::string ext, checked_extension(bytes));
  if (ext == "png" && !options.png_via_openimageio) return png_decode(bytes, options);
  BLENDTILE_ASSIGN_OR_RETURN(const OiioBackend* oiio, backend(display_name(ext)));
  return oiio->decode(bytes, ext, options);
}

Status decode_rows(std::span<const unsigned char> bytes, const DecodeOptions& options,
                   const RowRequest& request) {
  BLENDTILE_ASSIGN_OR_RETURN(std::string ext, checked_extension(bytes));
  if (ext == "png" && !options.png_via_openimageio) return png_decode_rows(bytes, options, request);
  BLENDTILE_ASSIGN_OR_RETURN(const OiioBackend* oiio, backend(display_name(ext)));
  return oiio->decode_rows(bytes, ext, options, request);
}

FileBytes::~FileBytes() {
  if (mapped_ != nullptr) munmap(const_cast<unsigned char*>(mapped_), size_);
}

FileBytes::FileBytes(FileBytes&& other) noexcept
    : mapped_(std::exchange(other.mapped_, nullptr)),
      size_(std::exchange(other.size_, 0)),
      read_(std::move(other.read_)) {}

FileBytes& FileBytes::operator=(FileBytes&& other) noexcept {
  if (this != &other) {
    if (mapped_ != nullptr) munmap(const_cast<unsigned char*>(mapped_), size_);
    mapped_ = std::exchange(other.mapped_, nullptr);
    size_ = std::exchange(other.size_, 0);
    read_ = std::move(other.read_);
  }
  return *this;
}

Result<FileBytes> map_file(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::NotFound("cannot open '" + path + "'");  // as read_file says
  struct stat st {};
  FileBytes f;
  if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    const auto size = static_cast<size_t>(st.st_size);
    void* p = mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p != MAP_FAILED) {
      close(fd);  // the mapping keeps the file
      // Hashed, then its header and its rows read: paged in ahead, once.
      madvise(p, size, MADV_WILLNEED);
      f.mapped_ = static_cast<const unsigned char*>(p);
      f.size_ = size;
      return f;
    }
  }
  // Not to be mapped (a pipe, a FIFO, a file of /proc): read through the same descriptor, to its
  // end, as read_file reads.
  unsigned char buffer[1 << 16];
  while (true) {
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      close(fd);
      return Status::IoError("cannot read '" + path + "'");
    }
    f.read_.insert(f.read_.end(), buffer, buffer + n);
  }
  close(fd);
  return f;
}

Result<Bytes> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::NotFound("cannot open '" + path + "'");
  // Sized from the file's length and read at once, not grown a byte at a time (reallocated and
  // copied 24 times for a 10 MB photograph).
  Bytes bytes;
  f.seekg(0, std::ios::end);
  const std::streamoff size = f ? static_cast<std::streamoff>(f.tellg()) : -1;
  f.clear();
  f.seekg(0);
  f.clear();
  if (size > 0) {
    bytes.resize(static_cast<size_t>(size));
    f.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
    bytes.resize(static_cast<size_t>(f.gcount()));
    f.clear();
  }
  // What the length did not tell (a pipe, a file of /proc, one still growing), to the end.
  bytes.insert(bytes.end(), std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (f.bad()) return Status::IoError("cannot read '" + path + "'");
  return bytes;
}

Status write_file(const std::string& path, std::span<const unsigned char> bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return Status::IoError("cannot create '" + path + "'");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) return Status::IoError("cannot write '" + path + "'");
  return Status::Ok();
}

Status validate(const EncodeOptions& o, int channels) {
  if (channels < 1 || channels > 4) {
    return Status::InvalidArgument("channels", "images have 1 to 4 channels");
  }
  switch (o.format) {
    case Format::kPng:
      BLENDTILE_RETURN_IF_ERROR(check_bits(o, {8, 16}));
      break;
    case Format::kTiff:
      BLENDTILE_RETURN_IF_ERROR(check_bits(o, {8, 16, 32}));
      break;
    case Format::kExr:
      BLENDTILE_RETURN_IF_ERROR(check_bits(o, {16, 32}));
      break;
    case Format::kJpeg:
      BLENDTILE_RETURN_IF_ERROR(check_bits(o, {8}));
      break;
    case Format::kRaw:
      BLENDTILE_RETURN_IF_ERROR(check_bits(o, {32}));
      break;
  }
  if (o.compression < 0 || o.compression > 9) {
    return Status::InvalidArgument("compression", "must be a zlib level from 0 to 9");
  }
  if (o.map_deflate_block_symbols < 1024 || o.map_deflate_block_symbols > (1 << 20)) {
    return Status::InvalidArgument("map_deflate_block_symbols", "must be from 1024 to 2^20");
  }
  if (o.quality < 1 || o.quality > 100) {
    return Status::InvalidArgument("quality", "must be from 1 to 100");
  }
  return Status::Ok();
}

Result<Bytes> encode_rows(int width, int height, int channels, const RowSource& rows,
                          const EncodeOptions& o) {
  BLENDTILE_RETURN_IF_ERROR(validate(o, channels));
  if (o.format == Format::kRaw) return raw_bytes(width, height, channels, rows);
  if (native_png(o)) {
    Bytes buffer;
    BLENDTILE_RETURN_IF_ERROR(
        png_encode_pipelined(width, height, channels, rows, o, append_to(buffer)));
    return buffer;
  }
  BLENDTILE_ASSIGN_OR_RETURN(const OiioBackend* oiio,
                             backend(display_name(format_name(o.format)), "format"));
  return oiio->encode(width, height, channels, rows, o);
}

Status encode_rows_to_file(const std::string& path, int width, int height, int channels,
                           const RowSource& rows, const EncodeOptions& o) {
  BLENDTILE_RETURN_IF_ERROR(validate(o, channels));
  if (o.format == Format::kRaw) return write_file(path, raw_bytes(width, height, channels, rows));
  if (native_png(o)) {
    return write_streamed(path, [&](const ByteSink& sink) {
      return png_encode_pipelined(width, height, channels, rows, o, sink);
    });
  }
  BLENDTILE_ASSIGN_OR_RETURN(const OiioBackend* oiio,
                             backend(display_name(format_name(o.format)), "format"));
  return oiio->encode_to_file(path, width, height, channels, rows, o);
}

Result<Bytes> encode_plane(const Plane& plane, const EncodeOptions& o) {
  return encode_rows(
      plane.width(), plane.height(), 1,
      [&](int y, float* row) { std::copy_n(plane.row(y), plane.width(), row); }, o);
}

Result<Bytes> encode_image(const Image& image, const EncodeOptions& o) {
  const size_t n = static_cast<size_t>(image.width()) * image.channels();
  return encode_rows(
      image.width(), image.height(), image.channels(),
      [&](int y, float* row) { std::copy_n(image.row(y), n, row); }, o);
}

Result<Image> decode_raw(std::span<const unsigned char> bytes, int width, int height,
                         int channels) {
  const size_t expected = static_cast<size_t>(width) * height * channels * sizeof(float);
  if (width <= 0 || height <= 0 || channels <= 0 || bytes.size() != expected) {
    return Status::CorruptData("raw float32 data of " + std::to_string(bytes.size()) +
                               " bytes does not hold " + std::to_string(width) + "x" +
                               std::to_string(height) + "x" + std::to_string(channels) +
                               " samples");
  }
  Image image = Image::uninitialized(width, height, channels);
  std::memcpy(image.data(), bytes.data(), expected);
  return image;
}

void set_codec_limits(int64_t max_pixels) {
  g_header_pixel_limit = max_pixels;
  if (g_backend_ready) (*oiio_backend())->set_limits(max_pixels);
}

Status load_codec_module() { return backend("JPEG, TIFF or OpenEXR").status(); }

Status find_codec_module() { return oiio_module_path().status(); }

}  // namespace blendtile
