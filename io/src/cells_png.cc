#include "cells_png.h"

#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "blendtile/map_layout.h"
#include "blendtile/parallel.h"
#include "hinted_deflate.h"
#include "png_bands.h"
#include "png_codec.h"

namespace blendtile {
namespace {

constexpr uint32_t kWindow = 32768;
constexpr size_t kChunkBytes = 256 << 10;  // IDAT chunks of about this size
constexpr int kGrainRows = 16;             // tile rows stored and filtered together

// Where a variant's tile row last appeared in the current map row: the stream position of its
// byte 0, and which of its bytes [lo, hi) were there.
struct Seen {
  int64_t origin = 0;
  size_t lo = 0, hi = 0;
  bool valid = false;
};

}  // namespace

MapSamples store_cell_samples(std::span<const float* const> tiles, int width, int height,
                              int channels, int bits) {
  MapSamples t;
  t.bits = bits;
  if (bits != 8 && bits != 16) return t;
  t.pixel_bytes = static_cast<size_t>(channels) * (bits / 8);
  t.row_bytes = static_cast<size_t>(width) * t.pixel_bytes;
  const int count = static_cast<int>(tiles.size());
  t.raw.resize(count);
  // Every tile's rows on every thread: each row stored, then (once all are) filtered against
  // the one above.
  const int bands = (height + kGrainRows - 1) / kGrainRows;
  const size_t row_samples = static_cast<size_t>(width) * channels;
  for (int v = 0; v < count; ++v) t.raw[v].resize(t.row_bytes * height);
  parallel_for(count * bands, 1, [&](int begin, int end) {
    for (int b = begin; b < end; ++b) {
      const int v = b / bands, y0 = (b % bands) * kGrainRows,
                y1 = std::min(height, y0 + kGrainRows);
      store_png_samples(tiles[v] + y0 * row_samples, (y1 - y0) * row_samples, bits,
                        t.raw[v].data() + y0 * t.row_bytes);
    }
  });
  filter_cell_samples(t, height);
  return t;
}

void filter_cell_samples(MapSamples& t, int height) {
  const int count = static_cast<int>(t.raw.size());
  t.filtered.resize(count);
  for (int v = 0; v < count; ++v) t.filtered[v].resize(t.row_bytes * height);
  const int bands = (height + kGrainRows - 1) / kGrainRows;
  parallel_for(count * bands, 1, [&](int begin, int end) {
    for (int b = begin; b < end; ++b) {
      const int v = b / bands, y0 = (b % bands) * kGrainRows,
                y1 = std::min(height, y0 + kGrainRows);
      for (int y = y0; y < y1; ++y) {
        const uint8_t* r = t.raw[v].data() + y * t.row_bytes;
        paeth_filter(r, y > 0 ? r - t.row_bytes : nullptr, 0, t.row_bytes, t.pixel_bytes,
                     t.filtered[v].data() + y * t.row_bytes);
      }
    }
  });
}

bool cells_png_applies(int tile_width, int channels, const MapOptions& map,
                       const EncodeOptions& e) {
  if (e.format != Format::kPng || e.png_via_openimageio || e.compression < 1) return false;
  if (e.bits != 8 && e.bits != 16) return false;
  if (map.arrangement != Arrangement::kCells) return false;
  return static_cast<int64_t>(tile_width) * channels * (e.bits / 8) <= kWindow &&
         map.width >= 2 * tile_width;
}

namespace {

// A run of a map row within one cell: where it starts in the row (bytes), its variant, its first
// tile column and its length in pixels.
struct Run {
  size_t at_row;
  int variant, tx, length;
};
constexpr size_t kMaxPixelBytes = 8;  // 4 channels of 16 bits

// One stretch of rows deflated as a stream of its own: ends on a byte boundary (or the final
// block), and its Adler-32.
struct Segment {
  std::vector<unsigned char> deflated;
  uint32_t adler = 1;  // Adler-32 of nothing
  size_t bytes = 0;    // filtered bytes
};

// Rows [y0, y1) filtered and deflated, `emit` handed the compressed bytes as they come but for the
// stream's end, which goes to segment.deflated. Matches
// reach back within a row, and a tile height of rows up when that fits the window and those rows
// are in the stretch.
void deflate_rows(const MapSamples& tiles, int tw, int th, const MapOptions& o, int y0, int y1,
                  bool last, HintedDeflater& deflater, Segment& segment,
                  const std::function<void(std::vector<unsigned char>&)>& emit) {
  const int k = static_cast<int>(tiles.raw.size());
  const size_t px = tiles.pixel_bytes;
  const size_t line = 1 + o.width * px;  // a filtered row: the filter type, then the row
  std::vector<unsigned char> row(line);
  std::vector<uint8_t> raw(o.width * px), above(o.width * px);
  std::vector<DeflateHint> hints;
  std::vector<Seen> seen(k);
  // Rows a tile height apart repeat when their cells' variants do; deflate can reach back that far
  // when a tile height of rows fits its window.
  const bool vertical = static_cast<int64_t>(th) * static_cast<int64_t>(line) <= kWindow;
  std::vector<std::vector<int>> row_variants(vertical ? th : 0);
  std::vector<int> variants_now;  // the row's runs: each one's variant
  std::vector<Run> runs;
  int64_t stream_pos = 0;
  if (y0 > 0) {  // the row above the stretch, for the Paeth filter
    const size_t tile_row = static_cast<size_t>(map_tile_row(o, th, y0 - 1)) * tiles.row_bytes;
    for_each_cell_run(o, tw, th, k, y0 - 1, [&](int v, int tx, int length, int x) {
      std::memcpy(above.data() + x * px, tiles.raw[v].data() + tile_row + tx * px, length * px);
    });
  }
  for (int y = y0; y < y1; ++y) {
    const int ty = map_tile_row(o, th, y);
    const size_t tile_row = static_cast<size_t>(ty) * tiles.row_bytes;
    uint8_t* filtered = row.data() + 1;
    row[0] = 4;  // PNG filter type Paeth
    hints.clear();
    variants_now.clear();
    runs.clear();
    // The row's own samples, for filtering it all (a tile's top row, the map's) and as the row
    // above such a row; other rows filter their cells' first pixels from the tiles' samples.
    const bool whole_row = ty == 0 || y == 0;
    const bool keep_raw = whole_row || ty == th - 1;
    std::fill(seen.begin(), seen.end(), Seen{});
    for_each_cell_run(o, tw, th, k, y, [&](int v, int tx, int length, int x) {
      const size_t a = tx * px, b = (tx + length) * px, at_row = x * px;
      if (keep_raw) std::memcpy(raw.data() + at_row, tiles.raw[v].data() + tile_row + a, b - a);
      std::memcpy(filtered + at_row, tiles.filtered[v].data() + tile_row + a, b - a);
      variants_now.push_back(v);
      runs.push_back({at_row, v, tx, length});
      const int64_t at = stream_pos + 1 + static_cast<int64_t>(at_row);
      // Where the same tile bytes were, in this variant first; then in the others, which share
      // the tile's border band.
      for (int i = 0; i < k; ++i) {
        const int u = (v + i) % k;
        const Seen& earlier = seen[u];
        if (!earlier.valid || earlier.lo > a || b > earlier.hi) continue;
        const int64_t distance = at - (earlier.origin + static_cast<int64_t>(a));
        if (distance > kWindow) continue;
        hints.push_back({static_cast<uint32_t>(1 + at_row),
                         static_cast<uint32_t>(1 + at_row + b - a),
                         static_cast<uint32_t>(distance)});
      }
      Seen& s = seen[v];
      if (!s.valid || (a <= s.lo && s.hi <= b)) s = {at - static_cast<int64_t>(a), a, b, true};
    });
    // Pixels whose neighbours lie in another cell, or outside the map, are filtered here.
    if (whole_row) {
      paeth_filter(raw.data(), y > 0 ? above.data() : nullptr, 0, raw.size(), px, filtered);
    } else {
      // The row above has the same cells (ty > 0): a cell's first pixel, the last of the cell to
      // its left, and the two above them are the tiles' samples.
      const size_t above_row = tile_row - tiles.row_bytes;
      for (size_t r = 0; r < runs.size(); ++r) {
        uint8_t pixels[2 * kMaxPixelBytes], up[2 * kMaxPixelBytes], out[2 * kMaxPixelBytes];
        size_t at = 0;
        if (r > 0) {
          const Run& left = runs[r - 1];
          const size_t last = static_cast<size_t>(left.tx + left.length - 1) * px;
          std::memcpy(pixels, tiles.raw[left.variant].data() + tile_row + last, px);
          std::memcpy(up, tiles.raw[left.variant].data() + above_row + last, px);
          at = px;
        }
        const size_t first = static_cast<size_t>(runs[r].tx) * px;
        std::memcpy(pixels + at, tiles.raw[runs[r].variant].data() + tile_row + first, px);
        std::memcpy(up + at, tiles.raw[runs[r].variant].data() + above_row + first, px);
        paeth_filter(pixels, up, at, at + px, px, out);
        std::memcpy(filtered + runs[r].at_row, out + at, px);
      }
    }
    if (vertical) {
      std::vector<int>& earlier = row_variants[ty];
      // Row th's Paeth bytes depend on row th − 1, row 0's on nothing: from th + 1 on they match.
      if (y > th && y - th >= y0 && earlier == variants_now) {
        hints.assign(1, {0, static_cast<uint32_t>(line), static_cast<uint32_t>(th * line)});
      }
      earlier = variants_now;
    }
    segment.adler = libdeflate_adler32(segment.adler, row.data(), row.size());
    segment.bytes += row.size();
    deflater.add(row, hints);
    stream_pos += static_cast<int64_t>(row.size());
    if (keep_raw) std::swap(raw, above);
    emit(deflater.output());
  }
  if (last) {
    deflater.finish();
  } else {
    deflater.sync();
  }
  // The stream's end: in the stretch's bytes, never handed to emit alone.
  segment.deflated.insert(segment.deflated.end(), deflater.output().begin(),
                          deflater.output().end());
}

}  // namespace

namespace {
Status encode_cells(const MapSamples& tiles, int tw, int th, int channels,
                    std::span<const uint8_t> palette, const MapOptions& o, const EncodeOptions& e,
                    const ByteSink& sink, size_t stretch_bytes);
}  // namespace

Status encode_cells_png(const MapSamples& tiles, int tw, int th, int channels, const MapOptions& o,
                        const EncodeOptions& e, const ByteSink& sink, size_t stretch_bytes) {
  return encode_cells(tiles, tw, th, channels, {}, o, e, sink, stretch_bytes);
}

Status encode_cells_png_indexed(const MapSamples& tiles, int tw, int th,
                                std::span<const uint8_t> palette, const MapOptions& o,
                                const EncodeOptions& e, const ByteSink& sink,
                                size_t stretch_bytes) {
  BLENDTILE_RETURN_IF_ERROR(validate_palette(palette));
  if (e.bits != 8) return Status::InvalidArgument("bits", "an indexed PNG has 8 bits");
  if (e.compression < 1 || e.compression > 9) {
    return Status::InvalidArgument("compression", "the cells writer takes levels 1 to 9");
  }
  return encode_cells(tiles, tw, th, 1, palette, o, e, sink, stretch_bytes);
}

namespace {

Status encode_cells(const MapSamples& tiles, int tw, int th, int channels,
                    std::span<const uint8_t> palette, const MapOptions& o, const EncodeOptions& e,
                    const ByteSink& sink, size_t stretch_bytes) {
  BLENDTILE_RETURN_IF_ERROR(write_png_head(sink, o.width, o.height, e.bits, channels, palette));

  std::vector<unsigned char> idat = {0x78, 0x01};  // zlib header: deflate, 32 KiB window
  Status written = Status::Ok();
  auto emit = [&](std::vector<unsigned char>& out) {
    idat.insert(idat.end(), out.begin(), out.end());
    out.clear();
    if (written.ok() && idat.size() >= kChunkBytes) {
      written = write_png_chunk(sink, "IDAT", idat);
      idat.clear();
    }
  };
  uint32_t adler = 1;
  if (channels == 1 && palette.empty()) {
    // Grey maps: one stream, row after row (their bytes predate the stretches below).
    Segment all;
    HintedDeflater deflater(static_cast<size_t>(e.map_deflate_block_symbols));
    deflate_rows(tiles, tw, th, o, 0, o.height, true, deflater, all, emit);
    idat.insert(idat.end(), all.deflated.begin(), all.deflated.end());
    adler = all.adler;
  } else {
    // Stretches of rows of about stretch_bytes, deflated on every thread and joined on byte
    // boundaries: their bounds follow the image's size alone, so the bytes are the same for any
    // thread count. Threads take the stretches in order, and whichever finds the next one to
    // write done writes it, and any after it that are done too, while the others deflate on: no
    // thread waits for the writing, and a stretch's bytes are freed once written.
    const size_t line = 1 + o.width * tiles.pixel_bytes;
    const int rows = static_cast<int>(std::max<size_t>(1, stretch_bytes / line));
    const int count = (o.height + rows - 1) / rows;
    std::vector<Segment> segments(count);
    const std::unique_ptr<std::atomic<bool>[]> done(new std::atomic<bool>[count]);
    for (int s = 0; s < count; ++s) done[s].store(false, std::memory_order_relaxed);
    std::atomic<bool> failed{false};
    std::mutex writing;  // guards next, adler, idat and written, and serializes the sink's calls
    int next = 0;        // the first stretch not yet written
    auto write_done = [&] {
      for (; next < count && done[next].load(std::memory_order_acquire); ++next) {
        Segment& segment = segments[next];
        adler = static_cast<uint32_t>(
            adler32_combine(adler, segment.adler, static_cast<z_off_t>(segment.bytes)));
        emit(segment.deflated);
        segment = Segment{};
      }
      if (!written.ok()) failed.store(true, std::memory_order_relaxed);
    };
    parallel_for(count, 1, [&](int begin, int end) {
      for (int s = begin; s < end; ++s) {
        if (failed.load(std::memory_order_relaxed)) return;
        const int y0 = s * rows, y1 = std::min(o.height, y0 + rows);
        Segment& segment = segments[s];
        // A deflater per thread, kept: a new one's buffers would be paged in each time.
        thread_local HintedDeflater deflater;
        deflater.reset(static_cast<size_t>(e.map_deflate_block_symbols));
        deflate_rows(tiles, tw, th, o, y0, y1, s + 1 == count, deflater, segment,
                     [&](std::vector<unsigned char>& out) {
                       segment.deflated.insert(segment.deflated.end(), out.begin(), out.end());
                       out.clear();
                     });
        done[s].store(true, std::memory_order_release);
        // Another thread writing now will find this stretch done, or leave it to the next
        // stretch's thread, or to the caller below.
        std::unique_lock lock(writing, std::try_to_lock);
        if (lock.owns_lock()) write_done();
      }
    });
    std::lock_guard lock(writing);
    write_done();
  }
  BLENDTILE_RETURN_IF_ERROR(written);
  put_u32(idat, adler);
  BLENDTILE_RETURN_IF_ERROR(write_png_chunk(sink, "IDAT", idat));
  return write_png_chunk(sink, "IEND", {});
}

}  // namespace

}  // namespace blendtile
