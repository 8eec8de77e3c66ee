// A deflate (RFC 1951) encoder for data whose repeats the caller already knows: instead of
// searching for matches, it is told, for ranges of each chunk, how far back the same bytes are
// expected, checks that they are, and emits a match wherever they are (literals elsewhere), with a
// dynamic Huffman code per block. A wrong hint costs compression, never correctness. Used for
// maps, whose cells repeat at distances the layout gives (map_encode.h). Not thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace blendtile {

struct DeflateHint {
  uint32_t begin = 0;  // bytes [begin, end) of the chunk passed to add()
  uint32_t end = 0;
  uint32_t distance = 0;  // how far back in the stream the same bytes are expected, 1 … 32768
};

class HintedDeflater {
 public:
  // Symbols (literals and matches) per block; the bytes depend on it. A block's codes take up to
  // 6 bytes a symbol of scratch space, allocated once per stream.
  static constexpr size_t kDefaultBlockSymbols = size_t{1} << 16;

  explicit HintedDeflater(size_t block_symbols = kDefaultBlockSymbols);

  // Appends `data` to the stream. `hints` are sorted by begin; hints over the same bytes are
  // alternatives (the longest match among them is taken), and otherwise they do not overlap.
  void add(std::span<const unsigned char> data, std::span<const DeflateHint> hints);
  // Ends the stream (the final block); add() may not be called after.
  void finish();
  // Starts a new stream, as a new deflater of `block_symbols` would, keeping the buffers.
  void reset(size_t block_symbols = kDefaultBlockSymbols);
  // Ends the current block without ending the stream and brings the output to a byte boundary
  // (an empty stored block, as zlib's Z_SYNC_FLUSH), where another stream's blocks may follow.
  void sync();

  // Compressed bytes produced so far; the caller may take them and clear() the vector.
  std::vector<unsigned char>& output() { return out_; }

  // The fast path (the default) compares bytes sixteen at a time with SIMD, and where no hint
  // matches at a byte, looks for the next byte where one could and codes the bytes between as
  // literals at once. The plain path compares eight bytes at a time and tries the hints at every
  // byte: the same stream (tests compare the two).
  void set_plain(bool plain) { plain_ = plain; }

 private:
  // The first byte after i of the chunk `a` (n bytes, `base` bytes of stream before it) where
  // one of `hints` (from those that may cover i on) could start a match, or where they change.
  static uint32_t next_candidate(const unsigned char* a, uint32_t n, uint32_t i,
                                 std::span<const DeflateHint> hints, size_t base);
  void emit_literals(const unsigned char* bytes, uint32_t count);
  void emit_match(uint32_t length, uint32_t distance);
  void flush_block(bool final);

  std::vector<unsigned char> window_;  // the stream's last bytes, at least 32 KiB when available
  // The current block: runs of literals (a count; the bytes are in literals_) and matches (flag
  // bit 31), and how many symbols they make (a literal or a match each).
  std::vector<uint32_t> tokens_;
  std::vector<unsigned char> literals_;
  size_t block_symbols_limit_;
  size_t block_symbols_ = 0;
  std::array<uint32_t, 286> lit_freq_{};  // the block's length symbol counts (literals: at flush)
  std::array<uint32_t, 30> dist_freq_{};  // and its distance symbol counts
  std::vector<unsigned char> out_;
  std::unique_ptr<unsigned char[]> scratch_;  // a block's codes, before they join out_
  size_t scratch_size_ = 0;
  uint64_t bit_buffer_ = 0;
  int bit_count_ = 0;
  bool plain_ = false;
};

// Appends `data` coded with Huffman codes alone (as zlib's Z_HUFFMAN_ONLY): the bytes a new
// HintedDeflater gives for add(data, {}) and then finish() when `last`, else sync(), without its
// copies of the data. Thread-safe.
void deflate_literals(std::span<const unsigned char> data, bool last,
                      std::vector<unsigned char>& out);

}  // namespace blendtile
