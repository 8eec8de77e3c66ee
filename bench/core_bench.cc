// Google Benchmark programs for the core's hot paths. Run: build/bench/blendtile_bench
// (--benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians);
// bench/run.sh runs them with the other tools and prints the ratios.
#include <benchmark/benchmark.h>

#include <random>

#include "blendtile/codec.h"
#include "blendtile/map.h"
#include "blendtile/map_encode.h"
#include "blendtile/parallel.h"
#include "blendtile/perlin.h"
#include "blendtile/tile.h"

#ifdef BLENDTILE_HAVE_LIBNOISE
#include <libnoise/noise.h>
#endif

namespace blendtile {
namespace {

Image random_texture(int size) {
  Image img(size, size, 1);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> dist(0.0f, 1.0f);
  for (int i = 0; i < size * size; ++i) img.data()[i] = dist(rng);
  return img;
}

// The default pipeline on a texture: periodic component, one B-spline level, range. Sizes 256
// to 2048 show how its cost grows (bench/run.sh divides by N² log N).
void BM_TilePipeline(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  const Image texture = random_texture(size);
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.width = r.height = size;
  for (auto _ : state) benchmark::DoNotOptimize(make_tiles(r, &texture));
  state.SetItemsProcessed(state.iterations() * size * size);
}
BENCHMARK(BM_TilePipeline)
    ->RangeMultiplier(2)
    ->Range(256, 2048)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Periodic Perlin fBm, 5 octaves, one thread: items/s is pixels/s.
void BM_PerlinFbm(benchmark::State& state) {
  set_thread_count(1);
  const int size = static_cast<int>(state.range(0));
  PerlinOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(perlin_fbm(o, size, size));
  state.SetItemsProcessed(state.iterations() * size * size);
  set_thread_count(0);
}
BENCHMARK(BM_PerlinFbm)->Arg(1024)->Unit(benchmark::kMillisecond);

#ifdef BLENDTILE_HAVE_LIBNOISE
// libnoise's Perlin module (not tileable), 5 octaves, sampled on the same grid of 4 cells across,
// into the same float plane, one thread.
void BM_LibnoisePerlin(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  noise::module::Perlin perlin;
  perlin.SetOctaveCount(5);
  perlin.SetFrequency(1.0);
  Plane out(size, size);
  for (auto _ : state) {
    for (int y = 0; y < size; ++y) {
      float* row = out.row(y);
      const double v = (y + 0.5) * 4.0 / size;
      for (int x = 0; x < size; ++x) {
        row[x] = static_cast<float>(perlin.GetValue((x + 0.5) * 4.0 / size, v, 0.0));
      }
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * size * size);
}
BENCHMARK(BM_LibnoisePerlin)->Arg(1024)->Unit(benchmark::kMillisecond);
#endif

TileSet map_tiles(int size, int variants) {
  TileRecipe r;
  r.width = r.height = size;
  r.variants = variants;
  return *make_tiles(r, nullptr);
}

// A size² map of a 128² tile, encoded as an 8-bit PNG at zlib level 1 by encode_map (the fast
// path): items/s is pixels/s, flat from 1024² to 16384² if the cost per pixel is.
void BM_MapEncode(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  const TileSet set = map_tiles(128, 1);
  const MapOptions m{size, size, 0, 0, 0};
  EncodeOptions e;
  e.compression = 1;
  size_t bytes = 0;
  for (auto _ : state) {
    Result<Bytes> png = encode_map(set.variants, m, e);
    bytes = png->size();
    benchmark::DoNotOptimize(png);
  }
  state.SetItemsProcessed(state.iterations() * int64_t{size} * size);
  state.counters["png_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_MapEncode)
    ->RangeMultiplier(4)
    ->Range(1024, 16384)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// What a server's cold map request encodes: a 512² map of a default (256²) tile, at level 6.
void BM_MapEncodeServerDefault(benchmark::State& state) {
  const TileSet set = map_tiles(256, 1);
  const MapOptions m{512, 512, 0, 0, 0};
  for (auto _ : state) benchmark::DoNotOptimize(encode_map(set.variants, m, EncodeOptions{}));
  state.SetItemsProcessed(state.iterations() * 512 * 512);
}
BENCHMARK(BM_MapEncodeServerDefault)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The same 4096² map through the plain path (render_map_row into libpng), for the ratio.
void BM_MapEncodePlain(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  const TileSet set = map_tiles(128, 1);
  const MapOptions m{size, size, 0, 0, 0};
  EncodeOptions e;
  e.compression = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(encode_rows(
        size, size, 1, [&](int y, float* row) { render_map_row(set.variants, m, y, row); }, e));
  }
  state.SetItemsProcessed(state.iterations() * int64_t{size} * size);
}
BENCHMARK(BM_MapEncodePlain)->Arg(4096)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace blendtile

BENCHMARK_MAIN();
