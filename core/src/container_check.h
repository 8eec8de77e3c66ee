// Checks of an image file's container before any decoder sees it: every length it declares must
// fit in the bytes actually given, and an EXR's size must be within the pixel limit, as OpenEXR
// sizes its decompression buffers from the header when the file is opened (a 622-byte EXR asked
// for 640 MB). libpng allocates an unknown chunk at its declared length, and
// OpenEXR its offset table from the declared data window, before either finds the file too short:
// a 90-byte PNG or a 324-byte EXR made them allocate 2 GB (found by fuzz/decode_fuzzer). Thread-
// safe: pure functions.
#pragma once

#include <span>
#include <string_view>

#include "blendtile/status.h"

namespace blendtile {

// `format` is the sniffed OpenImageIO extension ("png", "exr", …); formats without a check here
// pass. Fails with kCorruptData naming what does not fit, or kTooLarge for an EXR whose data
// window is over `max_pixels` or whose channels times one chunk's lines of width are over four
// times that.
Status check_container(std::span<const unsigned char> bytes, std::string_view format,
                       int64_t max_pixels);

}  // namespace blendtile
