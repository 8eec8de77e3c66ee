// The hinted deflater (io/src/hinted_deflate.h) beside libdeflate at level 1, its fastest
// search, on the same bytes: the filtered rows of a PNG map as encode_map deflates them (taken
// from a map it made), with the hints it gives for a one-variant map. The hinted stream must be
// the map's own, byte for byte, or the benchmark fails: the hints are the encoder's. Counters:
// compressed bytes and their share of the rows. bench/core_ratios.sh prints the ratios.
#include <benchmark/benchmark.h>
#include <libdeflate.h>
#include <zlib.h>

#include <cstring>
#include <vector>

#include "blendtile/map_encode.h"
#include "blendtile/tile.h"
#include "hinted_deflate.h"

namespace blendtile {
namespace {

using ByteVector = std::vector<unsigned char>;

uint32_t read_u32(const unsigned char* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | p[3];
}

// A map's rows, its deflate stream and the hints that made it.
struct MapRows {
  size_t line = 0;  // bytes of a filtered row: the filter type, then the samples
  ByteVector rows;  // every row, one after another
  std::vector<std::vector<DeflateHint>> hints;  // one list per row
  ByteVector deflated;                          // the map's IDAT data without zlib's framing
};

// The hints encode_map gives a one-variant map at offset (0, 0): each cell after a row's first
// repeats the cell before it, and a row a tile height back repeats whole when that is in reach.
std::vector<DeflateHint> one_variant_hints(int y, int map_width, int tile_width, int tile_height,
                                           size_t line) {
  const bool vertical = static_cast<size_t>(tile_height) * line <= 32768;
  if (vertical && y > tile_height) {
    return {{0, static_cast<uint32_t>(line), static_cast<uint32_t>(tile_height * line)}};
  }
  std::vector<DeflateHint> hints;
  for (int x = tile_width; x < map_width; x += tile_width) {
    const int end = std::min(map_width, x + tile_width);
    hints.push_back({static_cast<uint32_t>(1 + x), static_cast<uint32_t>(1 + end),
                     static_cast<uint32_t>(tile_width)});
  }
  return hints;
}

MapRows map_rows(int map_size, int tile_size) {
  TileRecipe r;
  r.width = r.height = tile_size;
  const TileSet set = *make_tiles(r, nullptr);
  EncodeOptions e;
  e.compression = 1;
  const Bytes png = *encode_map(set.variants, MapOptions{map_size, map_size, 0, 0, 0}, e);
  ByteVector zlib_stream;
  for (size_t at = 8; at + 12 <= png.size();) {
    const uint32_t length = read_u32(&png[at]);
    if (std::memcmp(&png[at + 4], "IDAT", 4) == 0) {
      zlib_stream.insert(zlib_stream.end(), &png[at + 8], &png[at + 8] + length);
    }
    at += 12 + length;
  }
  MapRows m;
  m.line = 1 + static_cast<size_t>(map_size);
  m.rows.resize(m.line * map_size);
  uLongf size = m.rows.size();
  if (uncompress(m.rows.data(), &size, zlib_stream.data(), zlib_stream.size()) != Z_OK ||
      size != m.rows.size()) {
    m.rows.clear();
  }
  m.deflated.assign(zlib_stream.begin() + 2, zlib_stream.end() - 4);
  for (int y = 0; y < map_size; ++y) {
    m.hints.push_back(one_variant_hints(y, map_size, tile_size, tile_size, m.line));
  }
  return m;
}

void set_counters(benchmark::State& state, const MapRows& m, size_t compressed) {
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * m.rows.size()));
  state.counters["compressed_bytes"] = static_cast<double>(compressed);
  state.counters["of_rows"] = static_cast<double>(compressed) / static_cast<double>(m.rows.size());
}

// Row by row, taking the output after each as encode_map does.
void BM_DeflateMapRowsHinted(benchmark::State& state) {
  const MapRows m = map_rows(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (m.rows.empty()) return state.SkipWithError("the map's rows did not inflate");
  ByteVector out;
  for (auto _ : state) {
    out.clear();
    HintedDeflater deflater;
    for (size_t y = 0; y < m.hints.size(); ++y) {
      deflater.add({m.rows.data() + y * m.line, m.line}, m.hints[y]);
      out.insert(out.end(), deflater.output().begin(), deflater.output().end());
      deflater.output().clear();
    }
    deflater.finish();
    out.insert(out.end(), deflater.output().begin(), deflater.output().end());
    benchmark::DoNotOptimize(out.data());
  }
  if (out != m.deflated) return state.SkipWithError("not the hints encode_map gives");
  set_counters(state, m, out.size());
}

// All rows in one call: libdeflate has no streaming interface, and one call is its fastest use.
void BM_DeflateMapRowsLibdeflate1(benchmark::State& state) {
  const MapRows m = map_rows(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (m.rows.empty()) return state.SkipWithError("the map's rows did not inflate");
  libdeflate_compressor* c = libdeflate_alloc_compressor(1);
  ByteVector out(libdeflate_deflate_compress_bound(c, m.rows.size()));
  size_t compressed = 0;
  for (auto _ : state) {
    compressed =
        libdeflate_deflate_compress(c, m.rows.data(), m.rows.size(), out.data(), out.size());
    benchmark::DoNotOptimize(out.data());
  }
  libdeflate_free_compressor(c);
  set_counters(state, m, compressed);
}

// {map side, tile side}: README benchmark 1's map, and a server's default map of a default tile.
BENCHMARK(BM_DeflateMapRowsHinted)
    ->Args({4096, 128})
    ->Args({512, 256})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_DeflateMapRowsLibdeflate1)
    ->Args({4096, 128})
    ->Args({512, 256})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace blendtile
