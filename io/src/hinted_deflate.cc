#include "hinted_deflate.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace blendtile {
namespace {

constexpr uint32_t kWindow = 32768;
constexpr uint32_t kMaxMatch = 258;
constexpr uint32_t kMinMatch = 3;
constexpr uint32_t kMatchFlag = 1u << 31;

constexpr std::array<uint16_t, 29> kLengthBase = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                                  15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                                  67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<uint8_t, 29> kLengthExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                  2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr std::array<uint16_t, 30> kDistanceBase = {
    1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
    193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr std::array<uint8_t, 30> kDistanceExtra = {0, 0, 0,  0,  1,  1,  2,  2,  3,  3,
                                                    4, 4, 5,  5,  6,  6,  7,  7,  8,  8,
                                                    9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
// The order in which the code-length code's lengths are sent (RFC 1951 §3.2.7).
constexpr std::array<uint8_t, 19> kCodeLengthOrder = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                                      11, 4,  12, 3, 13, 2, 14, 1, 15};

struct Tables {
  std::array<uint8_t, kMaxMatch + 1> length_code{};  // index into kLengthBase
  std::array<uint8_t, kWindow + 1> distance_code{};  // index into kDistanceBase
  Tables() {
    for (uint32_t len = kMinMatch; len <= kMaxMatch; ++len) {
      int c = 0;
      while (c + 1 < 29 && kLengthBase[c + 1] <= len) ++c;
      length_code[len] = static_cast<uint8_t>(c);
    }
    for (uint32_t d = 1; d <= kWindow; ++d) {
      int c = 0;
      while (c + 1 < 30 && kDistanceBase[c + 1] <= d) ++c;
      distance_code[d] = static_cast<uint8_t>(c);
    }
  }
};
const Tables& tables() {
  static const Tables t;
  return t;
}

// Code lengths of an optimal prefix code for `freq`, none longer than max_bits (the two-queue
// Huffman construction, then lengths over the limit folded back as zlib and miniz do).
// Deterministic: ties are broken by symbol.
std::vector<uint8_t> huffman_lengths(std::span<const uint32_t> freq, int max_bits) {
  std::vector<uint8_t> lengths(freq.size(), 0);
  std::vector<int> symbols;
  for (size_t i = 0; i < freq.size(); ++i) {
    if (freq[i] != 0) symbols.push_back(static_cast<int>(i));
  }
  if (symbols.empty()) return lengths;
  if (symbols.size() == 1) {
    lengths[symbols[0]] = 1;
    return lengths;
  }
  std::stable_sort(symbols.begin(), symbols.end(), [&](int a, int b) { return freq[a] < freq[b]; });
  const int m = static_cast<int>(symbols.size());
  std::vector<uint64_t> weight(2 * m - 1);
  std::vector<int> parent(2 * m - 1, -1);
  for (int k = 0; k < m; ++k) weight[k] = freq[symbols[k]];
  int leaf = 0, inner = m;
  for (int next = m; next < 2 * m - 1; ++next) {
    auto pick = [&] {
      if (leaf < m && (inner >= next || weight[leaf] <= weight[inner])) return leaf++;
      return inner++;
    };
    const int a = pick(), b = pick();
    weight[next] = weight[a] + weight[b];
    parent[a] = parent[b] = next;
  }
  std::vector<int> depth(2 * m - 1, 0);
  for (int k = 2 * m - 3; k >= 0; --k) depth[k] = depth[parent[k]] + 1;
  std::vector<int> count(m + 1, 0);
  int longest = 0;
  for (int k = 0; k < m; ++k) {
    ++count[depth[k]];
    longest = std::max(longest, depth[k]);
  }
  if (longest > max_bits) {
    for (int l = max_bits + 1; l <= longest; ++l) {
      count[max_bits] += count[l];
      count[l] = 0;
    }
    uint32_t kraft = 0;
    for (int l = 1; l <= max_bits; ++l) kraft += static_cast<uint32_t>(count[l]) << (max_bits - l);
    while (kraft != (1u << max_bits)) {
      --count[max_bits];
      for (int l = max_bits - 1; l > 0; --l) {
        if (count[l] != 0) {
          --count[l];
          count[l + 1] += 2;
          break;
        }
      }
      --kraft;
    }
    longest = max_bits;
  }
  // The least frequent symbols (first in `symbols`) take the longest codes.
  int k = 0;
  for (int l = longest; l >= 1; --l) {
    for (int c = 0; c < count[l]; ++c) lengths[symbols[k++]] = static_cast<uint8_t>(l);
  }
  return lengths;
}

// Canonical codes for `lengths` (RFC 1951 §3.2.2), bit-reversed for deflate's LSB-first order.
std::vector<uint16_t> canonical_codes(const std::vector<uint8_t>& lengths) {
  std::array<uint16_t, 16> count{}, next{};
  for (uint8_t l : lengths) ++count[l];
  count[0] = 0;
  uint16_t code = 0;
  for (int bits = 1; bits < 16; ++bits) {
    code = static_cast<uint16_t>((code + count[bits - 1]) << 1);
    next[bits] = code;
  }
  std::vector<uint16_t> codes(lengths.size(), 0);
  for (size_t i = 0; i < lengths.size(); ++i) {
    const int l = lengths[i];
    if (l == 0) continue;
    uint16_t c = next[l]++, reversed = 0;
    for (int b = 0; b < l; ++b) reversed |= static_cast<uint16_t>(((c >> b) & 1) << (l - 1 - b));
    codes[i] = reversed;
  }
  return codes;
}

// How many of the first `limit` bytes at `a` and `b` agree, eight at a time: the plain path.
uint32_t common_length_plain(const unsigned char* a, const unsigned char* b, uint32_t limit) {
  uint32_t k = 0;
  while (k + 8 <= limit) {
    uint64_t x, y;
    std::memcpy(&x, a + k, 8);
    std::memcpy(&y, b + k, 8);
    if (x != y) return k + static_cast<uint32_t>(__builtin_ctzll(x ^ y) / 8);
    k += 8;
  }
  while (k < limit && a[k] == b[k]) ++k;
  return k;
}

// The same, sixteen at a time where SSE2 is there.
uint32_t common_length(const unsigned char* a, const unsigned char* b, uint32_t limit) {
#if defined(__SSE2__)
  uint32_t k = 0;
  for (; k + 16 <= limit; k += 16) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + k));
    const __m128i y = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + k));
    const uint32_t differ =
        ~static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(x, y))) & 0xffff;
    if (differ != 0) return k + static_cast<uint32_t>(__builtin_ctz(differ));
  }
  return k + common_length_plain(a + k, b + k, limit - k);
#else
  return common_length_plain(a, b, limit);
#endif
}

// The first p in [begin, end) where the kMinMatch bytes at a + p equal those `distance` back,
// else end; a[p + 2] must exist for every such p (end + 1 < the data's length).
uint32_t next_match_start(const unsigned char* a, uint32_t distance, uint32_t begin, uint32_t end) {
  uint32_t p = begin;
  const unsigned char* b = a - distance;
#if defined(__SSE2__)
  // Sixteen starts at a time: the bytes at p, p + 1 and p + 2 against theirs `distance` back.
  for (; p + 16 <= end; p += 16) {
    auto equal = [&](uint32_t k) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + k));
      const __m128i y = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + k));
      return static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(x, y)));
    };
    const uint32_t starts = equal(p) & equal(p + 1) & equal(p + 2);
    if (starts != 0) return p + static_cast<uint32_t>(__builtin_ctz(starts));
  }
#endif
  for (; p < end; ++p) {
    if (a[p] == b[p] && a[p + 1] == b[p + 1] && a[p + 2] == b[p + 2]) return p;
  }
  return end;
}

struct CodeLengthSymbol {
  uint8_t symbol;  // 0–15 a length, 16 repeat the previous, 17/18 runs of zeros
  uint8_t extra;   // the repeat count's extra bits' value
};

// The run-length coding of a block's code lengths (RFC 1951 §3.2.7).
std::vector<CodeLengthSymbol> run_length_code(const std::vector<uint8_t>& lengths) {
  std::vector<CodeLengthSymbol> out;
  for (size_t i = 0; i < lengths.size();) {
    const uint8_t l = lengths[i];
    size_t run = 1;
    while (i + run < lengths.size() && lengths[i + run] == l) ++run;
    i += run;
    if (l == 0) {
      while (run >= 11) {
        const size_t r = std::min<size_t>(run, 138);
        out.push_back({18, static_cast<uint8_t>(r - 11)});
        run -= r;
      }
      if (run >= 3) {
        out.push_back({17, static_cast<uint8_t>(run - 3)});
        run = 0;
      }
    } else {
      out.push_back({l, 0});
      --run;
      while (run >= 3) {
        const size_t r = std::min<size_t>(run, 6);
        out.push_back({16, static_cast<uint8_t>(r - 3)});
        run -= r;
      }
    }
    for (; run > 0; --run) out.push_back({l, 0});
  }
  return out;
}

// Bits into memory with room for them all, eight bytes at a time: after each flush() the buffer
// holds under 8 bits, and flush() stores all 8 of its bytes and keeps what did not fill a byte
// (already stored at out[n]): no branch, and room for 56 bits between flushes.
struct BitWriter {
  unsigned char* out;
  size_t n = 0;
  uint64_t buffer = 0;
  int count = 0;
  void add(uint64_t bits, int bit_count) {
    buffer |= bits << count;
    count += bit_count;
  }
  void flush() {
    std::memcpy(out + n, &buffer, 8);  // little-endian: deflate's bit order
    n += static_cast<size_t>(count >> 3);
    buffer >>= count & 56;
    count &= 7;
  }
  void put(uint64_t bits, int bit_count) {  // bit_count ≤ 56
    add(bits, bit_count);
    flush();
  }
  // Up to the byte boundary, with zero bits.
  void pad() {
    n += count > 0 ? 1 : 0;
    buffer = 0;
    count = 0;
  }
};

// The room a block of `symbols` takes in a BitWriter: at most 48 bits a symbol, under 1 KiB of
// header, and 8 bytes of slack.
size_t block_bound(size_t symbols) { return symbols * 6 + 1024 + 8; }
// The same of a block of literals alone: at most 15 bits a literal.
size_t literal_block_bound(size_t literals) { return literals * 2 + 1024 + 8; }

// Adds the counts of the bytes `lit` to freq[0, 256), in eight tables: runs of one byte value
// (filtered maps are full of them) would otherwise wait on the same counter, store after load.
void count_literals(const unsigned char* lit, size_t n, uint32_t* freq) {
  std::array<std::array<uint32_t, 256>, 8> counts{};
  // Eight bytes a load, one to each table.
  size_t j = 0;
  for (; j + 8 <= n; j += 8) {
    uint64_t q;
    std::memcpy(&q, lit + j, 8);
    ++counts[0][q & 0xff];
    ++counts[1][(q >> 8) & 0xff];
    ++counts[2][(q >> 16) & 0xff];
    ++counts[3][(q >> 24) & 0xff];
    ++counts[4][(q >> 32) & 0xff];
    ++counts[5][(q >> 40) & 0xff];
    ++counts[6][(q >> 48) & 0xff];
    ++counts[7][q >> 56];
  }
  for (; j < n; ++j) ++counts[0][lit[j]];
  for (int c = 0; c < 256; ++c) {
    uint32_t sum = 0;
    for (const auto& table : counts) sum += table[c];
    freq[c] += sum;
  }
}

// A block's codes, and its literals' longest.
struct BlockCode {
  std::vector<uint8_t> lit_len, dist_len;
  std::vector<uint16_t> lit_code, dist_code;
  int longest_literal = 0;
};

// The codes of a block with these symbol counts (the end of block's added; `no_symbols` when it
// has nothing else), and its header: BFINAL, dynamic Huffman codes and their lengths.
BlockCode put_block_header(std::array<uint32_t, 286> lit_freq, std::array<uint32_t, 30> dist_freq,
                           bool no_symbols, bool final, BitWriter& w) {
  lit_freq[256] = 1;
  // Decoders want complete codes of at least two symbols, or one distance code.
  if (no_symbols) lit_freq[0] = 1;
  if (std::all_of(dist_freq.begin(), dist_freq.end(), [](uint32_t f) { return f == 0; })) {
    dist_freq[0] = 1;
  }
  BlockCode c;
  c.lit_len = huffman_lengths(lit_freq, 15);
  c.dist_len = huffman_lengths(dist_freq, 15);
  c.lit_code = canonical_codes(c.lit_len);
  c.dist_code = canonical_codes(c.dist_len);
  for (int l = 0; l < 256; ++l) {
    c.longest_literal = std::max<int>(c.longest_literal, c.lit_len[l]);
  }
  int hlit = 286, hdist = 30;
  while (hlit > 257 && c.lit_len[hlit - 1] == 0) --hlit;
  while (hdist > 1 && c.dist_len[hdist - 1] == 0) --hdist;

  std::vector<uint8_t> all(c.lit_len.begin(), c.lit_len.begin() + hlit);
  all.insert(all.end(), c.dist_len.begin(), c.dist_len.begin() + hdist);
  const std::vector<CodeLengthSymbol> rle = run_length_code(all);
  std::vector<uint32_t> cl_freq(19, 0);
  for (const CodeLengthSymbol& s : rle) ++cl_freq[s.symbol];
  const std::vector<uint8_t> cl_len = huffman_lengths(cl_freq, 7);
  const std::vector<uint16_t> cl_code = canonical_codes(cl_len);
  int hclen = 19;
  while (hclen > 4 && cl_len[kCodeLengthOrder[hclen - 1]] == 0) --hclen;

  w.put(final ? 1 : 0, 1);
  w.put(2, 2);  // dynamic Huffman codes
  w.put(hlit - 257, 5);
  w.put(hdist - 1, 5);
  w.put(hclen - 4, 4);
  for (int i = 0; i < hclen; ++i) w.put(cl_len[kCodeLengthOrder[i]], 3);
  for (const CodeLengthSymbol& s : rle) {
    w.put(cl_code[s.symbol], cl_len[s.symbol]);
    if (s.symbol == 16) w.put(s.extra, 2);
    if (s.symbol == 17) w.put(s.extra, 3);
    if (s.symbol == 18) w.put(s.extra, 7);
  }
  return c;
}

// The codes of `n` literals. They are joined first, off the bit buffer's chain of shifts: four (at
// most 56 bits) a flush when no code is longer than 14, else three (45).
void put_literals(const unsigned char* lit, size_t n, const BlockCode& c, BitWriter& writer) {
  // A copy in registers: stores through `out` (bytes) could otherwise alias the writer's fields.
  BitWriter w = writer;
  const uint16_t* code = c.lit_code.data();
  const uint8_t* len = c.lit_len.data();
  size_t i = 0;
  if (c.longest_literal <= 14) {
    for (; i + 4 <= n; i += 4) {
      uint32_t q;
      std::memcpy(&q, lit + i, 4);
      const unsigned b0 = q & 0xff, b1 = (q >> 8) & 0xff, b2 = (q >> 16) & 0xff, b3 = q >> 24;
      const int l0 = len[b0], l1 = len[b1], l2 = len[b2], l3 = len[b3];
      const uint64_t p0 = code[b0] | (uint64_t{code[b1]} << l0);
      const uint64_t p1 = code[b2] | (uint64_t{code[b3]} << l2);
      w.put(p0 | (p1 << (l0 + l1)), l0 + l1 + l2 + l3);
    }
  } else {
    for (; i + 3 <= n; i += 3) {
      const unsigned b0 = lit[i], b1 = lit[i + 1], b2 = lit[i + 2];
      const int l0 = len[b0], l1 = len[b1];
      w.put(code[b0] | (uint64_t{code[b1]} << l0) | (uint64_t{code[b2]} << (l0 + l1)),
            l0 + l1 + len[b2]);
    }
  }
  for (; i < n; ++i) w.put(code[lit[i]], len[lit[i]]);
  writer = w;
}

}  // namespace

HintedDeflater::HintedDeflater(size_t block_symbols)
    : block_symbols_limit_(std::max<size_t>(block_symbols, 1)) {
  tables();
  literals_.reserve(block_symbols_limit_ + kMaxMatch);
}

void HintedDeflater::reset(size_t block_symbols) {
  window_.clear();
  tokens_.clear();
  literals_.clear();
  block_symbols_limit_ = std::max<size_t>(block_symbols, 1);
  literals_.reserve(block_symbols_limit_ + kMaxMatch);
  block_symbols_ = 0;
  lit_freq_.fill(0);
  dist_freq_.fill(0);
  out_.clear();
  bit_buffer_ = 0;
  bit_count_ = 0;
}

void HintedDeflater::emit_literals(const unsigned char* bytes, uint32_t count) {
  if (count == 0) return;
  literals_.insert(literals_.end(), bytes, bytes + count);
  if (!tokens_.empty() && (tokens_.back() & kMatchFlag) == 0) {
    tokens_.back() += count;
  } else {
    tokens_.push_back(count);
  }
  block_symbols_ += count;
}

void HintedDeflater::emit_match(uint32_t length, uint32_t distance) {
  const Tables& t = tables();
  tokens_.push_back(kMatchFlag | ((length - kMinMatch) << 16) | (distance - 1));
  ++lit_freq_[257 + t.length_code[length]];
  ++dist_freq_[t.distance_code[distance]];
  ++block_symbols_;
}

uint32_t HintedDeflater::next_candidate(const unsigned char* a, uint32_t n, uint32_t i,
                                        std::span<const DeflateHint> hints, size_t base) {
  // Past the last kMinMatch bytes nothing matches, and where a hint begins or ends the hints
  // that cover a byte change: add() looks at those positions itself.
  const uint32_t last_start = n >= kMinMatch ? n - kMinMatch + 1 : 0;
  uint32_t next = n;
  for (const DeflateHint& hint : hints) {
    if (hint.begin > i) {
      next = std::min(next, hint.begin);
      break;
    }
    if (hint.end <= i) continue;
    next = std::min(next, hint.end);
    const uint32_t d = hint.distance;
    if (d < 1 || d > kWindow) continue;
    if (d > base + i) {  // reaches before the stream's start at i, not further on
      next = std::min<size_t>(next, d - base);
      continue;
    }
    const uint32_t end = std::min(next, std::max(last_start, i + 1));
    if (i + 1 < end) next = std::min(next, next_match_start(a, d, i + 1, end));
  }
  return std::max(next, i + 1);
}

void HintedDeflater::add(std::span<const unsigned char> data, std::span<const DeflateHint> hints) {
  const size_t base = window_.size();
  window_.insert(window_.end(), data.begin(), data.end());
  const unsigned char* stream = window_.data();
  const uint32_t n = static_cast<uint32_t>(data.size());
  size_t h = 0;
  uint32_t i = 0;
  while (i < n) {
    while (h < hints.size() && hints[h].end <= i) ++h;
    if (h == hints.size() || hints[h].begin > i) {
      const uint32_t next = h < hints.size() ? hints[h].begin : n;
      emit_literals(data.data() + i, next - i);
      i = next;
      continue;
    }
    // The longest match among the hints that cover i. A match may run past its hint's range:
    // the bytes are checked, not assumed.
    const unsigned char* at = stream + base + i;
    const uint32_t limit = std::min(kMaxMatch, n - i);
    uint32_t best_length = 0, best_distance = 0;
    for (size_t j = h; j < hints.size() && hints[j].begin <= i; ++j) {
      const uint32_t d = hints[j].distance;
      if (hints[j].end <= i || d < 1 || d > kWindow || d > base + i) continue;
      const uint32_t length =
          plain_ ? common_length_plain(at, at - d, limit) : common_length(at, at - d, limit);
      if (length > best_length) {
        best_length = length;
        best_distance = d;
        if (length == limit) break;
      }
    }
    if (best_length >= kMinMatch) {
      emit_match(best_length, best_distance);
      i += best_length;
    } else if (plain_) {
      emit_literals(data.data() + i++, 1);
    } else {
      const uint32_t next = next_candidate(stream + base, n, i, hints.subspan(h), base);
      emit_literals(data.data() + i, next - i);
      i = next;
    }
  }
  if (window_.size() > 4 * kWindow) {
    window_.erase(window_.begin(), window_.end() - kWindow);
  }
  if (block_symbols_ >= block_symbols_limit_) flush_block(false);
}

void HintedDeflater::finish() {
  flush_block(true);
  for (; bit_count_ > 0; bit_count_ -= 8) {
    out_.push_back(static_cast<unsigned char>(bit_buffer_));
    bit_buffer_ >>= 8;
  }
  bit_count_ = 0;
}

void HintedDeflater::sync() {
  flush_block(false);
  // The empty stored block: BFINAL 0 and BTYPE 00 (3 zero bits), the byte boundary, LEN 0 and
  // NLEN 0xffff.
  for (bit_count_ += 3; bit_count_ > 0; bit_count_ -= 8) {
    out_.push_back(static_cast<unsigned char>(bit_buffer_));
    bit_buffer_ >>= 8;
  }
  bit_count_ = 0;
  out_.insert(out_.end(), {0x00, 0x00, 0xff, 0xff});
}

void HintedDeflater::flush_block(bool final) {
  const Tables& t = tables();
  std::array<uint32_t, 286> lit_freq = lit_freq_;
  std::array<uint32_t, 30> dist_freq = dist_freq_;
  lit_freq_.fill(0);
  dist_freq_.fill(0);
  count_literals(literals_.data(), literals_.size(), lit_freq.data());
  const size_t bound = block_bound(block_symbols_);
  if (scratch_size_ < bound) {
    scratch_ = std::make_unique_for_overwrite<unsigned char[]>(bound);
    scratch_size_ = bound;
  }
  BitWriter w{scratch_.get(), 0, bit_buffer_, bit_count_};
  w.flush();
  const BlockCode code = put_block_header(lit_freq, dist_freq, tokens_.empty(), final, w);
  const unsigned char* lit = literals_.data();
  for (uint32_t token : tokens_) {
    if ((token & kMatchFlag) == 0) {
      put_literals(lit, token, code, w);
      lit += token;
      continue;
    }
    const uint32_t length = ((token >> 16) & 0xff) + kMinMatch;
    const uint32_t distance = (token & 0xffff) + 1;
    const int lc = t.length_code[length];
    w.add(code.lit_code[257 + lc] | (uint64_t{length - kLengthBase[lc]} << code.lit_len[257 + lc]),
          code.lit_len[257 + lc] + kLengthExtra[lc]);  // at most 20 bits
    const int dc = t.distance_code[distance];
    w.put(code.dist_code[dc] | (uint64_t{distance - kDistanceBase[dc]} << code.dist_len[dc]),
          code.dist_len[dc] + kDistanceExtra[dc]);  // at most 28 more
  }
  w.put(code.lit_code[256], code.lit_len[256]);
  out_.insert(out_.end(), w.out, w.out + w.n);
  bit_buffer_ = w.buffer;
  bit_count_ = w.count;
  tokens_.clear();
  literals_.clear();
  block_symbols_ = 0;
}

void deflate_literals(std::span<const unsigned char> data, bool last,
                      std::vector<unsigned char>& out) {
  // As HintedDeflater::add(data, {}) then finish() or sync(): one block of all the literals,
  // ended by add() when they reach a block's symbols, and then an empty block.
  // Scratch kept by each thread up to kKeptBytes (a 64 KiB chunk's takes 133 KiB), so that the
  // band writer's chunks reuse it; a longer line's is freed after it.
  constexpr size_t kKeptBytes = size_t{256} << 10;
  thread_local std::unique_ptr<unsigned char[]> scratch;
  thread_local size_t scratch_size = 0;
  const size_t bound = literal_block_bound(data.size()) + literal_block_bound(0) + 8;
  if (scratch_size < bound) {
    scratch = std::make_unique_for_overwrite<unsigned char[]>(bound);
    scratch_size = bound;
  }
  BitWriter w{scratch.get(), 0, 0, 0};
  auto block = [&](std::span<const unsigned char> literals, bool final) {
    std::array<uint32_t, 286> lit_freq{};
    const std::array<uint32_t, 30> dist_freq{};
    count_literals(literals.data(), literals.size(), lit_freq.data());
    const BlockCode code = put_block_header(lit_freq, dist_freq, literals.empty(), final, w);
    put_literals(literals.data(), literals.size(), code, w);
    w.put(code.lit_code[256], code.lit_len[256]);
  };
  if (data.size() >= HintedDeflater::kDefaultBlockSymbols) {
    block(data, false);
    data = {};
  }
  block(data, last);
  if (!last) {
    // The empty stored block: BFINAL 0 and BTYPE 00 (3 zero bits), the byte boundary, LEN 0 and
    // NLEN 0xffff.
    w.put(0, 3);
    w.pad();
    w.put(0xffff0000u, 32);
  }
  w.pad();
  out.insert(out.end(), w.out, w.out + w.n);
  if (scratch_size > kKeptBytes) {
    scratch.reset();
    scratch_size = 0;
  }
}

}  // namespace blendtile
