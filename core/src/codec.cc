#include "blendtile/codec.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>

#include "bounded_reader.h"
#include "container_check.h"

namespace blendtile {
namespace {

namespace oiio = OIIO;

static_assert(std::endian::native == std::endian::little,
              "raw float32 output assumes little-endian");

// blendtile schedules its own threads; OpenImageIO's pool would only add threads that compete
// with them (and that a thread sanitizer cannot see into). Runs once, before any codec use.
void configure_oiio_once() {
  static const bool configured = [] {
    oiio::attribute("threads", 1);
    oiio::attribute("exr_threads", 1);
    return true;
  }();
  (void)configured;
}

bool starts_with(std::span<const unsigned char> b, std::string_view magic, size_t at = 0) {
  return b.size() >= at + magic.size() &&
         std::memcmp(b.data() + at, magic.data(), magic.size()) == 0;
}

// The OpenImageIO format that the first bytes announce, as a file name extension it maps by;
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

std::string first_line(std::string s) {
  s = s.substr(0, s.find('\n'));
  if (s.size() > 160) s = s.substr(0, 160) + "…";
  return s;
}

std::string_view oiio_extension(Format f) {
  switch (f) {
    case Format::kPng:
      return "png";
    case Format::kTiff:
      return "tif";
    case Format::kExr:
      return "exr";
    case Format::kJpeg:
      return "jpg";
    case Format::kRaw:
      return "f32";
  }
  return "";
}

// The largest image a header may declare where a decoder allocates from the header itself
// (OpenEXR): set_codec_limits, by default DecodeOptions' default.
std::atomic<int64_t> g_header_pixel_limit{DecodeOptions{}.max_pixels};

// OpenImageIO's readers may throw from inside (GIF's threw std::length_error on a damaged file,
// fuzz/corpus/decode/gif-length-error, which would have ended the process). core never throws
// across its API, so every decode runs under this.
template <typename F>
auto without_exceptions(F&& decode) -> decltype(decode()) {
  try {
    return decode();
  } catch (...) {
    return Status::CorruptData("the image is damaged: its decoder failed");
  }
}

// Opens an OpenImageIO reader on in-memory bytes. The proxy must outlive the reader.
Result<std::unique_ptr<oiio::ImageInput>> open_reader(std::span<const unsigned char> bytes,
                                                      BoundedMemReader& proxy) {
  const std::string ext = sniff_extension(bytes);
  if (ext.empty()) {
    return Status::Unsupported("not an image of a supported format (PNG, JPEG, TIFF or OpenEXR)");
  }
  BLENDTILE_RETURN_IF_ERROR(check_container(bytes, ext, g_header_pixel_limit.load()));
  oiio::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  // create() + set_ioproxy() + open(): the static open() of OpenImageIO 2.4 ignores the proxy.
  auto in = oiio::ImageInput::create(ext);
  if (!in) return Status::Unsupported("no decoder for " + ext + " in this build");
  oiio::ImageSpec spec;
  if (!in->set_ioproxy(&proxy) || !in->open("upload." + ext, spec, config)) {
    std::string reason = in->geterror();
    if (reason.empty()) reason = oiio::geterror();
    return Status::CorruptData("the " + ext + " image could not be read: " + first_line(reason));
  }
  return in;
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

// Channels actually written: JPEG carries no alpha, so it is dropped there.
int written_channels(Format f, int channels) {
  if (f == Format::kJpeg && (channels == 2 || channels == 4)) return channels - 1;
  return channels;
}

// Writes all rows through `out`, already created (with its proxy, if any), to `name`.
Status write_rows(oiio::ImageOutput& out, const std::string& name, int width, int height,
                  int channels, const RowSource& rows, const EncodeOptions& o) {
  configure_oiio_once();
  const int wc = written_channels(o.format, channels);
  oiio::TypeDesc type = oiio::TypeDesc::UINT8;
  if (o.bits == 16) type = o.format == Format::kExr ? oiio::TypeDesc::HALF : oiio::TypeDesc::UINT16;
  if (o.bits == 32) type = oiio::TypeDesc::FLOAT;
  oiio::ImageSpec spec(width, height, wc, type);
  if (wc == 2 || wc == 4) spec.alpha_channel = wc - 1;
  switch (o.format) {
    case Format::kPng:
      spec.attribute("png:compressionLevel", o.compression);
      break;
    case Format::kJpeg:
      spec.attribute("Compression", "jpeg:" + std::to_string(o.quality));
      break;
    case Format::kTiff:
    case Format::kExr:
      spec.attribute("Compression", "zip");
      break;
    case Format::kRaw:
      break;
  }
  spec.attribute("oiio:UnassociatedAlpha", 1);
  // No time of writing in the file (TIFF DateTime, EXR capDate): the same image must give the
  // same bytes whenever it is encoded.
  spec.attribute("DateTime", "");
  if (!out.open(name, spec))
    return Status::IoError("cannot write the image: " + first_line(out.geterror()));
  std::vector<float> row(static_cast<size_t>(width) * channels);
  std::vector<float> packed(wc == channels ? 0 : static_cast<size_t>(width) * wc);
  for (int y = 0; y < height; ++y) {
    rows(y, row.data());
    const float* data = row.data();
    if (!packed.empty()) {
      for (int x = 0; x < width; ++x) {
        std::copy_n(&row[static_cast<size_t>(x) * channels], wc,
                    &packed[static_cast<size_t>(x) * wc]);
      }
      data = packed.data();
    }
    if (!out.write_scanline(y, 0, oiio::TypeDesc::FLOAT, data)) {
      return Status::IoError("cannot write the image: " + first_line(out.geterror()));
    }
  }
  if (!out.close())
    return Status::IoError("cannot finish the image: " + first_line(out.geterror()));
  return Status::Ok();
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

Result<ImageHeader> read_header_of(std::span<const unsigned char> bytes) {
  BoundedMemReader proxy(bytes);
  BLENDTILE_ASSIGN_OR_RETURN(std::unique_ptr<oiio::ImageInput> in, open_reader(bytes, proxy));
  const oiio::ImageSpec& spec = in->spec();
  ImageHeader h{spec.width, spec.height, spec.nchannels, static_cast<int>(spec.format.size() * 8),
                in->format_name()};
  in->close();
  return h;
}

Result<Image> decode_image_of(std::span<const unsigned char> bytes, const DecodeOptions& options) {
  BoundedMemReader proxy(bytes);
  BLENDTILE_ASSIGN_OR_RETURN(std::unique_ptr<oiio::ImageInput> in, open_reader(bytes, proxy));
  const oiio::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1) {
    return Status::CorruptData("the image header declares no usable 2-D size");
  }
  const int64_t pixels = static_cast<int64_t>(spec.width) * spec.height;
  if (spec.width > options.max_side || spec.height > options.max_side) {
    return Status::TooLarge("the image is " + std::to_string(spec.width) + "x" +
                                std::to_string(spec.height) + "; no side may be over " +
                                std::to_string(options.max_side) + " pixels",
                            "image");
  }
  if (pixels > options.max_pixels) {
    return Status::TooLarge("the image is " + std::to_string(spec.width) + "x" +
                                std::to_string(spec.height) + " (" + std::to_string(pixels) +
                                " pixels); the limit is " + std::to_string(options.max_pixels) +
                                " pixels",
                            "image");
  }
  const int channels = std::min(spec.nchannels, 4);
  Image image(spec.width, spec.height, channels);
  const bool ok = in->read_image(0, 0, 0, channels, oiio::TypeDesc::FLOAT, image.data());
  const std::string error = in->geterror();
  if (!ok || !error.empty()) {
    return Status::CorruptData("the " + std::string(in->format_name()) +
                               " image is damaged or truncated: " + first_line(error));
  }
  for (size_t i = 0; i < static_cast<size_t>(pixels) * channels; ++i) {
    if (!std::isfinite(image.data()[i])) image.data()[i] = 0.0f;
  }
  return image;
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
    return Status::InvalidArgument("output", std::move(message));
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
  return without_exceptions([&]() -> Result<ImageHeader> { return read_header_of(bytes); });
}

Result<Image> decode_image(std::span<const unsigned char> bytes, const DecodeOptions& options) {
  return without_exceptions([&]() -> Result<Image> { return decode_image_of(bytes, options); });
}

Result<Bytes> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::NotFound("cannot open '" + path + "'");
  Bytes bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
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
  if (o.quality < 1 || o.quality > 100) {
    return Status::InvalidArgument("quality", "must be from 1 to 100");
  }
  return Status::Ok();
}

Result<Bytes> encode_rows(int width, int height, int channels, const RowSource& rows,
                          const EncodeOptions& o) {
  BLENDTILE_RETURN_IF_ERROR(validate(o, channels));
  if (o.format == Format::kRaw) return raw_bytes(width, height, channels, rows);
  Bytes buffer;
  oiio::Filesystem::IOVecOutput proxy(buffer);
  const std::string name = "memory." + std::string(oiio_extension(o.format));
  configure_oiio_once();
  auto out = oiio::ImageOutput::create(name, &proxy);
  if (!out) return Status::Unsupported("no encoder for " + std::string(format_name(o.format)));
  BLENDTILE_RETURN_IF_ERROR(write_rows(*out, name, width, height, channels, rows, o));
  return buffer;
}

Status encode_rows_to_file(const std::string& path, int width, int height, int channels,
                           const RowSource& rows, const EncodeOptions& o) {
  BLENDTILE_RETURN_IF_ERROR(validate(o, channels));
  if (o.format == Format::kRaw) return write_file(path, raw_bytes(width, height, channels, rows));
  configure_oiio_once();
  auto out = oiio::ImageOutput::create(oiio_extension(o.format));
  if (!out) return Status::Unsupported("no encoder for " + std::string(format_name(o.format)));
  return write_rows(*out, path, width, height, channels, rows, o);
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
  Image image(width, height, channels);
  std::memcpy(image.data(), bytes.data(), expected);
  return image;
}

void set_codec_limits(int64_t max_pixels) {
  g_header_pixel_limit = max_pixels;
  const int64_t mb = std::max<int64_t>(1, (max_pixels * 4 * sizeof(float)) >> 20);
  oiio::attribute("limits:imagesize_MB", static_cast<int>(std::min<int64_t>(mb, 1 << 30)));
}

}  // namespace blendtile
