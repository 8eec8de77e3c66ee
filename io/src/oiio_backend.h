// The OpenImageIO side of the codecs, built as a module of its own (blendtile_oiio.so) and loaded
// on first use. OpenImageIO as Debian builds it pulls in some 260 shared libraries whose loading
// costs about 160 ms and 130 MB of resident memory per process; PNG and raw work never needs them,
// so a command that maps a PNG tile into a PNG map does not pay for them. The module and the core
// come from one build (one compiler, one standard library), so C++ types cross the boundary.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "blendtile/codec.h"
#include "blendtile/plane.h"
#include "blendtile/status.h"
#include "codec_internal.h"

namespace blendtile {

// Every function follows codec.h's rules (never throws, limits checked on the header). The bytes
// handed to read_header and decode have passed check_container already.
struct OiioBackend {
  int abi;  // kOiioBackendAbi
  // `extension` names the format the bytes were sniffed as: "jpg", "tif", "exr" or "png".
  Result<ImageHeader> (*read_header)(std::span<const unsigned char> bytes,
                                     const std::string& extension);
  Result<Image> (*decode)(std::span<const unsigned char> bytes, const std::string& extension,
                          const DecodeOptions& options);
  // decode's floats row by row into `request` (codec_internal.h), read in bands of scan lines.
  Status (*decode_rows)(std::span<const unsigned char> bytes, const std::string& extension,
                        const DecodeOptions& options, const RowRequest& request);
  Result<Bytes> (*encode)(int width, int height, int channels, const RowSource& rows,
                          const EncodeOptions& options);
  Status (*encode_to_file)(const std::string& path, int width, int height, int channels,
                           const RowSource& rows, const EncodeOptions& options);
  // OpenImageIO's own decode limit, from the largest image accepted (set_codec_limits).
  void (*set_limits)(int64_t max_pixels);
};

// Bumped whenever OiioBackend or a type it passes changes.
inline constexpr int kOiioBackendAbi = 3;

}  // namespace blendtile

// The module's one export.
extern "C" const blendtile::OiioBackend* blendtile_oiio_backend();

namespace blendtile {

// The loaded module, loading it on the first call (thread-safe). Looks in order at
// $BLENDTILE_CODEC_MODULE, beside the running program (../lib/blendtile/), the build tree, and
// the install prefix. Fails with kUnsupported, naming what was tried, when none loads.
Result<const OiioBackend*> oiio_backend();

// The path oiio_backend() would load from first, without loading it: the first candidate that
// exists. kUnsupported, naming the places looked at, if none does.
Result<std::string> oiio_module_path();

}  // namespace blendtile
