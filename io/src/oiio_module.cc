// The OpenImageIO codec module (oiio_backend.h): JPEG, TIFF and OpenEXR, and PNG when
// png_via_openimageio asks for it.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "bounded_reader.h"
#include "codec_internal.h"
#include "oiio_backend.h"

namespace blendtile {
namespace {

namespace oiio = OIIO;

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

std::string oiio_extension(Format f) {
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

// A decoder's message cut to its first line and 160 bytes, for a problem's detail.
std::string first_line(std::string s) {
  s = s.substr(0, s.find('\n'));
  if (s.size() > 160) s = s.substr(0, 160) + "…";
  return s;
}

// Channels actually written: JPEG carries no alpha, so it is dropped there.
int written_channels(Format f, int channels) {
  if (f == Format::kJpeg && (channels == 2 || channels == 4)) return channels - 1;
  return channels;
}

// OpenImageIO's readers may throw from inside (GIF's threw std::length_error on a damaged file,
// fuzz/corpus/decode/gif-length-error, which would have ended the process). core never throws
// across its API, so every call into OpenImageIO runs under this, returning `failure`: for a
// decode the image's fault (kCorruptData), for an encode not (kInternal, kIoError).
template <typename F>
auto without_exceptions(F&& call, Status failure) -> decltype(call()) {
  try {
    return call();
  } catch (...) {
    return failure;
  }
}
const Status kDecoderFailed = Status::CorruptData("the image is damaged: its decoder failed");

// Opens an OpenImageIO reader on in-memory bytes. The proxy must outlive the reader.
Result<std::unique_ptr<oiio::ImageInput>> open_reader(const std::string& ext,
                                                      BoundedMemReader& proxy) {
  configure_oiio_once();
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

Result<ImageHeader> read_header_of(std::span<const unsigned char> bytes, const std::string& ext) {
  BoundedMemReader proxy(bytes);
  BLENDTILE_ASSIGN_OR_RETURN(std::unique_ptr<oiio::ImageInput> in, open_reader(ext, proxy));
  const oiio::ImageSpec& spec = in->spec();
  ImageHeader h{spec.width, spec.height, spec.nchannels, static_cast<int>(spec.format.size() * 8),
                in->format_name()};
  in->close();
  return h;
}

// The reader of `proxy`'s bytes, its header checked against the decode limits; `proxy` must
// outlive it.
Result<std::unique_ptr<oiio::ImageInput>> open_checked(const std::string& ext,
                                                       BoundedMemReader& proxy,
                                                       const DecodeOptions& options) {
  BLENDTILE_ASSIGN_OR_RETURN(std::unique_ptr<oiio::ImageInput> in, open_reader(ext, proxy));
  const oiio::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1) {
    return Status::CorruptData("the image header declares no usable 2-D size");
  }
  BLENDTILE_RETURN_IF_ERROR(check_decode_size(spec.width, spec.height, options));
  return in;
}

Result<Image> decode_of(std::span<const unsigned char> bytes, const std::string& ext,
                        const DecodeOptions& options) {
  BoundedMemReader proxy(bytes);
  BLENDTILE_ASSIGN_OR_RETURN(std::unique_ptr<oiio::ImageInput> in,
                             open_checked(ext, proxy, options));
  const oiio::ImageSpec& spec = in->spec();
  const int channels = std::min(spec.nchannels, 4);
  Image image(spec.width, spec.height, channels);
  const bool ok = in->read_image(0, 0, 0, channels, oiio::TypeDesc::FLOAT, image.data());
  const std::string error = in->geterror();
  if (!ok || !error.empty()) {
    return Status::CorruptData("the " + std::string(in->format_name()) +
                               " image is damaged or truncated: " + first_line(error));
  }
  const size_t n = static_cast<size_t>(spec.width) * spec.height * channels;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(image.data()[i])) image.data()[i] = 0.0f;
  }
  return image;
}

// Scan lines read at a time by decode_rows: a band of a 4096-pixel RGB image is 3 MB of floats.
constexpr int kBandRows = 64;

Status decode_rows_of(std::span<const unsigned char> bytes, const std::string& ext,
                      const DecodeOptions& options, const RowRequest& request) {
  BoundedMemReader proxy(bytes);
  BLENDTILE_ASSIGN_OR_RETURN(std::unique_ptr<oiio::ImageInput> in,
                             open_checked(ext, proxy, options));
  const oiio::ImageSpec& spec = in->spec();
  const int channels = std::min(spec.nchannels, 4);
  BLENDTILE_ASSIGN_OR_RETURN(RowWindow window, request.start(spec.width, spec.height, channels));
  const size_t row_floats = static_cast<size_t>(spec.width) * channels;
  std::vector<float> band(row_floats * std::min(kBandRows, window.y1 - window.y0));
  const size_t first = static_cast<size_t>(window.x0) * channels;
  const size_t used = static_cast<size_t>(window.x1 - window.x0) * channels;
  for (int y0 = window.y0; y0 < window.y1; y0 += kBandRows) {
    const int y1 = std::min(y0 + kBandRows, window.y1);
    const bool ok = in->read_scanlines(0, 0, spec.y + y0, spec.y + y1, 0, 0, channels,
                                       oiio::TypeDesc::FLOAT, band.data());
    const std::string error = in->geterror();
    if (!ok || !error.empty()) {
      return Status::CorruptData("the " + std::string(in->format_name()) +
                                 " image is damaged or truncated: " + first_line(error));
    }
    for (int y = y0; y < y1; ++y) {
      float* row = band.data() + (y - y0) * row_floats + first;
      for (size_t i = 0; i < used; ++i) {
        if (!std::isfinite(row[i])) row[i] = 0.0f;
      }
      request.row(y, row);
    }
  }
  return Status::Ok();
}

// Writes all rows through `out`, already created (with its proxy, if any), to `name`.
Status write_rows(oiio::ImageOutput& out, const std::string& name, int width, int height,
                  int channels, const RowSource& rows, const EncodeOptions& o) {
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

Result<Bytes> encode(int width, int height, int channels, const RowSource& rows,
                     const EncodeOptions& o) {
  configure_oiio_once();
  Bytes buffer;
  oiio::Filesystem::IOVecOutput proxy(buffer);
  const std::string name = "memory." + oiio_extension(o.format);
  auto out = oiio::ImageOutput::create(name, &proxy);
  if (!out) return Status::Unsupported("no encoder for " + oiio_extension(o.format));
  BLENDTILE_RETURN_IF_ERROR(write_rows(*out, name, width, height, channels, rows, o));
  return buffer;
}

Status encode_to_file(const std::string& path, int width, int height, int channels,
                      const RowSource& rows, const EncodeOptions& o) {
  configure_oiio_once();
  auto out = oiio::ImageOutput::create(oiio_extension(o.format));
  if (!out) return Status::Unsupported("no encoder for " + oiio_extension(o.format));
  return write_rows(*out, path, width, height, channels, rows, o);
}

void set_limits(int64_t max_pixels) {
  const int64_t mb = std::max<int64_t>(1, (max_pixels * 4 * sizeof(float)) >> 20);
  oiio::attribute("limits:imagesize_MB", static_cast<int>(std::min<int64_t>(mb, 1 << 30)));
}

const OiioBackend kBackend{
    kOiioBackendAbi,
    [](std::span<const unsigned char> b, const std::string& ext) {
      return without_exceptions([&] { return read_header_of(b, ext); }, kDecoderFailed);
    },
    [](std::span<const unsigned char> b, const std::string& ext, const DecodeOptions& o) {
      return without_exceptions([&] { return decode_of(b, ext, o); }, kDecoderFailed);
    },
    [](std::span<const unsigned char> b, const std::string& ext, const DecodeOptions& o,
       const RowRequest& request) {
      return without_exceptions([&] { return decode_rows_of(b, ext, o, request); }, kDecoderFailed);
    },
    [](int width, int height, int channels, const RowSource& rows, const EncodeOptions& o) {
      return without_exceptions([&] { return encode(width, height, channels, rows, o); },
                                Status::Internal("OpenImageIO's encoder failed"));
    },
    [](const std::string& path, int width, int height, int channels, const RowSource& rows,
       const EncodeOptions& o) {
      return without_exceptions(
          [&] { return encode_to_file(path, width, height, channels, rows, o); },
          Status::IoError("cannot write the image: OpenImageIO's encoder failed"));
    },
    set_limits,
};

}  // namespace
}  // namespace blendtile

extern "C" __attribute__((visibility("default"))) const blendtile::OiioBackend*
blendtile_oiio_backend() {
  return &blendtile::kBackend;
}
