#include "blendtile/map_encode.h"

#include <libdeflate.h>

#include <cstring>
#include <memory>
#include <vector>

#include "blendtile/map_layout.h"
#include "hinted_deflate.h"
#include "png_bands.h"
#include "png_codec.h"

namespace blendtile {
namespace {

constexpr uint32_t kWindow = 32768;
constexpr size_t kChunkBytes = 256 << 10;  // IDAT chunks of about this size

}  // namespace

size_t MapSamples::bytes() const {
  size_t n = 0;
  for (size_t v = 0; v < raw.size(); ++v) n += raw[v].size() + filtered[v].size();
  return n;
}

MapSamples store_map_samples(std::span<const Plane> variants, int bits) {
  MapSamples t;
  t.bits = bits;
  if ((bits != 8 && bits != 16) || variants.empty()) return t;
  const int tw = variants[0].width(), th = variants[0].height();
  for (const Plane& v : variants) {
    if (v.width() != tw || v.height() != th) return t;
  }
  t.pixel_bytes = static_cast<size_t>(bits / 8);
  t.row_bytes = static_cast<size_t>(tw) * t.pixel_bytes;
  for (const Plane& v : variants) {
    std::vector<uint8_t> raw(t.row_bytes * th), filtered(raw.size());
    store_png_samples(v.data(), v.size(), bits, raw.data());
    for (int y = 0; y < th; ++y) {
      const uint8_t* r = raw.data() + y * t.row_bytes;
      paeth_filter(r, y > 0 ? r - t.row_bytes : nullptr, 0, t.row_bytes, t.pixel_bytes,
                   filtered.data() + y * t.row_bytes);
    }
    t.raw.push_back(std::move(raw));
    t.filtered.push_back(std::move(filtered));
  }
  return t;
}

namespace {

void put_u32(std::vector<unsigned char>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<unsigned char>(v >> shift));
}

// Where a variant's tile row last appeared in the current map row: the stream position of its
// byte 0, and which of its bytes [lo, hi) were there.
struct Seen {
  int64_t origin = 0;
  size_t lo = 0, hi = 0;
  bool valid = false;
};

// `stored` are the variants' samples at e.bits, or null to make them here.
Status encode_fast(std::span<const Plane> variants, const MapSamples* stored, const MapOptions& o,
                   const EncodeOptions& e, const ByteSink& sink) {
  const int tw = variants[0].width(), th = variants[0].height();
  const int k = static_cast<int>(variants.size());
  MapSamples made;
  if (stored == nullptr) {
    made = store_map_samples(variants, e.bits);
    stored = &made;
  }
  const MapSamples& tiles = *stored;
  const size_t px = tiles.pixel_bytes;

  static constexpr unsigned char kSignature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  BLENDTILE_RETURN_IF_ERROR(sink(kSignature));
  std::vector<unsigned char> ihdr;
  put_u32(ihdr, static_cast<uint32_t>(o.width));
  put_u32(ihdr, static_cast<uint32_t>(o.height));
  ihdr.insert(ihdr.end(), {static_cast<unsigned char>(e.bits), 0 /* gray */, 0, 0, 0});
  BLENDTILE_RETURN_IF_ERROR(write_png_chunk(sink, "IHDR", ihdr));

  HintedDeflater deflater(static_cast<size_t>(e.map_deflate_block_symbols));
  std::vector<unsigned char> idat = {0x78, 0x01};  // zlib header: deflate, 32 KiB window
  uint32_t adler = 1;                              // Adler-32 of nothing
  const size_t line = 1 + o.width * px;            // a filtered row: the filter type, then the row
  std::vector<unsigned char> row(line);
  std::vector<uint8_t> raw(o.width * px), above(o.width * px);
  std::vector<DeflateHint> hints;
  std::vector<Seen> seen(k);
  // Rows a tile height apart repeat when their cells' variants do; deflate can reach back that far
  // when a tile height of rows fits its window.
  const bool vertical = static_cast<int64_t>(th) * static_cast<int64_t>(line) <= kWindow;
  std::vector<std::vector<int>> row_variants(vertical ? th : 0);
  std::vector<int> variants_now;  // the row's runs: each one's variant, and where it starts
  std::vector<size_t> run_starts;
  int64_t stream_pos = 0;
  for (int y = 0; y < o.height; ++y) {
    const int ty = map_tile_row(o, th, y);
    const size_t tile_row = static_cast<size_t>(ty) * tiles.row_bytes;
    uint8_t* filtered = row.data() + 1;
    row[0] = 4;  // PNG filter type Paeth
    hints.clear();
    variants_now.clear();
    run_starts.clear();
    std::fill(seen.begin(), seen.end(), Seen{});
    for_each_cell_run(o, tw, th, k, y, [&](int v, int tx, int length, int x) {
      const size_t a = tx * px, b = (tx + length) * px, at_row = x * px;
      std::memcpy(raw.data() + at_row, tiles.raw[v].data() + tile_row + a, b - a);
      std::memcpy(filtered + at_row, tiles.filtered[v].data() + tile_row + a, b - a);
      variants_now.push_back(v);
      run_starts.push_back(at_row);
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
    const uint8_t* up = y > 0 ? above.data() : nullptr;
    if (ty == 0 || y == 0) {
      paeth_filter(raw.data(), up, 0, raw.size(), px, filtered);
    } else {
      for (size_t start : run_starts) paeth_filter(raw.data(), up, start, start + px, px, filtered);
    }
    if (vertical) {
      std::vector<int>& earlier = row_variants[ty];
      // Row th's Paeth bytes depend on row th − 1, row 0's on nothing: from th + 1 on they match.
      if (y > th && earlier == variants_now) {
        hints.assign(1, {0, static_cast<uint32_t>(line), static_cast<uint32_t>(th * line)});
      }
      earlier = variants_now;
    }
    adler = libdeflate_adler32(adler, row.data(), row.size());
    deflater.add(row, hints);
    stream_pos += static_cast<int64_t>(row.size());
    std::swap(raw, above);
    std::vector<unsigned char>& out = deflater.output();
    idat.insert(idat.end(), out.begin(), out.end());
    out.clear();
    if (idat.size() >= kChunkBytes) {
      BLENDTILE_RETURN_IF_ERROR(write_png_chunk(sink, "IDAT", idat));
      idat.clear();
    }
  }
  deflater.finish();
  idat.insert(idat.end(), deflater.output().begin(), deflater.output().end());
  put_u32(idat, adler);
  BLENDTILE_RETURN_IF_ERROR(write_png_chunk(sink, "IDAT", idat));
  return write_png_chunk(sink, "IEND", {});
}

// Whether `s` have the shape store_map_samples(variants, bits) gives.
bool samples_fit(const MapSamples& s, std::span<const Plane> variants, int bits) {
  if (variants.empty() || s.bits != bits || s.raw.size() != variants.size() ||
      s.filtered.size() != variants.size()) {
    return false;
  }
  const size_t tile_bytes =
      static_cast<size_t>(variants[0].width()) * variants[0].height() * (bits / 8);
  for (size_t v = 0; v < variants.size(); ++v) {
    if (s.raw[v].size() != tile_bytes || s.filtered[v].size() != tile_bytes) return false;
  }
  return s.row_bytes == static_cast<size_t>(variants[0].width()) * (bits / 8);
}

RowSource map_rows(std::span<const Plane> variants, const MapOptions& map,
                   std::shared_ptr<const GaussianTiles> gaussian = nullptr) {
  auto rows = std::make_shared<const MapRows>(variants, map, std::move(gaussian));
  return [rows](int y, float* row) { rows->row(y, row); };
}

// Stochastic maps never repeat, so no layout hints apply: their PNGs at levels 1–9 are rendered,
// filtered and deflated in parallel bands instead (png_bands.h).
bool bands_apply(const MapOptions& map, const EncodeOptions& e) {
  return map.arrangement == Arrangement::kStochastic && e.format == Format::kPng &&
         !e.png_via_openimageio && e.compression >= 1 && (e.bits == 8 || e.bits == 16);
}

Status encode_bands(const MapRows& rows, const EncodeOptions& e, const ByteSink& sink) {
  const MapOptions& map = rows.options();
  return png_encode_bands(
      map.width, map.height, 1, [&rows](int y, float* row) { rows.row(y, row); }, e, sink);
}

// encode_map: the fast path, with `stored` samples or without (null), or the plain one.
Result<Bytes> encode_to_bytes(std::span<const Plane> variants, const MapSamples* stored,
                              const MapOptions& map, const EncodeOptions& e,
                              std::shared_ptr<const GaussianTiles> gaussian = nullptr) {
  if (bands_apply(map, e)) {
    Bytes out;
    BLENDTILE_RETURN_IF_ERROR(
        encode_bands(MapRows(variants, map, std::move(gaussian)), e, append_to(out)));
    return out;
  }
  if (!map_fast_path_applies(variants, map, e)) {
    return encode_rows(map.width, map.height, 1, map_rows(variants, map, std::move(gaussian)), e);
  }
  BLENDTILE_RETURN_IF_ERROR(validate(e, 1));
  Bytes out;
  BLENDTILE_RETURN_IF_ERROR(encode_fast(variants, stored, map, e, append_to(out)));
  return out;
}

}  // namespace

bool map_fast_path_applies(std::span<const Plane> variants, const MapOptions& map,
                           const EncodeOptions& e) {
  if (e.format != Format::kPng || e.png_via_openimageio || e.compression < 1) return false;
  if (variants.empty() || (e.bits != 8 && e.bits != 16)) return false;
  if (map.arrangement != Arrangement::kCells) return false;
  const int tw = variants[0].width();
  return static_cast<int64_t>(tw) * (e.bits / 8) <= kWindow && map.width >= 2 * tw;
}

Result<Bytes> encode_map(std::span<const Plane> variants, const MapOptions& map,
                         const EncodeOptions& e) {
  return encode_to_bytes(variants, nullptr, map, e);
}

Result<Bytes> encode_map(std::span<const Plane> variants, const MapSamples* stored,
                         const MapOptions& map, const EncodeOptions& e) {
  if (stored != nullptr && !samples_fit(*stored, variants, e.bits)) stored = nullptr;
  return encode_to_bytes(variants, stored, map, e);
}

Result<Bytes> encode_map(std::span<const Plane> variants, const MapSamples* stored,
                         const MapOptions& map, const EncodeOptions& e,
                         std::shared_ptr<const GaussianTiles> gaussian) {
  if (stored != nullptr && !samples_fit(*stored, variants, e.bits)) stored = nullptr;
  return encode_to_bytes(variants, stored, map, e, std::move(gaussian));
}

Status encode_map_to_file(const std::string& path, std::span<const Plane> variants,
                          const MapOptions& map, const EncodeOptions& e) {
  if (bands_apply(map, e)) {
    return write_streamed(
        path, [&](const ByteSink& sink) { return encode_bands(MapRows(variants, map), e, sink); });
  }
  if (!map_fast_path_applies(variants, map, e)) {
    return encode_rows_to_file(path, map.width, map.height, 1, map_rows(variants, map), e);
  }
  BLENDTILE_RETURN_IF_ERROR(validate(e, 1));
  return write_streamed(
      path, [&](const ByteSink& sink) { return encode_fast(variants, nullptr, map, e, sink); });
}

}  // namespace blendtile
