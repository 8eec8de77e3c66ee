// Checks of an image file's container before any decoder sees it, each for a way a decoder was
// made to allocate from a header before finding the file short (found by fuzz/decode_fuzzer):
// every PNG chunk and EXR attribute must fit in the bytes given; an EXR attribute of a
// fixed-size type, a channel list and a preview must have exactly their size (OpenEXR reads them
// by type); an EXR's offset table must fit; and its data window must be within the pixel limit,
// as OpenEXR sizes its decompression buffers from it when the file is opened. Thread-safe: pure
// functions.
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
