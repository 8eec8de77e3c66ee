// Image codecs, in memory and on disk: decode PNG, JPEG, TIFF and OpenEXR (the readers checked
// against hostile input) into float Images scaled to [0, 1] by the format's range; encode PNG 8/16,
// TIFF 8/16/32f, EXR 16 (half)/32 (float), JPEG 8, and raw little-endian float32 (interleaved,
// row-major, no header). PNG goes through libpng; the other formats through OpenImageIO, in a
// module loaded on first use (its libraries cost a process 160 ms and 130 MB to load). Encoders
// take rows from a callback, so a large image never has to exist as a whole. Rules: functions
// never throw; limits are checked on the header, before any pixel buffer is allocated;
// thread-safe (each call uses its own decoder objects); a format that needs the OpenImageIO
// module fails with kUnsupported if the module cannot be loaded.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

using Bytes = std::vector<unsigned char>;

enum class Format { kPng, kTiff, kExr, kJpeg, kRaw };

// "png", "tiff" (or "tif"), "exr", "jpeg" (or "jpg"), "raw" (or "f32").
Result<Format> format_from_name(std::string_view name);
// From a file name's extension: .png .tif .tiff .exr .jpg .jpeg .f32 (else field "path").
Result<Format> format_from_path(std::string_view path);
std::string_view format_name(Format format);
std::string_view content_type(Format format);

struct DecodeOptions {
  // Largest width × height accepted, read from the header before decoding. Default 16 MP.
  int64_t max_pixels = int64_t{16} << 20;
  // Longest side accepted. OpenImageIO reads 64 scan lines at a time whatever the height, so a
  // 986885x1 EXR asked for 505 MB (fuzz/corpus/decode/exr-one-long-line). Default 65536.
  int max_side = 65536;
  // PNG through OpenImageIO's reader instead of libpng's: the same floats, slower to start.
  bool png_via_openimageio = false;
};

struct ImageHeader {
  int width = 0;
  int height = 0;
  int channels = 0;
  int bits = 0;        // per sample as stored: 8, 16, 32 …
  std::string format;  // OpenImageIO's format name: "png", "jpeg", "openexr", …
  bool operator==(const ImageHeader&) const = default;
};

// Reads only the header. Fails with kUnsupported for bytes of no known image format and with
// kCorruptData when the header cannot be read.
Result<ImageHeader> read_header(std::span<const unsigned char> bytes);

// Decodes the first subimage. Alpha stays unassociated (straight). Non-finite samples become 0.
// Fails with kTooLarge when the header declares more than max_pixels.
Result<Image> decode_image(std::span<const unsigned char> bytes, const DecodeOptions& options = {});

// Reads a whole file into memory (kNotFound, kIoError on failure).
Result<Bytes> read_file(const std::string& path);

// A whole file's bytes, mapped read-only where it is a regular file (no copy into a buffer the
// kernel first clears: a 10 MB photograph is paged in from the page cache as it is read), else
// read through the same descriptor to its end (a pipe, a FIFO, a file of /proc). For the CLI,
// which reads a file the user gives while it runs: another process that shrinks the file
// meanwhile ends the run (SIGBUS), and one that rewrites it in place changes what is read, as for
// any mapping. The service reads request bodies, never this. Move-only.
class FileBytes {
 public:
  FileBytes() = default;
  ~FileBytes();
  FileBytes(FileBytes&& other) noexcept;
  FileBytes& operator=(FileBytes&& other) noexcept;
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;

  std::span<const unsigned char> bytes() const {
    return mapped_ != nullptr ? std::span<const unsigned char>(mapped_, size_)
                              : std::span<const unsigned char>(read_);
  }

 private:
  friend Result<FileBytes> map_file(const std::string& path);
  const unsigned char* mapped_ = nullptr;
  size_t size_ = 0;
  Bytes read_;
};

// The file at `path` (kNotFound, kIoError on failure, as read_file).
Result<FileBytes> map_file(const std::string& path);
// Writes a whole file (kIoError on failure). Not atomic; the service's store adds that.
Status write_file(const std::string& path, std::span<const unsigned char> bytes);

struct EncodeOptions {
  Format format = Format::kPng;
  int bits = 8;         // png: 8|16; tiff: 8|16|32 (float); exr: 16 (half)|32; jpeg: 8; raw: 32
  int compression = 6;  // png: zlib level 0–9
  int quality = 92;     // jpeg: 1–100
  // PNG through OpenImageIO's writer instead of libpng's: the same pixels, other bytes (of an
  // 8-bit shade, RGB where the default writer may be indexed, shade_encode.h).
  bool png_via_openimageio = false;
  // Symbols (literals and matches) per deflate block on encode_map's PNG fast path (map_encode.h),
  // 1024 … 2^20: other bytes, the same pixels. The encoder's scratch space is 6 bytes a symbol,
  // so this sets whether it is over a process's malloc mmap threshold.
  int map_deflate_block_symbols = 1 << 16;
};

// Ok, or the offending field ("bits", "compression", "quality", "channels") named.
Status validate(const EncodeOptions& options, int channels);

// Fills `row` with width × channels floats of row y. Called once per row, in order, y = 0 … h−1.
using RowSource = std::function<void(int y, float* row)>;

Result<Bytes> encode_rows(int width, int height, int channels, const RowSource& rows,
                          const EncodeOptions& options);
Status encode_rows_to_file(const std::string& path, int width, int height, int channels,
                           const RowSource& rows, const EncodeOptions& options);

Result<Bytes> encode_plane(const Plane& plane, const EncodeOptions& options);
Result<Bytes> encode_image(const Image& image, const EncodeOptions& options);

// Raw float32 bytes of a width × height × channels image (kCorruptData if the size is wrong).
Result<Image> decode_raw(std::span<const unsigned char> bytes, int width, int height, int channels);

// Lowers OpenImageIO's own decode limit (limits:imagesize_MB) to match max_pixels of 4-channel
// float images, and refuses EXR headers over max_pixels (kTooLarge) before OpenEXR sizes its
// buffers from them; the default is DecodeOptions' default. Process-wide; call once at start-up.
void set_codec_limits(int64_t max_pixels);

// Loads the OpenImageIO module now rather than on first use.
Status load_codec_module();
// Ok if the OpenImageIO module is where it would be loaded from, without loading it (its
// libraries cost some 120 MB of resident memory, which a server of PNG alone need not pay).
Status find_codec_module();

}  // namespace blendtile
