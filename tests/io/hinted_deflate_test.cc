// HintedDeflater against zlib's inflate: whatever the hints, the stream must inflate to the data.
#include "hinted_deflate.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <random>
#include <utility>
#include <vector>

namespace blendtile {
namespace {

using ByteVector = std::vector<unsigned char>;

// Raw-deflate decoding by zlib, the plain reference.
ByteVector inflate_raw(const ByteVector& compressed, size_t expected) {
  ByteVector out(expected + 1);
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, -15), Z_OK);
  z.next_in = const_cast<Bytef*>(compressed.data());
  z.avail_in = static_cast<uInt>(compressed.size());
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END) << (z.msg ? z.msg : "");
  out.resize(z.total_out);
  inflateEnd(&z);
  return out;
}

ByteVector deflate_chunks(const std::vector<ByteVector>& chunks,
                          const std::vector<std::vector<DeflateHint>>& hints) {
  HintedDeflater d;
  for (size_t i = 0; i < chunks.size(); ++i) d.add(chunks[i], hints[i]);
  d.finish();
  return d.output();
}

TEST(HintedDeflate, PeriodicRowsWithTrueHintsShrinkAndInflateBack) {
  std::mt19937 rng(3);
  ByteVector period(100);
  for (auto& b : period) b = static_cast<unsigned char>(rng());
  std::vector<ByteVector> chunks;
  std::vector<std::vector<DeflateHint>> hints;
  ByteVector all;
  for (int r = 0; r < 200; ++r) {
    ByteVector row;
    for (int c = 0; c < 30; ++c) row.insert(row.end(), period.begin(), period.end());
    all.insert(all.end(), row.begin(), row.end());
    chunks.push_back(row);
    hints.push_back({{100, static_cast<uint32_t>(row.size()), 100}});
  }
  const ByteVector z = deflate_chunks(chunks, hints);
  EXPECT_EQ(inflate_raw(z, all.size()), all);
  EXPECT_LT(z.size(), all.size() / 20) << "the hinted matches were not used";
}

TEST(HintedDeflate, WrongHintsCostOnlySize) {
  std::mt19937 rng(4);
  std::vector<ByteVector> chunks;
  std::vector<std::vector<DeflateHint>> hints;
  ByteVector all;
  for (int r = 0; r < 50; ++r) {
    ByteVector row(3000);
    // Runs of a few values, so some wrong hints still find short matches.
    for (auto& b : row) b = static_cast<unsigned char>(rng() % 3);
    all.insert(all.end(), row.begin(), row.end());
    std::vector<DeflateHint> h;
    for (uint32_t at = 0; at + 100 <= row.size(); at += 150) {
      h.push_back({at, at + 100, 1 + static_cast<uint32_t>(rng() % 40000)});  // some > window
    }
    chunks.push_back(row);
    hints.push_back(h);
  }
  EXPECT_EQ(inflate_raw(deflate_chunks(chunks, hints), all.size()), all);
}

// The fast path (SIMD compares, the bytes where no hint can match skipped) against the plain one
// (eight bytes at a time, the hints tried at every byte): the same stream, whatever the hints. Data
// of few values, so that hints, right or wrong, find matches of every length; hints at the chunk's
// ends, alternatives over the same bytes, distances past the window and before the stream's start,
// chunks of a few bytes.
TEST(HintedDeflate, SkippedLiteralsGiveThePlainStream) {
  for (unsigned seed = 0; seed < 40; ++seed) {
    std::mt19937 rng(seed);
    auto below = [&](uint32_t m) { return static_cast<uint32_t>(rng() % m); };
    HintedDeflater fast(1024 + seed * 300), plain(1024 + seed * 300);
    plain.set_plain(true);
    ByteVector all;
    for (int r = 0; r < 30; ++r) {
      const uint32_t size = below(4) == 0 ? below(5) : 200 + below(3000);
      ByteVector row(size);
      const uint32_t values = 2 + seed % 5;
      for (auto& b : row) b = static_cast<unsigned char>(below(values));
      // Stretches copied from earlier bytes, for hints that hold.
      for (int c = 0; c < 6 && !all.empty() && size > 40; ++c) {
        const uint32_t at = below(size - 20);
        const uint32_t length = 1 + below(std::min<uint32_t>(300, size - at));
        const uint32_t back = 1 + below(static_cast<uint32_t>(std::min<size_t>(all.size(), 40000)));
        for (uint32_t k = 0; k < length; ++k) row[at + k] = all[all.size() - back + (k % back)];
      }
      std::vector<DeflateHint> hints;
      for (uint32_t at = below(4); at < size;) {
        const uint32_t end = std::min(size, at + 1 + below(400));
        const int alternatives = 1 + static_cast<int>(below(3));
        for (int k = 0; k < alternatives; ++k) {
          const uint32_t d = below(8) == 0 ? below(40000) : 1 + below(k == 0 ? 16 : 5000);
          hints.push_back({at, end, d});
        }
        at = end + below(50);
      }
      all.insert(all.end(), row.begin(), row.end());
      fast.add(row, hints);
      plain.add(row, hints);
    }
    fast.finish();
    plain.finish();
    ASSERT_EQ(fast.output(), plain.output()) << "seed " << seed;
    EXPECT_EQ(inflate_raw(fast.output(), all.size()), all) << "seed " << seed;
  }
}

TEST(HintedDeflate, SkewedFrequenciesKeepCodesWithinFifteenBits) {
  // Symbol i appears fib(i) times: an unlimited Huffman code would be 25 bits deep.
  ByteVector data;
  uint64_t a = 1, b = 1;
  for (int symbol = 0; symbol < 26; ++symbol) {
    data.insert(data.end(), a, static_cast<unsigned char>(symbol * 7));
    const uint64_t next = a + b;
    a = b;
    b = next;
  }
  std::shuffle(data.begin(), data.end(), std::mt19937(5));
  // In chunks, so that several blocks are written (a block holds 65536 tokens).
  std::vector<ByteVector> chunks;
  std::vector<std::vector<DeflateHint>> hints;
  for (size_t at = 0; at < data.size(); at += 40000) {
    chunks.emplace_back(data.begin() + at, data.begin() + std::min(data.size(), at + 40000));
    hints.emplace_back();
  }
  EXPECT_EQ(inflate_raw(deflate_chunks(chunks, hints), data.size()), data);
}

// The block size is the caller's: smaller blocks give other bytes (a code per block) and the same
// data back.
TEST(HintedDeflate, BlockSizeIsAParameter) {
  std::mt19937 rng(6);
  ByteVector data(50000);
  for (auto& b : data) b = static_cast<unsigned char>(rng() % 7);
  ByteVector streams[2];
  const size_t block_symbols[2] = {HintedDeflater::kDefaultBlockSymbols, 1024};
  for (int i = 0; i < 2; ++i) {
    HintedDeflater d(block_symbols[i]);
    for (size_t at = 0; at < data.size(); at += 5000) {
      d.add(std::span(data).subspan(at, 5000), {});
    }
    d.finish();
    streams[i] = d.output();
    EXPECT_EQ(inflate_raw(streams[i], data.size()), data) << block_symbols[i];
  }
  EXPECT_NE(streams[0], streams[1]);
}

// sync() ends on a byte boundary with the stream still open: streams joined after it inflate
// as one, and the deflater itself goes on (matches reaching back across the sync too).
TEST(HintedDeflate, SyncJoinsStreams) {
  std::mt19937 rng(4);
  ByteVector all, joined;
  for (int s = 0; s < 12; ++s) {
    ByteVector data(1 + rng() % 9000);
    for (auto& b : data) b = static_cast<unsigned char>(rng() % (s % 2 == 0 ? 256 : 5));
    all.insert(all.end(), data.begin(), data.end());
    HintedDeflater d;
    d.add(data, {});
    if (s % 3 == 0) d.sync();  // more than once: a sync of an empty block is valid
    if (s == 11) {
      d.finish();
    } else {
      d.sync();
      ASSERT_GE(d.output().size(), 4u);
      EXPECT_EQ(ByteVector(d.output().end() - 4, d.output().end()),
                ByteVector({0x00, 0x00, 0xff, 0xff}));
    }
    joined.insert(joined.end(), d.output().begin(), d.output().end());
  }
  EXPECT_EQ(inflate_raw(joined, all.size()), all);
  HintedDeflater d;
  const ByteVector half(3000, 7);
  d.add(half, {});
  d.sync();
  const std::vector<DeflateHint> back = {{0, 3000, 3000}};
  d.add(half, back);
  d.finish();
  const ByteVector twice(6000, 7);
  EXPECT_EQ(inflate_raw(d.output(), twice.size()), twice);
}

// A deflater reset after a stream, ended, synced or left open, makes the bytes a new one makes.
TEST(HintedDeflate, ResetStartsAFreshStream) {
  std::mt19937 rng(8);
  ByteVector first(20000), second(30000);
  for (auto& b : first) b = static_cast<unsigned char>(rng() % 11);
  for (auto& b : second) b = static_cast<unsigned char>(rng() % 3);
  const std::vector<DeflateHint> back = {{5000, 30000, 5000}};
  for (size_t block_symbols : {HintedDeflater::kDefaultBlockSymbols, size_t{777}}) {
    HintedDeflater fresh(block_symbols);
    fresh.add(second, back);
    fresh.finish();
    for (const char* ending : {"finished", "synced", "open"}) {
      HintedDeflater reused(1000);
      reused.add(first, {});
      if (ending[0] == 'f') reused.finish();
      if (ending[0] == 's') reused.sync();
      reused.reset(block_symbols);
      reused.add(second, back);
      reused.finish();
      EXPECT_EQ(reused.output(), fresh.output()) << block_symbols << ", " << ending;
    }
  }
}

// deflate_literals against the deflater it stands in for, and zlib's inflate: uniform bytes and
// skewed ones (codes of at most 11 bits: four literals a flush), byte values at Fibonacci
// frequencies (the most skewed code there is: its longest, 21 bits, limited to 15, so three a
// flush) and one value, in one block or two (at a block's symbols), synced and followed by another
// stream, or last.
TEST(HintedDeflate, LiteralsAloneAreTheDeflatersBytesWithoutHints) {
  std::mt19937 rng(12);
  for (const size_t n :
       {size_t{0}, size_t{1}, size_t{2}, size_t{3}, size_t{5}, size_t{1001},
        HintedDeflater::kDefaultBlockSymbols - 1, HintedDeflater::kDefaultBlockSymbols,
        size_t{70001}, size_t{200003}}) {  // the last over the scratch a thread keeps
    for (const char* kind : {"uniform", "skewed", "Fibonacci", "one value"}) {
      ByteVector data(n);
      for (size_t i = 0; i < n; ++i) {
        if (kind[0] == 'u') data[i] = static_cast<unsigned char>(rng());
        if (kind[0] == 's') data[i] = rng() % 64 == 0 ? static_cast<unsigned char>(rng()) : 0;
        if (kind[0] == 'o') data[i] = 7;
      }
      if (kind[0] == 'F') {
        // Value v (0–21) F(v + 1) times (1, 1, 2, 3, 5, …: 46367 bytes), over and over.
        ByteVector period;
        for (uint32_t v = 0, a = 1, b = 1; v < 22; ++v, a = std::exchange(b, a + b)) {
          period.insert(period.end(), a, static_cast<unsigned char>(v));
        }
        for (size_t i = 0; i < n; ++i) data[i] = period[i % period.size()];
      }
      for (const bool last : {false, true}) {
        HintedDeflater d;
        d.add(data, {});
        if (last) {
          d.finish();
        } else {
          d.sync();
        }
        ByteVector stream = {0xab};  // what the output held before
        deflate_literals(data, last, stream);
        EXPECT_EQ(ByteVector(stream.begin() + 1, stream.end()), d.output())
            << n << " bytes, " << kind << (last ? ", last" : ", synced");
        ByteVector tail(3, 9);
        if (!last) deflate_literals(tail, true, stream);
        ByteVector all = data;
        if (!last) all.insert(all.end(), tail.begin(), tail.end());
        EXPECT_EQ(inflate_raw(ByteVector(stream.begin() + 1, stream.end()), all.size()), all)
            << n << " bytes, " << kind << (last ? ", last" : ", synced");
      }
    }
  }
}

TEST(HintedDeflate, EmptyStreamIsValid) {
  HintedDeflater d;
  d.finish();
  EXPECT_TRUE(inflate_raw(d.output(), 0).empty());
}

}  // namespace
}  // namespace blendtile
