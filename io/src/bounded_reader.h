// An OpenImageIO reader over bytes in memory that never reads outside them.
// OpenImageIO 2.4's IOMemReader copies from before its buffer when a decoder seeks to a negative
// offset, which a damaged EXR offset table makes OpenEXR do (found by fuzz/decode_fuzzer; the
// input is fuzz/corpus/decode/exr-negative-offset). Not thread-safe: one reader per decode.
#pragma once

#include <OpenImageIO/filesystem.h>

#include <algorithm>
#include <cstring>
#include <span>

namespace blendtile {

// An IOMemReader (so readers that take its buffer directly, like JPEG's, still do) whose reads
// are clamped to the buffer whatever the offset.
class BoundedMemReader final : public OIIO::Filesystem::IOMemReader {
 public:
  // `bytes` must outlive the reader.
  explicit BoundedMemReader(std::span<const unsigned char> bytes)
      : IOMemReader(bytes.data(), bytes.size()) {}

  bool seek(int64_t offset) override {
    if (offset < 0) return false;
    m_pos = offset;
    return true;
  }
  size_t read(void* buf, size_t size) override {
    const size_t n = pread(buf, size, m_pos);
    m_pos += static_cast<int64_t>(n);
    return n;
  }
  size_t pread(void* buf, size_t size, int64_t offset) override {
    const int64_t end = m_buf.size();  // OpenImageIO's span has a signed size
    if (offset < 0 || offset >= end) return 0;
    const size_t n = std::min(size, static_cast<size_t>(end - offset));
    std::memcpy(buf, m_buf.data() + offset, n);
    return n;
  }
};

}  // namespace blendtile
