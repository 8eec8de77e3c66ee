#include "container_check.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace blendtile {
namespace {

uint32_t be32(const unsigned char* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | p[3];
}
int32_t le32(const unsigned char* p) {
  return static_cast<int32_t>(uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 |
                              uint32_t{p[3]} << 24);
}

// PNG: the signature, then chunks of length, type, data, CRC, up to IEND; IHDR first.
Status check_png(std::span<const unsigned char> b) {
  size_t at = 8;
  for (bool first = true;; first = false) {
    if (b.size() - at < 12) return Status::CorruptData("the PNG file ends inside a chunk header");
    const uint32_t length = be32(&b[at]);
    const std::string_view type(reinterpret_cast<const char*>(&b[at + 4]), 4);
    if (length > 0x7fffffffu || length > b.size() - at - 12) {
      return Status::CorruptData("the PNG " + std::string(type) + " chunk declares " +
                                 std::to_string(length) + " bytes; the file holds fewer");
    }
    if (first && (type != "IHDR" || length != 13)) {
      return Status::CorruptData("the PNG file does not start with its IHDR chunk");
    }
    if (type == "IEND") return Status::Ok();
    at += 12 + length;
  }
}

// OpenEXR: magic, version, then one header (several for a multi-part file) of attributes, then
// each part's offset table of 8-byte entries.
struct ExrPart {
  bool has_window = false;
  int64_t width = 0;
  int64_t height = 0;
  int compression = -1;
  int64_t tile_x = 0;
  int64_t tile_y = 0;
  int64_t chunk_count = -1;  // multi-part files say it
  int64_t channels = 0;
};

// Channels in a chlist value: (name, pixel type, pLinear, reserved, x and y sampling) each, then
// a NUL; -1 unless that ends exactly at the value's end (OpenEXR reads the list, not the size).
int64_t count_channels(const unsigned char* value, size_t size) {
  int64_t n = 0;
  size_t at = 0;
  while (at < size && value[at] != 0) {
    while (at < size && value[at] != 0) ++at;  // the name
    at += 1 + 16;
    ++n;
  }
  return at + 1 == size ? n : -1;
}

// The size a value of a fixed-size attribute type must have; 0 for the others. OpenEXR reads
// such values by their type, whatever size the file gives, so a wrong one would part its reading
// of the header from this check's.
size_t fixed_size_of(const std::string& type) {
  static const std::map<std::string, size_t> kSizes = {
      {"box2i", 16}, {"box2f", 16},         {"compression", 1}, {"lineOrder", 1},
      {"envmap", 1}, {"deepImageState", 1}, {"float", 4},       {"int", 4},
      {"double", 8}, {"rational", 8},       {"timecode", 8},    {"v2i", 8},
      {"v2f", 8},    {"v2d", 16},           {"v3i", 12},        {"v3f", 12},
      {"v3d", 24},   {"m33f", 36},          {"m33d", 72},       {"m44f", 64},
      {"m44d", 128}, {"tiledesc", 9},       {"keycode", 28},    {"chromaticities", 32}};
  auto it = kSizes.find(type);
  return it == kSizes.end() ? 0 : it->second;
}

// A preview image's value is its width, height and then width × height RGBA bytes; OpenEXR
// allocates from the two numbers.
bool preview_fits(const unsigned char* value, size_t size) {
  if (size < 8) return false;
  const uint64_t w = static_cast<uint32_t>(le32(value)), h = static_cast<uint32_t>(le32(value + 4));
  return w <= size && h <= size && w * h * 4 == size - 8;  // w, h ≤ size: no overflow
}

// Scan lines per chunk for each compression (OpenEXR's table); unknown: the largest.
int64_t lines_per_chunk(int compression) {
  switch (compression) {
    case 0:  // none
    case 1:  // rle
    case 2:  // zips
      return 1;
    case 3:  // zip
    case 5:  // pxr24
      return 16;
    case 4:  // piz
    case 6:  // b44
    case 7:  // b44a
    case 8:  // dwaa
      return 32;
    default:  // dwab and anything newer
      return 256;
  }
}

// Reads a NUL-terminated name of at most `limit` characters at `at`.
bool read_name(std::span<const unsigned char> b, size_t& at, size_t limit, std::string& name) {
  name.clear();
  while (at < b.size() && b[at] != 0) {
    if (name.size() == limit) return false;
    name.push_back(static_cast<char>(b[at++]));
  }
  if (at == b.size()) return false;
  ++at;  // the NUL
  return true;
}

Status check_exr(std::span<const unsigned char> b, int64_t max_pixels) {
  if (b.size() < 8) return Status::CorruptData("the EXR file ends inside its version field");
  const uint32_t flags = static_cast<uint32_t>(le32(&b[4]));
  const bool tiled = flags & 0x200, long_names = flags & 0x400, multipart = flags & 0x1000;
  const size_t name_limit = long_names ? 255 : 31;
  const Status truncated = Status::CorruptData("the EXR header does not fit in the file");
  std::vector<ExrPart> parts;
  size_t at = 8;
  for (;;) {
    if (at >= b.size()) return truncated;
    if (multipart && !parts.empty() && b[at] == 0) {  // the empty header ends the list
      ++at;
      break;
    }
    ExrPart part;
    std::string name, type;
    // A name given twice is refused: OpenEXR and this check could each take a different one
    // (fuzz/corpus/decode/exr-two-data-windows).
    std::set<std::string> seen;
    for (;;) {
      if (at >= b.size()) return truncated;
      if (b[at] == 0) {  // the header's end
        ++at;
        break;
      }
      if (!read_name(b, at, name_limit, name) || !read_name(b, at, name_limit, type) ||
          b.size() - at < 4) {
        return truncated;
      }
      if (!seen.insert(name).second) {
        return Status::CorruptData("the EXR header gives " + name.substr(0, 40) + " twice");
      }
      const int32_t size = le32(&b[at]);
      at += 4;
      if (size < 0 || static_cast<size_t>(size) > b.size() - at) {
        return Status::CorruptData("the EXR attribute " + name.substr(0, 40) + " declares " +
                                   std::to_string(size) + " bytes; the file holds fewer");
      }
      const unsigned char* value = &b[at];
      const size_t fixed = fixed_size_of(type);
      const int64_t channels =
          type == "chlist" ? count_channels(value, static_cast<size_t>(size)) : 0;
      if ((fixed > 0 && static_cast<size_t>(size) != fixed) || channels < 0 ||
          (type == "preview" && !preview_fits(value, static_cast<size_t>(size)))) {
        return Status::CorruptData("the EXR attribute " + name.substr(0, 40) + " of type " +
                                   type.substr(0, 40) + " has the wrong size");
      }
      if (name == "dataWindow" && type == "box2i") {
        part.has_window = true;
        part.width = int64_t{le32(value + 8)} - le32(value) + 1;
        part.height = int64_t{le32(value + 12)} - le32(value + 4) + 1;
      } else if (name == "compression" && type == "compression") {
        part.compression = value[0];
      } else if (name == "tiles" && type == "tiledesc") {
        part.tile_x = static_cast<uint32_t>(le32(value));
        part.tile_y = static_cast<uint32_t>(le32(value + 4));
      } else if (name == "channels" && type == "chlist") {
        part.channels = channels;
      } else if (name == "chunkCount" && type == "int") {
        part.chunk_count = le32(value);
      }
      at += static_cast<size_t>(size);
    }
    parts.push_back(part);
    if (!multipart) break;
  }

  // The offset tables must fit in what is left of the file.
  int64_t chunks = 0;
  for (const ExrPart& p : parts) {
    if (!p.has_window || p.width <= 0 || p.height <= 0) {
      return Status::CorruptData("the EXR header declares no usable data window");
    }
    int64_t n = 0;
    if (p.chunk_count >= 0) {
      n = p.chunk_count;
    } else if (tiled || p.tile_x > 0) {
      if (p.tile_x <= 0 || p.tile_y <= 0) {
        return Status::CorruptData("the EXR tile size is not usable");
      }
      n = ((p.width + p.tile_x - 1) / p.tile_x) * ((p.height + p.tile_y - 1) / p.tile_y);
    } else {
      const int64_t lines = lines_per_chunk(p.compression);
      n = (p.height + lines - 1) / lines;
    }
    chunks += n;
    if (chunks > static_cast<int64_t>((b.size() - at) / 8)) {
      return Status::CorruptData("the EXR offset table (" + std::to_string(chunks) +
                                 " chunks) does not fit in the file");
    }
  }
  for (const ExrPart& p : parts) {
    const int64_t lines = p.tile_y > 0 ? p.tile_y : lines_per_chunk(p.compression);
    const int64_t channels = std::max<int64_t>(1, p.channels);
    if (p.width > max_pixels / p.height ||
        p.width > 4 * max_pixels / (channels * std::min<int64_t>(lines, p.height))) {
      return Status::TooLarge("image", "the EXR image is " + std::to_string(p.width) + "x" +
                                           std::to_string(p.height) + " with " +
                                           std::to_string(channels) + " channels; the limit is " +
                                           std::to_string(max_pixels) + " pixels");
    }
  }
  return Status::Ok();
}

}  // namespace

Status check_container(std::span<const unsigned char> bytes, std::string_view format,
                       int64_t max_pixels) {
  if (format == "png") return check_png(bytes);
  if (format == "exr") return check_exr(bytes, max_pixels);
  return Status::Ok();
}

}  // namespace blendtile
