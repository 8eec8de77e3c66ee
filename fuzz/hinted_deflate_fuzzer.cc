// libFuzzer target: the hinted deflater (io/src/hinted_deflate.h) on a stream the input
// describes: chunks of the input's own bytes, of pseudo-random bytes over a small alphabet, or of
// earlier stream bytes copied from a distance with a few changed, each chunk with hints of random
// ranges and distances (the true distance, a near one, or any, beyond the window too), and the
// output taken in pieces as the map encoder takes it. Checks that zlib inflates the stream to
// exactly the bytes added, and that nothing follows the final block.
#include <zlib.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include "hinted_deflate.h"

namespace {

using ByteVector = std::vector<unsigned char>;

// Past this the stream ends: room for several blocks (a block is 65,536 symbols), and quick.
constexpr size_t kMaxStream = size_t{512} << 10;

void require(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "hinted_deflate_fuzzer: %s\n", what);
  std::abort();
}

// The input read from the front, little-endian; 0 once it is used up.
class Input {
 public:
  Input(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool empty() const { return at_ == size_; }
  uint32_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  uint32_t u16() { return byte() | byte() << 8; }
  uint32_t u32() { return u16() | u16() << 16; }
  // Up to `n` of the input's bytes.
  std::span<const uint8_t> bytes(size_t n) {
    n = std::min(n, size_ - at_);
    std::span<const uint8_t> s(data_ + at_, n);
    at_ += n;
    return s;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t at_ = 0;
};

uint64_t splitmix(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The next chunk, appended to `stream` too; `distance` is how far back it repeats (0: nowhere).
ByteVector next_chunk(Input& in, const ByteVector& stream, uint32_t& distance) {
  ByteVector chunk;
  distance = 0;
  switch (in.byte() % 3) {
    case 0: {  // the input's own bytes
      std::span<const uint8_t> b = in.bytes(in.u16() % 4096);
      chunk.assign(b.begin(), b.end());
      break;
    }
    case 1: {  // pseudo-random bytes over an alphabet of 1 … 256 values
      const uint32_t alphabet = in.byte() + 1;
      uint64_t state = in.u32();
      chunk.resize(in.u32() % (size_t{96} << 10));
      for (auto& b : chunk) b = static_cast<unsigned char>(splitmix(state) % alphabet);
      break;
    }
    default: {  // a copy from `distance` back (overlapping when shorter than the chunk), edited
      if (stream.empty()) break;
      distance = 1 + in.u32() % std::min<size_t>(stream.size(), 40000);
      chunk.resize(in.u32() % (size_t{64} << 10));
      for (size_t i = 0; i < chunk.size(); ++i) {
        chunk[i] = i < distance ? stream[stream.size() - distance + i] : chunk[i - distance];
      }
      for (uint32_t edits = in.byte() % 16; edits > 0 && !chunk.empty(); --edits) {
        chunk[in.u32() % chunk.size()] = static_cast<unsigned char>(in.byte());
      }
      break;
    }
  }
  return chunk;
}

// Hints over `n` bytes, sorted by begin as add() requires; ranges may overlap and run past n.
std::vector<blendtile::DeflateHint> hints_for(Input& in, uint32_t n, uint32_t distance) {
  std::vector<blendtile::DeflateHint> hints(in.byte() % 64);
  for (auto& h : hints) {
    h.begin = in.u32() % (n + 1);
    h.end = h.begin + in.u32() % (n + 300);
    switch (in.byte() % 3) {
      case 0:
        h.distance = distance;
        break;
      case 1:
        h.distance = distance + in.byte() - 128;
        break;
      default:
        h.distance = in.u32() % 70000;
        break;
    }
  }
  std::stable_sort(hints.begin(), hints.end(),
                   [](const auto& a, const auto& b) { return a.begin < b.begin; });
  return hints;
}

ByteVector inflate_raw(const ByteVector& compressed, size_t expected) {
  ByteVector out(expected + 1);
  z_stream z{};
  require(inflateInit2(&z, -15) == Z_OK, "inflateInit2 failed");
  z.next_in = const_cast<Bytef*>(compressed.data());
  z.avail_in = static_cast<uInt>(compressed.size());
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  require(inflate(&z, Z_FINISH) == Z_STREAM_END, "zlib does not inflate the stream");
  require(z.avail_in == 0, "bytes follow the final block");
  out.resize(z.total_out);
  inflateEnd(&z);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Input in(data, size);
  blendtile::HintedDeflater deflater;
  ByteVector stream, compressed;
  while (!in.empty() && stream.size() < kMaxStream) {
    uint32_t distance = 0;
    ByteVector chunk = next_chunk(in, stream, distance);
    chunk.resize(std::min(chunk.size(), kMaxStream - stream.size()));
    const auto hints = hints_for(in, static_cast<uint32_t>(chunk.size()), distance);
    deflater.add(chunk, hints);
    stream.insert(stream.end(), chunk.begin(), chunk.end());
    const uint32_t action = in.byte();
    if (action % 8 == 1) deflater.sync();  // a byte boundary, as the band writer's chunks end
    if (action % 4 == 0) {                 // take the output so far, as encode_map does
      compressed.insert(compressed.end(), deflater.output().begin(), deflater.output().end());
      deflater.output().clear();
    }
  }
  deflater.finish();
  compressed.insert(compressed.end(), deflater.output().begin(), deflater.output().end());
  require(inflate_raw(compressed, stream.size()) == stream,
          "the stream inflates to other bytes than were added");
  return 0;
}
