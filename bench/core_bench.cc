// Google Benchmark programs for the core's hot paths. Run: build/bench/blendtile_bench
// (--benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians).
#include <benchmark/benchmark.h>

#include <random>

#include "blendtile/codec.h"
#include "blendtile/map.h"
#include "blendtile/parallel.h"
#include "blendtile/perlin.h"
#include "blendtile/tile.h"

namespace blendtile {
namespace {

Image random_texture(int size) {
  Image img(size, size, 1);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> dist(0.0f, 1.0f);
  for (int i = 0; i < size * size; ++i) img.data()[i] = dist(rng);
  return img;
}

// The default pipeline on a texture: periodic component, one B-spline level, range.
void BM_TilePipeline(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  const Image texture = random_texture(size);
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.width = r.height = size;
  for (auto _ : state) benchmark::DoNotOptimize(make_tiles(r, &texture));
  state.SetItemsProcessed(state.iterations() * size * size);
}
BENCHMARK(BM_TilePipeline)->Arg(128)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();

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

// A 4096² map of a 128² tile with 4 variants, rendered row by row into an 8-bit PNG at zlib 1.
void BM_MapRenderEncode(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  TileRecipe r;
  r.width = r.height = 128;
  r.variants = 4;
  r.border = 16;
  const TileSet set = *make_tiles(r, nullptr);
  const MapOptions m{size, size, 0, 0, 0};
  EncodeOptions e;
  e.compression = 1;
  size_t bytes = 0;
  for (auto _ : state) {
    Result<Bytes> png = encode_rows(
        size, size, 1, [&](int y, float* row) { render_map_row(set.variants, m, y, row); }, e);
    bytes = png->size();
    benchmark::DoNotOptimize(png);
  }
  state.SetItemsProcessed(state.iterations() * int64_t{size} * size);
  state.counters["png_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_MapRenderEncode)->Arg(4096)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace blendtile

BENCHMARK_MAIN();
